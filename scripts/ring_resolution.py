"""The sharp-exit duct ring in axial flow on uniform grids down to the exit's resolution: does
our solver's drag fall toward the references when the 24 mm base is resolved?

    python scripts/ring_resolution.py [--h-mm 10 7.5 5] [--box 2.4] [--patch-ratio 3
        [--patch lips|ring]] [--no-wall-ghosts] [--json F]

The vehicle ring of ``scripts/canonical_walls.py`` (D = 0.267 m mid-wall, chord 0.10 m, wall
24 mm, 12 mm lips, sharp exit), 10 m/s down its axis, in a free box ``--box`` D wide (the
ladder's box is 3.8 D; a smaller one makes 5 mm affordable: the solid annulus blocks 5 % of a
2.4 D box, with open sides), 0.8 D above the inlet and 2.2 D below it. The drag is split at
mid-chord into the front half (the lips' pressure, friction) and the rear half (the base's
pressure, friction), as in ``scripts/section_2d.py``. References: the OpenFOAM RANS / URANS /
DDES of the same ring, C_D 0.28 / 0.28 / 0.30 on D c (``docs/flow_walls.md`` item 6).
``--json`` is written after each grid; a rerun with the same file skips the grids it holds.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from ductuav.air import RHO
from ductuav.canonical.flow_cases import V, settled_force
from ductuav.canonical.shapes import ring
from ductuav.coupling.result import lift_drag
from ductuav.flow import FlowSolver, Grid, freestream_b
from ductuav.flow.refinement import Patch, RefinedFlowSolver
from ductuav.flow.walls import WALL_MODELS
from ductuav.io import write_text_atomic

D, C, T, LIP = 0.267, 0.10, 0.024, 0.012


class SplitRing:
    """The ring with its loads split at mid-chord: ``front_half`` (inlet lips), ``rear_half``
    (the exit and its base)."""

    part_names = ("front_half", "rear_half")

    def __init__(self, geo):
        self.geo = geo
        self.t = geo.t
        self.z_mid = geo.z_top + 0.5 * geo.chord

    def sdf(self, p):
        return self.geo.sdf(p)

    def part_index(self, p):
        return (np.asarray(p)[..., 2] >= self.z_mid).astype(np.int8)

    def check_inside(self, grid):
        self.geo.check_inside(grid)


def lip_patch(geo, ratio: int) -> Patch:
    """The refined box around the ring's inlet lips: the ring's outline + 1 cm, from 2 cm
    above the inlet to 3.5 cm below it (the lip radius is 1.2 cm)."""
    r = geo.Ri + geo.t + 0.01
    return Patch((-r, -r, geo.z_top - 0.02), (r, r, geo.z_top + 0.035), ratio)


def ring_patch(geo, ratio: int) -> Patch:
    """The refined box around the whole ring: its outline + 2 cm, from 2 cm above the inlet
    to 2 cm below the exit, so that no wall crosses the patch's boundary."""
    r = geo.Ri + geo.t + 0.02
    return Patch((-r, -r, geo.z_top - 0.02), (r, r, geo.z_top + geo.chord + 0.02), ratio)


PATCHES = {"lips": lip_patch, "ring": ring_patch}


def ring_drag(h: float, box: float, threads: int, wall: str = "log-law",
              patch_ratio: int = 0, wall_ghosts: bool = True, patch: str = "lips") -> dict:
    """C_D (on D c) of the sharp-exit ring in axial flow, split front / rear, and the bore's
    mass-flow ratio; ``patch_ratio`` > 0 refines the box ``patch`` (:data:`PATCHES`)."""
    geo = SplitRing(ring(D, C, T, LIP, 0.0))
    lo = np.array([-0.5 * box * D, -0.5 * box * D, geo.geo.z_top - 0.8 * D])
    n = np.ceil(np.array([box, box, 3.0]) * D / h).astype(int)
    g = Grid(h, lo, tuple(n))
    aoa = -0.5 * math.pi
    if patch_ratio:
        s = RefinedFlowSolver(g, geo, freestream_b(V, aoa), [PATCHES[patch](geo.geo, patch_ratio)],
                              threads=threads, wall=wall, wall_ghosts=wall_ghosts)
    else:
        s = FlowSolver(g, geo, freestream_b(V, aoa), threads=threads, wall=wall,
                       wall_ghosts=wall_ghosts)
    t0 = time.perf_counter()
    drag = lift_drag(settled_force(s), aoa)[1]
    rear = lift_drag(s.part_loads()["rear_half"].force, aoa)[1]
    w = s.fields()[2]
    k = g.nearest_index(2, geo.z_mid, staggered=True)
    xc, yc, _ = g.coords(None)
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    mdot = RHO * float(w[:, :, k][np.hypot(X, Y) < geo.geo.Ri + 0.5 * T].sum()) * h * h
    q = 0.5 * RHO * V * V * D * C
    return {"h_mm": 1e3 * h, "box_D": box, "wall": wall, "patch_ratio": patch_ratio,
            "patch": patch if patch_ratio else None,
            "wall_ghosts": wall_ghosts,
            "CD": drag / q, "CD_front": (drag - rear) / q, "CD_rear": rear / q,
            "mdot_ratio": mdot / (RHO * V * math.pi * geo.geo.Ri ** 2),
            "cells": g.ncells + sum(lv.grid.ncells for lv in getattr(s, "levels", [])),
            "steps": s.nstep, "wall_s": time.perf_counter() - t0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-mm", type=float, nargs="+", default=[10.0, 7.5, 5.0])
    ap.add_argument("--box", type=float, default=2.4, help="box width [ring diameters]")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--wall", choices=WALL_MODELS, default="log-law")
    ap.add_argument("--wall-ghosts", action=argparse.BooleanOptionalAction, default=True,
                    help="FlowSolver(wall_ghosts=), default on")
    ap.add_argument("--patch-ratio", type=int, default=0,
                    help="refine the patch by this ratio (0: a uniform grid)")
    ap.add_argument("--patch", choices=tuple(PATCHES), default="lips",
                    help="the refined box: the inlet lips or the whole ring")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    done = json.loads(args.json.read_text()) if args.json and args.json.exists() else {}
    for h_mm in args.h_mm:
        key = f"{h_mm:g}mm/box{args.box:g}/{args.wall}" + (
            f"/{args.patch}-x{args.patch_ratio}" if args.patch_ratio else "") + (
            "/ghosts" if args.wall_ghosts else "")
        if key not in done:
            done[key] = ring_drag(1e-3 * h_mm, args.box, args.threads, args.wall,
                                  args.patch_ratio, args.wall_ghosts, args.patch)
            if args.json:
                write_text_atomic(args.json, json.dumps(done, indent=1))
        r = done[key]
        print(f"h {h_mm:5.1f} mm  {r.get('patch') or 'patch'} x{r.get('patch_ratio', 0)}  "
              f"box {args.box:g} D  ghosts {r.get('wall_ghosts', False)}  "
              f"{args.wall}  C_D {r['CD']:.3f} (front half {r['CD_front']:+.3f}, rear half "
              f"{r['CD_rear']:+.3f})  mdot ratio {r['mdot_ratio']:.3f}  ({r['cells']} cells, "
              f"{r['steps']} steps, {r['wall_s']:.0f} s)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
