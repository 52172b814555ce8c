"""Impermeable walls on the MAC grid: blocked faces from the signed distance of the solid.

A velocity face is *blocked* when the segment that joins the centres of its two cells (the
face's stencil in the divergence and in the pressure gradient) touches the solid::

    blocked_f  =  min over s in [-h/2, h/2] of  sdf(x_f + s e_f)  <  0

sampled at a spacing of at most h/8 and a quarter of the thinnest wall. A blocked face carries
no velocity and no flux: the predictor's momentum there is the force on the part (exact
bookkeeping, :mod:`kernels`), the pressure projection treats it as a wall (zero flux,
d phi / dn = 0, :class:`poisson.PoissonBlocked`). So no mass crosses a wall, whatever its
thickness relative to h: a wall thinner than a cell becomes a baffle at the face between the
two cell centres it separates. A wall of thickness t >= 0 is represented by the faces within
+/- h/2 of its true position (a staircase; no bias on average, as the grid lines fall).

Any cell whose centre is in the solid has all six faces blocked: a *solid cell*, left out of
the pressure solve (its pressure stays 0, the reference of the loads on the walls around it).
"""

from __future__ import annotations

import math

import numpy as np


def _samples(geometry, grid, wall):
    """Offsets [m] along a segment of length h, spaced at most h/8 and a quarter wall."""
    t = float(wall if wall is not None else geometry.t)
    n = max(8, math.ceil(grid.h / (0.25 * t)))
    return (np.arange(n + 1) / n - 0.5) * grid.h


def touches_solid(geometry, pts, axis, offsets) -> np.ndarray:
    """Whether the segments pts + s e_axis (s in ``offsets``) touch the solid, (n,) bool."""
    dmin = np.full(len(pts), np.inf)
    for s in offsets:
        q = pts.copy()
        q[:, axis] += s
        dmin = np.minimum(dmin, geometry.sdf(q))
    return dmin < 0.0


def blocked_faces(geometry, grid, wall: float | None = None) -> tuple[np.ndarray, ...]:
    """Blocked masks (float 0 / 1) on the u, v, w faces of ``grid`` (interior shapes).

    ``wall`` [m]: the thinnest wall to catch (default the geometry's duct wall thickness)."""
    h = grid.h
    offsets = _samples(geometry, grid, wall)
    out = []
    for c in range(3):
        pts = grid.points(c)
        near = geometry.sdf(pts) < 0.5 * h * (1.0 + 1e-12)   # farther faces see no solid
        mask = np.zeros(pts.shape[:-1])
        mask[near] = touches_solid(geometry, pts[near], c, offsets).astype(float)
        out.append(np.ascontiguousarray(mask))
    return tuple(out)


def solid_cells(blocked) -> np.ndarray:
    """Boolean (nx, ny, nz): cells with all six faces blocked."""
    bu, bv, bw = (np.asarray(b) > 0.5 for b in blocked)
    return (bu[:-1] & bu[1:] & bv[:, :-1] & bv[:, 1:] & bw[:, :, :-1] & bw[:, :, 1:])


#: wall treatments of the tangential velocity next to a blocked face (``FlowSolver(wall=)``)
WALL_MODELS = ("log-law", "no-slip", "slip")

KAPPA, B_LOG = 0.41, 5.2   # von Karman constant and log-law intercept (Spalding 1961)


