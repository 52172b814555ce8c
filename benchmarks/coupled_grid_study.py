"""Coupled-model grid study (issue 3 verification items 5 and 6) and seconds per case.

    python benchmarks/coupled_grid_study.py [--grids test coarse medium] [--rpm 6000]

For each grid: hover duct share of lift (target 15-50 %, < 5 points between two grids), hover
lift and wall time; edgewise at 10.7 m/s: drag / (mdot V) with mdot = rho * integral of the
sampled axial inflow over both disks (target 1.0-1.3), the pitching moment (nose-up, same sign
and within 20 % between grids), and wall time cold and warm-started from the hover solution.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from ductuav.coupling.case import GRIDS, CaseSettings, solve_case
from ductuav.rotor.disk import disk_grid
from ductuav.vehicle import load_vehicle


def mass_flow(res, vehicle, rho=1.225) -> float:
    """rho * sum over both disks of the axial inflow U_P (+ down) times the element area."""
    r = vehicle.rotor
    nr, npsi = res.inflow_speed.shape[-2:]
    area = disk_grid(r.hub_radius, r.radius, nr, npsi).area()
    return float(rho * np.sum(res.inflow_b[..., 2] * area))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--grids", nargs="+", default=["test", "coarse"], choices=list(GRIDS))
    ap.add_argument("--rpm", type=float, default=6000.0)
    ap.add_argument("--speed", type=float, default=10.7)
    args = ap.parse_args(argv)
    v = load_vehicle()
    rows = []
    for g in args.grids:
        s = CaseSettings.for_grid(g, max_updates=150)
        t0 = time.perf_counter()
        hov, state = solve_case(v, args.rpm, args.rpm, 0.0, 0.0, s)
        t_h = time.perf_counter() - t0
        t0 = time.perf_counter()
        edge, _ = solve_case(v, args.rpm, args.rpm, args.speed, 0.0, s)
        t_e = time.perf_counter() - t0
        t0 = time.perf_counter()
        warm, _ = solve_case(v, args.rpm, args.rpm, args.speed, 0.0, s, warm_state=state)
        t_w = time.perf_counter() - t0
        mdot = mass_flow(edge, v)
        rows.append((g, GRIDS[g], hov.lift, hov.duct_share, t_h, edge.drag,
                     edge.drag / (mdot * args.speed), edge.pitch_moment, t_e, t_w,
                     warm.lift / edge.lift - 1))
        print(f"{g}: done", flush=True)
    print(f"\nD1A, {args.rpm:.0f} RPM; edgewise {args.speed} m/s at AoA 0; peak RSS "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    print(f"{'grid':>7s} {'h mm':>5s} {'hover L':>8s} {'share':>6s} {'t_h s':>6s} "
          f"{'drag N':>7s} {'D/mdotV':>8s} {'M_y Nm':>7s} {'t_cold':>6s} {'t_warm':>6s} "
          f"{'warm dL':>7s}")
    for g, h, L, sh, th, D, dm, My, te, tw, dl in rows:
        print(f"{g:>7s} {h * 1e3:5.0f} {L:8.2f} {sh:6.1%} {th:6.0f} {D:7.2f} {dm:8.2f} "
              f"{My:+7.3f} {te:6.0f} {tw:6.0f} {dl:+7.1%}")
    if len(rows) >= 2:
        a, b = rows[-2], rows[-1]
        print(f"duct share change {a[0]} -> {b[0]}: {100 * (b[3] - a[3]):+.1f} points "
              f"(target < 5); M_y ratio {b[7] / a[7]:.2f} (target 0.8-1.2, same sign)")


if __name__ == "__main__":
    main()
