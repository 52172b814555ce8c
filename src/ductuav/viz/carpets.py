"""Carpet plots of an aero table (matplotlib, Agg canvas, no pyplot state).

At a chosen front-fan RPM and RPM ratio k, versus advance ratio mu (airspeed V = mu Omega_f R
on the top axis), one curve per angle of attack (the table's alpha grid), markers at the grid
mu values:

- ``thrust``: rotor thrust of both fans, T = -(F_z,front + F_z,aft) [N] (body z down);
- ``h_force``: rotor H-force, H = -(F_x,front + F_x,aft) [N] (+ aft);
- ``pitch_moment``: all loads about the reference point, M_y [N m] (nose-up +);
- ``power``: shaft power of both fans [W].
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..tables.interp import AeroTable
from ..tables.store import channel_scale

QUANTITIES = {
    "thrust": ("rotor thrust T = -(Fz_front + Fz_aft)", "N"),
    "h_force": ("rotor H-force H = -(Fx_front + Fx_aft)", "N"),
    "pitch_moment": ("pitching moment My about the reference point", "N m"),
    "power": ("shaft power, both fans", "W"),
}


def carpet_values(table: AeroTable, rpm: float, k: float, mu: np.ndarray,
                  alpha: np.ndarray) -> dict[str, np.ndarray]:
    """The plotted quantities on the (alpha, mu) mesh, shape (nalpha, nmu), dimensional."""
    omega = rpm * np.pi / 30.0
    m, a = np.meshgrid(mu, alpha)
    c = table.coefficients(m, a, np.full_like(m, k))
    dim = {n: c[n] * channel_scale(n, table.rho, table.radius, omega) for n in c}
    f = table.fan_names
    return {
        "thrust": -(dim[f"{f[0]}_Fz"] + dim[f"{f[1]}_Fz"]),
        "h_force": -(dim[f"{f[0]}_Fx"] + dim[f"{f[1]}_Fx"]),
        "pitch_moment": _total_my(table, dim),
        "power": dim[f"{f[0]}_power"] + dim[f"{f[1]}_power"],
    }


def _total_my(table: AeroTable, dim: dict) -> np.ndarray:
    my = sum(dim[f"{p}_My"] for p in table.part_names)
    for j, f in enumerate(table.fan_names):
        x, _, z = table.fan_position_b[j]
        my = my + dim[f"{f}_My"] + z * dim[f"{f}_Fx"] - x * dim[f"{f}_Fz"]
    return my


def carpet_plots(table: AeroTable, out_dir: str | Path, *, rpm: float | None = None,
                 k: float = 1.0, n_mu: int = 61) -> list[Path]:
    """Write ``carpet_<quantity>.png`` for thrust, H-force, pitching moment and power.

    rpm: front fan RPM (default: the table's reference RPM); k: RPM ratio (clamped to the
    table with a warning if outside). Returns the PNG paths.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rpm = table.reference_rpm if rpm is None else float(rpm)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mu_fine = np.linspace(table.mu[0], table.mu[-1], n_mu)
    fine = carpet_values(table, rpm, k, mu_fine, table.alpha)
    nodes = carpet_values(table, rpm, k, table.mu, table.alpha)
    vt = rpm * np.pi / 30.0 * table.radius
    paths = []
    for q, (label, unit) in QUANTITIES.items():
        fig = Figure(figsize=(7.0, 4.8), layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        for i, a in enumerate(table.alpha):
            (ln,) = ax.plot(mu_fine, fine[q][i], lw=1.4, label=f"{np.degrees(a):+.0f} deg")
            ax.plot(table.mu, nodes[q][i], "o", ms=3, color=ln.get_color())
        ax.set_xlabel("advance ratio mu = V / (Omega_f R)")
        ax.set_ylabel(f"{q.replace('_', ' ')} [{unit}]")
        ax.set_title(f"{label}\n{rpm:.0f} RPM front, k = {k:g}", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(title="alpha", fontsize=7, ncol=2)
        top = ax.secondary_xaxis("top", functions=(lambda m: m * vt, lambda v: v / vt))
        top.set_xlabel("airspeed V [m/s]")
        p = out / f"carpet_{q}.png"
        fig.savefig(p, dpi=110)
        paths.append(p)
    return paths
