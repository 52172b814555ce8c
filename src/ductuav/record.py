"""The flight record: the one flight-path object from the simulators to the viewers and files.

A :class:`FlightRecord` is a finished flight, plain arrays only, SI throughout (names of
series and effectors carry their SI unit: ``alpha_rad``, ``omega_cmd_front_rad_s``):

==============  ===========================  ==============================================
field           shape                        meaning
==============  ===========================  ==============================================
t               (N,)                         time [s], strictly increasing
pos_n           (N, 3)                       reference-point position, NED [m]
quat_nb         (N, 4)                       attitude (w, x, y, z), body -> NED:
                                             v_n = R(q) v_b (normalised on construction)
vel_b           (N, 3)                       velocity (u, v, w), body axes [m/s]
rates_b         (N, 3)                       angular rates (p, q, r), body axes [rad/s]
fan_force_b     (N, nfan, 3)                 force of the air on each rotor, body axes [N]
body_force_b    (N, 3)                       ducts + fuselage aero force, body axes [N]
omega           (N, nfan)                    fan speed [rad/s]
power_W         (N,)                         total shaft power [W]
fan_names       (nfan,) str                  fan names as in the vehicle ("front", "aft")
effectors       (N, m) or None               other effectors, SI units in effector_names
effector_names  (m,) str                     e.g. ("vane_common_rad", "tilt_rad")
inflow_speed    (N, nfan, nr, npsi) or None  inflow speed at the BET elements [m/s]
blade_alpha     (N, nfan, nr, npsi) or None  blade angle of attack at the elements [rad]
series          dict[str, (N,)]              extra time series, SI units in the names
source          str                          where the record came from (file, run id)
==============  ===========================  ==============================================

The disk fields follow :func:`ductuav.rotor.disk.disk_grid` (element (i, j) at r_i, psi_j);
rows that were not computed may hold NaN. Body axes x forward, y right, z down; earth NED.

:func:`record_columns` is the file boundary out: the results-CSV columns in display units
(degrees, RPM, named in the columns); :func:`record_from_columns` / :func:`load_results_csv`
the way back in. :func:`display_name` maps one SI series to its display name and values.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import ConfigError

RPM_PER_RAD_S = 30.0 / np.pi


@dataclass(frozen=True, eq=False)
class FlightRecord:
    """A finished flight as plain arrays (see the module docstring for the table of fields)."""

    t: np.ndarray
    pos_n: np.ndarray
    quat_nb: np.ndarray
    vel_b: np.ndarray
    rates_b: np.ndarray
    fan_force_b: np.ndarray
    body_force_b: np.ndarray
    omega: np.ndarray
    power_W: np.ndarray
    fan_names: tuple[str, ...] = ("front", "aft")
    effectors: np.ndarray | None = None
    effector_names: tuple[str, ...] = ()
    inflow_speed: np.ndarray | None = None
    blade_alpha: np.ndarray | None = None
    series: dict[str, np.ndarray] = field(default_factory=dict)
    source: str = ""

    def __post_init__(self):
        def arr(name, shape, optional=False):
            v = getattr(self, name)
            if v is None:
                if optional:
                    return
                raise ConfigError(f"FlightRecord.{name} is required")
            v = np.asarray(v, dtype=float)
            want = tuple(s if s is not None else v.shape[k] if k < v.ndim else -1
                         for k, s in enumerate(shape))
            if v.shape != want:
                raise ConfigError(f"FlightRecord.{name} has shape {v.shape}; expected "
                                  f"{_shape_str(shape)} (N = {n}, nfan = {nfan})")
            object.__setattr__(self, name, v)

        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size < 1:
            raise ConfigError(f"FlightRecord.t must be 1-D and non-empty, got shape {t.shape}")
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise ConfigError("FlightRecord.t must be finite and strictly increasing")
        object.__setattr__(self, "t", t)
        n = t.size
        names = tuple(str(s) for s in self.fan_names)
        object.__setattr__(self, "fan_names", names)
        nfan = len(names)
        if nfan < 1 or len(set(names)) != nfan:
            raise ConfigError(f"FlightRecord.fan_names must be unique and non-empty: {names}")
        for name, shape in (("pos_n", (n, 3)), ("quat_nb", (n, 4)), ("vel_b", (n, 3)),
                            ("rates_b", (n, 3)), ("fan_force_b", (n, nfan, 3)),
                            ("body_force_b", (n, 3)), ("omega", (n, nfan)), ("power_W", (n,))):
            arr(name, shape)
        q = self.quat_nb
        qn = np.linalg.norm(q, axis=1)
        if not np.all(np.isfinite(qn)) or np.any(np.abs(qn - 1.0) > 1e-3):
            k = int(np.argmax(~np.isfinite(qn) | (np.abs(qn - 1.0) > 1e-3)))
            raise ConfigError(f"FlightRecord.quat_nb is not a unit quaternion at t = {t[k]:g} s "
                              f"(|q| = {qn[k]:g})")
        object.__setattr__(self, "quat_nb", q / qn[:, None])
        enames = tuple(str(s) for s in self.effector_names)
        object.__setattr__(self, "effector_names", enames)
        if self.effectors is not None:
            arr("effectors", (n, len(enames)))
        elif enames:
            raise ConfigError("FlightRecord.effector_names given without effectors")
        for name in ("inflow_speed", "blade_alpha"):
            arr(name, (n, nfan, None, None), optional=True)
        if (self.inflow_speed is not None and self.blade_alpha is not None
                and self.inflow_speed.shape != self.blade_alpha.shape):
            raise ConfigError(f"FlightRecord.inflow_speed {self.inflow_speed.shape} and "
                              f"blade_alpha {self.blade_alpha.shape} differ in shape")
        series = {}
        for k, v in dict(self.series).items():
            v = np.asarray(v, dtype=float)
            if v.shape != (n,):
                raise ConfigError(f"FlightRecord.series[{k!r}] has shape {v.shape}, expected "
                                  f"({n},)")
            series[str(k)] = v
        object.__setattr__(self, "series", series)

    # ------------------------------------------------------------------ derived quantities
    @property
    def n(self) -> int:
        return int(self.t.size)

    @property
    def altitude(self) -> np.ndarray:
        """Height above the NED origin, -down [m]."""
        return -self.pos_n[:, 2]

    @property
    def airspeed(self) -> np.ndarray:
        """``series["airspeed_m_s"]`` if the producer gave one (wind included), else |vel_b|
        (still air) [m/s]."""
        if "airspeed_m_s" in self.series:
            return self.series["airspeed_m_s"]
        return np.linalg.norm(self.vel_b, axis=1)

    def euler(self) -> np.ndarray:
        """(roll phi, pitch theta, yaw psi) [rad], 3-2-1 sequence, shape (N, 3)."""
        return quat_to_euler(self.quat_nb)

    def fan_index(self, name: str) -> int:
        try:
            return self.fan_names.index(name)
        except ValueError:
            raise KeyError(f"no fan {name!r} in {self.fan_names}") from None


def _shape_str(shape) -> str:
    return "(" + ", ".join("N" if i == 0 else "*" if s is None else str(s)
                           for i, s in enumerate(shape)) + ")"


# ---------------------------------------------------------------------- attitude helpers
def euler_to_quat(phi, theta, psi) -> np.ndarray:
    """Body -> NED quaternion (w, x, y, z) of the 3-2-1 Euler angles [rad]; shape (..., 4)."""
    cf, sf = np.cos(0.5 * np.asarray(phi)), np.sin(0.5 * np.asarray(phi))
    ct, st = np.cos(0.5 * np.asarray(theta)), np.sin(0.5 * np.asarray(theta))
    cp, sp = np.cos(0.5 * np.asarray(psi)), np.sin(0.5 * np.asarray(psi))
    return np.stack([cf * ct * cp + sf * st * sp, sf * ct * cp - cf * st * sp,
                     cf * st * cp + sf * ct * sp, cf * ct * sp - sf * st * cp], axis=-1)


def quat_to_euler(q) -> np.ndarray:
    """3-2-1 Euler angles (phi, theta, psi) [rad] of body -> NED quaternions (..., 4)."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    phi = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    theta = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    psi = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.stack([phi, theta, psi], axis=-1)