def wall_links(blocked, grid, geometry, wall: float | None = None):
    """Open faces with a wall toward a tangential neighbour, per component ``c``: the
    neighbour is blocked, or the segment to it touches the solid (a baffle between two open
    faces). A dict of ``I`` (3, n) padded indices, ``axis`` (n,) the neighbour's axis, ``side``
    (n,) +1 / -1 (int64), ``nb_blocked`` (n,) 0 / 1, ``y`` (n,) the face's distance to the
    true wall [m] (the SDF, at least h / 4), ``pos`` (n, 3) [m] the neighbour's position and
    ``lab`` (n,) its part index."""
    from .grid import NG
    h = grid.h
    offsets = 0.5 * h + _samples(geometry, grid, wall)     # from the face to the neighbour
    out = []
    for c in range(3):
        b = np.asarray(blocked[c]) > 0.5
        pts = grid.points(c)
        near = np.argwhere(~b & (geometry.sdf(pts) < 1.5 * h))
        rows = {k: [] for k in ("I", "axis", "side", "nb_blocked", "pos")}
        for a in (x for x in range(3) if x != c):
            for s in (-1, 1):
                ii = near
                nb = ii.copy()
                nb[:, a] += s
                inside = (nb[:, a] >= 0) & (nb[:, a] < b.shape[a])
                ii, nb = ii[inside], nb[inside]
                nbb = b[tuple(nb.T)]
                wall_between = nbb | touches_solid(geometry, pts[tuple(ii.T)], a, s * offsets)
                ii, nb, nbb = ii[wall_between], nb[wall_between], nbb[wall_between]
                rows["I"].append(ii + NG)
                rows["axis"].append(np.full(len(ii), a))
                rows["side"].append(np.full(len(ii), s))
                rows["nb_blocked"].append(nbb.astype(float))
                rows["pos"].append(pts[tuple(nb.T)])
        I = np.concatenate(rows["I"])
        out.append({"I": np.ascontiguousarray(I.T.astype(np.int64)),
                    "axis": np.concatenate(rows["axis"]).astype(np.int64),
                    "side": np.concatenate(rows["side"]).astype(np.int64),
                    "nb_blocked": np.concatenate(rows["nb_blocked"]),
                    "y": np.maximum(geometry.sdf(pts[tuple((I - NG).T)]), 0.25 * h),
                    "pos": np.ascontiguousarray(np.concatenate(rows["pos"]))})
        out[-1]["lab"] = np.ascontiguousarray(geometry.part_index(out[-1]["pos"]), np.int64)
    return out


#: apertures below this open fraction are closed (a sliver of a face carries no flux)
APERTURE_MIN = 0.02


def apertures(geometry, grid, blocked, n_sub: int = 8) -> tuple[np.ndarray, ...]:
    """Open fractions of the u, v, w faces (interior shapes, 0 .. 1) for cut cells.

    A face that one of its two cell centres sees inside the solid and the other outside (the
    surface of a thick wall crosses its stencil) gets the open fraction of its area, sampled at
    ``n_sub`` x ``n_sub`` points; so does an open face that the surface clips. A face blocked
    with both centres outside the solid (a wall thinner than the stencil: a baffle) or both
    inside stays closed, and a geometry whose thinnest wall ``t`` is under two cells keeps its
    staircase (a wall through a cell centre would otherwise open that cell to both sides),
    so thin walls keep sealing; a sample on the surface counts as solid, and fractions under
    :data:`APERTURE_MIN` close. Elsewhere 1 - ``blocked``."""
    h = grid.h
    if float(geometry.t) < 2.0 * h:
        return tuple(np.ascontiguousarray(1.0 - np.asarray(b, float)) for b in blocked)
    sub = (np.arange(n_sub) + 0.5) / n_sub - 0.5
    out = []
    for c in range(3):
        b = np.asarray(blocked[c]) > 0.5
        pts = grid.points(c)
        alpha = 1.0 - b.astype(float)
        near = np.argwhere(np.abs(geometry.sdf(pts)) < 0.75 * h)
        p = pts[tuple(near.T)]
        lo, hi = p.copy(), p.copy()
        lo[:, c] -= 0.5 * h
        hi[:, c] += 0.5 * h
        inside_lo, inside_hi = geometry.sdf(lo) < 0.0, geometry.sdf(hi) < 0.0
        crossing = inside_lo != inside_hi
        cut = crossing | ~b[tuple(near.T)]
        a1, a2 = [a for a in range(3) if a != c]
        frac = np.zeros(len(p))
        for s1 in sub:
            for s2 in sub:
                q = p.copy()
                q[:, a1] += s1 * h
                q[:, a2] += s2 * h
                frac += geometry.sdf(q) > 1e-12
        frac /= n_sub * n_sub
        frac[frac < APERTURE_MIN] = 0.0
        idx = tuple(near[cut].T)
        alpha[idx] = frac[cut]
        out.append(np.ascontiguousarray(alpha))
    return tuple(out)


