"""Run an exported OpenFOAM case and read its results into ``ductuav solve --json``'s keys.

Read from the case (all text, parsed, nothing executed):

* ``postProcessing/forces_<part>/<start>/force.dat`` (every start of a resumed run, joined):
  the wall force per part (body axes) per
  iteration; ``forces_bands/0/forceBin.dat``: the same over all parts in height bands.
* ``log.simpleFoam`` (``log.pimpleFoam``, transient): per iteration (time step) the
  ``rotorDisk output`` blocks (``Effective lift`` in the fvOptions' order, the fans' order)
  and the initial residuals; ``ClockTime``.
* ``postProcessing/mdot_<fan>/0/surfaceFieldValue.dat``: sum(phi) through the inlet faceZone
  (volume flow, + down the shaft) times rho.
* ``log.checkMesh``: the cell count.

Rotor force: rotorDisk reports only the blade lift along its axis; the rotor's force is taken
as that thrust along the shaft (-z_h), its in-plane (H) force is not available (a rotorDisk
limitation), so ``drag_N`` holds the walls' drag and the thrust's component alone.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np

from ..coupling.result import lift_drag
from ..errors import ConfigError, DuctUAVError

FOAM_BASHRC = "/usr/share/openfoam/etc/bashrc"
_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def openfoam_available() -> bool:
    return shutil.which("simpleFoam") is not None or Path(FOAM_BASHRC).is_file()


def run_case(case: str | Path, nice: int = 0, resume: bool = False) -> float:
    """Run ``Allrun`` (or ``Allrun solve`` to resume) in ``case``; wall time [s]. Raises a
    DuctUAVError naming the failed step's log when OpenFOAM fails or is absent."""
    case = Path(case)
    if not (case / "Allrun").is_file() or not (case / "ductuav_case.json").is_file():
        raise ConfigError(f"{case}: not a case written by 'ductuav export openfoam'")
    if not openfoam_available():
        raise DuctUAVError("OpenFOAM is not installed (apt-get install openfoam: v1912; "
                           f"expects simpleFoam on PATH or {FOAM_BASHRC})")
    cmd = ["bash", "./Allrun"] + (["solve"] if resume else [])
    if nice:
        cmd = ["nice", "-n", str(int(nice))] + cmd
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=case, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        tail = (proc.stdout + proc.stderr).strip().splitlines()[-3:]
        raise DuctUAVError(f"{case}: Allrun failed: " + " | ".join(tail))
    return time.perf_counter() - t0


# ---------------------------------------------------------------------- parsers
def time_key(x: float) -> float:
    """An iteration or time value as the log and the .dat files both name it (9 digits: a
    transient case's times printed at different precisions match)."""
    return float(f"{x:.9g}")


