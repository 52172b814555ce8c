"""The duct ring's wall section in 2-D: how its drag and lift converge with the grid.

    python scripts/section_2d.py [--h-mm 30 22 15 10 7.5 5] [--inc 0 8.7] [--lip-mm 12]
        [--exit-mm 0] [--shape section|ellipse] [--wall MODEL] [--cs C] [--cut-cells]
        [--wall-ghosts] [--json docs/section_2d.json]

A rung below the bare ring of ``scripts/canonical_walls.py``: the vehicle ring's section
(chord 0.10 m, wall 24 mm, the inlet lip rounded to ``--lip-mm``, the exit edge to
``--exit-mm``: 0 is the vehicle's sharp exit) as a 2-D section between slip side walls (the
channel of ``canonical.flow_cases.plate_case``), 10 m/s, on the project's flow solver. The
ring's C_D on D c is pi times its section's drag per span over q c where the ring is a swept
2-D section, so this case says how much of the thick ring's drag (``docs/flow_walls.md`` item 5:
1.05 at 30 mm, 0.85 at 10 mm, against 0.26 in RANS, i.e. 0.33 / 0.27 / 0.083 per section) the
staircase of the section alone makes, and at which h it is gone. The drag is split at
mid-chord into the front half (the upstream half: nose pressure, friction) and the rear half
(base pressure, friction); the wake's momentum balance around the shape checks the loads.
``--shape ellipse``: a 24 %-thick ellipse instead, the smooth forebody whose attached flow has
no nose drag (``docs/flow_walls.md`` items 7-8). Until session 12 the section faced the stream
with its exit (the stream of ``freestream_b`` moves toward -x): rows from before then have
their halves swapped.

What a 2-D section of this shape should give (no fit, textbook estimates, stated as bands):
turbulent skin friction on both sides at Re_c = V c / nu = 6.7e4, 2 x 0.074 Re_c^-0.2 = 0.016,
plus the base drag of the 24 mm blunt exit, -C_pb t / c with C_pb -0.4 .. -0.6 (Hoerner,
Fluid-Dynamic Drag, ch. 3, blunt trailing edges): 0.10-0.16 on the chord; a square nose adds
forebody pressure drag of order t / c (0.1-0.2).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from ductuav.air import NU, RHO
from ductuav.canonical.flow_cases import V
from ductuav.coupling.result import lift_drag
from ductuav.flow import FlowSolver, Grid, freestream_b
from ductuav.flow.walls import WALL_MODELS
from ductuav.io import write_text_atomic

CHORD, THICK = 0.10, 0.024


class Section:
    """2-D wall section |z| <= t/2, x in [x0, x0 + c], unbounded in y; the leading-edge
    corners rounded to ``r_le``, the trailing-edge ones to ``r_te`` [m] (each <= t/2).

    The stream of :func:`section_case` moves toward -x (``freestream_b`` at small
    incidence), so the leading edge is the high-x end (x0 + c) and the trailing edge x0."""

    part_names = ("front_half", "rear_half")     # split at mid-chord: nose vs base drag

    def __init__(self, chord: float, t: float, r_le: float, r_te: float):
        self.x0, self.c, self.t = -0.5 * chord, chord, t
        self.r_le, self.r_te = min(r_le, 0.5 * t), min(r_te, 0.5 * t)

    def sdf(self, p):
        p = np.asarray(p, dtype=float)
        x, z = p[..., 0], p[..., 2]
        xm = self.x0 + 0.5 * self.c
        r = np.where(x >= xm, self.r_le, self.r_te)      # the nose upstream, at high x
        qx = np.abs(x - xm) - (0.5 * self.c - r)
        qz = np.abs(z) - (0.5 * self.t - r)
        return (np.hypot(np.maximum(qx, 0.0), np.maximum(qz, 0.0))
                + np.minimum(np.maximum(qx, qz), 0.0) - r)

    def part_index(self, p):
        return (np.asarray(p)[..., 0] < self.x0 + 0.5 * self.c).astype(np.int8)

    def check_inside(self, grid):
        """The section spans the box in y."""


class Ellipse(Section):
    """2-D ellipse of chord ``chord`` and thickness ``t`` centred at the origin, unbounded in
    y: a smooth forebody whose attached potential flow gives its upstream half a slight
    thrust (C_d -0.023 on the chord at t/c 0.24), the staircase's test. The SDF is the
    scaled-circle bound (never above the true distance)."""

    def __init__(self, chord: float, t: float):
        super().__init__(chord, t, 0.0, 0.0)
        self.a, self.b = 0.5 * chord, 0.5 * t

    def sdf(self, p):
        p = np.asarray(p, dtype=float)
        return (np.hypot(p[..., 0] / self.a, p[..., 2] / self.b) - 1.0) * self.b


def section_case(inc_deg: float, h: float, r_le: float, r_te: float, threads: int = 1,
                 shape: str = "section", wall: str = "log-law", cs: float = 0.17,
                 cut_cells: bool = False, wall_ghosts: bool = False) -> dict:
    """C_l and C_d (on the chord) of the section (or ``shape`` "ellipse") in the stream at
    ``inc_deg`` [deg], the drag split at mid-chord, and the drag from the wake's momentum
    balance (``FlowSolver.box_flux`` around the shape, averaged over the same window)."""
    a = math.radians(inc_deg)
    g = Grid(h, [-0.3 + 1e-4, -2 * h, -0.3 + 1e-4], (round(0.9 / h), 4, round(0.6 / h)))
    geo = Ellipse(CHORD, THICK) if shape == "ellipse" else Section(CHORD, THICK, r_le, r_te)
    s = FlowSolver(g, geo, freestream_b(V, a), walls=(False, True, False), threads=threads,
                   wall=wall, cs=cs, cut_cells=cut_cells, wall_ghosts=wall_ghosts)
    t0 = time.perf_counter()
    T = s.flow_through_time()
    s.run_for(2.0 * T)
    s.reset_loads()
    flux, n, t_start = np.zeros(3), 0, s.t
    while s.t - t_start < 0.5 * T:
        s.step()
        flux += s.box_flux([-0.2, -h, -0.15], [0.15, h, 0.15])
        n += 1
    lift, drag = lift_drag(s.total_load().force, a)
    rear = lift_drag(s.part_loads()["rear_half"].force, a)[1]
    qs = 0.5 * RHO * V * V * CHORD * 4 * h
    box_drag = lift_drag(-flux / n, a)[1] * 2.0      # the box spans 2 of the 4 cells in y
    return {"h_mm": 1e3 * h, "inc_deg": inc_deg, "shape": shape, "wall": wall, "cs": cs,
            "cut_cells": cut_cells, "wall_ghosts": wall_ghosts, "Cl": lift / qs, "Cd": drag / qs,
            "Cd_front": (drag - rear) / qs, "Cd_rear": rear / qs, "Cd_box": box_drag / qs,
            "cells": g.ncells, "steps": s.nstep, "wall_s": time.perf_counter() - t0}


def textbook_cd_band() -> tuple[float, float]:
    """Skin friction (turbulent, both sides) plus blunt-base drag, C_pb -0.4 .. -0.6."""
    cf = 2 * 0.074 * (V * CHORD / NU) ** -0.2
    return cf + 0.4 * THICK / CHORD, cf + 0.6 * THICK / CHORD


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--h-mm", type=float, nargs="+", default=[30, 22, 15, 10, 7.5, 5],
                    help="grid spacings [mm]")
    ap.add_argument("--inc", type=float, nargs="+", default=[0.0, 8.7],
                    help="stream incidences [deg]")
    ap.add_argument("--lip-mm", type=float, default=12.0, help="leading-edge radius [mm]")
    ap.add_argument("--exit-mm", type=float, default=0.0, help="trailing-edge radius [mm]")
    ap.add_argument("--threads", type=int, default=1, help="flow-solver threads")
    ap.add_argument("--shape", choices=("section", "ellipse"), default="section")
    ap.add_argument("--wall", choices=WALL_MODELS, default="log-law")
    ap.add_argument("--cs", type=float, default=0.17, help="Smagorinsky constant (> 0)")
    ap.add_argument("--cut-cells", action="store_true", help="face apertures (an experiment)")
    ap.add_argument("--wall-ghosts", action=argparse.BooleanOptionalAction, default=True,
                    help="slip-wall ghosts in the stencils (FlowSolver(wall_ghosts=), default on)")
    ap.add_argument("--json", help="write the rows to this JSON file")
    args = ap.parse_args(argv)
    lo, hi = textbook_cd_band()
    print(f"section {CHORD * 1e3:.0f} x {THICK * 1e3:.0f} mm, lip {args.lip_mm:g} mm, exit "
          f"{args.exit_mm:g} mm; textbook C_d at 0 deg {lo:.3f} .. {hi:.3f}")
    rows = []
    for inc in args.inc:
        for h_mm in args.h_mm:
            r = section_case(inc, 1e-3 * h_mm, 1e-3 * args.lip_mm, 1e-3 * args.exit_mm,
                             args.threads, args.shape, args.wall, args.cs, args.cut_cells,
                             args.wall_ghosts)
            rows.append(r)
            print(f"{args.shape} inc {inc:4.1f} deg  h {h_mm:5.1f} mm  C_l {r['Cl']:+.3f}  C_d "
                  f"{r['Cd']:.3f} (front half {r['Cd_front']:+.3f}, rear half "
                  f"{r['Cd_rear']:+.3f}; wake balance {r['Cd_box']:.3f})  ({r['cells']} "
                  f"cells, {r['steps']} steps, {r['wall_s']:.0f} s)", flush=True)
    if args.json:
        write_text_atomic(args.json, json.dumps(
            {"shape": args.shape, "lip_mm": args.lip_mm, "exit_mm": args.exit_mm,
             "textbook_cd_0deg": [lo, hi], "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
