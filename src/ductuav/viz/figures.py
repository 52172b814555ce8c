"""Figures of flights and trim sweeps (matplotlib, Agg): functions that take records (SI) and
write PNGs; degrees and RPM are made here, at the plot, through
:func:`ductuav.record.record_columns`. Every title names the conditions."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import pyplot
from ..record import FlightRecord, record_columns


def _finish(fig, bottom_axes, title: str, path: Path) -> Path:
    """Time axis labels on the bottom row, the title, and the PNG (90 dpi)."""
    for a in bottom_axes:
        a.set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    pyplot().close(fig)
    return path


def plot_simulation(record: FlightRecord, out_dir, title: str = "") -> list[Path]:
    """states.png and trajectory.png of a flight (display units in the axes)."""
    plt = pyplot()
    c = record_columns(record)
    t = c["time_s"]
    fig, ax = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    groups = [("attitude [deg]", ("roll_deg", "pitch_deg", "yaw_deg")),
              ("body rates [deg/s]", ("p_dps", "q_dps", "r_dps")),
              ("body velocity [m/s]", ("u_m_s", "v_m_s", "w_m_s")),
              ("fan speed [RPM]", ("rpm_front", "rpm_aft", "rpm_cmd_front", "rpm_cmd_aft")),
              ("effectors [deg]", ("vane_common_deg", "vane_diff_deg", "tilt_deg")),
              ("power [W]", ("power_front_W", "power_aft_W", "power_W"))]
    for a, (lab, keys) in zip(ax.ravel(), groups, strict=True):
        for k in keys:
            a.plot(t, c[k], label=k, ls="--" if "cmd" in k else "-")
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    p1 = _finish(fig, ax[-1], title, Path(out_dir) / "states.png")
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    ax[0].plot(c["east_m"], c["north_m"])
    ax[0].set_xlabel("east [m]")
    ax[0].set_ylabel("north [m]")
    ax[0].axis("equal")
    ax[0].grid(alpha=0.3)
    ax[1].plot(t, -c["down_m"], label="height [m]")
    ax[1].plot(t, c["airspeed_m_s"], label="airspeed [m/s]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend()
    ax[1].grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    p2 = Path(out_dir) / "trajectory.png"
    fig.savefig(p2, dpi=90)
    plt.close(fig)
    return [p1, p2]


def plot_sweep(cols: dict[str, np.ndarray], path: Path, title: str) -> Path:
    """trim_sweep.png: attitude, fan speeds, effectors and power vs airspeed (display units:
    the columns of :func:`ductuav.results.sweep_columns`)."""
    plt = pyplot()
    v = cols["speed_m_s"]
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    ax[0, 0].plot(v, cols["theta_deg"], "o-", label="theta")
    ax[0, 0].plot(v, cols["phi_deg"], "s-", label="phi")
    ax[0, 0].set_ylabel("attitude [deg]")
    ax[0, 1].plot(v, cols["rpm_front"], "o-", label="front")
    ax[0, 1].plot(v, cols["rpm_aft"], "s-", label="aft")
    ax[0, 1].set_ylabel("fan speed [RPM]")
    ax[1, 0].plot(v, cols["vane_common_deg"], "o-", label="vane common")
    ax[1, 0].plot(v, cols["vane_diff_deg"], "s-", label="vane diff")
    ax[1, 0].plot(v, cols["tilt_deg"], "^-", label="tilt")
    ax[1, 0].set_ylabel("effectors [deg]")
    ax[1, 1].plot(v, cols["power_W"], "o-", label="total")
    ax[1, 1].set_ylabel("shaft power [W]")
    for a in ax.ravel():
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    for a in ax[1]:
        a.set_xlabel("airspeed [m/s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_envelope(cols: dict[str, np.ndarray], edges: dict[str, np.ndarray],
                  limit_names, path: Path, title: str) -> Path:
    """envelope.png: trimmed (dot, coloured by the largest limit fraction) and untrimmed
    (cross) points over airspeed x flight-path angle, the speed edge of each angle marked and
    labelled with its limiting constraint (the columns of
    :func:`ductuav.dynamics.envelope.envelope_columns` and ``edge_columns``)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 6))
    ok = cols["trimmed"] > 0.5
    usage = np.max(np.nan_to_num(np.column_stack([cols[k] for k in cols
                                                  if k.startswith("usage_")])), axis=1)
    sc = ax.scatter(cols["speed_m_s"][ok], cols["climb_deg"][ok], c=usage[ok], s=14,
                    cmap="viridis", vmin=0.0, vmax=1.0)
    ax.scatter(cols["speed_m_s"][~ok], cols["climb_deg"][~ok], marker="x", s=10, c="0.7",
               label="no trim")
    fig.colorbar(sc, ax=ax, label="largest fraction of a limit used")
    ax.plot(edges["edge_speed_m_s"], edges["climb_deg"], "k-", lw=1.5, label="speed edge")
    for v, g, code, fail in zip(edges["edge_speed_m_s"], edges["climb_deg"],
                                edges["limit_code"], edges["first_failed_m_s"], strict=True):
        if np.isfinite(v) and np.isfinite(fail) and code >= 0:
            ax.annotate(limit_names[int(code)], (v, g), xytext=(4, 2),
                        textcoords="offset points", fontsize=8)
    ax.set_xlabel("airspeed [m/s]")
    ax.set_ylabel("flight-path angle [deg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower left")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path