def cut_face_list(aperture, grid, geometry) -> list[dict]:
    """Per axis, the interior cut faces (0 < aperture < 1): the flat indices of the cells
    below (``lo``) and above (``hi``) each along its axis, the solid area ``w`` = (1 -
    aperture) h^2 [m^2], the face centres ``pos`` [m] and their part indices ``lab``."""
    out = []
    for c in range(3):
        a = aperture[c]
        idx = np.argwhere((a > 0.0) & (a < 1.0))
        idx = idx[(idx[:, c] > 0) & (idx[:, c] < grid.shape[c])]
        below = idx.copy()
        below[:, c] -= 1
        pos = grid.points(c)[tuple(idx.T)]
        out.append({"lo": np.ravel_multi_index(tuple(below.T), grid.shape),
                    "hi": np.ravel_multi_index(tuple(idx.T), grid.shape),
                    "w": (1.0 - a[tuple(idx.T)]) * grid.h ** 2, "pos": pos,
                    "lab": np.asarray(geometry.part_index(pos)).astype(np.int64)})
    return out


def padded_open(open_int, grid, comp) -> np.ndarray:
    """The open fractions of component ``comp``'s faces (interior shape) as a padded array
    (ghost layers open), the advecting-velocity weights of the predictor kernels."""
    from .grid import NG
    out = np.ones(grid.padded_shape(comp))
    out[NG:-NG, NG:-NG, NG:-NG] = open_int
    return out


def _neighbour_open(b, a: int, s: int) -> np.ndarray:
    """Faces (bool mask ``b`` of blocked ones) whose neighbour one face along axis ``a`` in
    direction ``s`` (+1 / -1) is open; False at the array's edge."""
    out = np.zeros(b.shape, bool)
    src, dst = [slice(None)] * 3, [slice(None)] * 3
    src[a], dst[a] = (slice(1, None), slice(0, -1)) if s == 1 else (slice(0, -1), slice(1, None))
    out[tuple(dst)] = ~b[tuple(src)]
    return out


def baffle_faces(b, c) -> np.ndarray:
    """Blocked faces of component ``c`` (bool mask ``b``) with an open face on both sides
    along their own axis: a wall thinner than a cell, at which this face is the wall-normal
    velocity, 0 exactly (no-penetration), with air on both sides."""
    return b & _neighbour_open(b, c, -1) & _neighbour_open(b, c, 1)


def wall_ghost_maps(blocked, grid) -> list:
    """Per component, the blocked faces next to an open face of the same component (along any
    axis) and the averaging matrix that gives each the mean of those open neighbours (flat
    padded indices: ``(targets, matrix rows)``, or None when there are none). Filled into the
    velocity arrays before a step, these are a slip wall's reflection for the advection and
    eddy-viscosity stencils of the faces around the wall (the wall model carries the shear).

    Baffle faces (:func:`baffle_faces`) are left out and keep their 0: with air on both sides
    a one-sided reflection is undefined, and their true value, the normal velocity at the
    wall, is 0 (docs/flow_walls.md item 10: ghosting them cost a thin plate 16 % of its lift)."""
    import scipy.sparse as sp

    from .grid import NG
    out = []
    for c in range(3):
        b = np.asarray(blocked[c]) > 0.5
        shp = grid.padded_shape(c)
        ghostable = b & ~baffle_faces(b, c)
        rows, cols = [], []
        for a in range(3):
            for s in (-1, 1):
                idx = np.argwhere(ghostable & _neighbour_open(b, a, s))
                nb = idx.copy()
                nb[:, a] += s
                rows.append(np.ravel_multi_index(tuple((idx + NG).T), shp))
                cols.append(np.ravel_multi_index(tuple((nb + NG).T), shp))
        rows, cols = np.concatenate(rows), np.concatenate(cols)
        if not len(rows):
            out.append(None)
            continue
        n = int(np.prod(shp))
        M = sp.coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n)).tocsr()
        count = np.asarray(M.sum(axis=1)).ravel()
        targets = np.nonzero(count)[0]
        out.append((targets, (sp.diags(1.0 / np.maximum(count, 1.0)) @ M)[targets].tocsr()))
    return out


def fill_wall_ghosts(arrays, maps) -> None:
    """Put the wall ghosts of :func:`wall_ghost_maps` into the padded ``arrays`` (u, v, w)."""
    for arr, gm in zip(arrays, maps, strict=False):
        if gm is not None:
            flat = arr.reshape(-1)
            flat[gm[0]] = gm[1] @ flat