def quat_to_dcm(q) -> np.ndarray:
    """Rotation matrices R (v_n = R v_b) of body -> NED quaternions (..., 4) -> (..., 3, 3)."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=-2)


# ---------------------------------------------------------------------- results CSV reader
REQUIRED = ("time_s", "north_m", "east_m", "down_m", "u_m_s", "v_m_s", "w_m_s")
_ATTITUDE_SETS = (("q0", "q1", "q2", "q3"), ("qw", "qx", "qy", "qz"),
                  ("roll_deg", "pitch_deg", "yaw_deg"), ("phi_deg", "theta_deg", "psi_deg"))
_RATE_SETS = ((("p_dps", "q_dps", "r_dps"), np.pi / 180.0),
              (("p_rad_s", "q_rad_s", "r_rad_s"), 1.0))
#: columns read as effectors (units in the names); the remaining unclaimed columns go to series
EFFECTOR_PREFIXES = ("vane_", "tilt_", "delta_", "elevon_", "flap_")


def read_csv_columns(path) -> dict[str, np.ndarray]:
    """A CSV file with one header row of names and numeric rows -> {name: (N,) float array}."""
    path = Path(path)
    try:
        with path.open(newline="") as f:
            rows = list(csv.reader(f))
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read results CSV ({exc.strerror})") from None
    rows = [r for r in rows if r and any(c.strip() for c in r)]
    if not rows:
        raise ConfigError(f"{path}: empty file (expected a header row of column names)")
    names = [c.strip() for c in rows[0]]
    if len(set(names)) != len(names):
        dup = sorted({c for c in names if names.count(c) > 1})
        raise ConfigError(f"{path}: duplicate column names {dup}")
    data = np.empty((len(rows) - 1, len(names)))
    for i, r in enumerate(rows[1:]):
        if len(r) != len(names):
            raise ConfigError(f"{path}: line {i + 2} has {len(r)} fields, the header "
                              f"{len(names)}")
        try:
            data[i] = [float(c) if c.strip() else np.nan for c in r]
        except ValueError:
            raise ConfigError(f"{path}: line {i + 2} holds a non-numeric value") from None
    if data.shape[0] < 1:
        raise ConfigError(f"{path}: no data rows")
    return {k: data[:, j] for j, k in enumerate(names)}


def load_results_csv(path, vehicle=None, fan_names: Sequence[str] | None = None
                     ) -> FlightRecord:
    """Read a simulator ``results.csv`` into a :class:`FlightRecord` (see
    :func:`record_from_columns` for the columns used). Raises ConfigError naming the file and the
    missing column."""
    return record_from_columns(read_csv_columns(path), vehicle=vehicle, fan_names=fan_names,
                               source=str(path))


def record_from_columns(columns: Mapping[str, np.ndarray], vehicle=None,
                        fan_names: Sequence[str] | None = None, source: str = "columns"
                        ) -> FlightRecord:
    """A :class:`FlightRecord` from columns in the results-CSV naming (units in the names, e.g.
    :func:`record_columns`), using the columns present.

    Required: ``time_s``, ``north_m``, ``east_m``, ``down_m``, ``u_m_s``, ``v_m_s``, ``w_m_s``
    and one attitude set: ``q0..q3`` (or ``qw, qx, qy, qz``; scalar first, body -> NED) or
    ``roll_deg, pitch_deg, yaw_deg`` (or ``phi_deg, theta_deg, psi_deg``; 3-2-1).
    Optional, by name:

    - rates ``p_dps, q_dps, r_dps`` or ``p_rad_s, ...`` (else zero);
    - ``rpm_<fan>`` per fan (else NaN);
    - fan forces ``Fx_<fan>_N, Fy_<fan>_N, Fz_<fan>_N`` (body axes); else ``thrust_<fan>_N``
      along the shaft, -z_h turned by the tilt (``tilt_deg`` column, else the vehicle's fan
      tilt); else zero;
    - ``Fx_body_N, Fy_body_N, Fz_body_N`` (ducts + fuselage, body axes; else zero);
    - ``power_W``, else the sum of ``power_<fan>_W`` (else NaN);
    - effectors: columns starting with one of :data:`EFFECTOR_PREFIXES`;
    - every other column becomes a ``series`` entry under its own name.

    Fan names: ``fan_names``, else the vehicle's, else the ``rpm_<name>`` columns, else
    ("front", "aft"). Raises ConfigError naming ``source`` and the missing column.
    """
    path = source
    cols = {str(k): np.asarray(v, dtype=float) for k, v in columns.items()}
    used: set[str] = set()

    def take(name):
        used.add(name)
        return cols[name]

    for c in REQUIRED:
        if c not in cols:
            raise ConfigError(f"{path}: missing required column '{c}' (have: "
                              f"{', '.join(cols)})")
    t = take("time_s")
    pos = np.column_stack([take(c) for c in ("north_m", "east_m", "down_m")])
    vel = np.column_stack([take(c) for c in ("u_m_s", "v_m_s", "w_m_s")])

    att = next((s for s in _ATTITUDE_SETS if all(c in cols for c in s)), None)
    if att is None:
        partial = next((s for s in _ATTITUDE_SETS if any(c in cols for c in s)), None)
        if partial is not None:
            miss = next(c for c in partial if c not in cols)
            raise ConfigError(f"{path}: missing required column '{miss}' (attitude set "
                              f"{', '.join(partial)})")
        raise ConfigError(f"{path}: missing required column 'q0' (attitude: give q0..q3 or "
                          "roll_deg, pitch_deg, yaw_deg)")
    if att[0].startswith("q"):
        quat = np.column_stack([take(c) for c in att])
    else:
        quat = euler_to_quat(*(np.radians(take(c)) for c in att))

    rates = np.zeros_like(vel)
    for names, k in _RATE_SETS:
        if all(c in cols for c in names):
            rates = np.column_stack([take(c) for c in names]) * k
            break

    if fan_names is None and vehicle is not None:
        fan_names = [f.name for f in vehicle.fans]
    if fan_names is None:
        fan_names = [c[4:] for c in cols if c.startswith("rpm_") and not
                     c.startswith("rpm_cmd_")] or ["front", "aft"]
    fan_names = tuple(fan_names)
    n, nfan = t.size, len(fan_names)

    omega = np.full((n, nfan), np.nan)
    F = np.zeros((n, nfan, 3))
    tilt_col = np.radians(cols["tilt_deg"]) if "tilt_deg" in cols else None
    for i, name in enumerate(fan_names):
        if f"rpm_{name}" in cols:
            omega[:, i] = take(f"rpm_{name}") / RPM_PER_RAD_S
        comp = [f"F{a}_{name}_N" for a in "xyz"]
        if all(c in cols for c in comp):
            F[:, i] = np.column_stack([take(c) for c in comp])
        elif f"thrust_{name}_N" in cols:
            T = cols[f"thrust_{name}_N"]  # stays in series too: it is also a plain output
            if tilt_col is not None:
                tilt = tilt_col
            elif vehicle is not None:
                tilt = np.full(n, vehicle.fan(name).tilt)
            else:
                tilt = np.zeros(n)
            F[:, i] = T[:, None] * np.column_stack([np.sin(tilt), 0 * tilt, -np.cos(tilt)])
    comp = ("Fx_body_N", "Fy_body_N", "Fz_body_N")
    Fb = (np.column_stack([take(c) for c in comp]) if all(c in cols for c in comp)
          else np.zeros((n, 3)))
    if "power_W" in cols:
        power = take("power_W")
    elif all(f"power_{f}_W" in cols for f in fan_names):
        power = sum(cols[f"power_{f}_W"] for f in fan_names)
    else:
        power = np.full(n, np.nan)

    enames = tuple(c for c in cols if c.startswith(EFFECTOR_PREFIXES) and c not in used)
    used.update(enames)
    eff = dict(si_name(c, cols[c]) for c in enames)
    series = dict(si_name(k, v) for k, v in cols.items() if k not in used)
    return FlightRecord(t=t, pos_n=pos, quat_nb=quat, vel_b=vel, rates_b=rates,
                        fan_force_b=F, body_force_b=Fb, omega=omega, power_W=power,
                        fan_names=fan_names,
                        effectors=np.column_stack(list(eff.values())) if eff else None,
                        effector_names=tuple(eff), series=series, source=str(source))


# ---------------------------------------------------------------------- display units
def display_name(name: str, values) -> tuple[str, np.ndarray]:
    """An SI series as shown in files and plots: ``omega_X_rad_s`` -> ``rpm_X`` [RPM],
    ``X_rad_s`` -> ``X_dps`` [deg/s], ``X_rad`` -> ``X_deg``; anything else unchanged."""
    v = np.asarray(values, dtype=float)
    if name.startswith("omega_") and name.endswith("_rad_s"):
        return "rpm_" + name[6:-6], v * RPM_PER_RAD_S
    if name.endswith("_rad_s"):
        return name[:-6] + "_dps", np.degrees(v)
    if name.endswith("_rad"):
        return name[:-4] + "_deg", np.degrees(v)
    return name, v


def si_name(name: str, values) -> tuple[str, np.ndarray]:
    """The inverse of :func:`display_name` (``rpm_X`` -> ``omega_X_rad_s``, ``X_dps`` ->
    ``X_rad_s``, ``X_deg`` -> ``X_rad``)."""
    v = np.asarray(values, dtype=float)
    if name.startswith("rpm_"):
        return f"omega_{name[4:]}_rad_s", v / RPM_PER_RAD_S
    if name.endswith("_dps"):
        return name[:-4] + "_rad_s", np.radians(v)
    if name.endswith("_deg"):
        return name[:-4] + "_rad", np.radians(v)
    return name, v


#: column groups of the results CSV, in order (a trailing "_" is a prefix); others go last
_CSV_ORDER = ("time_s", "north_m", "east_m", "down_m", "roll_deg", "pitch_deg", "yaw_deg",
              "u_m_s", "v_m_s", "w_m_s", "p_dps", "q_dps", "r_dps", "rpm_", "vane_", "tilt_",
              "airspeed_", "alpha_", "thrust_", "power_", "gust_", "climb_", "F")


def _csv_rank(name: str) -> int:
    return next((i for i, p in enumerate(_CSV_ORDER)
                 if name == p or (p.endswith("_") or p == "F") and name.startswith(p)),
                len(_CSV_ORDER))


def record_columns(record: FlightRecord) -> dict[str, np.ndarray]:
    """The results-CSV columns of a record, display units named in the columns (degrees,
    deg/s, RPM): the file boundary (:func:`record_from_columns` reads them back)."""
    d = np.degrees
    eul = d(record.euler())
    cols = {"time_s": record.t, "north_m": record.pos_n[:, 0], "east_m": record.pos_n[:, 1],
            "down_m": record.pos_n[:, 2], "roll_deg": eul[:, 0], "pitch_deg": eul[:, 1],
            "yaw_deg": eul[:, 2], "u_m_s": record.vel_b[:, 0], "v_m_s": record.vel_b[:, 1],
            "w_m_s": record.vel_b[:, 2], "p_dps": d(record.rates_b[:, 0]),
            "q_dps": d(record.rates_b[:, 1]), "r_dps": d(record.rates_b[:, 2])}
    for i, f in enumerate(record.fan_names):
        cols[f"rpm_{f}"] = record.omega[:, i] * RPM_PER_RAD_S
    for j, e in enumerate(record.effector_names):
        cols.update([display_name(e, record.effectors[:, j])])
    cols.update(display_name(k, v) for k, v in record.series.items())
    cols["power_W"] = record.power_W
    for i, f in enumerate(record.fan_names):
        cols.update({f"F{c}_{f}_N": record.fan_force_b[:, i, k] for k, c in enumerate("xyz")})
    cols.update({f"F{c}_body_N": record.body_force_b[:, k] for k, c in enumerate("xyz")})
    return {k: cols[k] for k in sorted(cols, key=_csv_rank)}
