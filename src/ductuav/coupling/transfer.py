"""Rotor-disk <-> flow-grid transfer: blade-element forces to face force densities (spread) and
grid velocities to blade-element inflow (sample), both precomputed sparse matrices.

Rotor-disk convention (shared with the BET code)
------------------------------------------------
Per fan, hub axes = body axes rotated by the fan's tilt about body y (``R_hb`` maps hub
vectors to body vectors, p_b = center_b + R_hb p_h); the hub origin is at the fan position.
The shaft is z_h (down), the thrust of a lifting rotor is along -z_h, the air goes +z_h.
Azimuth psi is measured from the rear (-x_h) in the direction of rotation; spin s = +1 for cw
seen from above (angular velocity +z_h), -1 for ccw. An element at radius r, azimuth psi::

    p_h = r (-cos psi, -s sin psi, 0),     psi = atan2(-s y_h, -x_h)

so psi = 90 deg is at -y_h (left) for a cw fan and at +y_h (right) for a ccw fan.
Elements: radial annuli between ``r_edges`` (nr + 1, hub to tip) and ``npsi`` equal sectors
centred on psi_j = (j + 1/2) 2 pi / npsi (the half offset puts sector edges, not centres, on
psi = 0, so the sectors are symmetric about the fore/aft line). Element centres are at the
mid radius (r_i + r_{i+1}) / 2 and psi_j.

Spread
------
Each u/v/w face inside a fan's sweep volume (|z_h| < thickness/2, r_hub <= rho_h <= R) takes
the element area densities F_e / A_e interpolated bilinearly in (r, psi) between element
centres (constant beyond the first and last radial centre, periodic in psi), times the
axial hat kernel k(z_h) = (1 - |z_h|/a)/a, a = thickness/2, times the fluid fraction
(1 - chi) of the face. Each element's column is then normalised so that its weights
integrate to one (sum_f M_fe dV = 1): every element's force, hence every fan's total force
per component, is conserved exactly whatever the mask or grid; an element that touches no
face (elements finer than the grid) is given to the fluid face nearest its centre.
Per-element normalisation is used (not per fan and component) because in-plane (torque)
forces of a fan sum to about zero, which a per-fan rescaling cannot handle.

Defaults: thickness = max(2 h, 0.02 m): at least two face layers under the hat (for a hat
of half-width h the discrete axial weights sum exactly to 1/h for any disk position), and
about the blade's axial extent (chord 2 cm x sin(pitch)) when the grid is fine.
Sample: the velocity at the element centres in the disk plane (offset 0; ``offset`` [m]
moves the points upstream along -z_h), trilinear in each staggered component over the fluid
faces only (a blocked face's 0 is the wall's, not the air's). The thesis sampled "on a thin
grid just above the rotor sweep volume" (ch. 4), a few millimetres above its disk on its
fine grid. Our first default, thickness/2 + h, was a grid-dependent 44 mm at h = 22 mm and
60 mm at 30 mm: above the D1A's inlet lip (the rotor sits 35 mm down the duct), where the
air has not yet accelerated into the bore, so the BET saw 8.6 m/s where the bore carried
11.7 m/s and gave 37 % more thrust in hover than in the disk plane (docs/flow_walls.md
item 9). In the disk plane the axial velocity is the through-flow (continuity), and the
swirl is the mean of the zero above and the full swirl below, the blade's own in momentum
theory (and what OpenFOAM's ``rotorDisk`` reads from its cells).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import cKDTree

from ..errors import ConfigError


def hub_to_body(tilt: float) -> np.ndarray:
    """R_hb for a shaft tilt [rad] about body y, positive tilting the thrust (-z_h) forward:
    R_hb (0, 0, -1) = (sin tilt, 0, -cos tilt)."""
    c, s = np.cos(tilt), np.sin(tilt)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


class DiskTransfer:
    """Sparse spread/sample operators between rotor elements and the flow grid.

    Parameters
    ----------
    grid : ductuav.flow.Grid
    centers_b : (nfan, 3) hub origins [m, body axes]
    R_hb : (nfan, 3, 3) hub -> body rotations
    spins : (nfan,) +1 cw seen from above, -1 ccw
    r_edges : (nr + 1,) annulus edges [m], hub radius to tip radius R
    npsi : number of azimuthal sectors
    thickness : sweep-volume thickness [m] (None: max(2 h, 0.02 m))
    chi : (chi_u, chi_v, chi_w) solid fractions at the faces (None: all fluid), e.g.
        ``solver.chi``
    """

    def __init__(self, grid, centers_b, R_hb, spins, r_edges, npsi, thickness=None, chi=None):
        self.grid = grid
        self.centers = np.asarray(centers_b, dtype=float).reshape(-1, 3)
        self.nfan = self.centers.shape[0]
        self.R_hb = np.asarray(R_hb, dtype=float).reshape(self.nfan, 3, 3)
        self.spins = np.asarray(spins).astype(int).reshape(self.nfan)
        self.r_edges = np.asarray(r_edges, dtype=float)
        if not np.all(np.isfinite(self.centers)) or not np.all(np.isfinite(self.R_hb)):
            raise ConfigError("DiskTransfer: centers and rotations must be finite")
        if np.any(np.abs(self.spins) != 1):
            raise ConfigError(f"DiskTransfer: spins must be +1 or -1, got {spins!r}")
        for k in range(self.nfan):
            if not np.allclose(self.R_hb[k] @ self.R_hb[k].T, np.eye(3), atol=1e-9):
                raise ConfigError(f"DiskTransfer: R_hb[{k}] is not a rotation")
        if self.r_edges.ndim != 1 or self.r_edges.size < 2 or np.any(np.diff(self.r_edges) <= 0) \
                or self.r_edges[0] < 0 or not np.all(np.isfinite(self.r_edges)):
            raise ConfigError("DiskTransfer: r_edges must be >= 2 increasing radii >= 0")
        if int(npsi) != npsi or npsi < 1:
            raise ConfigError(f"DiskTransfer: npsi = {npsi!r} must be a positive integer")
        self.npsi = int(npsi)
        self.nr = self.r_edges.size - 1
        h = grid.h
        self.thickness = max(2.0 * h, 0.02) if thickness is None else float(thickness)
        if not (np.isfinite(self.thickness) and self.thickness > 0):
            raise ConfigError(f"DiskTransfer: thickness = {thickness!r} must be > 0")
        self.default_offset = 0.0
        self.r_c = 0.5 * (self.r_edges[:-1] + self.r_edges[1:])
        self.dpsi = 2.0 * np.pi / self.npsi
        self.psi_c = (np.arange(self.npsi) + 0.5) * self.dpsi
        self.area = (0.5 * (self.r_edges[1:] ** 2 - self.r_edges[:-1] ** 2))[:, None] \
            * self.dpsi * np.ones(self.npsi)
        self.nelem = self.nr * self.npsi
        if chi is None:
            chi = tuple(np.zeros(grid.face_shape(c)) for c in range(3))
        self.fluid = tuple(1.0 - np.asarray(c, dtype=float) for c in chi)
        self.M = tuple(self._spread_matrix(c) for c in range(3))
        self._sample_cache = {}

    @classmethod
    def from_vehicle(cls, grid, vehicle, nr: int = 16, npsi: int = 128, thickness=None,
                     chi=None) -> DiskTransfer:
        """Transfer for all fans of a vehicle: equal annuli from hub_radius to radius."""
        rot = vehicle.rotor
        r_edges = np.linspace(rot.hub_radius, rot.radius, nr + 1)
        centers = np.array([f.position for f in vehicle.fans], dtype=float)
        R_hb = np.array([hub_to_body(f.tilt) for f in vehicle.fans])
        spins = np.array([f.spin for f in vehicle.fans])
        return cls(grid, centers, R_hb, spins, r_edges, npsi, thickness, chi)

    # ------------------------------------------------------------------ geometry
    def element_points_h(self, offset: float = 0.0) -> np.ndarray:
        """Element centres in hub axes (nfan, nr, npsi, 3), moved by ``offset`` along -z_h."""
        out = np.empty((self.nfan, self.nr, self.npsi, 3))
        r = self.r_c[:, None]
        for k in range(self.nfan):
            s = self.spins[k]
            out[k, ..., 0] = -r * np.cos(self.psi_c)
            out[k, ..., 1] = -s * r * np.sin(self.psi_c)
            out[k, ..., 2] = -offset
        return out

    def element_points_b(self, offset: float = 0.0) -> np.ndarray:
        """Element centres in body axes (nfan, nr, npsi, 3) [m]."""
        ph = self.element_points_h(offset)
        return np.einsum("kab,kijb->kija", self.R_hb, ph) + self.centers[:, None, None, :]

    def to_hub(self, k: int, points_b: np.ndarray) -> np.ndarray:
        """Body points (..., 3) -> hub axes of fan k."""
        return (np.asarray(points_b) - self.centers[k]) @ self.R_hb[k]

    def azimuth(self, k: int, p_h: np.ndarray) -> np.ndarray:
        """psi in [0, 2 pi) of hub points (..., 3) of fan k."""
        return np.mod(np.arctan2(-self.spins[k] * p_h[..., 1], -p_h[..., 0]), 2.0 * np.pi)

    # ------------------------------------------------------------------ spread
    def _spread_matrix(self, c: int) -> sp.csr_matrix:
        g = self.grid
        shp = g.face_shape(c)
        coords = g.coords(c)
        a = 0.5 * self.thickness
        R = self.r_edges[-1]
        r_hub = self.r_edges[0]
        rows, cols, vals = [], [], []
        fb_rows, fb_cols = [], []
        for k in range(self.nfan):
            # faces in the bounding box of the sweep volume
            ext = R + a + g.h
            sel = []
            for ax in range(3):
                x = coords[ax]
                sel.append(np.nonzero(np.abs(x - self.centers[k, ax]) <= ext)[0])
            if any(s.size == 0 for s in sel):
                raise ConfigError(f"DiskTransfer: fan {k} lies outside the grid")
            I, J, K = np.meshgrid(*sel, indexing="ij")
            I, J, K = I.ravel(), J.ravel(), K.ravel()
            pts = np.stack([coords[0][I], coords[1][J], coords[2][K]], axis=-1)
            ph = self.to_hub(k, pts)
            rho = np.hypot(ph[:, 0], ph[:, 1])
            kz = np.maximum(0.0, 1.0 - np.abs(ph[:, 2]) / a) / a
            fl = self.fluid[c][I, J, K]
            inside = (kz > 0) & (rho >= r_hub) & (rho <= R)
            flat = (I * shp[1] + J) * shp[2] + K
            wbase = kz * fl * inside
            # bilinear weights in (r, psi) between element centres
            tr = np.interp(rho, self.r_c, np.arange(self.nr, dtype=float))
            i0 = np.minimum(np.floor(tr).astype(int), max(self.nr - 2, 0))
            fr = tr - i0 if self.nr > 1 else np.zeros_like(tr)
            i1 = np.minimum(i0 + 1, self.nr - 1)
            tp = self.azimuth(k, ph) / self.dpsi - 0.5
            j0 = np.floor(tp).astype(int)
            fp = tp - j0
            j0 = np.mod(j0, self.npsi)
            j1 = np.mod(j0 + 1, self.npsi)
            m = wbase > 0
            for ir, wr in ((i0, 1.0 - fr), (i1, fr)):
                for jp, wp in ((j0, 1.0 - fp), (j1, fp)):
                    wt = wbase * wr * wp
                    mm = m & (wt > 0)
                    rows.append(flat[mm])
                    cols.append(k * self.nelem + ir[mm] * self.npsi + jp[mm])
                    vals.append(wt[mm])
            # fallback targets: nearest fluid face to each element centre (in this fan's box)
            ec = self.element_points_b(0.0)[k].reshape(-1, 3)
            ok = (fl > 1e-6) & inside
            if not np.any(ok):
                ok = fl > 1e-6
            if not np.any(ok):
                raise ConfigError(f"DiskTransfer: fan {k} sweep volume is all solid")
            _, nearest = cKDTree(pts[ok]).query(ec)
            fb_rows.append(flat[ok][nearest])
            fb_cols.append(k * self.nelem + np.arange(self.nelem))
        n_el = self.nfan * self.nelem
        nface = int(np.prod(shp))
        W = sp.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(nface, n_el))
        W.sum_duplicates()
        colsum = np.asarray(W.sum(axis=0)).ravel() * g.dV
        empty = colsum <= 1e-14 * max(colsum.max(), 1e-300)
        scale = np.where(empty, 0.0, 1.0 / np.where(empty, 1.0, colsum))
        W = W @ sp.diags(scale)
        if np.any(empty):
            fr_, fc_ = np.concatenate(fb_rows), np.concatenate(fb_cols)
            pick = empty[fc_]
            F = sp.csc_matrix((np.full(pick.sum(), 1.0 / g.dV), (fr_[pick], fc_[pick])),
                              shape=(nface, n_el))
            W = W + F
        return W.tocsr()

    def spread(self, F_elem_b):
        """Element forces ON THE FLUID (nfan, nr, npsi, 3) [N, body axes] -> face force
        densities (fu, fv, fw) [N/m^3] (interior face shapes) for ``FlowSolver.set_force``."""
        F = np.asarray(F_elem_b, dtype=float)
        if F.shape != (self.nfan, self.nr, self.npsi, 3):
            raise ConfigError(f"spread: F_elem_b shape {F.shape}, expected "
                              f"{(self.nfan, self.nr, self.npsi, 3)}")
        if not np.all(np.isfinite(F)):
            raise ConfigError("spread: element forces are not finite")
        flat = F.reshape(-1, 3)
        return tuple((self.M[c] @ flat[:, c]).reshape(self.grid.face_shape(c))
                     for c in range(3))

    def spread_fan_totals(self, f) -> np.ndarray:
        """Per-fan total force (nfan, 3) [N] of spread densities ``f`` (for checks)."""
        out = np.zeros((self.nfan, 3))
        dV = self.grid.dV
        for c in range(3):
            fc = np.asarray(f[c]).ravel()
            for k in range(self.nfan):
                cols = slice(k * self.nelem, (k + 1) * self.nelem)
                rows = np.unique(self.M[c][:, cols].nonzero()[0])
                out[k, c] = fc[rows].sum() * dV
        return out

    # ------------------------------------------------------------------ sample
    def sample_matrices(self, offset: float | None = None):
        """(S_u, S_v, S_w): sparse (nfan nr npsi, n_faces_c) trilinear interpolation to the
        element centres moved ``offset`` [m] along -z_h (None: default offset)."""
        off = self.default_offset if offset is None else float(offset)
        key = round(off, 12)
        if key not in self._sample_cache:
            pts = self.element_points_b(off).reshape(-1, 3)
            self._sample_cache[key] = tuple(self._fluid_weighted(
                self.grid.interp_matrix(pts, c), self.fluid[c]) for c in range(3))
        return self._sample_cache[key]

    @staticmethod
    def _fluid_weighted(S: sp.csr_matrix, fluid: np.ndarray) -> sp.csr_matrix:
        """Trilinear weights on the fluid faces only, renormalised per point: a blocked
        face's 0 is the wall's, not the flow's (the wall model carries the shear), so a
        point next to a wall reads the air beside it. A point whose stencil is all solid
        keeps the plain weights."""
        f = np.ascontiguousarray(fluid, dtype=float).ravel()
        Sf = S @ sp.diags(f)
        tot = np.asarray(Sf.sum(axis=1)).ravel()
        ok = tot > 1e-12
        scale = np.where(ok, 1.0 / np.where(ok, tot, 1.0), 0.0)
        out = sp.diags(scale) @ Sf + sp.diags((~ok).astype(float)) @ S
        return sp.csr_matrix(out)

    def sample(self, solver_or_fields, offset: float | None = None) -> np.ndarray:
        """Velocity [m/s, body axes] at the element centres moved ``offset`` upstream along
        -z_h: (nfan, nr, npsi, 3). ``solver_or_fields``: a FlowSolver or interior (u, v, w)."""
        if hasattr(solver_or_fields, "fields"):
            fields = solver_or_fields.fields()[:3]
        else:
            fields = solver_or_fields
        S = self.sample_matrices(offset)
        out = np.empty((self.nfan * self.nelem, 3))
        for c in range(3):
            a = np.asarray(fields[c])
            if a.shape != self.grid.face_shape(c):
                raise ConfigError(f"sample: field {'uvw'[c]} shape {a.shape}, expected "
                                  f"{self.grid.face_shape(c)}")
            out[:, c] = S[c] @ np.ascontiguousarray(a).ravel()
        return out.reshape(self.nfan, self.nr, self.npsi, 3)
