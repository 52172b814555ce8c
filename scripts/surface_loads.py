"""Where the fuselage's vertical force comes from: top and bottom surface pressure by region.

    python scripts/surface_loads.py --speed 18.3 [--rpm 6000] [--h 0.03] [--tunnel]

Runs one coupled case (AoA 0) and integrates the final pressure field over the fuselage plan
form (minus the bores) on the first whole cell above the top surface and below the bottom
surface, split into nose (ahead of the front fan axis), mid (between the fan axes) and tail.
Forces are +z = DOWN [N]. An approximation of the surface integral (the pressure half a cell
to 1.5 cells off the surface, the rounded edges and bore walls left out): a diagnostic of the
sign and size of each region's share, not a load. The part loads of the case (exact momentum
sums) are printed beside it.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ductuav.coupling.case import CaseSettings, solve_case
from ductuav.flow import Geometry, grid_around
from ductuav.flow.grid import NG, grid_in_tunnel
from ductuav.flow.solver import DEFAULT_THREADS
from ductuav.vehicle import load_vehicle


def surface_split(grid, geo, p):
    """{region: (top Fz, bottom Fz)} [N, +down] from the interior pressure ``p`` (nx, ny, nz)."""
    h = grid.h
    x, y, z = grid.coords(None)
    X, Y = np.meshgrid(x, y, indexing="ij")
    mid = np.stack([X, Y, np.full_like(X, 0.5 * (geo.z_top + geo.z_bot))], -1)
    foot = geo.sdf(mid) < 0.0
    kt = np.where(z < geo.z_top - 0.5 * h)[0].max()
    kb = np.where(z > geo.z_bot + 0.5 * h)[0].min()
    xf, xa = geo.fan_xy[:, 0].max(), geo.fan_xy[:, 0].min()
    regions = {"nose": X > xf, "mid": (X <= xf) & (X >= xa), "tail": X < xa}
    out = {}
    for name, m in regions.items():
        mm = m & foot
        out[name] = (float(p[:, :, kt][mm].sum() * h * h), float(-p[:, :, kb][mm].sum() * h * h))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, required=True, help="[m/s]")
    ap.add_argument("--rpm", type=float, default=6000.0)
    ap.add_argument("--h", type=float, default=0.03, help="grid spacing [m]")
    ap.add_argument("--tunnel", action="store_true")
    ap.add_argument("--max-updates", type=int, default=200)
    args = ap.parse_args(argv)
    veh = load_vehicle()
    dom = "tunnel" if args.tunnel else "free"
    res, state = solve_case(veh, args.rpm, args.rpm, args.speed, 0.0,
                            CaseSettings(h=args.h, max_updates=args.max_updates, domain=dom),
                            threads=DEFAULT_THREADS)
    grid = grid_in_tunnel(veh, args.h) if args.tunnel else grid_around(veh, args.h)
    p = state["p"][NG:-NG, NG:-NG, NG:-NG]
    print(f"{dom} {args.rpm:.0f} RPM {args.speed} m/s h {args.h * 1e3:.0f} mm: lift "
          f"{res.lift:.3f} N, drag {res.drag:.3f} N, thrust {res.thrust.sum():.3f} N, converged "
          f"{res.converged}, {res.wall_s:.0f} s")
    print("part Fz [N, +down]: " + ", ".join(f"{n} {f[2]:+.3f}" for n, f in
                                             zip(res.part_names, res.part_force_b, strict=True)))
    print(f"{'region':6s} {'top Fz':>8s} {'bottom Fz':>10s} {'net':>8s}")
    for name, (top, bot) in surface_split(grid, Geometry.from_vehicle(veh), p).items():
        print(f"{name:6s} {top:+8.3f} {bot:+10.3f} {top + bot:+8.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
