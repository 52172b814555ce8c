"""Transition OCP benchmark: build and solve time, IPOPT iterations vs mesh size.

    .venv/bin/python benchmarks/ocp_bench.py [--table PATH | --notional] [--intervals 30 100]
                                             [--hessian limited-memory|exact]

Uses aero_tables/d1a_default.nc when it exists (or --table), otherwise (or with --notional)
the notional test table of tests/test_dynamics.py built into a temporary folder. For each N it
solves the hover -> 10 m/s transition and the back-transition of scenarios/*.toml and prints
build/solve time [s], iterations, T* [s], energy [J], the re-simulation deviation and the
naive-schedule energy. Timings are wall-clock on this machine (one process, serial casadi).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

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


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--table")
    ap.add_argument("--notional", action="store_true")
    ap.add_argument("--intervals", type=int, nargs="+", default=[30, 100])
    ap.add_argument("--hessian", choices=("limited-memory", "exact"), default=None)
    ap.add_argument("--problems", nargs="+", default=["transition", "back_transition"])
    args = ap.parse_args(argv)
    from ductuav.dynamics import load_flight_model
    from ductuav.errors import ConvergenceError
    from ductuav.ocp import TransitionOCP, load_problem
    from ductuav.ocp.transition import check_transition
    path, kind = _table(args.table, args.notional)
    model = load_flight_model(path)
    print(f"table: {path} ({kind})")
    print(f"{'problem':>16s} {'N':>4s} {'build_s':>8s} {'solve_s':>8s} {'iter':>5s} "
          f"{'T_s':>6s} {'E_J':>8s} {'dpos_m':>7s} {'dV_m_s':>7s} {'dth_deg':>7s} "
          f"{'droll':>6s} {'naive_J':>8s} {'opt@Tn_J':>8s} status")
    for name in args.problems:
        base = load_problem(ROOT / "scenarios" / f"{name}.toml")
        if args.hessian:
            base = replace(base, hessian=args.hessian)
        for n in args.intervals:
            prob = base.with_intervals(n)
            t0 = time.perf_counter()
            ocp = TransitionOCP(model, prob)
            build = time.perf_counter() - t0
            try:
                r = ocp.solve()
            except ConvergenceError as exc:
                r = exc.result
            r = check_transition(model, ocp, r, same_time=(n == args.intervals[0]))
            d, nv = r.deviation, r.naive
            print(f"{name:>16s} {n:4d} {build:8.2f} {r.solve_s:8.2f} {r.iterations:5d} "
                  f"{r.final_time_s:6.3f} {r.energy_J:8.1f} {d['position_m']:7.3f} "
                  f"{d['speed_m_s']:7.3f} {d['pitch_deg']:7.3f} {d['roll_deg']:6.2f} "
                  f"{nv['energy_J']:8.1f} {nv.get('optimal_same_time_energy_J', float('nan')):8.1f}"
                  f" {r.status}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
