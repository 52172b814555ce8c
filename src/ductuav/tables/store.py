"""Aero-table files: schema, channel names and scaling, netCDF write/read with an integrity hash.

Format: netCDF classic (CDF-1) through :class:`scipy.io.netcdf_file` (no extra dependency;
``xarray.open_dataset(path)`` reads it). Dimensions ``mu``, ``alpha``, ``k`` (coordinate
variables; ``alpha`` in rad), ``r``, ``psi`` (the case solver's disk grid, no coordinates).

Coefficients (``units = "1"``; ``scale`` attribute gives the dimensional factor), with
A = pi R^2, Omega_f the front fan's angular speed [rad/s], R the rotor radius [m]::

    forces     C_F = F / (rho A (Omega_f R)^2)
    moments    C_M = M / (rho A R (Omega_f R)^2)      (torque too)
    power      C_P = P / (rho A (Omega_f R)^3)
    velocities v / (Omega_f R)

Integrity: the global attribute ``data_sha256`` is the SHA-256 over every variable, in sorted
name order, of ``name | dtype (big-endian) | shape | data bytes``; :func:`read_table`
recomputes it. A tampered file gives ``ConfigError("...: data hash mismatch ...")``; a
truncated file ``ConfigError("...: truncated or not a netCDF file ...")``.
"""

from __future__ import annotations

import hashlib
import json
import struct
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError
from ..io import write_netcdf

if TYPE_CHECKING:
    from .interp import AeroTable

SCHEMA = "ductuav.aero_table/1"
FAN_NAMES: tuple[str, ...] = ("front", "aft")
PART_NAMES: tuple[str, ...] = ("front_duct", "aft_duct", "body")
FORCE_MOMENT: tuple[str, ...] = ("Fx", "Fy", "Fz", "Mx", "My", "Mz")
FAN_SUFFIXES: tuple[str, ...] = FORCE_MOMENT + ("torque", "power")
DISK_FIELDS: tuple[str, ...] = ("inflow_speed", "blade_alpha")

SCALING = {
    "force": "F / (rho * pi * R^2 * (Omega_f * R)^2)",
    "moment": "M / (rho * pi * R^3 * (Omega_f * R)^2)",
    "power": "P / (rho * pi * R^2 * (Omega_f * R)^3)",
    "velocity": "v / (Omega_f * R)",
    "mu": "V / (Omega_f * R), Omega_f = front fan angular speed [rad/s], R = rotor radius",
    "k": "rpm_aft / rpm_front",
    "alpha": "atan2(w, u), (u, w) vehicle velocity relative to the air, body axes; nose-up +",
}
MU0_NOTE = ("at mu = 0 the angle of attack is degenerate: one case per k is solved (V = 0, "
            "aoa = 0) and stored at every alpha")


def channel_names(fans: tuple[str, ...] = FAN_NAMES,
                  parts: tuple[str, ...] = PART_NAMES) -> tuple[str, ...]:
    """Scalar channels in their fixed order: per fan Fx..Mz, torque, power; per part Fx..Mz."""
    return (tuple(f"{f}_{s}" for f in fans for s in FAN_SUFFIXES)
            + tuple(f"{p}_{s}" for p in parts for s in FORCE_MOMENT))


CHANNELS: tuple[str, ...] = channel_names()


def channel_kind(name: str) -> str:
    """``"force"``, ``"moment"`` or ``"power"`` (torque is a moment)."""
    s = name.rsplit("_", 1)[-1]
    if s in ("Fx", "Fy", "Fz"):
        return "force"
    if s in ("Mx", "My", "Mz", "torque"):
        return "moment"
    if s == "power":
        return "power"
    raise KeyError(name)


def channel_scale(name: str, rho, radius, omega_front):
    """Dimensional factor of a channel: rho A (Omega_f R)^2 [N], times R [N m], or rho A
    (Omega_f R)^3 [W]. Plain arithmetic: works on numpy values and casadi symbols."""
    area = np.pi * radius * radius
    vt = omega_front * radius
    kind = channel_kind(name)
    if kind == "force":
        return rho * area * vt * vt
    if kind == "moment":
        return rho * area * radius * vt * vt
    return rho * area * vt * vt * vt


_DIM_UNITS = {"force": "N", "moment": "N m", "power": "W"}


def _long_name(name: str) -> str:
    owner, s = name.rsplit("_", 1)
    kind = channel_kind(name)
    where = ("on the rotor, about its hub" if owner in FAN_NAMES
             else "on the part, about the vehicle reference point")
    what = {"torque": "aerodynamic shaft torque", "power": "shaft power"}.get(
        s, f"{'force' if s[0] == 'F' else 'moment'} {s[1]} (body axes)")
    return f"{owner} {what}, {where} / {SCALING[kind].split(' / ')[1]}"


def data_sha256(variables: dict[str, np.ndarray]) -> str:
    """SHA-256 over all variables in sorted name order: name, big-endian dtype, shape, bytes."""
    h = hashlib.sha256()
    for name in sorted(variables):
        a = np.asarray(variables[name])
        be = a.astype(a.dtype.newbyteorder(">"), copy=False)
        h.update(name.encode())
        h.update(be.dtype.str.encode())
        h.update(repr(tuple(a.shape)).encode())
        h.update(np.ascontiguousarray(be).tobytes())
    return h.hexdigest()


