"""The D1A with a refined patch over its whole body (lips, bores, surfaces): does resolving
the 12 mm inlet lips bring the RANS's 18.3 m/s lift (issue 14, rung 6 (a); docs/flow_walls.md
item 12)?

    python scripts/body_patch.py --h-mm 30 --ratio 3 --speed 18.3 [--max-updates 400]
    python scripts/body_patch.py --h-mm 30 --ratio 3 --speed 0      # hover, free air

Our case settings at grid h with ``patch_ratio = ratio`` (``CaseSettings``): one patch of
``ratio`` x finer cells over the body and its ducts with ``patch_margin`` (2.5 cm) to spare,
grown to whole coarse cells, so that no wall crosses the patch's boundary (the rotors'
sources lie inside it). Edgewise: in the tunnel, the walls'
lift split top / bottom and the centreline C_p as ``scripts/wall_split.py`` prints them, and
the mean lift over the last 15 / 50 / 100 / 150 updates (with the lips resolved the flow is
unsteady and the case's 15-update window is a snapshot). Hover: free air, lift, thrust and
the walls' share. One core; 6-15 min a case on the project machine.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np
import wall_split

from ductuav.coupling.case import CaseSettings, solve_case
from ductuav.vehicle import load_vehicle


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-mm", type=float, default=30.0)
    ap.add_argument("--ratio", type=int, default=3)
    ap.add_argument("--speed", type=float, default=18.3, help="[m/s]; 0: hover in free air")
    ap.add_argument("--max-updates", type=int, default=400)
    args = ap.parse_args(argv)
    history = {}

    def solve(vehicle, rpm_f, rpm_a, speed, aoa, settings, **kw):
        res, state = solve_case(vehicle, rpm_f, rpm_a, speed, aoa,
                                dataclasses.replace(settings, max_updates=args.max_updates,
                                                    patch_ratio=args.ratio),
                                **kw)
        history["lift"] = np.asarray(res.history["lift"])
        return res, state

    label = f"ours {args.h_mm:g} mm + {args.h_mm / args.ratio:g} mm body patch"
    if args.speed == 0.0:
        res, _ = solve(load_vehicle(), 6000, 6000, 0.0, 0.0, CaseSettings(h=1e-3 * args.h_mm),
                       threads=1)
        walls = sum(-f[2] for f in res.part_force_b)
        print(f"{label}, hover, 6000 RPM: lift {res.lift:.2f} N, thrust "
              f"{res.thrust[0]:.2f} / {res.thrust[1]:.2f} N, walls {walls:.2f} N "
              f"({100 * walls / res.lift:.1f} %), converged {res.converged} after "
              f"{res.n_updates} updates, {res.wall_s:.0f} s")
        return 0
    wall_split.solve_case = solve
    r = wall_split.ours(args.speed, 1e-3 * args.h_mm, "fuselage", False, 1, with_line=True)
    print(wall_split.line(f"{label} ({r['updates']} updates)", r))
    for n in (n for n in (15, 50, 100, 150) if n <= len(history["lift"])):
        L = history["lift"][-n:]
        print(f"  lift over the last {n:3d} updates: mean {L.mean():.2f} N "
              f"(min {L.min():.2f}, max {L.max():.2f})")
    wall_split.print_lines(r["line"], None)
    print(f"  {r['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
