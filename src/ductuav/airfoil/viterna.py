"""Viterna-Corrigan / AirfoilPrep extension of a tabulated polar to +/-180 deg.

References: Viterna, L. A. & Corrigan, R. D. (1982), "Fixed pitch rotor performance of large
horizontal axis wind turbines", NASA CP-2230; NREL AirfoilPrep (Hansen), as used by Halwick
(2012) sec. 2.2.3 to extend the D1A polar.

Positive side, table end alpha_s (last tabulated alpha, 0 < alpha_s < 90 deg), fitted so the
curve passes through (alpha_s, CL_s, CD_s)::

    Cd_max = max(1.11 + 0.018 AR, max(CD_table))            (AR <= 50)
    B1 = Cd_max,  A1 = B1 / 2
    A2 = (CL_s - Cd_max sin a_s cos a_s) sin a_s / cos^2 a_s
    B2 = (CD_s - Cd_max sin^2 a_s) / cos a_s
    CL_v(a) = A1 sin 2a + A2 cos^2 a / sin a,  CD_v(a) = B1 sin^2 a + B2 cos a   a_s < a <= 90

Beyond 90 deg (AirfoilPrep reflection, flat-plate reversal with the 0.7 factor)::

    CL(a) = -0.7 CL_v(180 - a),  CD(a) = CD_v(180 - a)          90 < a <= 180 - a_s
    CL(a) = -0.7 CL_s (180 - a) / a_s                          180 - a_s < a <= 180

and near 180 deg CD is blended (smoothstep weight) to CD_180 = mean of the two sides' B2
(floored at the table's minimum Cd) so that CD is continuous across the +/-180 seam.
The negative side mirrors this about alpha = 0 with CL -> -CL, fitted at the first tabulated
alpha alpha_n (-90 < alpha_n < 0).

Resulting values: CL(+/-90) = 0, CD(+/-90) = Cd_max, CL(+/-180) = 0, continuous at the table
ends. Sign pattern (for CL_s > 0 and CL_n < 0, true of any cambered airfoil):
CL > 0 on (alpha_s, 90), CL < 0 on (90, 180), CL < 0 on (-90, alpha_n), CL > 0 on (-180, -90).
Kinks in slope at the junctions are removed later by the periodic PCHIP the Polar builds.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError

CL_REVERSE_FACTOR = 0.7
AR_MAX = 50.0


def viterna_cd_max(aspect_ratio: float) -> float:
    """Viterna flat-plate maximum drag Cd_max = 1.11 + 0.018 * AR (valid 0 < AR <= 50).

    Viterna & Corrigan (1982); AirfoilPrep. AR is the blade aspect ratio (span / chord).
    """
    ar = float(aspect_ratio)
    if not (0.0 < ar <= AR_MAX):
        raise ConfigError(f"aspect_ratio = {aspect_ratio!r} outside the allowed range (0, 50]")
    return 1.11 + 0.018 * ar


def viterna_coefficients(alpha_s: float, cl_s: float, cd_s: float, cd_max: float):
    """Viterna coefficients (A1, A2, B1, B2) fitted at stall angle ``alpha_s`` [rad].

    A1 = Cd_max/2, A2 = (CL_s - Cd_max sin a_s cos a_s) sin a_s / cos^2 a_s,
    B1 = Cd_max,   B2 = (CD_s - Cd_max sin^2 a_s) / cos a_s.
    """
    s, c = np.sin(alpha_s), np.cos(alpha_s)
    a1 = 0.5 * cd_max
    a2 = (cl_s - cd_max * s * c) * s / (c * c)
    b1 = cd_max
    b2 = (cd_s - cd_max * s * s) / c
    return a1, a2, b1, b2


def _viterna_eval(a, coef):
    """CL_v, CD_v of the Viterna fit at angles ``a`` [rad] (0 < a <= pi/2)."""
    a1, a2, b1, b2 = coef
    s, c = np.sin(a), np.cos(a)
    return a1 * np.sin(2.0 * a) + a2 * c * c / s, b1 * s * s + b2 * c


def _smoothstep(u):
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _one_side(x, x_s, cl_s, cd_s, cd_max, cd_180):
    """Extension on one side in the mirrored coordinate x = |alpha| in (x_s, pi] [rad].

    Returns CL, CD for a positive-side fit through (x_s, cl_s, cd_s).
    """
    coef = viterna_coefficients(x_s, cl_s, cd_s, cd_max)
    half = 0.5 * np.pi
    cl = np.empty_like(x)
    cd = np.empty_like(x)
    # region 1: x_s < x <= 90 deg
    r1 = x <= half
    cl[r1], cd[r1] = _viterna_eval(x[r1], coef)
    # region 2: 90 < x <= 180 - x_s, reflected
    xr = np.pi - x
    r2 = (~r1) & (xr >= x_s)
    cl_v, cd_v = _viterna_eval(xr[r2], coef)
    cl[r2] = -CL_REVERSE_FACTOR * cl_v
    cd[r2] = cd_v
    # region 3: 180 - x_s < x <= 180: linear lift ramp to zero, drag blended to cd_180
    r3 = (~r1) & (~r2)
    u = xr[r3] / x_s
    cl[r3] = -CL_REVERSE_FACTOR * cl_s * u
    _, cd_v = _viterna_eval(np.maximum(xr[r3], 1e-12), coef)
    cd_v0 = coef[3]  # CD_v(0) = B2
    cd[r3] = cd_v + (cd_180 - cd_v0) * (1.0 - _smoothstep(u))
    return cl, cd


def extend_polar(alpha, alpha_tab, cl_tab, cd_tab, cd_max: float, inside):
    """CL, CD of the Viterna/AirfoilPrep-extended polar at ``alpha`` [rad] in [-pi, pi].

    ``alpha_tab`` [rad] is the increasing table (alpha_tab[0] in (-pi/2, 0), alpha_tab[-1] in
    (0, pi/2)); ``inside(alpha)`` -> (cl, cd) interpolates the table within its range.
    ``cd_max`` is the Viterna Cd_max (see :func:`viterna_cd_max`). Equations: module docstring.
    """
    alpha = np.asarray(alpha, dtype=float)
    a_n, a_s = float(alpha_tab[0]), float(alpha_tab[-1])
    cl_n, cd_n = float(cl_tab[0]), float(cd_tab[0])
    cl_s, cd_s = float(cl_tab[-1]), float(cd_tab[-1])
    cd_floor = float(np.min(cd_tab))
    b2_pos = viterna_coefficients(a_s, cl_s, cd_s, cd_max)[3]
    b2_neg = viterna_coefficients(-a_n, -cl_n, cd_n, cd_max)[3]
    cd_180 = max(0.5 * (b2_pos + b2_neg), cd_floor)

    cl = np.empty_like(alpha)
    cd = np.empty_like(alpha)
    mid = (alpha >= a_n) & (alpha <= a_s)
    cl[mid], cd[mid] = inside(alpha[mid])
    pos = alpha > a_s
    cl_p, cd_p = _one_side(alpha[pos], a_s, cl_s, cd_s, cd_max, cd_180)
    cl[pos], cd[pos] = cl_p, cd_p
    neg = alpha < a_n
    cl_m, cd_m = _one_side(-alpha[neg], -a_n, -cl_n, cd_n, cd_max, cd_180)
    cl[neg], cd[neg] = -cl_m, cd_m
    out = ~mid
    cd[out] = np.maximum(cd[out], cd_floor)
    return cl, cd
