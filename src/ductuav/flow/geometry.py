"""Solid geometry as signed distance functions (SDF), smooth volume fractions and part labels.

Signed distance ``d`` [m]: negative inside the solid, positive in the air. The flow solver
turns it into impermeable blocked faces (:mod:`walls`). The smooth volume fraction of solid at a
point, the linear ramp

    chi = clip(1/2 - d / h, 0, 1)

(the first wall design's Brinkman fraction, which let the walls leak) is kept as a measure:
the solid volume ``sum(chi) h^3`` does not depend on where the grid lines fall (second order in
h for a true distance).

Shapes (body axes x forward, y right, z down; z_top = fan z - duct.rotor_depth is the duct
inlet plane):

* ``"fuselage"`` (the D1A): a plan-form rounded rectangle (length x width, corner radius) of
  height ``body.height`` from z_top down, outer top/bottom edges rounded with
  ``body.edge_radius``, minus one cylindrical bore of radius ``duct.inner_radius`` per fan,
  its inlet lip rounded with ``duct.lip_radius`` and its exit edge with ``duct.exit_radius``
  (0 = sharp). A body thinner than the duct
  chord (``body.height < duct.chord``) is joined (SDF minimum) with the duct rings of the
  ``"ducts"`` shape, which then protrude below it.
* ``"ducts"``: isolated duct rings (wall thickness ``duct.thickness``, chord ``duct.chord``),
  no fuselage: both top corners of the ring rounded with ``lip_radius``, both bottom corners
  with ``exit_radius``.

Each edge radius acts on its own half of the solid (the inlet half z < mid-height, the exit
half below it). That split is exact: a rounding of radius r only moves the surface within r of
its edge, and both radii are at most half the wall thickness, the chord and the height.

Rounded intersection of A and B with radius r (exact for orthogonal exact distances)::

    q = (dA + r, dB + r);   d = |max(q, 0)| + min(max(q_1, q_2), 0) - r

(r = 0 gives the sharp intersection exactly: the same floating-point operations with + 0.)

Part labels: a solid point closer (horizontally) than ``inner_radius + thickness`` to a fan
axis belongs to that fan's duct, ``fan.name + "_duct"``; the rest is ``"body"``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError


def round_intersect(dA, dB, r):
    """SDF of the intersection of A and B with the edge rounded by radius ``r`` [m]."""
    qa = dA + r
    qb = dB + r
    outside = np.sqrt(np.maximum(qa, 0.0) ** 2 + np.maximum(qb, 0.0) ** 2)
    return outside + np.minimum(np.maximum(qa, qb), 0.0) - r


def rounded_rect_2d(x, y, half_x, half_y, rc):
    """SDF of a rounded rectangle centred at the origin (half sides, corner radius) [m]."""
    qx = np.abs(x) - (half_x - rc)
    qy = np.abs(y) - (half_y - rc)
    outside = np.sqrt(np.maximum(qx, 0.0) ** 2 + np.maximum(qy, 0.0) ** 2)
    return outside + np.minimum(np.maximum(qx, qy), 0.0) - rc


def volume_fraction(d, h):
    """Smooth solid fraction chi = clip(1/2 - d/h, 0, 1)."""
    return np.clip(0.5 - d / h, 0.0, 1.0)


class Geometry:
    """Solid of the vehicle: ``sdf(points)`` and ``part_index(points)``; see module docstring.

    Parameters are plain numbers so the class does not depend on the vehicle loader; use
    :meth:`from_vehicle`. ``fans``: list of (name, (x, y, z)) hub positions [m].
    ``exit_radius`` [m]: the exit edge's radius; ``None`` rounds it like the inlet lip (the
    geometry before ``duct.exit_radius`` existed).
    """

    def __init__(self, kind, fans, inner_radius, thickness, chord, lip_radius, rotor_depth,
                 length=None, width=None, height=None, corner_radius=0.0, edge_radius=0.0,
                 exit_radius=None):
        if kind not in ("fuselage", "ducts"):
            raise ConfigError(f"Geometry: kind = {kind!r}; use 'fuselage' or 'ducts'")
        self.kind = kind
        self.fan_names = tuple(str(n) for n, _ in fans)
        self.fan_xy = np.array([[float(p[0]), float(p[1])] for _, p in fans])
        self.fan_z = float(np.mean([float(p[2]) for _, p in fans]))
        self.Ri = float(inner_radius)
        self.t = float(thickness)
        self.chord = float(chord)
        self.r_lip = float(lip_radius)
        self.r_exit = self.r_lip if exit_radius is None else float(exit_radius)
        self.z_top = self.fan_z - float(rotor_depth)
        self.z_ring_bot = self.z_top + self.chord
        if kind == "fuselage":
            self.length, self.width, self.height = float(length), float(width), float(height)
            self.rc, self.re = float(corner_radius), float(edge_radius)
            self.z_bot = self.z_top + self.height
        else:
            self.z_bot = self.z_ring_bot
        vals = [self.Ri, self.t, self.chord]
        if not np.all(np.isfinite(vals)) or min(vals) <= 0.0:
            raise ConfigError("Geometry: inner_radius, thickness and chord must be > 0")
        r_max = 0.5 * min(self.t, self.chord, self.z_bot - self.z_top)
        for name, r in (("lip_radius", self.r_lip), ("exit_radius", self.r_exit)):
            if not 0.0 <= r <= r_max:
                raise ConfigError(f"Geometry: {name} = {r:g} must be in 0 .. {r_max:g} m (half "
                                  "the wall thickness, the chord and the height)")
        self.part_names = tuple(n + "_duct" for n in self.fan_names) + ("body",)

    @classmethod
    def from_vehicle(cls, vehicle, kind: str = "fuselage") -> Geometry:
        d, b = vehicle.duct, vehicle.body
        fans = [(f.name, np.asarray(f.position, float)) for f in vehicle.fans]
        return cls(kind, fans, d.inner_radius, d.thickness, d.chord, d.lip_radius,
                   d.rotor_depth, b.length, b.width, b.height, b.corner_radius, b.edge_radius,
                   exit_radius=d.exit_radius)

    # ------------------------------------------------------------------ distances
    def _rho_min(self, x, y):
        """Horizontal distance to the nearest fan axis and that fan's index."""
        dx = x[..., None] - self.fan_xy[:, 0]
        dy = y[..., None] - self.fan_xy[:, 1]
        rho = np.sqrt(dx * dx + dy * dy)
        return rho.min(axis=-1), rho.argmin(axis=-1)

    def sdf(self, points) -> np.ndarray:
        """Signed distance [m] (negative in the solid) at ``points`` (..., 3) [m, body axes]."""
        p = np.asarray(points, dtype=float)
        x, y, z = p[..., 0], p[..., 1], p[..., 2]
        rho, _ = self._rho_min(x, y)
        zc = 0.5 * (self.z_top + self.z_bot)
        if self.kind == "fuselage":
            d_plan = rounded_rect_2d(x, y, 0.5 * self.length, 0.5 * self.width, self.rc)
            d_slab = np.abs(z - zc) - 0.5 * self.height
            d_body = round_intersect(d_plan, d_slab, self.re)
            d_notbore = self.Ri - rho  # complement of the union of (disjoint) bores
            d_fus = self._edges(d_body, d_notbore, z < zc)
            return d_fus if self.height >= self.chord else np.minimum(d_fus, self._rings(rho, z))
        return self._rings(rho, z)

    def _rings(self, rho, z):
        """SDF of the duct rings (chord from z_top down, lips rounded)."""
        d_ring = np.abs(rho - (self.Ri + 0.5 * self.t)) - 0.5 * self.t
        zc = 0.5 * (self.z_top + self.z_ring_bot)
        d_slab = np.abs(z - zc) - 0.5 * self.chord
        return self._edges(d_ring, d_slab, z < zc)

    def _edges(self, dA, dB, inlet_half):
        """Rounded intersection with the lip radius in the inlet half and the exit radius in
        the exit half (the split is exact, see the module docstring)."""
        d_in = round_intersect(dA, dB, self.r_lip)
        if self.r_exit == self.r_lip:
            return d_in
        return np.where(inlet_half, d_in, round_intersect(dA, dB, self.r_exit))

    def part_index(self, points) -> np.ndarray:
        """Part index (into :attr:`part_names`) of ``points`` (..., 3), int8."""
        p = np.asarray(points, dtype=float)
        rho, k = self._rho_min(p[..., 0], p[..., 1])
        lab = np.where(rho < self.Ri + self.t, k, len(self.fan_names))
        return lab.astype(np.int8)

    # ------------------------------------------------------------------ on a grid
    def fractions(self, grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Solid fractions chi at the u, v, w faces of ``grid`` (interior shapes)."""
        return tuple(volume_fraction(self.sdf(grid.points(c)), grid.h) for c in range(3))

    def labels(self, grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Part indices at the u, v, w faces (interior shapes)."""
        return tuple(self.part_index(grid.points(c)) for c in range(3))

    def solid_volume(self, grid) -> float:
        """Solid volume sum(chi) h^3 [m^3] from the cell-centred fractions."""
        return float(volume_fraction(self.sdf(grid.points(None)), grid.h).sum() * grid.dV)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The solid's bounding box (lo, hi) [m, body axes]."""
        if self.kind == "fuselage":
            lo = np.array([-0.5 * self.length, -0.5 * self.width, self.z_top])
            hi = np.array([0.5 * self.length, 0.5 * self.width, max(self.z_bot, self.z_ring_bot)])
        else:
            R = self.Ri + self.t
            lo = np.array([self.fan_xy[:, 0].min() - R, self.fan_xy[:, 1].min() - R, self.z_top])
            hi = np.array([self.fan_xy[:, 0].max() + R, self.fan_xy[:, 1].max() + R, self.z_bot])
        return lo, hi

    def check_inside(self, grid) -> None:
        """ConfigError unless the solid (and one cell of air around it) fits inside the box."""
        lo, hi = self.bounds()
        pad = 2.0 * grid.h
        if np.any(lo - pad < grid.lo) or np.any(hi + pad > grid.hi):
            raise ConfigError(
                f"grid box {np.round(grid.lo, 3).tolist()} .. {np.round(grid.hi, 3).tolist()} m "
                f"does not hold the {self.kind} solid {np.round(lo, 3).tolist()} .. "
                f"{np.round(hi, 3).tolist()} m with 2 cells of air around it")
