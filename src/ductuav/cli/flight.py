"""``ductuav trim``, ``simulate`` and ``replay``: thin I/O at the edge (RPM, degrees, m/s).

Registered by the main CLI (``ductuav.cli.build_parser``) with ``add_trim_parser(sub)``,
``add_simulate_parser(sub)`` and ``add_replay_parser(sub)``.

Each sub-command sets ``func(args) -> int``; errors are DuctUAVErrors (the main CLI prints them
and returns 2 for bad input, 1 for a failed computation). ``--out`` is checked before any
work; results are written as one atomic folder. A trim sweep that stops early still writes its
files and returns 1.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import ConfigError
from ..io import check_out_dir, check_out_file, dumps_json, result_folder
from .args import (
    EXIT_FAILED,
    add_flight_model_options,
    air_density,
    finite_float,
    flight_model,
    float_range,
    int_in,
)


def cmd_trim(args) -> int:
    if args.sweep is not None:
        check_out_dir(args.out)               # before any heavy import
    if args.state_space:
        if not args.linearize or Path(args.state_space).suffix not in (".json", ".npz"):
            raise ConfigError(f"--state-space {args.state_space}: needs --linearize and a "
                              "file name ending in .json or .npz")
        check_out_file(args.state_space, "--state-space")
    import numpy as np

    from ..dynamics.trim import trim_point, trim_sweep
    model = flight_model(args)
    climb = np.radians(args.climb_deg)
    turn = np.radians(args.turn_rate_dps)
    if args.sweep is not None:
        from ..results import write_sweep
        sw = trim_sweep(model, args.sweep, climb, turn, tilt=np.radians(args.tilt_deg),
                        optimise=args.optimise)
        files = write_sweep(sw, args.out, model, plots=not args.no_plots)
        for r in sw.results:
            print(f"V {r.speed:6.2f} m/s  theta {np.degrees(r.theta):7.2f} deg  rpm "
                  f"{r.rpm_front:7.0f} / {r.rpm_aft:7.0f}  power {r.power_W:7.1f} W"
                  + ("" if r.within_limits else "  [" + "; ".join(r.notes) + "]"))
        print("wrote " + ", ".join(str(f) for f in files))
        if not sw.complete:
            print(f"ductuav: trim sweep incomplete: {sw.error}", file=sys.stderr)
            return EXIT_FAILED
        return 0
    t = trim_point(model, args.speed, climb, turn, tilt=np.radians(args.tilt_deg),
                   optimise=args.optimise)
    d = t.to_dict()
    if args.linearize:
        from ..dynamics.linear import linearize
        lin = linearize(model, t)
        d["modes"] = [{"eigenvalue_re": m.eigenvalue.real, "eigenvalue_im": m.eigenvalue.imag,
                       "frequency_rad_s": m.frequency, "damping": m.damping,
                       "name": m.name, "dominant": list(m.dominant)} for m in lin.modes]
        d["derivatives"] = lin.derivatives()
        if args.state_space:
            d["state_space_file"] = str(write_state_space(lin, args.state_space))
    if args.json:
        print(dumps_json(d))
    else:
        for k, v in d.items():
            if k not in ("modes", "derivatives"):
                print(f"{k:>16s}  {v}")
        if args.linearize:
            print(lin.format_modes())
            print(lin.format_derivatives())
    return 0


def write_state_space(lin, path) -> Path:
    """The linearisation's named state space as JSON or .npz (by the suffix), atomically."""
    import numpy as np

    from ..io import atomic_path, write_text_atomic
    path = Path(path)
    ss = lin.state_space()
    if path.suffix == ".npz":
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            np.savez(f, **{k: np.asarray(v) for k, v in ss.items()})
        return path
    return write_text_atomic(path, dumps_json(ss) + "\n")


