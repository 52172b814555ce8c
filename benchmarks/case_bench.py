"""Seconds per coupled case at the production (table) grid, 1 vs 2 threads, cold and warm.

    python benchmarks/case_bench.py [--rpm 6000] [--speed 10.7] [--threads 1 2]
        [--patch-ratio 1 3]

Table settings (``ductuav.tables.build.TABLE_H``, ``TABLE_CASE``: h = 30 mm, free air). Per
thread count: a cold start at (rpm, speed); a warm start from it at rpm + 500 (the
neighbouring RPM point of a table row) and one at speed + 2 m/s (the next speed). Prints wall
seconds, BET updates, flow steps, ms per step and the lift, with each figure's ratio to the
1-thread cold run of the same process (the baseline: the first ``--patch-ratio``'s). With
``--patch-ratio 1 3`` the same rows with the refined patch over the vehicle
(``CaseSettings.patch_ratio``). Prints figures, asserts nothing.
"""

from __future__ import annotations

import argparse
import time

from ductuav.coupling.case import CaseSettings, solve_case
from ductuav.tables.build import TABLE_CASE, TABLE_H
from ductuav.vehicle import load_vehicle


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rpm", type=float, default=6000.0)
    ap.add_argument("--speed", type=float, default=10.7)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--patch-ratio", type=int, nargs="+", default=[1])
    args = ap.parse_args(argv)
    v = load_vehicle()
    rows = []
    for ratio in args.patch_ratio:
        s = CaseSettings(h=TABLE_H, patch_ratio=ratio, **TABLE_CASE)
        solve_case(v, args.rpm, args.rpm, args.speed, 0.0,       # compile / warm the caches
                   CaseSettings(h=TABLE_H, patch_ratio=ratio, max_updates=2, min_updates=2,
                                window=2))
        for th in args.threads:
            t0 = time.perf_counter()
            cold, state = solve_case(v, args.rpm, args.rpm, args.speed, 0.0, s, threads=th)
            rows.append((ratio, th, "cold", time.perf_counter() - t0, cold, 0))
            for label, rpm, V in (("warm rpm+500", args.rpm + 500, args.speed),
                                  ("warm V+2", args.rpm, args.speed + 2.0)):
                t0 = time.perf_counter()
                r, _ = solve_case(v, rpm, rpm, V, 0.0, s, warm_state=state, threads=th)
                rows.append((ratio, th, label, time.perf_counter() - t0, r, state["step"]))
            print(f"patch ratio {ratio}, threads {th}: done", flush=True)
    base = rows[0][3]
    print(f"\nD1A at h = {TABLE_H * 1e3:.0f} mm (table settings {TABLE_CASE}), "
          f"{args.rpm:.0f} RPM, {args.speed} m/s, AoA 0")
    print(f"{'patch':>5s} {'thr':>3s} {'start':>13s} {'wall s':>7s} {'x base':>7s} "
          f"{'updates':>7s} {'steps':>6s} {'ms/step':>7s} {'lift N':>7s} {'conv':>5s} "
          f"{'avg':>4s}")
    for ratio, th, label, wall, r, step0 in rows:
        n = r.n_steps - step0
        print(f"{ratio:5d} {th:3d} {label:>13s} {wall:7.1f} {base / wall:7.2f} "
              f"{r.n_updates:7d} {n:6d} {1e3 * wall / n:7.1f} {r.lift:7.2f} "
              f"{str(r.converged):>5s} {r.averaged_updates:4d}")


if __name__ == "__main__":
    main()
