"""Transition OCP benchmark: build and solve time, IPOPT iterations vs mesh size.

    .venv/bin/python benchmarks/ocp_bench.py [--table PATH | --notional] [--intervals 30 100]
                                             [--hessian limited-memory|exact]
                                             [--body-lateral symmetric|table]

Uses aero_tables/d1a_default.nc when it exists (or --table), otherwise (or with --notional)
the notional test table of tests/test_dynamics.py built into a temporary folder. For each N it
solves the hover -> 10 m/s transition and the back-transition of scenarios/*.toml and prints
build/solve time [s], iterations, T* [s], energy [J], the re-simulation deviation and the
naive-schedule energy, then IPOPT's time split of the fine solve (casadi's solver stats):
the function evaluations (f, g, grad_f, jac_g: seconds, calls, ms per call) and the rest
(IPOPT itself: linear algebra and the L-BFGS update, plus casadi's setup of the NLP
functions). Timings are wall-clock on this machine (one process, serial casadi).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from ductuav.dynamics.vehicle_model import BODY_LATERAL

ROOT = Path(__file__).resolve().parents[1]


def _table(path, notional):
    if path:
        return Path(path), "given"
    from ductuav.dynamics.vehicle_model import default_table_path
    from ductuav.errors import ConfigError
    if not notional:
        try:
            return default_table_path(), "default"
        except ConfigError:
            pass
    sys.path.insert(0, str(ROOT / "tests"))
    from test_dynamics import notional_table_path
    return notional_table_path(Path(tempfile.mkdtemp())), "notional (tests)"


def timing_split(t: dict) -> str:
    """One line of IPOPT's time split (ductuav.ocp.nlp.solver_timing)."""
    evals = ", ".join(f"{f} {t[f'nlp_{f}_s']:.2f} s ({t[f'nlp_{f}_calls']} x "
                      f"{t[f'nlp_{f}_ms_per_call']:.1f} ms)" for f in ("jac_g", "grad_f", "g", "f"))
    return (f"function evaluations {t['function_evaluations_s']:.2f} s [{evals}]; IPOPT "
            f"(linear algebra, L-BFGS) + setup {t['ipopt_and_setup_s']:.2f} s; of solve "
            f"{t['solve_s']:.2f} s")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--table")
    ap.add_argument("--notional", action="store_true")
    ap.add_argument("--intervals", type=int, nargs="+", default=[30, 100])
    ap.add_argument("--hessian", choices=("limited-memory", "exact"), default=None)
    ap.add_argument("--problems", nargs="+", default=["transition", "back_transition"])
    ap.add_argument("--body-lateral", choices=BODY_LATERAL, default="symmetric",
                    help="FlightModel(body_lateral=) (default %(default)s)")
    ap.add_argument("--coarse", type=int, default=25,
                    help="also solve each N > this by mesh continuation from this N (0: off)")
    args = ap.parse_args(argv)
    from ductuav.dynamics import load_flight_model
    from ductuav.ocp import load_problem, solve_transition
    path, kind = _table(args.table, args.notional)
    model = load_flight_model(path, body_lateral=args.body_lateral)
    print(f"table: {path} ({kind})")
    print("build_s / solve_s: fine mesh (+ coarse build + solve with continuation); dev: max "
          "re-simulation deviation open loop | closed loop (position m, pitch deg, roll deg)")
    print(f"{'problem':>16s} {'N':>4s} {'from':>4s} {'build_s':>8s} {'solve_s':>8s} "
          f"{'iter':>5s} {'T_s':>6s} {'E_J':>8s} {'dev open':>18s} {'dev closed':>18s} "
          f"{'naive_J':>8s} status")
    for name in args.problems:
        base = load_problem(ROOT / "scenarios" / f"{name}.toml")
        if args.hessian:
            base = replace(base, hessian=args.hessian)
        for n in args.intervals:
            starts = [0] + ([args.coarse] if 0 < args.coarse < n else [])
            for nc in starts:
                prob = replace(base.with_intervals(n), coarse_intervals=nc)
                t0 = time.perf_counter()
                r = solve_transition(model, prob, same_time=False, raise_on_failure=False)
                wall = time.perf_counter() - t0
                c = r.coarse
                build = r.build_s + c.get("build_s", 0.0)
                solve = r.solve_s + c.get("solve_s", 0.0)
                d, dc, nv = r.open_loop.deviation, r.closed_loop.deviation, r.naive
                print(f"{name:>16s} {n:4d} {nc or '-':>4} {build:8.2f} {solve:8.2f} "
                      f"{r.iterations:5d} {r.final_time_s:6.3f} {r.energy_J:8.1f} "
                      f"{d['position_m']:6.2f}/{d['pitch_deg']:5.2f}/{d['roll_deg']:5.1f} "
                      f"{dc['position_m']:6.2f}/{dc['pitch_deg']:5.2f}/{dc['roll_deg']:5.1f} "
                      f"{nv['energy_J']:8.1f} {r.status}, check "
                      f"{'passed' if r.check_passed else 'FAILED'} (wall {wall:.1f} s incl. "
                      "check)",
                      flush=True)
                print("    fine solve: " + timing_split(r.solver_timing), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
