"""Lift of the bare fuselage (fans off) at angle of attack: does the flow solver carry
circulation lift on the body at all? A diagnostic for the edgewise-lift gap (docs/edgewise_lift.md).

    python scripts/body_lift.py [--h 0.022] [--speed 18.3] [--aoa 0 5 10]

Free air, the D1A fuselage with open bores and no momentum sources. Per AoA: two flow-through
times to wash out the start, then ten windows of 0.2 flow-through times; prints the mean
lift and drag [N] (wind axes) with the window scatter, C_L and C_D on the plan-form area
S = l w - (4 - pi) r_c^2 (bores included), and the part forces. Reference for the slope:
Helmbold's low-aspect-ratio wing, C_L_alpha = 2 pi A / (2 + sqrt(A^2 + 4)), A = w^2 / S (a
thin SOLID plate; the bores, 43 % of the plan form, let air through, so expect less).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ductuav.coupling.result import lift_drag
from ductuav.flow import FlowSolver, Geometry, freestream_b, grid_around
from ductuav.flow.solver import DEFAULT_THREADS
from ductuav.vehicle import load_vehicle


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h", type=float, default=0.022)
    ap.add_argument("--speed", type=float, default=18.3)
    ap.add_argument("--aoa", type=float, nargs="+", default=[0.0, 5.0, 10.0])
    ap.add_argument("--threads", type=int, default=DEFAULT_THREADS)
    args = ap.parse_args(argv)
    veh = load_vehicle()
    g = grid_around(veh, args.h)
    b = veh.body
    S = b.length * b.width - (4.0 - np.pi) * b.corner_radius ** 2
    A = b.width ** 2 / S
    cla = 2.0 * np.pi * A / (2.0 + np.sqrt(A * A + 4.0))
    q = 0.5 * 1.225 * args.speed ** 2
    print(f"grid {g.shape} (h = {args.h * 1e3:.0f} mm), S = {S:.4f} m^2, A = {A:.3f}, "
          f"q = {q:.1f} Pa; Helmbold C_L_alpha = {cla:.3f} /rad")
    print(f"{'aoa':>5s} {'lift N':>7s} {'sd':>6s} {'drag N':>7s} {'C_L':>7s} {'C_D':>6s} "
          f"{'C_L/a':>6s}  part forces x, z [N]")
    for a_deg in args.aoa:
        t0 = time.perf_counter()
        a = np.radians(a_deg)
        s = FlowSolver(g, Geometry.from_vehicle(veh), freestream_b(args.speed, a),
                       threads=args.threads)
        T = s.flow_through_time()
        s.run_for(2.0 * T)
        s.reset_loads()
        ld = np.array([lift_drag(sum(x.force for x in s.run_for(0.2 * T).loads.values()), a)
                       for _ in range(10)])
        L, D = ld.mean(axis=0)
        parts = "  ".join(f"{n} {f.force[0]:+.2f}, {f.force[2]:+.2f}"
                          for n, f in s.part_loads().items())
        slope = f"{L / (q * S) / a:6.3f}" if a_deg != 0.0 else f"{'-':>6s}"
        print(f"{a_deg:5.1f} {L:7.3f} {ld[:, 0].std():6.3f} {D:7.3f} {L / (q * S):7.4f} "
              f"{D / (q * S):6.4f} {slope}  {parts}  ({time.perf_counter() - t0:.0f} s)",
              flush=True)


if __name__ == "__main__":
    main()