def plot_monte_carlo(rows: list[dict], path: Path, title: str) -> Path:
    """Histograms of the Monte Carlo outcome metrics (departed runs in red, the 5/50/95th
    percentiles of all runs dashed)."""
    from ..dynamics.monte_carlo import METRICS, PERCENTILES
    plt = pyplot()
    names = METRICS[1:]
    fig, ax = plt.subplots(2, 3, figsize=(12, 6.5))
    dep = np.array([r["departed"] > 0 for r in rows])
    for a, m in zip(ax.ravel(), names, strict=False):
        x = np.array([r[m] for r in rows], float)
        ok = np.isfinite(x)
        if ok.any():
            bins = np.histogram_bin_edges(x[ok], bins=min(30, max(5, ok.sum() // 3)))
            a.hist([x[ok & ~dep], x[ok & dep]], bins=bins, stacked=True,
                   color=["tab:blue", "tab:red"], label=["within limits", "departed"])
            for p in PERCENTILES:
                a.axvline(np.percentile(x[ok], p), color="k", ls="--", lw=0.8)
        a.set_xlabel(m)
        a.grid(alpha=0.3)
    if ax[0, 0].get_legend_handles_labels()[0]:        # no bars when no run departed
        ax[0, 0].legend(fontsize=7)
    for a in ax.ravel()[len(names):]:
        a.set_visible(False)
    fig.suptitle(f"{title} ({int(dep.sum())} departed; dashed: p5, p50, p95)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_transition(nodes: FlightRecord, resim: FlightRecord | None, out_dir, title: str,
                    resim_closed: FlightRecord | None = None) -> list[Path]:
    """transition.png (the OCP's nodes, the open-loop 6-DOF re-simulation and the closed-loop
    one, each labelled so) and trajectory.png; ``title`` names the conditions (speeds,
    objective, time, energy)."""
    plt = pyplot()
    c = record_columns(nodes)
    r = record_columns(resim) if resim is not None else None
    rc = record_columns(resim_closed) if resim_closed is not None else None
    t = c["time_s"]
    fig, ax = plt.subplots(3, 2, figsize=(11, 9), sharex=True)
    groups = [("height [m]", ("down_m",), -1.0), ("pitch [deg]", ("pitch_deg",), 1.0),
              ("body velocity [m/s]", ("u_m_s", "w_m_s"), 1.0),
              ("fan speed [RPM]", ("rpm_front", "rpm_aft"), 1.0),
              ("vanes [deg]", ("vane_common_deg", "vane_diff_deg"), 1.0),
              ("power [W]", ("power_W",), 1.0)]
    for a, (lab, keys, sgn) in zip(ax.ravel(), groups, strict=True):
        for k in keys:
            name = f"-{k}" if sgn < 0 else k
            a.plot(t, sgn * c[k], "o-", ms=2, label=f"{name} (OCP)")
            if r is not None:
                a.plot(r["time_s"], sgn * r[k], "--", label=f"{name} (re-sim, open loop)")
            if rc is not None:
                a.plot(rc["time_s"], sgn * rc[k], ":", label=f"{name} (re-sim, closed loop)")
        a.set_ylabel(lab)
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    ax[1, 1].step(t[:-1], c["rpm_cmd_front"][:-1], where="post", lw=0.8, label="cmd front")
    ax[1, 1].step(t[:-1], c["rpm_cmd_aft"][:-1], where="post", lw=0.8, label="cmd aft")
    ax[1, 1].legend(fontsize=7)
    p1 = _finish(fig, ax[-1], title, Path(out_dir) / "transition.png")
    fig, a = plt.subplots(figsize=(8, 4))
    a.plot(c["north_m"], -c["down_m"], "o-", ms=2, label="OCP")
    if r is not None:
        a.plot(r["north_m"], -r["down_m"], "--", label="re-simulation (6-DOF, open loop)")
    if rc is not None:
        a.plot(rc["north_m"], -rc["down_m"], ":", label="re-simulation (6-DOF, closed loop)")
    a.set_xlabel("north [m]")
    a.set_ylabel("height [m]")
    a.grid(alpha=0.3)
    a.legend()
    a.set_title(title, fontsize=9)
    fig.tight_layout()
    p2 = Path(out_dir) / "trajectory.png"
    fig.savefig(p2, dpi=90)
    plt.close(fig)
    return [p1, p2]
