"""Canonical case for the refined patch's rotor coupling: the D1A's two rotors with no ducts
and no body (``geometry = "none"``), hover, free air, against blade-element momentum theory.

    python scripts/open_rotor_patch.py [--rpm 6000] [--grids 30 30x3 22 15] [--json F]

A grid is ``H`` (uniform, H mm) or ``HxR`` (H mm with a patch R times finer over the rotors,
``CaseSettings.patch_ratio``; ``coupling.case.patch_box``). Nothing but the rotors' sources is
in the flow, so a patch should move the thrust only as much as the uniform grids move it
between H and H / R: an open rotor in hover settles near the BEMT thrust (the same blade
elements and polar with momentum-theory inflow, no tip loss, as the coupled cases), whatever
the grid resolves. The D1A's patched cases gained 10 % of rotor thrust at 6.1 m/s (issue 14,
docs/flow_walls.md item 13): this separates the patch's coupling from the walls' flow.
One core; about 1-10 min a grid.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from ductuav.coupling.case import CaseSettings, solve_case
from ductuav.rotor.bet import BladeDisk
from ductuav.rotor.disk import disk_grid
from ductuav.rotor.propeller import bet_with_bemt_inflow
from ductuav.vehicle import load_vehicle


def parse_grid(text: str) -> tuple[float, int]:
    h, _, r = text.partition("x")
    return 1e-3 * float(h), int(r or 1)


def bemt_thrust(vehicle, rpm: float, s: CaseSettings) -> float:
    """Per rotor [N]: BEMT inflow on the BET disk, no tip loss (the coupled cases' start)."""
    rotor = vehicle.rotor
    disk = BladeDisk.build(rotor, disk_grid(rotor.hub_radius, rotor.radius, s.nr, s.npsi))
    _, bet = bet_with_bemt_inflow(disk, rpm * np.pi / 30.0, spin=1, tip_loss=False)
    return float(bet.thrust)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rpm", type=float, default=6000.0)
    ap.add_argument("--grids", nargs="+", default=["30", "30x3", "22", "15"])
    ap.add_argument("--max-updates", type=int, default=300)
    ap.add_argument("--json", help="write the rows to this JSON file")
    args = ap.parse_args(argv)
    v = load_vehicle()
    T_bemt = bemt_thrust(v, args.rpm, CaseSettings())
    print(f"open rotors, hover, {args.rpm:g} RPM: BEMT {T_bemt:.3f} N per rotor", flush=True)
    rows = {"bemt_thrust_N": T_bemt}
    for g in args.grids:
        h, ratio = parse_grid(g)
        s = CaseSettings(h=h, patch_ratio=ratio, geometry="none", max_updates=args.max_updates)
        res, _ = solve_case(v, args.rpm, args.rpm, 0.0, 0.0, s, threads=1)
        T = res.thrust
        rows[g] = {"thrust_N": T.tolist(), "lift_N": res.lift, "converged": res.converged,
                   "updates": res.n_updates, "wall_s": res.wall_s}
        print(f"  {g:>6s}: thrust {T[0]:.3f} / {T[1]:.3f} N ({T.mean() / T_bemt - 1:+.1%} of "
              f"BEMT), lift {res.lift:.2f} N, converged {res.converged} after {res.n_updates} "
              f"updates, {res.wall_s:.0f} s", flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
