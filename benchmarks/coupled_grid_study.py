"""Coupled-model grid study (issue 3 verification items 5 and 6) and seconds per case.

    python benchmarks/coupled_grid_study.py [--grids test coarse medium] [--rpm 6000]

For each grid: hover duct share of lift (target 15-50 %, < 5 points between two grids), hover
lift and wall time; edgewise at 10.7 m/s: drag / (mdot V) with mdot = rho * integral of the
sampled axial inflow over both disks (target 1.0-1.3), the pitching moment (nose-up, same sign
and within 20 % between grids), and wall time cold and warm-started from the hover solution.

``--single``: item 6 as the issue words it, ONE ducted fan (the front fan moved to the origin,
duct only, no center-body). The mass flow is reported two ways: the BET's sampled axial
inflow (D/mdotV) and the flow field's w-face flux through the rotor-plane disk r <= the duct's
inner radius (D/mdotV_f; the sampled inflow sits just above the rotor, where the edgewise
crossflow and the reversed flow behind the front lip are mixed in).
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from ductuav.coupling.case import GRIDS, CaseSettings, case_grid, solve_case
from ductuav.coupling.duct_flow import duct_flow, single_fan
from ductuav.flow.solver import DEFAULT_THREADS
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
    ap.add_argument("--single", action="store_true", help="one ducted fan, no center-body")
    ap.add_argument("--threads", type=int, default=DEFAULT_THREADS)
    args = ap.parse_args(argv)
    v = load_vehicle()
    kw = {"max_updates": 150}
    if args.single:
        v = single_fan(v)
        kw["geometry"] = "ducts"
    rows = []
    for g in args.grids:
        s = CaseSettings.for_grid(g, **kw)
        t0 = time.perf_counter()
        hov, state = solve_case(v, args.rpm, args.rpm, 0.0, 0.0, s, threads=args.threads)
        t_h = time.perf_counter() - t0
        t0 = time.perf_counter()
        edge, st_e = solve_case(v, args.rpm, args.rpm, args.speed, 0.0, s, threads=args.threads)
        t_e = time.perf_counter() - t0
        t0 = time.perf_counter()
        warm, _ = solve_case(v, args.rpm, args.rpm, args.speed, 0.0, s, warm_state=state,
                             threads=args.threads)
        t_w = time.perf_counter() - t0
        flux = duct_flow(case_grid(v, s), st_e, v, args.speed, above=0.0)
        mV = args.speed * np.array([mass_flow(edge, v), sum(d["mdot"] for d in flux)])
        rows.append((g, GRIDS[g], hov.lift, hov.duct_share, t_h, edge.drag,
                     *(edge.drag / mV), edge.pitch_moment, t_e, t_w,
                     warm.lift / edge.lift - 1))
        print(f"{g}: done", flush=True)
    what = "one ducted fan (front fan, no center-body)" if args.single else "D1A"
    print(f"\n{what}, {args.rpm:.0f} RPM; edgewise {args.speed} m/s at AoA 0; "
          f"{args.threads} threads; peak RSS "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")
    print(f"{'grid':>7s} {'h mm':>5s} {'hover L':>8s} {'share':>6s} {'t_h s':>6s} "
          f"{'drag N':>7s} {'D/mdotV':>8s} {'D/mdotV_f':>9s} {'M_y Nm':>7s} {'t_cold':>6s} "
          f"{'t_warm':>6s} {'warm dL':>7s}")
    for g, h, L, sh, th, D, dm, dmf, My, te, tw, dl in rows:
        print(f"{g:>7s} {h * 1e3:5.0f} {L:8.2f} {sh:6.1%} {th:6.0f} {D:7.2f} {dm:8.2f} "
              f"{dmf:9.2f} {My:+7.3f} {te:6.0f} {tw:6.0f} {dl:+7.1%}")
    if len(rows) >= 2:
        a, b = rows[-2], rows[-1]
        print(f"duct share change {a[0]} -> {b[0]}: {100 * (b[3] - a[3]):+.1f} points "
              f"(target < 5); M_y ratio {b[8] / a[8]:.2f} (target 0.8-1.2, same sign)")


if __name__ == "__main__":
    main()
