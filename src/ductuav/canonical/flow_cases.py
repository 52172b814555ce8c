"""The canonical cases on the project's flow solver (rungs 1-3 of the flow-walls ladder):
a bare ring in axial flow and at incidence, a 2-D flat plate at incidence; free air, 10 m/s,
no fan. The geometry stays grid-aligned and the stream turns (the ring's axis is z, the
plate's chord x), so a staircase never changes with the angle.

Each case runs two flow-through times of its box, then averages the loads over half of one.
Returns plain dicts: the ring's bore mass flow at mid-chord over rho V_axial pi R_i^2 and over
rho V_axial times the open (unblocked) bore area of the staircase (1 when no wall leaks), its
C_D and C_L on D c (wind axes: drag along the stream, lift normal to it in the x-z plane);
the plate's C_L and C_D on its chord.
"""

from __future__ import annotations

import math

import numpy as np

from ..air import RHO
from ..coupling.result import lift_drag
from ..flow import FlowSolver, Grid, freestream_b
from .shapes import Plate, ring

V = 10.0


def settled_force(s) -> np.ndarray:
    """Force of the air on the solid [N, body axes], the mean over half a flow-through time
    after two of them."""
    T = s.flow_through_time()
    s.run_for(2.0 * T)
    s.reset_loads()
    s.run_for(0.5 * T)
    return s.total_load().force


def ring_case(thickness, inc_deg, h, wall="log-law", threads=1, D=0.267, C=0.10,
              exit_radius=None, wall_ghosts=True):
    """A bare ring (mid-wall diameter D, chord C, wall ``thickness`` [m], lips rounded to
    half of it up to 12 mm, the exit edge likewise unless ``exit_radius`` [m] is given) at
    ``inc_deg`` [deg] from axial flow, in a free box 3.8 D wide and 4.5 D high, on a grid of
    spacing h [m]: mdot ratio, C_D, C_L."""
    geo = ring(D, C, thickness, min(0.012, 0.5 * thickness), exit_radius)
    lo = np.array([-1.9 * D, -1.9 * D, -1.4 * D])
    n = np.ceil((np.array([3.8, 3.8, 4.5]) * D) / h).astype(int)
    g = Grid(h, lo, tuple(n))
    aoa = math.radians(inc_deg) - 0.5 * math.pi               # down the axis, tilted to -x
    Vb = freestream_b(V, aoa)
    s = FlowSolver(g, geo, Vb, wall=wall, threads=threads, wall_ghosts=wall_ghosts)
    lift, drag = lift_drag(settled_force(s), aoa)
    w = s.fields()[2]
    k = g.nearest_index(2, geo.z_top + 0.5 * C, staggered=True)
    xc, yc, _ = g.coords(None)
    X, Y = np.meshgrid(xc, yc, indexing="ij")
    bore = np.hypot(X, Y) < geo.Ri + 0.5 * geo.t
    mdot = RHO * float(w[:, :, k][bore].sum()) * h * h
    open_area = float((bore & (s.chi[2][:, :, k] < 0.5)).sum()) * h * h
    q = 0.5 * RHO * V * V
    return {"mdot_ratio": mdot / (RHO * Vb[2] * math.pi * geo.Ri ** 2),
            "mdot_open_ratio": mdot / (RHO * Vb[2] * open_area), "CD": drag / (q * D * C),
            "CL": lift / (q * D * C), "cells": g.ncells, "steps": s.nstep}


def plate_case(inc_deg, h, wall="log-law", threads=1, C=0.10, wall_ghosts=True):
    """The 2-D plate (chord C, 2 mm) between slip side walls 4 cells apart, in a box 0.9 x
    0.6 m, the stream at ``inc_deg`` [deg]: C_L, C_D (on C x the span)."""
    a = math.radians(inc_deg)
    g = Grid(h, [-0.3 + 1e-4, -2 * h, -0.3 + 1e-4], (round(0.9 / h), 4, round(0.6 / h)))
    s = FlowSolver(g, Plate(-0.5 * C, 0.5 * C, 0.002), freestream_b(V, a),
                   walls=(False, True, False), wall=wall, threads=threads,
                   wall_ghosts=wall_ghosts)
    lift, drag = lift_drag(settled_force(s), a)
    q, S = 0.5 * RHO * V * V, C * 4 * h
    return {"CL": lift / (q * S), "CD": drag / (q * S), "cells": g.ncells, "steps": s.nstep,
            "box_height": g.shape[2] * h}


