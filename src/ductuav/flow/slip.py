"""Slip (normal-only) Brinkman penalization: an experimental wall model of the flow solver.

The default penalization is no-slip, u* <- (1 - chi) u*, which on a 16-30 mm grid grows an
artificial boundary layer one cell thick. The slip variant removes, at each solid face, the
velocity component normal to the surface and keeps the tangential one, except deeper in the
solid where the tangential part is removed too::

    u_n = n . u*                 (u* interpolated to the face: the two other components are
                                  the means of their 4 neighbouring faces)
    u*  <- u* - chi n u_n - chi_t (u* - n u_n)

n = grad(d) / |grad(d)| from the signed distance d (outward), chi = clip(1/2 - d/h, 0, 1) as
for no-slip, chi_t = clip(-d/h - 1/2, 0, 1) (0 on the surface layer, 1 from 1.5 cells inside).
The removed momentum, rho (u*_before - u*_after) dV, is the force of the air on the part, as
for no-slip (exact bookkeeping). Only the faces with chi > 0 are touched (index lists, numpy).
"""

from __future__ import annotations

import numpy as np

from .grid import NG


class SlipPenalization:
    """Precomputed solid faces of one grid and geometry; :meth:`apply` penalizes u*, v*, w*."""

    def __init__(self, grid, geometry, chi, labels, eps: float | None = None):
        h = grid.h
        eps = 0.05 * h if eps is None else float(eps)
        self.faces = []
        for c in range(3):
            mask = chi[c] > 0.0
            idx = np.nonzero(mask)
            pts = grid.points(c)[mask]
            d = geometry.sdf(pts)
            grad = np.stack([(geometry.sdf(pts + eps * e) - geometry.sdf(pts - eps * e))
                             / (2 * eps) for e in np.eye(3)], axis=-1)
            n = grad / np.maximum(np.linalg.norm(grad, axis=-1, keepdims=True), 1e-12)
            chi_t = np.clip(-d / h - 0.5, 0.0, 1.0)
            pad = tuple(i + NG for i in idx)
            # neighbours of the other components: along axis c the cells on both sides of the
            # face (offset -1, 0), along the other component's axis its two faces (0, +1)
            nb = {}
            for o in range(3):
                if o == c:
                    continue
                lst = []
                for dc in (-1, 0):
                    for do in (0, 1):
                        ii = [a.copy() for a in pad]
                        ii[c] = ii[c] + dc
                        ii[o] = ii[o] + do
                        lst.append(tuple(ii))
                nb[o] = lst
            self.faces.append({"pad": pad, "n": n, "chi": chi[c][mask], "chi_t": chi_t,
                               "lab": labels[c][mask].astype(np.intp), "pts": pts, "nb": nb})
        self.mdv = grid.dV

    def apply(self, fields, rho: float, nparts: int) -> np.ndarray:
        """Penalize the padded (u*, v*, w*) in place; returns the removed momentum per part
        (nparts, 6): force [N s] and its moment about the origin [N m s]."""
        vel = []
        for c, F in enumerate(self.faces):
            comp = np.empty((len(F["chi"]), 3))
            for o in range(3):
                if o == c:
                    comp[:, o] = fields[o][F["pad"]]
                else:
                    comp[:, o] = 0.25 * sum(fields[o][ii] for ii in F["nb"][o])
            vel.append(comp)
        out = np.zeros((nparts, 6))
        new = []
        for c, F in enumerate(self.faces):
            U = vel[c]
            n = F["n"]
            un = (n * U).sum(axis=1)
            uc = U[:, c]
            du = -F["chi"] * n[:, c] * un - F["chi_t"] * (uc - n[:, c] * un)
            new.append(uc + du)
            m = -rho * self.mdv * du                    # momentum given to the solid
            Fv = np.zeros((len(m), 3))
            Fv[:, c] = m
            M = np.cross(F["pts"], Fv)
            np.add.at(out, (F["lab"], c), m)
            for k in range(3):
                np.add.at(out, (F["lab"], 3 + k), M[:, k])
        for c, F in enumerate(self.faces):
            fields[c][F["pad"]] = new[c]
        return out
