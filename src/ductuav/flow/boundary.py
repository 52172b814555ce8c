"""Boundary conditions of the box: ghost velocities, face pressures, ghost viscosity.

Each axis of the box has either two open faces or two slip walls (``walls[a]``; a wind-tunnel
test section: walls on y and z, open ends in x). A wall is a symmetry plane: zero normal
velocity on the face, mirrored ghosts (normal component odd, tangential even: no shear),
d p / dn = 0 (ghost p = p inside, Neumann in the Poisson solve). Between walls the inflow
face is a *velocity inlet*: u = V_inf on the face and in the ghosts, d p / dn = 0, so the
tunnel runs at its set speed whatever the model does to the flow (a total-pressure inlet
would let the fans pump more air through the section, or the drag choke it). Without walls
(free air) every face is *open*, as described below. An open face is an *inflow face* when
the freestream enters through it, V_inf . n < 0 (n the outward normal); all other open faces
(and every face in hover) are *outflow faces*.

Velocity (ghost layers, used by the advection/diffusion stencils), open faces:

* inflow face: every component's ghost = the freestream value (Dirichlet), except where the
  local flow leaves through the face (a wake blown against the freestream, e.g. the fans'
  downwash at small speed and positive AoA): there zero gradient, as on an outflow face,
* outflow face: zero gradient (ghost = the nearest interior value; for the normal component
  the value on the boundary face itself).

The normal velocity ON a boundary face is not fixed: the pressure projection sets it, with
the face pressure p_b below as a Dirichlet value (ghost p = 2 p_b - p_inside; the correction
phi is 0 on the face, so the FFT solve is homogeneous). Face pressure [Pa, gauge to p_inf]:

* inflow face, u_b . n < 0 (inflow):                 p_b = rho/2 (|V_inf|^2 - |u_b|^2)
* inflow face, u_b . n >= 0 (local outflow):         p_b = 0
  (the total-pressure form applied to outgoing flow is a runaway: faster outflow, lower p_b,
  faster outflow; it blew up the D1A at 4.4 m/s and 10 deg AoA)
* outflow face, u_b . n >= 0 (outflow):              p_b = 0
* outflow face, u_b . n <  0 (backflow):             p_b = -rho/2 |u_b - V_t|^2

V_t is the freestream's component tangential to the face; in hover (V_inf = 0) the backflow
value is the ambient total pressure -rho/2 |u_b|^2, so entrainment is drawn in without
resistance and the wake is not pushed back. Relative to V_t, a face that the freestream
grazes (side faces in edgewise flight) sees no artificial suction from the tangential flow.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .grid import NG


def _sl(axis, idx, ndim=3):
    s = [slice(None)] * ndim
    s[axis] = idx
    return tuple(s)


def _outgoing(un, stagger_axis):
    """Mask of boundary cells with outgoing normal velocity ``un`` (2-D cross-section); for a
    component staggered along the cross-section axis ``stagger_axis`` the mask grows by one
    along it (a face is outgoing if either neighbouring cell is)."""
    m = un > 0.0
    if stagger_axis is None:
        return m
    pad = np.concatenate([m.take([0], stagger_axis), m, m.take([-1], stagger_axis)],
                         stagger_axis)
    n = pad.shape[stagger_axis]
    return pad.take(range(n - 1), stagger_axis) | pad.take(range(1, n), stagger_axis)


class OpenBoundary:
    """Box boundary conditions for freestream ``V_inf_b`` (3,) [m/s] and density ``rho``;
    ``walls`` (3 bools): slip walls on both faces of that axis, else open faces (with walls,
    the inflow faces are velocity inlets). ``kind[a][side]``: "open", "wall" or "inlet"
    (side 0 = low face, n = -e_a; 1 = high face, n = +e_a)."""

    def __init__(self, grid, V_inf_b, rho, walls=(False, False, False)):
        self.grid = grid
        self.V = np.asarray(V_inf_b, dtype=float).copy()
        self.rho = float(rho)
        self.walls = tuple(bool(x) for x in walls)
        if len(self.walls) != 3 or all(self.walls):
            raise ConfigError(f"walls = {walls!r}: 3 flags, at least one axis open")
        self.p0 = 0.5 * self.rho * float(self.V @ self.V)
        tol = 1e-12 * max(1.0, float(np.abs(self.V).max()))
        for a in range(3):
            if self.walls[a] and abs(self.V[a]) > tol:
                raise ConfigError(
                    f"the freestream {np.round(self.V, 6).tolist()} m/s crosses the walls "
                    f"normal to {'xyz'[a]}; in a tunnel the flow must be parallel to the walls "
                    f"(angle of attack and sideslip 0)")
        self.inflow = [[bool(-self.V[a] < -tol), bool(self.V[a] < -tol)] for a in range(3)]
        tunnel = any(self.walls)
        self.kind = [["wall"] * 2 if self.walls[a] else
                     ["inlet" if (tunnel and self.inflow[a][s]) else "open" for s in (0, 1)]
                     for a in range(3)]
        self.p_face = [[None, None] for _ in range(3)]

    @property
    def ghost_sign(self) -> np.ndarray:
        """(3, 2) ghost factor of the pressure correction per face: -1 on open faces (phi = 0
        on the face), +1 on walls and velocity inlets (d phi / dn = 0)."""
        return np.array([[-1.0 if k == "open" else 1.0 for k in ks] for ks in self.kind])

    @property
    def poisson_bc(self) -> tuple:
        return tuple(tuple("dirichlet" if k == "open" else "neumann" for k in ks)
                     for ks in self.kind)

    # ------------------------------------------------------------------ velocity ghosts
    def fix_normal(self, u, v, w):
        """Set the prescribed normal velocity on wall (0) and inlet (V) faces (padded)."""
        g = NG
        for a, arr in enumerate((u, v, w)):
            for side, idx in ((0, g), (1, g + self.grid.shape[a])):
                k = self.kind[a][side]
                if k != "open":
                    arr[_sl(a, idx)] = 0.0 if k == "wall" else self.V[a]

    def _fill_wall(self, a, c, arr):
        """Mirror ghosts across the two walls normal to axis ``a`` (odd for c == a)."""
        g = NG
        na = self.grid.shape[a]
        if c == a:   # faces at g and g + na
            for m in range(1, g + 1):
                arr[_sl(a, g - m)] = -arr[_sl(a, g + m)]
                arr[_sl(a, g + na + m)] = -arr[_sl(a, g + na - m)]
        else:        # cells g .. g + na - 1; the walls lie between ghost and cell
            for m in range(1, g + 1):
                arr[_sl(a, g - m)] = arr[_sl(a, g + m - 1)]
                arr[_sl(a, g + na - 1 + m)] = arr[_sl(a, g + na - m)]

    def fill_velocity(self, u, v, w):
        """Fill the ghost layers of the padded u, v, w (axis by axis: edges and corners too)."""
        g = NG
        n = self.grid.shape
        for a in range(3):
            for c, arr in enumerate((u, v, w)):
                if self.walls[a]:
                    self._fill_wall(a, c, arr)
                    continue
                na = n[a]
                if c == a:  # normal component: boundary faces at g and g + na
                    lo_b, hi_b = g, g + na
                else:       # tangential: first/last interior cells
                    lo_b, hi_b = g, g + na - 1
                normal = (u, v, w)[a]
                for side, ghosts, b in ((0, slice(0, g), lo_b), (1, slice(hi_b + 1, None), hi_b)):
                    inside = arr[_sl(a, slice(b, b + 1))]
                    if self.kind[a][side] == "inlet":
                        arr[_sl(a, ghosts)] = self.V[c]
                    elif self.inflow[a][side]:
                        i_n = g if side == 0 else g + na
                        un = (-1.0 if side == 0 else 1.0) * normal[_sl(a, i_n)]
                        out = _outgoing(un, None if c == a else (c if c < a else c - 1))
                        arr[_sl(a, ghosts)] = np.where(np.expand_dims(out, a), inside, self.V[c])
                    else:
                        arr[_sl(a, ghosts)] = inside

    def fill_scalar(self, q):
        """Zero-gradient ghosts of a padded cell-centred array (eddy viscosity)."""
        g = NG
        for a in range(3):
            na = self.grid.shape[a]
            q[_sl(a, slice(0, g))] = q[_sl(a, slice(g, g + 1))]
            q[_sl(a, slice(g + na, None))] = q[_sl(a, slice(g + na - 1, g + na))]

    # ------------------------------------------------------------------ face pressure
    def face_velocity(self, a, side, u, v, w):
        """Velocity (3, n_b, n_c) on boundary face (axis a, side) at the interior face centres."""
        g = NG
        nx, ny, nz = self.grid.shape
        inner = [slice(g, g + nx), slice(g, g + ny), slice(g, g + nz)]
        na = self.grid.shape[a]
        out = []
        for c, arr in enumerate((u, v, w)):
            if c == a:
                idx = list(inner)
                idx[a] = g if side == 0 else g + na
                out.append(arr[tuple(idx)])
            else:
                # average over the staggered direction c and across the face (ghost | inside)
                i_in = g if side == 0 else g + na - 1
                i_gh = g - 1 if side == 0 else g + na
                acc = 0.0
                for ia in (i_in, i_gh):
                    for dc in (0, 1):
                        idx = list(inner)
                        idx[a] = ia
                        idx[c] = slice(g + dc, g + dc + self.grid.shape[c])
                        acc = acc + arr[tuple(idx)]
                out.append(0.25 * acc)
        return np.stack(out)

    def update_pressure(self, p, u, v, w):
        """Compute the face pressures p_b from the current velocity and fill the p ghosts."""
        g = NG
        nx, ny, nz = self.grid.shape
        inner = [slice(g, g + nx), slice(g, g + ny), slice(g, g + nz)]
        half_rho = 0.5 * self.rho
        for a in range(3):
            na = self.grid.shape[a]
            for side in (0, 1):
                if self.kind[a][side] != "open":   # wall or velocity inlet: d p / dn = 0
                    i_in, i_gh = (g, g - 1) if side == 0 else (g + na - 1, g + na)
                    p[_sl(a, i_gh)] = p[_sl(a, i_in)]
                    continue
                ub = self.face_velocity(a, side, u, v, w)
                sgn = -1.0 if side == 0 else 1.0
                un = sgn * ub[a]
                if self.inflow[a][side]:
                    pb = np.where(un < 0.0,
                                  self.p0 - half_rho * (ub[0] ** 2 + ub[1] ** 2 + ub[2] ** 2),
                                  0.0)
                else:
                    rel = ub - self.V[:, None, None]
                    rel[a] = ub[a]  # the normal part of V is not subtracted
                    pb = np.where(un < 0.0, -half_rho * (rel[0] ** 2 + rel[1] ** 2 + rel[2] ** 2),
                                  0.0)
                self.p_face[a][side] = pb
                i_in = g if side == 0 else g + na - 1
                i_gh = g - 1 if side == 0 else g + na
                idx_in = list(inner)
                idx_in[a] = i_in
                idx_gh = list(inner)
                idx_gh[a] = i_gh
                p[tuple(idx_gh)] = 2.0 * pb - p[tuple(idx_in)]
