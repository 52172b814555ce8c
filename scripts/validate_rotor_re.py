"""The rotor model with each bundled polar, one-Re and Re-dependent, against measurements.

    python scripts/validate_rotor_re.py [--out docs/validation_rotor_re.md]

1. D1A rotor (three blades, R = 0.119 m) in hover by BEMT without tip loss (as the coupled
   model runs it), 4000-10,000 RPM: thrust and its power-law exponent, against the exponent
   of the measured hover lift, 1.86 (13.75 N at 6000, 35.6 N at 10,000 RPM, Halwick 2012
   Fig. 3-4; lift = rotor thrust + duct lift, so the rotor alone is a comparison of trends).
2. Table 5-1 (thesis sec. 5.1): BET on the BEMT inflow at 6000 RPM, without and with tip
   loss (thesis 5.46 and 5.04 N; rotor thrust estimated from the measurement 4.47-5.5 N).
3. Open Master Airscrew 10x7 (two blades, R0 = 0.127 m, UIUC geometry,
   ``ductuav/data/ma10x7_rotor.toml``; tip loss and swirl on): CT, CP and efficiency vs J
   = 0 .. 0.8 at 4000 and 6000 RPM, CSV and plot to lay over the UIUC measurements (held
   outside the project).

The polars come from section shape and Re only (NeuralFoil, or the thesis's stated features
with NeuralFoil's Re dependence); no number here was fitted to a force measurement. Writes the
Markdown summary, ``<stem>/hover.csv``, ``<stem>/open_10x7.csv`` and ``<stem>/open_10x7.png``.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import sys
from importlib import resources
from pathlib import Path

import numpy as np

from ductuav.airfoil import load_polar
from ductuav.errors import ConvergenceError
from ductuav.report import table_5_1
from ductuav.rotor.bemt import solve_bemt
from ductuav.rotor.disk import disk_grid
from ductuav.rotor.propeller import propeller_point
from ductuav.vehicle import load_rotor_file, load_vehicle

POLARS = ("d1a_blended", "d1a_blended_multi_re", "goe527_re70k", "goe527_multi_re")
HOVER_RPM = np.arange(4000.0, 10001.0, 1000.0)
EXP_HOVER = {6000.0: 13.75, 10000.0: 35.6}  # measured hover lift, both fans [N]
EXP_EXPONENT = float(np.log(35.6 / 13.75) / np.log(10000 / 6000))
OPEN_RPM = (4000.0, 6000.0)
OPEN_J = np.round(np.arange(0.0, 0.801, 0.05), 3)


def with_polar(rotor, ref):
    """``rotor`` with the polar ``ref`` (bundled name or CSV path)."""
    return dataclasses.replace(rotor, polar=load_polar(ref, rotor.aspect_ratio))


def label(ref) -> str:
    return Path(ref).stem


def hover_rows(rotor, name) -> list[dict]:
    """BEMT hover thrust per fan (no tip loss, no swirl) over HOVER_RPM."""
    rot = with_polar(rotor, name)
    g = disk_grid(rot.hub_radius, rot.radius)
    rows = []
    for rpm in HOVER_RPM:
        res = solve_bemt(rot, g, rpm * np.pi / 30, tip_loss=False)
        k = int(np.argmin(np.abs(g.r - 0.75 * rot.radius)))
        rows.append({"polar": label(name), "rpm": rpm, "thrust_N": res.thrust, "power_W": res.power,
                     "Re_075R": float(res.Re[k]), "alpha_075R_deg": np.degrees(res.alpha[k])})
    return rows


def exponent(rows, lo=6000.0, hi=10000.0) -> float:
    t = {r["rpm"]: r["thrust_N"] for r in rows}
    return float(np.log(t[hi] / t[lo]) / np.log(hi / lo))


def open_rows(rotor, name) -> list[dict]:
    """CT, CP, eta of the open 10x7 vs J; a point without a BEMT bracket is written as failed."""
    rot = with_polar(rotor, name)
    rows = []
    for rpm in OPEN_RPM:
        for J in OPEN_J:
            V = float(J) * rpm / 60.0 * 2.0 * rot.radius
            try:
                p = propeller_point(rot, rpm, V)
                rows.append({"polar": label(name), "rpm": rpm, "J": J, "CT": p.CT, "CP": p.CP,
                             "eta": p.eta, "converged": p.converged})
            except ConvergenceError:
                rows.append({"polar": label(name), "rpm": rpm, "J": J, "CT": np.nan, "CP": np.nan,
                             "eta": np.nan, "converged": False})
    return rows


def write_csv(path: Path, rows: list[dict]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def plot_open(path: Path, rows: list[dict], polars) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, name in enumerate(map(label, polars)):
        for rpm, ls in zip(OPEN_RPM, ("--", "-"), strict=True):
            sel = [r for r in rows if r["polar"] == name and r["rpm"] == rpm]
            J = [r["J"] for r in sel]
            for ax, key in zip(axes, ("CT", "CP"), strict=True):
                ax.plot(J, [r[key] for r in sel], ls, color=f"C{k}",
                        label=f"{name} {rpm:.0f} RPM")
    for ax, key in zip(axes, ("CT", "CP"), strict=True):
        ax.set_xlabel("J = V / (n D)")
        ax.set_ylabel(key)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("Open MA 10x7 (2 blades, UIUC geometry), BEMT with tip loss and swirl")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def summary(hover, t51, open_, polars) -> str:
    lines = ["# Rotor model with one-Re and Re-dependent polars", "",
             "Made by `python scripts/validate_rotor_re.py` (see its docstring).", "",
             "## D1A rotor in hover (BEMT, no tip loss): thrust per fan [N]", "",
             "| polar | " + " | ".join(f"{r:.0f}" for r in HOVER_RPM)
             + " | exponent 6000-10000 | Re at 0.75 R, 6000 / 10000 RPM |",
             "|---|" + "---|" * (len(HOVER_RPM) + 2)]
    for name in map(label, polars):
        rows = [r for r in hover if r["polar"] == name]
        re = {r["rpm"]: r["Re_075R"] for r in rows}
        lines.append(f"| {name} | " + " | ".join(f"{r['thrust_N']:.2f}" for r in rows)
                     + f" | {exponent(rows):.2f} | {re[6000.0]:.0f} / {re[10000.0]:.0f} |")
    lines += ["", f"Measured hover lift (both fans, rotor + duct): 13.75 N at 6000, 35.6 N at "
              f"10,000 RPM, exponent {EXP_EXPONENT:.2f}.", "",
              "## Table 5-1 (BET on the BEMT inflow, 6000 RPM, per fan) [N]", "",
              "| polar | no tip loss (thesis 5.46) | tip loss (thesis 5.04) |", "|---|---|---|"]
    lines += [f"| {name} | {a:.2f} | {b:.2f} |" for name, (a, b) in t51.items()]
    lines += ["", "Rotor thrust estimated from the measured lift: 4.47-5.5 N, mean 4.99 N.", "",
              "## Open MA 10x7, CT at J = 0 / 0.4 / 0.8 (4000 and 6000 RPM)", "",
              "| polar | 4000 RPM | 6000 RPM |", "|---|---|---|"]
    for name in map(label, polars):
        cells = []
        for rpm in OPEN_RPM:
            ct = {r["J"]: r["CT"] for r in open_ if r["polar"] == name and r["rpm"] == rpm}
            cells.append(" / ".join(f"{ct[j]:.4f}" for j in (0.0, 0.4, 0.8)))
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("docs/validation_rotor_re.md"))
    ap.add_argument("--polar", action="append", help="polar name or CSV path, repeatable "
                    f"(default: {', '.join(POLARS)})")
    args = ap.parse_args(argv)
    polars = args.polar or POLARS
    vehicle = load_vehicle()
    with resources.as_file(resources.files("ductuav") / "data" / "ma10x7_rotor.toml") as p:
        open_rotor = load_rotor_file(p)
    hover = [r for n in polars for r in hover_rows(vehicle.rotor, n)]
    t51 = {}
    for n in polars:
        v = dataclasses.replace(vehicle, rotor=with_polar(vehicle.rotor, n))
        t51[label(n)] = tuple(row["ours"] for row in table_5_1(v))
    open_ = [r for n in polars for r in open_rows(open_rotor, n)]
    stem = args.out.with_suffix("")
    write_csv(stem / "hover.csv", hover)
    write_csv(stem / "open_10x7.csv", open_)
    plot_open(stem / "open_10x7.png", open_, polars)
    text = summary(hover, t51, open_, polars)
    args.out.write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