def table_variables(table: AeroTable) -> tuple[dict, dict, dict]:
    """(data, dims, attributes) of every netCDF variable of a table."""
    data, dims, attrs = {}, {}, {}
    g = ("mu", "alpha", "k")
    data["mu"], dims["mu"] = np.asarray(table.mu, float), ("mu",)
    attrs["mu"] = {"units": "1", "long_name": "advance ratio " + SCALING["mu"]}
    data["alpha"], dims["alpha"] = np.asarray(table.alpha, float), ("alpha",)
    attrs["alpha"] = {"units": "rad", "long_name": "angle of attack " + SCALING["alpha"]}
    data["k"], dims["k"] = np.asarray(table.k, float), ("k",)
    attrs["k"] = {"units": "1", "long_name": "RPM ratio " + SCALING["k"]}
    for i, c in enumerate(table.channels):
        kind = channel_kind(c)
        data[c], dims[c] = np.ascontiguousarray(table.data[..., i], float), g
        attrs[c] = {"units": "1", "long_name": _long_name(c), "scale": SCALING[kind],
                    "dimensional_units": _DIM_UNITS[kind]}
    for name, a in table.disk.items():
        data[name], dims[name] = np.asarray(a, np.float32), g + ("r", "psi")
        if name.endswith("inflow_speed"):
            attrs[name] = {"units": "1", "long_name": f"{name.split('_')[0]} fan inflow speed "
                           "on the BET disk grid / (Omega_f R)", "scale": SCALING["velocity"]}
        else:
            attrs[name] = {"units": "rad",
                           "long_name": f"{name.split('_')[0]} fan blade angle of attack on "
                                        "the BET disk grid"}
    data["converged"], dims["converged"] = np.asarray(table.converged, np.int8), g
    attrs["converged"] = {"units": "1", "long_name": "1 if the coupled case converged"}
    data["n_updates"], dims["n_updates"] = np.asarray(table.n_updates, np.int32), g
    attrs["n_updates"] = {"units": "1", "long_name": "coupling updates of the case"}
    for i, f in enumerate(table.fan_names):
        n = f"{f}_residual"
        data[n], dims[n] = np.asarray(table.residual[i], float), g
        attrs[n] = {"units": "1", "long_name": f"{f} fan last relative RMS change of the "
                    "inflow speed between updates (thesis eq. 4.16)"}
    return data, dims, attrs


def write_table(path: str | Path, table: AeroTable) -> Path:
    """Write a table atomically (:func:`ductuav.io.write_netcdf`).

    Sets ``data_sha256`` and ``schema``; the other global attributes come from
    ``table.attrs`` (strings).
    """
    data, dims, vattrs = table_variables(table)
    gattrs = dict(table.attrs)
    gattrs["schema"] = SCHEMA
    gattrs["data_sha256"] = data_sha256(data)
    shape = table.data.shape[:3]
    some_disk = next(iter(table.disk.values()))
    sizes = dict(zip(("mu", "alpha", "k", "r", "psi"), (*shape, *some_disk.shape[3:]),
                     strict=True))
    return write_netcdf(path, sizes, data, dims, gattrs, vattrs)


def _text(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def read_variables(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, str],
                                               dict[str, dict[str, str]]]:
    """Read all variables and attributes; checks the schema and the data hash."""
    from scipy.io import netcdf_file

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{path}: aero table file not found")
    try:
        with netcdf_file(path, "r", mmap=False) as f:
            gattrs = {k: _text(v) for k, v in f._attributes.items()}
            data = {n: np.array(v.data) for n, v in f.variables.items()}
            vattrs = {n: {k: _text(a) for k, a in v._attributes.items()}
                      for n, v in f.variables.items()}
    except (ValueError, TypeError, IndexError, KeyError, EOFError, OSError, struct.error,
            UnicodeDecodeError) as exc:
        raise ConfigError(f"{path}: truncated or not a netCDF file ({exc})") from None
    schema = gattrs.get("schema")
    if schema != SCHEMA:
        raise ConfigError(f"{path}: 'schema' = {schema!r}; this ductuav reads {SCHEMA!r}")
    want = gattrs.get("data_sha256", "")
    got = data_sha256(data)
    if got != want:
        raise ConfigError(f"{path}: data hash mismatch (file says data_sha256 = {want[:16]}..., "
                          f"data gives {got[:16]}...): the file was modified or damaged")
    return data, gattrs, vattrs


def read_table(path: str | Path) -> AeroTable:
    """Load an aero table written by :func:`write_table` (schema and hash checked)."""
    from .interp import AeroTable

    path = Path(path)
    data, gattrs, _ = read_variables(path)
    try:
        fans = tuple(json.loads(gattrs["fan_names"]))
        parts = tuple(json.loads(gattrs["part_names"]))
        channels = channel_names(fans, parts)
        stacked = np.stack([data[c].astype(float) for c in channels], axis=-1)
        disk = {f"{f}_{d}": data[f"{f}_{d}"].astype(np.float32)
                for f in fans for d in DISK_FIELDS}
        table = AeroTable(
            mu=data["mu"].astype(float), alpha=data["alpha"].astype(float),
            k=data["k"].astype(float), channels=channels, data=stacked, disk=disk,
            converged=data["converged"].astype(np.int8),
            residual=np.stack([data[f"{f}_residual"].astype(float) for f in fans]),
            n_updates=data["n_updates"].astype(np.int32),
            radius=float(gattrs["rotor_radius"]), rho=float(gattrs["rho"]),
            reference_rpm=float(gattrs["reference_rpm"]), fan_names=fans, part_names=parts,
            fan_position_b=np.asarray(json.loads(gattrs["fan_position_b"]), float),
            attrs=gattrs, source=str(path))
    except (KeyError, ValueError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{path}: missing or bad table field {exc}") from None
    return table
