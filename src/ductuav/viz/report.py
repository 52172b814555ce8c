"""Report figures (matplotlib, Agg) and a markdown summary: functions that take data and write
files. Units are named in every axis label; inputs are SI (angles in rad), figures show deg.

Disk plots (:func:`plot_disk_fields`) are top views (looking down +z_h) rotated so that the
**front of the fan (+x_h) points left** and the right side (+y_h) up, as in the thesis's
Figs. 5-8/5-9; the azimuth tick labels are the BET azimuth psi (0 at the rear, i.e. on the
right, increasing in the sense of rotation: clockwise on the page for a clockwise fan).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..io import pyplot
from ..record import RPM_PER_RAD_S, display_name
from ..rotor.disk import DiskGrid


def _save(fig, path, dpi=110) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


# ---------------------------------------------------------------------- disk fields
def plot_disk_fields(path, grid: DiskGrid, inflow_speed, blade_alpha, titles: Sequence[str],
                     *, spins: Sequence[int] | None = None, inflow_range=None,
                     alpha_range_deg=None) -> Path:
    """Polar maps of the inflow speed [m/s] (top row) and blade angle of attack [deg, from
    ``blade_alpha`` in rad] (bottom row) on the BET disk, one column per fan.

    inflow_speed, blade_alpha: (nfan, nr, npsi) on ``grid``; titles: one per fan; spins: +1
    (cw seen from above) / -1 per fan (default +1). Orientation: see the module docstring
    (front to the left). One colour range per row, shared by the fans.
    """
    plt = pyplot()
    U = np.asarray(inflow_speed, float)
    A = np.degrees(np.asarray(blade_alpha, float))
    nfan = U.shape[0]
    if U.shape != (nfan, *grid.shape) or A.shape != U.shape:
        raise ConfigError(f"plot_disk_fields: fields {U.shape}, {A.shape} must be "
                          f"(nfan, {grid.nr}, {grid.npsi})")
    if len(titles) != nfan:
        raise ConfigError(f"plot_disk_fields: {len(titles)} titles for {nfan} fans")
    spins = [1] * nfan if spins is None else list(spins)
    psi_e = np.arange(grid.npsi + 1) * grid.dpsi
    fig, axes = plt.subplots(2, nfan, figsize=(4.8 * nfan + 1.6, 9.6),
                             subplot_kw={"projection": "polar"}, squeeze=False)
    fig.subplots_adjust(left=0.05, right=0.86, top=0.88, bottom=0.06, wspace=0.35,
                        hspace=0.42)
    rows = [(U, "inflow speed [m/s]", "viridis", inflow_range),
            (A, "blade angle of attack [deg]", "coolwarm", alpha_range_deg)]
    for row, (F, label, cmap, rng) in enumerate(rows):
        fin = F[np.isfinite(F)]
        lo, hi = rng if rng is not None else ((fin.min(), fin.max()) if fin.size else (0, 1))
        for i in range(nfan):
            ax = axes[row, i]
            ax.set_theta_zero_location("E")       # psi = 0 (rear) on the right
            ax.set_theta_direction(-spins[i])     # psi in the sense of rotation, seen from above
            m = ax.pcolormesh(psi_e, grid.r_edges, F[i], cmap=cmap, vmin=lo, vmax=hi,
                              shading="flat")
            ax.set_ylim(0.0, grid.r_edges[-1])
            R = grid.r_edges[-1]
            ax.set_yticks([0.5 * R, R], [f"{0.5 * R * 1e3:.0f} mm", f"{R * 1e3:.0f} mm"],
                          fontsize=7)
            ax.set_rlabel_position(22.5 * spins[i])  # between the psi = 0 and 45 deg ticks
            ax.set_xticks(np.radians(np.arange(0, 360, 45)),
                          ["0\n(rear)" if d == 0 else f"{d}" for d in range(0, 360, 45)],
                          fontsize=8)
            sense = "cw" if spins[i] > 0 else "ccw"
            ax.set_title(f"{titles[i]} ({sense}): {label.split(' [')[0]}", fontsize=10,
                         pad=22)
            ax.text(0.0, -0.06, "\u2190 front (+x)", transform=ax.transAxes, fontsize=8,
                    ha="left", va="top")
        fig.colorbar(m, ax=list(axes[row]), shrink=0.85, pad=0.06, label=label)
    fig.suptitle("Rotor disk seen from above: front (+x) left, right side (+y) up;\n"
                 "ticks: azimuth psi [deg] from the rear in the sense of rotation",
                 fontsize=11)
    return _save(fig, path)


# ---------------------------------------------------------------------- flow slices
def plot_flow_slices(path, slices: Mapping, *, planes: Sequence[str] = ("xz",),
                     quiver_every: int = 4) -> Path:
    """Velocity magnitude |U| [m/s] (left) and pressure p [Pa] (right) on the planes of
    :meth:`ductuav.flow.solver.FlowSolver.mid_plane_slices` (its dict as is: 1-D cell-centre
    coordinates ``x, y, z`` [m], ``y_xz``, ``z_xy`` and per plane ``u, v, w, p``).

    ``"xz"`` (y = y_xz, the thesis's Figs. 5-5..5-7) is drawn with x forward to the right and
    z down pointing down; ``"xy"`` (z = z_xy) with x right, y (right side) down. In-plane
    velocity arrows every ``quiver_every``-th cell.
    """
    plt = pyplot()
    planes = list(planes)
    for pl in planes:
        if pl not in ("xz", "xy") or pl not in slices:
            raise ConfigError(f"plot_flow_slices: plane {pl!r} not in the slices "
                              f"(have {[k for k in ('xz', 'xy') if k in slices]})")
    fig, axes = plt.subplots(len(planes), 2, figsize=(12.5, 4.8 * len(planes)), squeeze=False)
    for row, pl in enumerate(planes):
        d = slices[pl]
        h_name, v_name = ("x", "z") if pl == "xz" else ("x", "y")
        h, v = np.asarray(slices[h_name]), np.asarray(slices[v_name])
        a_h, a_v = ("u", "w") if pl == "xz" else ("u", "v")
        speed = np.sqrt(np.asarray(d["u"]) ** 2 + np.asarray(d["v"]) ** 2
                        + np.asarray(d["w"]) ** 2)
        where = (f"y = {slices['y_xz']:.3f} m" if pl == "xz" else
                 f"z = {slices['z_xy']:.3f} m")
        for col, (F, label, cmap) in enumerate(((speed, "|U| [m/s]", "viridis"),
                                                (np.asarray(d["p"]), "p [Pa]", "RdBu_r"))):
            ax = axes[row, col]
            if col == 1:
                lim = float(np.nanmax(np.abs(F))) or 1.0
                m = ax.pcolormesh(h, v, F.T, cmap=cmap, vmin=-lim, vmax=lim, shading="nearest")
            else:
                m = ax.pcolormesh(h, v, F.T, cmap=cmap, shading="nearest")
                k = max(1, int(quiver_every))
                ax.quiver(h[::k], v[::k], np.asarray(d[a_h])[::k, ::k].T,
                          np.asarray(d[a_v])[::k, ::k].T, color="w", alpha=0.7,
                          angles="xy", pivot="mid")
            ax.invert_yaxis()  # z down (xz) / y right (xy) drawn downwards
            ax.set_aspect("equal")
            ax.set_xlabel(f"{h_name} (body, forward) [m]")
            ax.set_ylabel(f"{v_name} (body, {'down' if v_name == 'z' else 'right'}) [m]")
            ax.set_title(f"{label.split(' [')[0]} on the {pl} plane, {where}", fontsize=10)
            fig.colorbar(m, ax=ax, label=label, shrink=0.9)
    fig.tight_layout()
    return _save(fig, path)


# ---------------------------------------------------------------------- time histories
def plot_time_histories(path, record, *, title: str = "") -> Path:
    """Eight panels over time [s]: position (north, east, height), attitude [deg], body
    velocity [m/s], body rates [deg/s], fan speed [RPM], rotor and body forces [N],
    effectors (units in the names), power [W]."""
    plt = pyplot()
    t = record.t
    fig, ax = plt.subplots(4, 2, figsize=(12, 11), sharex=True)
    ax = ax.ravel()

    def panel(a, ylabel, lines):
        for y, lab, *style in lines:
            a.plot(t, y, label=lab, **(style[0] if style else {}))
        a.set_ylabel(ylabel)
        a.grid(alpha=0.3)
        if lines:
            a.legend(fontsize=8, loc="best")

    p = record.pos_n
    panel(ax[0], "position [m]", [(p[:, 0], "north"), (p[:, 1], "east"),
                                  (record.altitude, "height (-down)")])
    e = np.degrees(record.euler())
    panel(ax[1], "attitude [deg]", [(e[:, 0], "roll"), (e[:, 1], "pitch"), (e[:, 2], "yaw")])
    v = record.vel_b
    panel(ax[2], "body velocity [m/s]", [(v[:, 0], "u"), (v[:, 1], "v"), (v[:, 2], "w"),
                                         (record.airspeed, "airspeed", {"ls": "--"})])
    w = np.degrees(record.rates_b)
    panel(ax[3], "body rates [deg/s]", [(w[:, 0], "p"), (w[:, 1], "q"), (w[:, 2], "r")])
    panel(ax[4], "fan speed [RPM]", [(record.omega[:, i] * RPM_PER_RAD_S, n)
                                     for i, n in enumerate(record.fan_names)])
    F = record.fan_force_b
    panel(ax[5], "force [N]", [*[(-F[:, i, 2], f"-Fz {n} (rotor)")
                                 for i, n in enumerate(record.fan_names)],
                               *[(F[:, i, 0], f"Fx {n} (rotor)", {"ls": "--"})
                                 for i, n in enumerate(record.fan_names)],
                               (record.body_force_b[:, 0], "Fx body aero", {"ls": ":"}),
                               (-record.body_force_b[:, 2], "-Fz body aero", {"ls": ":"})])
    eff = [] if record.effectors is None else [
        display_name(n, record.effectors[:, j])[::-1] for j, n in enumerate(record.effector_names)]
    panel(ax[6], "effectors (units in legend)", eff)
    if not eff:
        ax[6].text(0.5, 0.5, "no effectors in record", ha="center", transform=ax[6].transAxes)
    panel(ax[7], "power [W]", [(record.power_W, "total shaft power")])
    for a in ax[-2:]:
        a.set_xlabel("time [s]")
    fig.suptitle(title or (f"flight record {record.source}" if record.source else
                           "flight record"), fontsize=11)
    fig.tight_layout()
    return _save(fig, path, dpi=100)


# ---------------------------------------------------------------------- table vs references
def plot_hover_lift(path, rpm, lift, measured: Mapping[float, float],
                    thesis: Mapping[float, float]) -> Path:
    """Hover lift [N] vs fan speed [RPM] (the aero table's curve) with the measured and the
    thesis's coupled values ({RPM: N})."""
    plt = pyplot()
    f, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(rpm, lift, label="ductuav (aero table)")
    ax.plot(list(measured), list(measured.values()), "ks", label="experiment (thesis Fig. 3-4)")
    ax.plot(list(thesis), list(thesis.values()), "r^", label="thesis coupled BET-CFD")
    ax.set_xlabel("fan speed [RPM]")
    ax.set_ylabel("hover lift, both fans [N]")
    ax.set_title("Hover lift, both fans at equal RPM, AoA 0", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend()
    f.tight_layout()
    return _save(f, path)


def plot_lift_drag_vs_speed(path, speed, curves: Mapping[float, tuple], hover_measured: float
                            ) -> Path:
    """Total lift and net drag [N] vs tunnel speed [m/s] at AoA 0, one curve per fan speed
    ({RPM: (lift, drag)}), with the measured hover lift at 6000 RPM."""
    plt = pyplot()
    f, ax = plt.subplots(1, 2, figsize=(10, 4))
    for (rpm_i, (L, D)), c in zip(curves.items(), ("C0", "C1", "C2", "C3"), strict=False):
        ax[0].plot(speed, L, c, label=f"{rpm_i} RPM")
        ax[1].plot(speed, D, c, label=f"{rpm_i} RPM")
    ax[0].plot([0], [hover_measured], "ks", label="experiment, hover 6000 RPM")
    for a, yl in zip(ax, ("total lift [N]", "net drag [N]"), strict=True):
        a.set_xlabel("tunnel speed [m/s] (AoA 0)")
        a.set_ylabel(yl)
        a.grid(alpha=0.3)
        a.legend()
    f.suptitle("Lift and drag vs tunnel speed, AoA 0 (thesis Fig. 3-11 conditions; its curves "
               "are not in the surviving text)", fontsize=9)
    f.tight_layout()
    return _save(f, path)


# ---------------------------------------------------------------------- validation bars
_SOURCES = (("ours", "ductuav", "tab:blue"), ("thesis", "thesis (Halwick 2012)", "tab:orange"),
            ("experiment", "experiment", "tab:green"))


def plot_validation_bars(path, rows: Sequence[Mapping], *, title: str = "") -> Path:
    """One small bar chart per quantity: ours vs thesis vs experiment.

    rows: mappings with ``label`` (str), ``ours`` (float, required), ``thesis`` and
    ``experiment`` (float or None: not available), optional ``unit`` (str). Bars carry their
    values; the title of each panel names the deviation of ours from the experiment (or from
    the thesis when there is no experiment)."""
    plt = pyplot()
    rows = list(rows)
    if not rows:
        raise ConfigError("plot_validation_bars: no rows")
    for i, r in enumerate(rows):
        if "label" not in r or r.get("ours") is None:
            raise ConfigError(f"plot_validation_bars: row {i} needs 'label' and 'ours' ({r})")
    ncol = min(3, len(rows))
    nrow = int(np.ceil(len(rows) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.4 * ncol, 3.6 * nrow + 0.6), squeeze=False)
    for a in axes.ravel()[len(rows):]:
        a.set_visible(False)
    for a, r in zip(axes.ravel(), rows, strict=False):
        vals = [r.get(k) for k, _, _ in _SOURCES]
        xs = np.arange(len(_SOURCES))
        for x, v, (_, lab, c) in zip(xs, vals, _SOURCES, strict=True):
            if v is None or not np.isfinite(v):
                a.text(x, 0, "n/a", ha="center", va="bottom", fontsize=9, color="0.3")
                continue
            a.bar(x, v, color=c, label=lab, width=0.7)
            a.text(x, v, f"{v:.4g}", ha="center", va="bottom" if v >= 0 else "top",
                   fontsize=8)
        a.set_xticks(xs, [s[1].split(" (")[0] for s in _SOURCES], fontsize=8)
        a.set_xlim(-0.6, len(_SOURCES) - 0.4)
        a.set_ylabel(f"{r['label']} [{r['unit']}]" if r.get("unit") else r["label"],
                     fontsize=8)
        ref = r.get("experiment") if r.get("experiment") is not None else r.get("thesis")
        dev = (f"\nours {100 * (r['ours'] - ref) / ref:+.1f} % vs "
               f"{'experiment' if r.get('experiment') is not None else 'thesis'}"
               if ref not in (None, 0) else "")
        a.set_title(f"{r['label']}{dev}", fontsize=9)
        a.grid(axis="y", alpha=0.3)
        a.margins(y=0.15)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for _, _, c in _SOURCES]
    fig.legend(handles, [s[1] for s in _SOURCES], loc="lower center", ncol=3, fontsize=9,
               bbox_to_anchor=(0.5, 0.0))
    if title:
        fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    return _save(fig, path)


# ---------------------------------------------------------------------- markdown
def md_cell(v) -> str:
    """A table cell's text: ``|`` escaped, line breaks as spaces (GitHub-flavoured markdown)."""
    return " ".join(str(v).split()).replace("|", "\\|")


def _md_table(rows: Sequence[Mapping]) -> str:
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]

    def fmt(v):
        if v is None:
            return "n/a"
        if isinstance(v, float | np.floating):
            return f"{v:.4g}"
        return md_cell(v)

    lines = ["| " + " | ".join(map(md_cell, keys)) + " |", "|" + "---|" * len(keys)]
    lines += ["| " + " | ".join(fmt(r.get(k)) for k in keys) + " |" for r in rows]
    return "\n".join(lines)


def write_markdown_summary(path, sections: Mapping[str, object] | Sequence[tuple[str, object]],
                           *, title: str = "ductuav summary") -> Path:
    """A markdown file with one ``##`` section per entry, in order. A section's body is
    markdown text (str), a table (a list of mappings: the keys are the columns), or an image
    (a Path: linked relative to the summary's folder when it lies below it)."""
    path = Path(path)
    items = list(sections.items()) if isinstance(sections, Mapping) else list(sections)
    out = [f"# {title}", ""]
    for name, body in items:
        out += [f"## {name}", ""]
        if isinstance(body, Path):
            try:
                rel = body.resolve().relative_to(path.parent.resolve())
            except ValueError:
                rel = body
            out.append(f"![{name}]({rel.as_posix()})")
        elif isinstance(body, str):
            out.append(body)
        elif isinstance(body, Sequence) and all(isinstance(r, Mapping) for r in body):
            out.append(_md_table(body))
        else:
            raise ConfigError(f"write_markdown_summary: section {name!r} must be str, Path "
                              f"or a list of mappings, got {type(body).__name__}")
        out.append("")
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(out))
    return path


__all__ = ["md_cell", "plot_disk_fields", "plot_flow_slices", "plot_hover_lift",
           "plot_lift_drag_vs_speed", "plot_time_histories", "plot_validation_bars",
           "write_markdown_summary"]
