"""The BET disk grid (thesis ch. 4.2: 16 radial x 128 azimuthal points) and hub-axis geometry.

Hub axes: body axes rotated by the fan's shaft tilt about body y; origin at the hub; z_h along
the shaft, pointing down (the direction the rotor pushes the air). Thrust acts along -z_h.

Azimuth psi is measured from the rear (-x_h) in the direction of rotation. With spin s = +1
(clockwise seen from above, angular velocity +Omega z_h) or s = -1 (counter-clockwise), the
element at (r, psi) sits at  p_h = r (-cos psi, -s sin psi, 0), so psi = 90 deg is the advancing
side for either sense. Radial unit e_r = p_h / r; the blade moves along
e_t = s z_h x e_r = (sin psi, -s cos psi, 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True, eq=False)
class DiskGrid:
    """Annuli (edges r_edges [m]) x equal azimuth sectors centred on psi_j = (j + 1/2) dpsi."""

    r_edges: np.ndarray
    npsi: int

    @property
    def r(self) -> np.ndarray:
        return 0.5 * (self.r_edges[1:] + self.r_edges[:-1])

    @property
    def dr(self) -> np.ndarray:
        return np.diff(self.r_edges)

    @property
    def nr(self) -> int:
        return self.r_edges.size - 1

    @property
    def dpsi(self) -> float:
        return 2.0 * np.pi / self.npsi

    @property
    def psi(self) -> np.ndarray:
        return (np.arange(self.npsi) + 0.5) * self.dpsi

    @property
    def shape(self) -> tuple[int, int]:
        return (self.nr, self.npsi)

    def area(self) -> np.ndarray:
        """Element areas [m^2], shape (nr, npsi)."""
        a = 0.5 * (self.r_edges[1:] ** 2 - self.r_edges[:-1] ** 2) * self.dpsi
        return np.repeat(a[:, None], self.npsi, axis=1)


def disk_grid(hub_radius: float, radius: float, nr: int = 16, npsi: int = 128,
              spacing: str = "tip") -> DiskGrid:
    """Radial edges from hub to tip: ``"uniform"`` or ``"tip"``-clustered,
    r = R_hub + (R - R_hub) sin(pi t / 2), t uniform in [0, 1] (resolves the tip-loss drop)."""
    t = np.linspace(0.0, 1.0, nr + 1)
    if spacing == "tip":
        t = np.sin(0.5 * np.pi * t)
    elif spacing != "uniform":
        raise ValueError(f"spacing must be 'tip' or 'uniform', got {spacing!r}")
    return DiskGrid(hub_radius + (radius - hub_radius) * t, npsi)


def unit_vectors(psi: np.ndarray, spin) -> tuple[np.ndarray, np.ndarray]:
    """e_r and e_t in hub axes, shape (..., npsi, 3); ``spin`` (+1/-1, scalar or shape (...,))
    broadcasts against the leading axes."""
    s = np.asarray(spin, dtype=float)
    s = s[..., None] if s.ndim else s
    c, sn = np.cos(psi), np.sin(psi)
    e_r = np.stack(np.broadcast_arrays(-c, -s * sn, 0.0 * c), axis=-1)
    e_t = np.stack(np.broadcast_arrays(sn, -s * c, 0.0 * c), axis=-1)
    return e_r, e_t


def element_positions_h(grid: DiskGrid, spin: int) -> np.ndarray:
    """Element centres in hub axes [m], shape (nr, npsi, 3)."""
    e_r, _ = unit_vectors(grid.psi, spin)
    return grid.r[:, None, None] * e_r[None, :, :]


def hub_to_body(tilt: float) -> np.ndarray:
    """Rotation R_hb (v_b = R_hb v_h) for a shaft tilted by ``tilt`` [rad] about body y;
    positive tilt turns the thrust (-z_h) forward: -z_h -> (sin tilt, 0, -cos tilt)."""
    c, s = np.cos(tilt), np.sin(tilt)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
