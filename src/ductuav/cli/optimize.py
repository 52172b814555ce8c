"""``ductuav optimize``: solve a transition problem file, re-simulate, write CSV/JSON/PNG.

Registered by the main CLI (:func:`ductuav.cli.build_parser`) with ``add_optimize_parser(sub)``.
"""

from __future__ import annotations

import argparse
import sys

from ..io import check_out_dir, dumps_json, result_folder
from .args import EXIT_FAILED, add_body_lateral_option, add_table_mismatch_option, int_in


def cmd_optimize(args) -> int:
    """Check the outputs (before any heavy import), then solve, re-simulate and write."""
    from .flight import rerun_path
    check_out_dir(args.out)
    return _optimize(args, rerun_path(args))


def _optimize(args, rrd) -> int:
    from ..dynamics.vehicle_model import load_flight_model
    from ..errors import ConvergenceError
    from ..ocp.config import load_problem
    from ..ocp.transition import solve_transition
    from ..results import add_transition
    from .flight import log_rerun
    prob = load_problem(args.problem)
    if args.intervals is not None:
        prob = prob.with_intervals(args.intervals)
    model = load_flight_model(args.table or prob.table, args.vehicle,
                              accept_table_mismatch=args.accept_table_mismatch,
                              body_lateral=args.body_lateral)
    failed = None
    try:
        res = solve_transition(model, prob, same_time=not args.no_same_time,
                               progress=ProgressPrinter() if args.progress else None)
    except ConvergenceError as exc:
        from ..ocp.result import TransitionResult
        if not isinstance(exc.result, TransitionResult):
            raise                       # e.g. the initial-guess trim sweep failed
        failed, res = exc, exc.result
    with result_folder(args.out) as folder:
        add_transition(folder, res, model, plots=not args.no_plots)
        if res.open_loop is not None:
            log_rerun(args, folder, rrd, res.open_loop.record(
                f"{prob.name}: 6-DOF re-simulation of the schedule, open loop"), model,
                "transition.rrd")
    files = folder.files
    s = res.summary()
    if failed is None and res.check_passed is False:
        failed = check_error(res)
    if failed is not None:
        s["error"] = str(failed)
    if args.json:
        print(dumps_json(s))
    else:
        print(f"{prob.name}: {prob.speed_start:g} -> {prob.speed_end:g} m/s, {prob.objective}: "
              f"{'converged' if res.converged else 'NOT converged'} ({res.status}) in "
              f"{res.iterations} iterations, {res.solve_s:.2f} s; T = {res.final_time_s:.3f} s, "
              f"energy {res.energy_J:.1f} J")
        for r, label in ((res.open_loop, "open loop"),
                         (res.closed_loop, "closed loop, attitude/speed-tracking SAS")):
            if r is not None:
                d, bad = r.deviation, r.failures
                print(f"  re-simulation (6-DOF, {label}): max deviation in-plane position "
                      f"{d['inplane_position_m']:.3f} m, speed {d['inplane_speed_m_s']:.3f} m/s, "
                      f"pitch {d['pitch_deg']:.3f} deg; lateral position "
                      f"{d['lateral_position_m']:.3f} m, speed {d['lateral_speed_m_s']:.3f} m/s, "
                      f"roll {d['roll_deg']:.2f} deg, yaw {d['yaw_deg']:.2f} deg: "
                      + ("within tolerance" if not bad else "NOT within tolerance ("
                         + ", ".join(bad) + ")"))
        if res.naive:
            n = res.naive
            print(f"  naive (trim sweep, constant acceleration) over {n['final_time_s']:.2f} s: "
                  f"{n['energy_J']:.1f} J; optimum at that time "
                  f"{n.get('optimal_same_time_energy_J', float('nan')):.1f} J")
        print("wrote " + ", ".join(str(f) for f in files))
    if failed is not None:
        print(f"ductuav: error: {failed}", file=sys.stderr)
        return EXIT_FAILED
    return 0


def check_error(res) -> str:
    """The failed re-simulation check in one line, each failing key with its loop."""
    bad = [f"{k.replace('_', ' ')}: {', '.join(v)}" for k, v in res.check_failures.items() if v]
    return ("the 6-DOF re-simulation of the optimal schedule deviates beyond the [check] "
            "tolerances (" + "; ".join(bad) + ")")


class ProgressPrinter:
    """IPOPT progress on stderr (stdout stays clean for --json): a line per iteration once a
    solve has run ``after_s``, then at most every ``every_s``."""

    def __init__(self, after_s: float = 2.0, every_s: float = 2.0):
        self.after_s, self.every_s = after_s, every_s
        self._last = None

    def __call__(self, it: dict) -> None:
        t = it["elapsed_s"]
        if it["iteration"] == 0:
            self._last = None
        due = self.after_s if self._last is None else self._last + self.every_s
        if t < due:
            return
        self._last = t
        fixed = ", final time fixed" if it.get("final_time_fixed") else ""
        print(f"  IPOPT N = {it['intervals']}{fixed}: iteration {it['iteration']}, objective "
              f"{it['objective']:.6g}, infeasibility {it['infeasibility']:.2e}, {t:.1f} s",
              file=sys.stderr, flush=True)


def add_optimize_parser(subparsers) -> argparse.ArgumentParser:
    sp = subparsers.add_parser("optimize", help="optimal hover <-> cruise transition (casadi "
                                                "Opti + IPOPT), re-simulated on the 6-DOF model")
    sp.add_argument("problem", help="problem file, e.g. scenarios/transition.toml")
    sp.add_argument("--out", required=True, help="output folder (ocp.csv, resim.csv, run.json, "
                                                 "PNG)")
    sp.add_argument("--table", help="aero table (default: the problem's, then "
                                    "aero_tables/d1a_default.nc)")
    sp.add_argument("--vehicle", help="vehicle TOML (default: bundled D1A)")
    add_table_mismatch_option(sp)
    add_body_lateral_option(sp)
    sp.add_argument("--intervals", type=int_in(4, 2000),
                    help="mesh intervals N (overrides the file)")
    sp.add_argument("--no-same-time", action="store_true",
                    help="skip the optimum at the naive schedule's final time (one solve)")
    sp.add_argument("--no-plots", action="store_true", help="no PNG")
    sp.add_argument("--json", action="store_true", help="print the summary as JSON")
    sp.add_argument("--progress", action=argparse.BooleanOptionalAction, default=True,
                    help="IPOPT iterations, objective and infeasibility on stderr during "
                         "solves longer than 2 s")
    from .flight import add_rerun_options
    add_rerun_options(sp)
    sp.set_defaults(func=cmd_optimize)
    return sp