def add_trim_parser(subparsers) -> argparse.ArgumentParser:
    sp = subparsers.add_parser("trim", help="trim the 6-DOF model (Newton / IPOPT, continued "
                                            "from hover when a cold start fails) or sweep "
                                            "speed")
    g = sp.add_mutually_exclusive_group()
    g.add_argument("--speed", type=finite_float(0.0, 100.0), default=0.0, help="airspeed [m/s]")
    g.add_argument("--sweep", type=float_range(0.0, 100.0, 2001), metavar="START:STOP:STEP",
                   help="continuation sweep in airspeed [m/s], within [0, 100], at most 2001 "
                        "points; writes CSV + PNG to --out")
    sp.add_argument("--climb-deg", type=finite_float(-90.0, 90.0), default=0.0,
                    help="flight-path angle [deg], climb +")
    sp.add_argument("--turn-rate-dps", type=finite_float(-360.0, 360.0), default=0.0,
                    help="coordinated turn rate [deg/s], right +")
    sp.add_argument("--tilt-deg", type=finite_float(-30.0, 30.0), default=0.0,
                    help="fixed fan tilt [deg] (Newton trim)")
    sp.add_argument("--optimise", action="store_true",
                    help="minimum-power trim with the fan tilt free (IPOPT)")
    add_flight_model_options(sp)
    sp.add_argument("--out", default="trim_sweep", help="output folder of --sweep")
    sp.add_argument("--no-plots", action="store_true", help="no PNG (--sweep)")
    sp.add_argument("--linearize", action="store_true", help="also print modes, derivatives")
    sp.add_argument("--state-space", metavar="FILE.json|FILE.npz",
                    help="with --linearize: write the named state space (A, B, C, D, state and "
                         "input names, SI units)")
    sp.add_argument("--json", action="store_true", help="print JSON")
    sp.set_defaults(func=cmd_trim)
    return sp


DEFAULT_ENVELOPE_SPEEDS, DEFAULT_ENVELOPE_CLIMBS = "0:20:0.5", "-30:30:10"


def cmd_envelope(args) -> int:
    """Map the trim envelope over speed x flight-path angle; write CSV, PNG and run.json."""
    check_out_dir(args.out)
    import numpy as np

    from ..dynamics.envelope import (
        edge_columns,
        envelope_columns,
        format_envelope,
        trim_envelope,
    )
    from ..dynamics.trim import LIMIT_NAMES
    from ..io import provenance, write_csv
    speeds = _range(args.speeds or DEFAULT_ENVELOPE_SPEEDS, "--speeds", 0.0, 100.0)
    climbs = _range(args.climbs_deg or DEFAULT_ENVELOPE_CLIMBS, "--climbs-deg", -89.0, 89.0,
                    181)
    model = flight_model(args)
    env = trim_envelope(model, speeds, np.radians(climbs),
                        np.radians(args.turn_rate_dps), tilt=np.radians(args.tilt_deg))
    cols, edges = envelope_columns(model, env), edge_columns(env)
    with result_folder(args.out) as folder:
        write_csv(folder / "envelope.csv", cols)
        write_csv(folder / "envelope_edges.csv", edges)
        folder.meta.update({
            **provenance(model), "speeds_m_s": speeds, "climbs_deg": climbs,
            "turn_rate_dps": args.turn_rate_dps, "tilt_deg": args.tilt_deg,
            "limit_codes": list(LIMIT_NAMES),
            "edges": [{"climb_deg": float(np.degrees(e.climb)), "edge_speed_m_s": e.edge_speed,
                       "first_failed_m_s": e.first_failed, "limiting_constraint": e.limit,
                       "limit_detail": e.detail} for e in env.edges]})
        if not args.no_plots:
            from ..viz.figures import plot_envelope
            plot_envelope(cols, edges, LIMIT_NAMES, folder / "envelope.png",
                          f"trim envelope, turn rate {args.turn_rate_dps:g} deg/s")
    print(format_envelope(env))
    print("wrote " + ", ".join(str(f) for f in folder.files))
    if not env.trimmed.any():
        print("ductuav: error: no flight condition trims", file=sys.stderr)
        return EXIT_FAILED
    return 0


def _range(text: str, option: str, lo: float, hi: float, max_points: int = 2001):
    """START:STOP:STEP within [lo, hi], at most ``max_points`` values; else a named error."""
    try:
        return float_range(lo, hi, max_points)(text)
    except argparse.ArgumentTypeError as exc:
        raise ConfigError(f"{option}: {exc}") from None


def add_envelope_parser(subparsers) -> argparse.ArgumentParser:
    sp = subparsers.add_parser("envelope", help="map where the vehicle trims over speed x "
                                                "flight-path angle and which limit ends it")
    sp.add_argument("--speeds", metavar="START:STOP:STEP",
                    help="airspeeds [m/s] of each continuation sweep (from 0; default "
                         f"{DEFAULT_ENVELOPE_SPEEDS})")
    sp.add_argument("--climbs-deg", metavar="START:STOP:STEP",
                    help="flight-path angles [deg], climb + (default "
                         f"{DEFAULT_ENVELOPE_CLIMBS}; a negative start needs "
                         "--climbs-deg=-30:30:10)")
    sp.add_argument("--turn-rate-dps", type=finite_float(-360.0, 360.0), default=0.0,
                    help="coordinated turn rate [deg/s], right +")
    sp.add_argument("--tilt-deg", type=finite_float(-30.0, 30.0), default=0.0,
                    help="fixed fan tilt [deg]")
    sp.add_argument("--out", default="envelope", help="output folder (envelope.csv, "
                                                      "envelope_edges.csv, PNG, run.json)")
    sp.add_argument("--no-plots", action="store_true", help="no PNG")
    add_flight_model_options(sp)
    sp.set_defaults(func=cmd_envelope)
    return sp


