"""Make the bundled default polar ``d1a_blended.csv`` (PSU D1A blade section, Re = 70,000).

Parametric reconstruction of the XFOIL polar of Halwick (2012) sec. 2.2.3 (50/50 blend of
GOE 527 and the D1A tip section) from its stated features ONLY: CL_max ~ 0.80 at stall ~ 11 deg,
CL(0) ~ 0.11, drag bucket about -2 .. +5 deg, Cd_min ~ 0.054 (printed "0.54"). The negative stall
(CL_min ~ -0.5 near -9 deg) and the post-stall levels are assumptions, not thesis data.

Model (alpha in degrees, all smooth functions)::

    sigma_p = 1 / (1 + exp(-(alpha - alpha_p) / w_p))          positive-stall weight
    sigma_n = 1 / (1 + exp( (alpha - alpha_n) / w_n))          negative-stall weight
    CL_att = c_0 + a alpha - (a - a_n) softplus(-3 - alpha)    slope a, a_n below -3 deg
    CL = (1 - sigma_p - sigma_n) CL_att + sigma_p CL_sep+ + sigma_n CL_sep-
    CL_sep+ = 0.60 + 0.0024 (alpha - 20),   CL_sep- = -0.42 - 0.002 (alpha + 20)
    CD_att = Cd_min + k (softplus(alpha - 5) + softplus(-2 - alpha))^2
    CD = (1 - sigma_p - sigma_n) CD_att + (sigma_p + sigma_n) (0.06 + 1.3 sin^2 alpha)

softplus(x) = w ln(1 + exp(x / w)). The five parameters c_0, a, alpha_p, alpha_n, a_n are
solved (w_p = w_n = 1.2 deg fixed) so that CL(0) = 0.11, CL'(11) = 0, CL(11) = 0.80,
CL'(-9) = 0, CL(-9) = -0.50. Usage: ``python scripts/make_d1a_polar.py [--out FILE]``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import fsolve

from ductuav.airfoil.csvpolar import format_polar_csv
from ductuav.io import write_text_atomic

DEFAULT_OUT = Path(__file__).resolve().parents[1] / "src/ductuav/data/polars/d1a_blended.csv"

REYNOLDS = 70_000.0
CL0 = 0.11
CL_MAX, ALPHA_STALL_DEG = 0.80, 11.0
CL_MIN, ALPHA_NEG_STALL_DEG = -0.50, -9.0
CD_MIN = 0.054
BUCKET_DEG = (-2.0, 5.0)
K_BUCKET = 0.0010  # [1/deg^2] drag rise outside the bucket
W_POS_DEG = 1.2
W_NEG_DEG = 1.2
KNEE_NEG_DEG = -3.0  # lift-curve slope changes from a to a_n around here
KNEE_W_DEG = 1.5
SOFTPLUS_W_DEG = 0.5


def _sig(x):
    return 1.0 / (1.0 + np.exp(-x))


def _softplus(x, w=SOFTPLUS_W_DEG):
    return w * np.logaddexp(0.0, x / w)


def polar_model(alpha_deg, params):
    """CL, CD of the reconstruction at ``alpha_deg`` for params (c_0, a, alpha_p, alpha_n, a_n)."""
    c_0, a, alpha_p, alpha_n, a_n = params
    al = np.asarray(alpha_deg, dtype=float)
    sp = _sig((al - alpha_p) / W_POS_DEG)
    sn = _sig(-(al - alpha_n) / W_NEG_DEG)
    att = 1.0 - sp - sn
    cl_att = c_0 + a * al - (a - a_n) * _softplus(KNEE_NEG_DEG - al, KNEE_W_DEG)
    cl_sep_p = 0.60 + 0.0024 * (al - 20.0)
    cl_sep_n = -0.42 - 0.002 * (al + 20.0)
    cl = att * cl_att + sp * cl_sep_p + sn * cl_sep_n
    lo, hi = BUCKET_DEG
    cd_att = CD_MIN + K_BUCKET * (_softplus(al - hi) + _softplus(lo - al)) ** 2
    cd_sep = 0.06 + 1.3 * np.sin(np.deg2rad(al)) ** 2
    cd = att * cd_att + (sp + sn) * cd_sep
    return cl, cd


def solve_params():
    """Solve (c_0, a, alpha_p, alpha_n, a_n) for the stated CL_max / CL_min features."""
    h = 1e-4

    def residual(p):
        def cl(x):
            return polar_model(x, p)[0]

        return [
            cl(0.0) - CL0,
            (cl(ALPHA_STALL_DEG + h) - cl(ALPHA_STALL_DEG - h)) / (2 * h),
            cl(ALPHA_STALL_DEG) - CL_MAX,
            (cl(ALPHA_NEG_STALL_DEG + h) - cl(ALPHA_NEG_STALL_DEG - h)) / (2 * h),
            cl(ALPHA_NEG_STALL_DEG) - CL_MIN,
        ]

    p, info, ier, msg = fsolve(residual, [CL0, 0.07, 12.1, -8.5, 0.06], full_output=True)
    if ier != 1 or np.max(np.abs(residual(p))) > 1e-9:
        raise RuntimeError(f"make_d1a_polar: parameter solve failed: {msg}")
    return p


def make_csv() -> str:
    """CSV text of the reconstruction, -20..+20 deg in 0.5 deg steps."""
    params = solve_params()
    alpha = np.arange(-20.0, 20.0 + 0.25, 0.5)
    cl, cd = polar_model(alpha, params)
    c_0, a, alpha_p, alpha_n, a_n = params
    meta = {
        "reynolds": f"{REYNOLDS:.0f}",
        "source": (
            "reconstruction from Halwick 2012 sec. 2.2.3 stated features: CL_max 0.80 at "
            "11 deg, CL(0) 0.11, drag bucket -2..+5 deg, Cd_min 0.054 (printed 0.54); "
            "negative stall CL_min -0.50 at -9 deg and post-stall levels assumed"
        ),
        "airfoil": "D1A blade section, 50/50 blend of GOE 527 and D1A tip section",
        "generator": "scripts/make_d1a_polar.py (smooth parametric model)",
        "model_params": (
            f"c_0={c_0:.6f} a={a:.6f}/deg alpha_p={alpha_p:.4f} deg w_p={W_POS_DEG} deg "
            f"alpha_n={alpha_n:.4f} deg w_n={W_NEG_DEG} deg a_n={a_n:.6f}/deg "
            f"k_bucket={K_BUCKET}/deg^2"
        ),
    }
    return format_polar_csv(alpha, cl, cd, meta)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output CSV file")
    args = parser.parse_args(argv)
    path = write_text_atomic(args.out, make_csv())
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
