"""Monte Carlo over a scenario: gust seeds and initial-condition perturbations.

Run k of ``N`` draws from ``numpy.random.default_rng([seed, k])`` (so any run is reproduced
alone, whatever the worker count or order): a uniform perturbation in [-h, h] of each state
named in the scenario's ``[monte_carlo]`` table (half-widths h, added to the initial trim's
perturbation or to the explicit state), and, where the scenario has ``[turbulence]`` and
``gust_seeds`` is true (the default), a fresh turbulence seed. Each run is simulated as
``ductuav simulate`` would (:func:`~ductuav.dynamics.scenario.run_scenario`) and reduced to
its outcome metrics (:data:`METRICS`); the summary holds their percentiles and the departures.

Runs go to a ``concurrent.futures`` executor: in this process (``workers = 1``), in spawned
processes, or on a Dask cluster (``distributed.Client(scheduler).get_executor()``). A worker
builds the flight model once (its own cache) from the table and vehicle paths it is given.
"""

from __future__ import annotations

import functools
from concurrent.futures import Executor, as_completed
from dataclasses import dataclass, replace

import numpy as np

from ..errors import ConfigError

#: the per-run outcome metrics (display units in the names)
METRICS = ("departed", "departure_time_s", "roll_max_deg", "pitch_max_deg", "rate_max_dps",
           "height_loss_m", "airspeed_change_max_m_s")
#: the departure kinds of dynamics.outcome (a 0/1 column each: ``event_<kind>``)
EVENT_KINDS = ("attitude", "rate", "table", "motors", "non-finite", "ground")
#: percentiles of the summary
PERCENTILES = (5, 50, 95)
#: the largest N (the work is N x the scenario's steps, checked before any run)
MAX_RUNS = 10_000


@dataclass(frozen=True)
class FlightSetup:
    """What a worker needs to build the flight model (paths and flags, cheap to send)."""

    table: str | None
    vehicle: str | None
    accept_table_mismatch: bool = False
    rho: float | None = None
    body_lateral: str = "symmetric"


@functools.lru_cache(maxsize=2)
def flight_model(setup: FlightSetup):
    """The FlightModel of a setup, built once per process."""
    from .vehicle_model import load_flight_model
    return load_flight_model(setup.table, setup.vehicle,
                             accept_table_mismatch=setup.accept_table_mismatch, rho=setup.rho,
                             body_lateral=setup.body_lateral)


def draw(scenario, k: int, seed: int) -> tuple[dict, int | None]:
    """Run k's perturbation {state key: SI value} and turbulence seed (None: the file's)."""
    mc = scenario.monte_carlo or {}
    rng = np.random.default_rng([seed, k])
    pert = {key: float(rng.uniform(-h, h)) for key, h in sorted(mc.get("ranges", {}).items())}
    gust = (int(rng.integers(0, 2**31 - 1)) if scenario.turbulence is not None
            and mc.get("gust_seeds", True) else None)
    return pert, gust


def perturbed(scenario, pert: dict, gust: int | None):
    """The scenario of one run: ``pert`` added to the initial state, turbulence seed ``gust``."""
    ini = scenario.initial
    field = "perturbation" if ini.mode == "trim" else "explicit"
    base = getattr(ini, field)
    ini = replace(ini, **{field: {**base, **{k: base.get(k, 0.0) + v for k, v in pert.items()}}})
    turb = scenario.turbulence if gust is None else {**scenario.turbulence, "seed": gust}
    return replace(scenario, initial=ini, turbulence=turb)


def run_one(scenario, setup: FlightSetup, k: int, seed: int, jit: bool = True) -> dict:
    """Run k: its draw and its outcome metrics (a flat dict of numbers)."""
    from .scenario import run_scenario
    pert, gust = draw(scenario, k, seed)
    res = run_scenario(perturbed(scenario, pert, gust), flight_model(setup), jit=jit)
    return {"run": k, **{f"d_{key}": v for key, v in pert.items()},
            "gust_seed": -1 if gust is None else gust, **metrics(res)}


def metrics(res) -> dict:
    """The :data:`METRICS` of a ScenarioResult."""
    o, s = res.outcome, res.sim
    finite = np.all(np.isfinite(s.x), axis=1)
    v = s.outputs["airspeed"][finite]
    return {"departed": float(o.departed),
            "departure_time_s": min((e.time_s for e in o.events), default=float("nan")),
            "roll_max_deg": o.peaks["roll_max_deg"], "pitch_max_deg": o.peaks["pitch_max_deg"],
            "rate_max_dps": o.peaks["rate_max_dps"],
            "height_loss_m": max(0.0, -o.peaks["height_min_m"]),
            "airspeed_change_max_m_s": float(np.max(np.abs(v - v[0]))) if v.size else np.nan,
            **{f"event_{k}": float(any(e.kind == k for e in o.events)) for k in EVENT_KINDS}}


def check_size(scenario, n: int) -> None:
    """Refuse N outside [1, MAX_RUNS] before any work, naming the bound."""
    if scenario.kind != "simulation":
        raise ConfigError(f"{scenario.source}: --monte-carlo needs a simulation scenario")
    if not 1 <= n <= MAX_RUNS:
        raise ConfigError(f"--monte-carlo {n}: between 1 and {MAX_RUNS:,} runs")


def run_monte_carlo(scenario, setup: FlightSetup, n: int, seed: int, executor: Executor | None,
                    progress=None, jit: bool = True) -> list[dict]:
    """The N runs' rows, in run order. ``executor`` None: in this process. ``progress``:
    called with (done, n) after each run."""
    check_size(scenario, n)
    rows = {}
    if executor is None:
        for k in range(n):
            rows[k] = run_one(scenario, setup, k, seed, jit)
            if progress:
                progress(len(rows), n)
    else:
        futures = [executor.submit(run_one, scenario, setup, k, seed, jit) for k in range(n)]
        for f in as_completed(futures):
            r = f.result()
            rows[r["run"]] = r
            if progress:
                progress(len(rows), n)
    return [rows[k] for k in range(n)]


def summary(rows: list[dict]) -> dict:
    """Departures and the percentiles (and min, max) of every metric over the runs."""
    out = {"runs": len(rows), "departed": int(sum(r["departed"] for r in rows)),
           "departures_by_kind": {k: int(sum(r[f"event_{k}"] for r in rows))
                                  for k in EVENT_KINDS},
           "metrics": {}}
    for m in METRICS[1:]:
        x = np.array([r[m] for r in rows], float)
        x = x[np.isfinite(x)]
        out["metrics"][m] = ({"n": int(x.size), "min": float(x.min()), "max": float(x.max()),
                              **{f"p{p}": float(np.percentile(x, p)) for p in PERCENTILES}}
                             if x.size else {"n": 0})
    return out


def format_summary(s: dict) -> str:
    """Console lines of :func:`summary`."""
    kinds = ", ".join(f"{k} {n}" for k, n in s["departures_by_kind"].items() if n)
    lines = [f"monte carlo: {s['runs']} runs, {s['departed']} departed"
             + (f" (runs with: {kinds})" if kinds else "")]
    for m, v in s["metrics"].items():
        if v["n"]:
            lines.append(f"  {m:24s} " + "  ".join(f"p{p} {v[f'p{p}']:9.3f}"
                                                  for p in PERCENTILES)
                         + f"  (min {v['min']:.3f}, max {v['max']:.3f}, n {v['n']})")
        else:
            lines.append(f"  {m:24s} (no finite values)")
    return "\n".join(lines)