def cmd_sas(args) -> int:
    """Design the scheduled LQR SAS on the table and print its closed-loop eigenvalues."""
    import numpy as np

    from ..dynamics.sas import design_sas
    speeds = _range(args.speeds or "0:20:1", "--speeds", 0.0, 100.0)
    model = flight_model(args)
    d = design_sas(model, speeds, np.radians(args.climb_deg))
    if args.json:
        out = d.summary()
        out["closed_loop_eigenvalues"] = [
            [{"re": float(z.real), "im": float(z.imag)} for z in p.closed_loop]
            for p in d.points]
        print(dumps_json(out))
    else:
        print(d.format())
        if not d.complete:
            print(f"design sweep incomplete: {d.error.splitlines()[0]}")
    if not d.stable:
        print("ductuav: error: the closed loop is unstable at "
              + ", ".join(f"{p.speed:g}" for p in d.points if not p.stable) + " m/s",
              file=sys.stderr)
        return EXIT_FAILED
    return 0


def add_sas_parser(subparsers) -> argparse.ArgumentParser:
    sp = subparsers.add_parser("sas", help="design the LQR stability augmentation scheduled "
                                           "over speed and print its closed-loop eigenvalues")
    sp.add_argument("--speeds", metavar="START:STOP:STEP",
                    help="design speeds [m/s] (continuation from 0; default 0:20:1, ends at "
                         "the trim envelope)")
    sp.add_argument("--climb-deg", type=finite_float(-89.0, 89.0), default=0.0,
                    help="flight-path angle of the design trims [deg]")
    sp.add_argument("--json", action="store_true", help="print JSON")
    add_flight_model_options(sp)
    sp.set_defaults(func=cmd_sas)
    return sp


def cmd_simulate(args) -> int:
    """Check the outputs (before any heavy import), then run the scenario and write."""
    check_out_dir(args.out)
    if args.monte_carlo is not None:
        return _monte_carlo(args)
    return _simulate(args, rerun_path(args))


def _monte_carlo(args) -> int:
    """``simulate --monte-carlo N``: N runs (dynamics.monte_carlo), a row each in
    monte_carlo.csv, the percentiles in run.json and monte_carlo.png; exit 1 if any departed."""
    import contextlib

    from ..dynamics import monte_carlo as mc
    from ..dynamics.scenario import load_scenario
    from ..io import provenance, write_csv
    sc = load_scenario(args.scenario)
    mc.check_size(sc, args.monte_carlo)
    setup = mc.FlightSetup(args.table or sc.table, args.vehicle, args.accept_table_mismatch,
                           air_density(args), args.body_lateral)
    model = mc.flight_model(setup)            # bad table / vehicle: named before any run

    def progress(done, n):
        print(f"\rmonte carlo: {done}/{n} runs", end="" if done < n else "\n", flush=True)

    with contextlib.ExitStack() as stack:
        ex = _executor(args, stack)
        rows = mc.run_monte_carlo(sc, setup, args.monte_carlo, args.seed, ex, progress,
                                  jit=args.jit)
    s = mc.summary(rows)
    print(mc.format_summary(s))
    with result_folder(args.out) as folder:
        cols = {k: [r.get(k, 0.0) for r in rows] for k in rows[0]}
        write_csv(folder / "monte_carlo.csv", cols)
        folder.meta.update({"monte_carlo": {"runs": args.monte_carlo, "seed": args.seed,
                                            "spec": sc.monte_carlo, **s},
                            "scenario": sc.raw, "scenario_file": sc.source,
                            **provenance(model)})
        if not args.no_plots:
            from ..viz.figures import plot_monte_carlo
            plot_monte_carlo(rows, folder / "monte_carlo.png", f"{sc.name}: {len(rows)} runs")
    print("wrote " + ", ".join(str(f) for f in folder.files))
    if s["departed"]:
        print(f"ductuav: error: {s['departed']} of {s['runs']} runs departed", file=sys.stderr)
        return EXIT_FAILED
    return 0


def _executor(args, stack):
    """None (this process), spawned processes (--workers) or a Dask cluster (--scheduler)."""
    if args.scheduler:
        try:
            import distributed
        except ImportError as exc:
            raise ConfigError(f"--scheduler needs dask.distributed (pip install "
                              f"'ductuav[cluster]'): {exc}") from None
        client = stack.enter_context(distributed.Client(args.scheduler))
        return client.get_executor(pure=False)
    if args.workers > 1:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor
        return stack.enter_context(ProcessPoolExecutor(args.workers,
                                                       mp_context=mp.get_context("spawn")))
    return None