def read_vector_rows(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Iterations (N,) and the vectors of each row (N, M, 3) of a forces .dat file."""
    its, rows = [], []
    for line in Path(path).read_text().splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        nums = [float(x) for x in re.findall(_NUM, line)]
        its.append(time_key(nums[0]))
        rows.append(nums[1:])
    if not rows:
        raise ConfigError(f"{path}: no data rows")
    n = max(len(r) for r in rows)     # a shorter row is one being written (a running case)
    keep = [i for i, r in enumerate(rows) if len(r) == n and n % 3 == 0]
    return (np.array([its[i] for i in keep]),
            np.array([rows[i] for i in keep]).reshape(len(keep), -1, 3))


def read_scalar_rows(path: Path) -> tuple[np.ndarray, np.ndarray]:
    its, vals = [], []
    for line in Path(path).read_text().splitlines():
        a = line.split()
        if len(a) >= 2 and not line.lstrip().startswith("#") and re.fullmatch(_NUM, a[1]):
            its.append(time_key(float(a[0])))
            vals.append(float(a[1]))
    if not vals:
        raise ConfigError(f"{path}: no data rows")
    return np.array(its), np.array(vals)


def start_files(fo: Path, name: str) -> list[Path]:
    """``name`` in each start-time folder of the function object's output ``fo``, oldest
    first (a resumed run writes ``postProcessing/<fo>/<start time>/``); [] when none."""
    if not fo.is_dir():
        return []
    dirs = sorted((d for d in fo.iterdir() if d.is_dir() and re.fullmatch(_NUM, d.name)),
                  key=lambda d: float(d.name))
    return [d / name for d in dirs if (d / name).is_file()]


def read_joined(files: list[Path], reader) -> tuple[np.ndarray, np.ndarray]:
    """``reader``'s (iterations, values) joined over the files of a resumed run: a later
    start's rows replace an earlier one's from its first iteration on."""
    if not files:
        raise ConfigError("no output file in any start-time folder")
    its, vals = reader(files[0])
    for f in files[1:]:
        i, v = reader(f)
        keep = its < i[0]
        its, vals = np.concatenate([its[keep], i]), np.concatenate([vals[keep], v])
    return its, vals


def read_solver_log(path: Path, n_fans: int) -> dict:
    """Per finished iteration (``Time = N`` block with all ``n_fans`` rotorDisk outputs):
    ``lift`` {N: (n_fans,) rotorDisk 'Effective lift' [N]}, ``residuals`` {field: {N: first
    initial residual}}, and the last ``ClockTime`` [s]."""
    lift, res, clock = {}, {}, float("nan")
    it, cur_lift, cur_res = None, [], {}

    def close():
        if it is not None and len(cur_lift) == n_fans:
            lift[it] = np.array(cur_lift)
            for k, v in cur_res.items():
                res.setdefault(k, {})[it] = v

    for line in Path(path).read_text().splitlines():
        if line.startswith("Time = "):
            close()
            it, cur_lift, cur_res = time_key(float(line.split("=")[1])), [], {}
        elif "Effective lift" in line:
            cur_lift.append(float(line.split("=")[1]))
        elif "Solving for" in line and "Initial residual" in line:
            m = re.search(r"Solving for (\w+), Initial residual = (" + _NUM + ")", line)
            if m and m.group(1) not in cur_res:
                cur_res[m.group(1)] = float(m.group(2))
        elif line.startswith("ExecutionTime"):
            m = re.search(r"ClockTime = (" + _NUM + ")", line)
            clock = float(m.group(1)) if m else clock
    close()
    return {"lift": lift, "residuals": res, "clock_s": clock}


def read_cells(case: Path) -> int | None:
    p = case / "log.checkMesh"
    if p.is_file():
        m = re.search(r"^\s*cells:\s+(\d+)", p.read_text(), re.MULTILINE)
        return int(m.group(1)) if m else None
    return None


# ---------------------------------------------------------------------- results
def read_results(case: str | Path, window: int = 20) -> dict:
    """The solve's JSON keys from a run case (values averaged over the last ``window``
    iterations), plus ``history`` (per-iteration series) and ``bands``. ConfigError when the
    case has not run (a missing log or forces file)."""
    try:
        return _read_results(Path(case), window)
    except (OSError, ValueError, IndexError, KeyError) as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(f"{case}: cannot read the OpenFOAM results: "
                          f"{type(exc).__name__}: {exc}") from None


def _read_results(case: Path, window: int) -> dict:
    rec = json.loads((case / "ductuav_case.json").read_text())
    opt, fans, parts = rec["options"], rec["fans"], rec["parts"]
    aoa, rho = float(opt["aoa"]), float(rec["rho"])
    pp = case / "postProcessing"
    disks = fans if rec.get("rotors", True) else []      # fans with a rotorDisk source
    transient = bool(opt.get("transient", False))
    log = read_solver_log(case / f"log.{'pimpleFoam' if transient else 'simpleFoam'}",
                          len(disks))
    part_F, common = {}, set(log["lift"])
    for p in parts:
        its_p, F = read_joined(start_files(pp / f"forces_{p}", "force.dat"), read_vector_rows)
        part_F[p] = dict(zip(its_p.tolist(), F[:, 0, :], strict=True))   # total force [N]
        common &= set(part_F[p])
    its = np.array(sorted(common))
    if its.size == 0:
        raise ConfigError(f"{case}: no iteration has both wall forces and rotor output")
    n = its.size
    for p in parts:
        part_F[p] = np.array([part_F[p][i] for i in its])
    sign = np.array([-1.0 if f["mirrored"] else 1.0 for f in disks])
    thrust = sign * np.array([log["lift"][i] for i in its]).reshape(n, len(disks))  # + up
    zh = np.array([f["shaft_z_b"] for f in disks]).reshape(len(disks), 3)
    rotor_F = -thrust[:, :, None] * zh[None]           # (n, nfan, 3) thrust along -z_h
    wall_F = sum(part_F[p] for p in parts)
    total_F = wall_F + rotor_F.sum(axis=1)
    lift = np.array([lift_drag(f, aoa)[0] for f in total_F])
    drag = np.array([lift_drag(f, aoa)[1] for f in total_F])
    w = min(window, n)
    out = {"backend": "openfoam", "rpm_front": opt["omega_front"] * 30 / math.pi,
           "rpm_aft": opt["omega_aft"] * 30 / math.pi, "speed_m_s": opt["speed"],
           "aoa_deg": math.degrees(aoa), "tunnel": opt["tunnel"],
           "lift_N": float(lift[-w:].mean()), "drag_N": float(drag[-w:].mean()),
           "lift_band_N": [float(lift[-w:].min()), float(lift[-w:].max())],
           "n_iterations": int(round(its[-1] / opt["delta_t"])) if transient else int(its[-1]),
           "cells": read_cells(case), "wall_s": log["clock_s"], "window": w}
    if transient:        # rows are time steps of delta_t: the window is a time average
        out.update(transient=True, time_s=float(its[-1]), window_s=w * float(opt["delta_t"]))
    for i, f in enumerate(disks):
        out[f"thrust_{f['name']}_N"] = float(thrust[-w:, i].mean())
    for p in parts:
        out[f"lift_{p}_N"] = float(np.mean([lift_drag(F, aoa)[0] for F in part_F[p][-w:]]))
        out[f"drag_{p}_N"] = float(np.mean([lift_drag(F, aoa)[1] for F in part_F[p][-w:]]))
    for f in fans:
        fp = start_files(pp / f"mdot_{f['name']}", "surfaceFieldValue.dat")
        if fp:
            out[f"mdot_{f['name']}_kg_s"] = float(rho * read_joined(fp, read_scalar_rows)[1][-w:]
                                                  .mean())
    residuals = {k: [v[i] for i in its if i in v] for k, v in log["residuals"].items()}
    for k, v in residuals.items():
        out[f"residual_{k}"] = float(v[-1])
    out["bands"] = read_bands(start_files(pp / "forces_bands", "forceBin.dat"), aoa, w)
    out["history"] = {"iteration": its.tolist(), "lift_N": lift.tolist(),
                      "drag_N": drag.tolist(), "thrust_N": thrust.tolist(),
                      "residuals": residuals}
    return out


def read_bands(files: list[Path], aoa: float, window: int) -> dict | None:
    """Lift per height band (z from the top of the walls down), averaged over ``window``;
    ``files``: the forceBin.dat of each start (:func:`start_files`), None when there is none."""
    if not files:
        return None
    text = files[0].read_text()
    nb = int(re.search(r"#\s*bins\s*:\s*(\d+)", text).group(1))
    z0 = float(re.search(r"#\s*start\s*:\s*(" + _NUM + ")", text).group(1))
    m = re.search(r"#\s*end\s*:\s*(" + _NUM + ")", text)
    z1 = float(m.group(1)) if m else float("nan")
    _, F = read_joined(files, read_vector_rows)
    total = F[-window:, : 3 * nb : 3, :].mean(axis=0)   # per bin: total, pressure, viscous
    edges = np.linspace(z0, z1, nb + 1)
    return {"z_edges_m": edges.tolist(),
            "lift_N": [lift_drag(f, aoa)[0] for f in total],
            "drag_N": [lift_drag(f, aoa)[1] for f in total]}
