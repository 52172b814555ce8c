"""Prandtl tip and hub loss factors and the ducted tip-gap blend (Leishman 2006, sec. 3.6)."""

from __future__ import annotations

import numpy as np

_SIN_MIN = 1e-4  # |sin phi| floor: F -> 1 smoothly as the inflow angle vanishes


def prandtl_tip(r, radius: float, blades: int, phi):
    """F_tip = (2/pi) acos(exp(-f)),  f = (N_b / 2) (R - r) / (r |sin phi|)."""
    s = np.maximum(np.abs(np.sin(phi)), _SIN_MIN)
    f = 0.5 * blades * (radius - r) / (r * s)
    return (2.0 / np.pi) * np.arccos(np.exp(-np.maximum(f, 0.0)))


def prandtl_hub(r, hub_radius: float, blades: int, phi):
    """F_hub = (2/pi) acos(exp(-f)),  f = (N_b / 2) (r - R_hub) / (R_hub |sin phi|)."""
    s = np.maximum(np.abs(np.sin(phi)), _SIN_MIN)
    f = 0.5 * blades * (r - hub_radius) / (max(hub_radius, 1e-9) * s)
    return (2.0 / np.pi) * np.arccos(np.exp(-np.maximum(f, 0.0)))


def tip_gap_blend(F, gap: float, gap_full: float):
    """Ducted rotor: the duct wall unloads the tip vortex when the gap is small.

    F_gap = 1 - (1 - F) min(1, gap / gap_full), gap = tip clearance / R (engineering model:
    gap 0 -> no tip loss, gap >= gap_full -> open-rotor Prandtl)."""
    return 1.0 - (1.0 - F) * min(1.0, max(gap, 0.0) / gap_full)


def loss_factor(r, phi, radius: float, hub_radius: float, blades: int, *, tip: bool,
                hub: bool = False, gap: float | None = None, gap_full: float = 0.10):
    """Combined loss factor F = F_tip F_hub (optionally tip-gap blended); 1 when switched off."""
    F = np.ones(np.broadcast_shapes(np.shape(r), np.shape(phi)))
    if tip:
        Ft = prandtl_tip(r, radius, blades, phi)
        F = F * (Ft if gap is None else tip_gap_blend(Ft, gap, gap_full))
    if hub and hub_radius > 0:
        F = F * prandtl_hub(r, hub_radius, blades, phi)
    return F