def _simulate(args, rrd) -> int:
    from ..dynamics.scenario import load_scenario, run_scenario
    from ..results import StreamedResults, add_simulation, write_sweep
    sc = load_scenario(args.scenario)
    model = flight_model(args, sc.table)
    if sc.kind == "sweep":
        res = run_scenario(sc, model)
        files = write_sweep(res.sweep, args.out, model, plots=not args.no_plots)
        print(f"{sc.name}: {len(res.sweep.results)} trim points; wrote "
              + ", ".join(str(f) for f in files))
        if not res.sweep.complete:
            print(f"ductuav: trim sweep incomplete: {res.sweep.error}", file=sys.stderr)
            return EXIT_FAILED
        return 0
    with result_folder(args.out) as folder:     # results.csv streams in as the run goes
        stream = StreamedResults(folder, sc.source, sc.limits)
        res = run_scenario(sc, model, jit=args.jit, progress=_step_progress, sink=stream)
        _print_simulation(sc, res)
        add_simulation(folder, res, plots=not args.no_plots, streamed=stream)
        log_rerun(args, folder, rrd, res.sim.record(sc.source), model)
    outside = rrd is not None and not rrd.absolute().is_relative_to(folder.final)
    print("wrote " + ", ".join(str(f) for f in [*folder.files, *([rrd] if outside else [])]))
    if res.outcome.departed:
        print(f"ductuav: error: {sc.name} departed: "
              + "; ".join(f"{e.kind} at t = {e.time_s:.3f} s" for e in res.outcome.events),
              file=sys.stderr)
        return EXIT_FAILED
    return 0


def _print_simulation(sc, res) -> None:
    """The console summary of a simulation: final state, the SAS, the outcome."""
    import numpy as np
    s = res.sim
    last = int(np.flatnonzero(np.all(np.isfinite(s.x), axis=1))[-1])
    print(f"{sc.name}: {s.t[-1]:g} s at dt {s.dt:g} s ({'JIT' if s.jit else 'interpreted'}); "
          f"final pitch {np.degrees(s.outputs['theta'][last]):.2f} deg, height "
          f"{-s.x[last, 2]:.2f} m, airspeed {s.outputs['airspeed'][last]:.2f} m/s")
    if res.sas_design is not None:
        d = res.sas_design
        print(f"SAS: LQR scheduled over {d.speeds[0]:g} to {d.speeds[-1]:g} m/s "
              f"({len(d.points)} design points), closed loop "
              + ("stable at every one" if d.stable else "UNSTABLE at some"))
    print(res.outcome.summary())


def _step_progress(done: int, n: int) -> None:
    """Progress of a simulation longer than one chunk (dynamics.simulate.CHUNK_STEPS)."""
    from ..dynamics.simulate import CHUNK_STEPS
    if n > CHUNK_STEPS:
        print(f"\rsimulate: {done:,}/{n:,} steps", end="" if done < n else "\n", flush=True)


def rerun_path(args):
    """The ``--rrd`` file checked before the work: ``None`` (not saving, or into the result
    folder as ``default_name``) or an outside path."""
    if args.rerun != "save" or args.rrd is None:
        return None
    return check_out_file(args.rrd, "--rrd")


def log_rerun(args, folder, rrd, record, model, default_name: str = "flight.rrd") -> None:
    """``--rerun``: spawn/connect a viewer, or save ``rrd`` (default: into the result folder)."""
    if not args.rerun:
        return
    from ..viz.flight import with_disk_fields, write_rerun
    path = None
    if args.rerun == "save":
        path = rrd.absolute() if rrd is not None else folder / default_name
        if path.is_relative_to(folder.final):          # inside --out: into the new folder
            path = folder / path.relative_to(folder.final)
    write_rerun(with_disk_fields(record, model.table), model.vehicle, args.rerun, path)


def add_rerun_options(sp) -> None:
    """``--rerun spawn|connect|save [--rrd FILE]``: replay the flight in rerun after the run."""
    sp.add_argument("--rerun", choices=("spawn", "connect", "save"),
                    help="log the flight to rerun (save writes OUT/flight.rrd or --rrd)")
    sp.add_argument("--rrd", help="recording file for --rerun save")


def add_simulate_parser(subparsers) -> argparse.ArgumentParser:
    sp = subparsers.add_parser("simulate", help="run a scenario TOML (6-DOF, RK4)")
    sp.add_argument("scenario", help="scenario file, e.g. scenarios/hover_hold.toml")
    sp.add_argument("--out", required=True, help="output folder (results.csv, run.json, PNG)")
    add_flight_model_options(sp, "aero table (default: the scenario's, then "
                                 "aero_tables/d1a_default.nc)")
    sp.add_argument("--jit", action=argparse.BooleanOptionalAction, default=True,
                    help="compile the RK4 step with gcc (falls back with a warning)")
    sp.add_argument("--no-plots", action="store_true", help="no PNG")
    mc = sp.add_argument_group("Monte Carlo (the scenario's [monte_carlo] ranges, gust seeds)")
    mc.add_argument("--monte-carlo", type=int_in(1, 10_000), metavar="N",
                    help="run N perturbed copies; monte_carlo.csv, percentiles in run.json")
    mc.add_argument("--seed", type=int_in(0, 2**31 - 1), default=0,
                    help="Monte Carlo seed (run k draws from (seed, k)) (default %(default)s)")
    mc.add_argument("--workers", type=int_in(1, 1024), default=1,
                    help="local processes (default %(default)s)")
    mc.add_argument("--scheduler", help="Dask scheduler address (tcp://host:8786)")
    add_rerun_options(sp)
    sp.set_defaults(func=cmd_simulate)
    return sp


def cmd_replay(args) -> int:
    """Replay a results CSV in rerun: geometry, pose, trail, force arrows, disk fields,
    time series."""
    from ..record import load_results_csv
    from ..vehicle import load_vehicle
    from ..viz.rerun_log import (
        FORCE_SCALE,
        close_recording,
        log_flight,
        log_vehicle_geometry,
        make_blueprint,
        open_recording,
    )
    if args.save is not None:
        check_out_file(args.save, "--save")
    vehicle = load_vehicle(args.vehicle)
    record = load_results_csv(args.results, vehicle)
    if args.disk_fields is not None:
        record = _with_disk_fields(record, args.disk_fields)
    if args.save is not None:
        mode, where = "save", {"path": args.save}
    elif args.connect is not None:
        mode, where = "connect", {"url": args.connect or None}
    else:
        mode, where = "spawn", {}
    rec = open_recording(mode, blueprint=make_blueprint(record.fan_names), **where)
    log_vehicle_geometry(rec, vehicle)
    log_flight(rec, record, vehicle, force_scale=args.force_scale or FORCE_SCALE,
               disk_every=args.disk_every, trail_every=args.trail_every)
    close_recording(rec)
    if args.save is not None:
        print(f"wrote {args.save} ({args.save.stat().st_size / 1e6:.2f} MB)")
    return 0


def _with_disk_fields(record, path: Path):
    import dataclasses

    import numpy as np

    from ..errors import ConfigError
    with np.load(path) as z:
        extra = {k: z[k] for k in ("inflow_speed", "blade_alpha") if k in z}
    if not extra:
        raise ConfigError(f"{path}: holds neither 'inflow_speed' nor 'blade_alpha'")
    return dataclasses.replace(record, **extra)


def add_replay_parser(subparsers) -> argparse.ArgumentParser:
    sp = subparsers.add_parser("replay", help="replay a results CSV in rerun (save, spawn or "
                                              "connect)")
    sp.add_argument("results", type=Path, help="results CSV of simulate (units in the "
                                               "column names)")
    dest = sp.add_mutually_exclusive_group()
    dest.add_argument("--save", type=Path, metavar="OUT.rrd", help="write a .rrd file")
    dest.add_argument("--spawn", action="store_true", help="start a viewer (the default)")
    dest.add_argument("--connect", nargs="?", const="", metavar="URL",
                      help="connect to a running viewer (default: its standard address)")
    sp.add_argument("--vehicle", type=Path, help="vehicle TOML (default: the bundled D1A)")
    sp.add_argument("--disk-fields", type=Path, metavar="FIELDS.npz",
                    help="npz with inflow_speed [m/s] and blade_alpha [rad], "
                         "(N, nfan, nr, npsi)")
    sp.add_argument("--force-scale", type=finite_float(1e-6, 10.0),
                    help="arrow length per force [m/N] (default: viz.rerun_log.FORCE_SCALE, "
                         "0.02)")
    sp.add_argument("--disk-every", type=int_in(1, 10**6), default=10,
                    help="log disk meshes every k-th step (default %(default)s)")
    sp.add_argument("--trail-every", type=int_in(1, 10**6), default=10,
                    help="update the trail every k-th step (default %(default)s)")
    sp.set_defaults(func=cmd_replay)
    return sp
