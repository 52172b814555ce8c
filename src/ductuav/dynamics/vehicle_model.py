"""FlightModel: the 6-DOF vehicle from an aero table, the vehicle file and an effector model.

Controls u (5), SI inside (RPM and degrees only at the edges, named in keys)::

    0 omega_cmd_front  front fan speed command [rad/s]
    1 omega_cmd_aft    aft fan speed command [rad/s]
    2 vane_common      exit-vane deflection, both ducts [rad] (+ pushes the vehicle to +y_b)
    3 vane_diff        differential deflection: front delta_c + delta_d, aft delta_c - delta_d
                       [rad] (+ yaws nose right)
    4 tilt             common fan tilt about body y [rad] (+ tilts the thrust forward)

Exogenous input wind_b (3): air velocity w.r.t. the earth in body axes [m/s] (turbulence);
every aerodynamic load sees the air-relative velocity v_air = v_b + w_b x (r - r_cg) - wind_b
at its own point.

Loads (all about the CG, body axes)
-----------------------------------
* **Table loads.** The table (no sideslip axis) is evaluated three times per call, each at the
  local air velocity and for its own channels only: at the front hub (front rotor + front duct
  channels), at the aft hub (aft rotor + aft duct) and at the reference point (body channels);
  mu = V/(Omega_f R) and k = Omega_a/Omega_f always from the actual fan speeds. Evaluating each
  fan at its hub velocity gives the pitch/heave damping of the fans from q x r. With fan tilt
  tau the whole ducted-fan unit turns about its hub: it is evaluated with the velocity in its
  hub axes, v_h = C_bh^T v_air, and its loads are turned back, F_b = C_bh F_h, C_bh = R_y(-tau).
  Counter-rotating aero torques are the table's per-fan Mz (they cancel only at equal RPM).
  By default (``body_lateral="symmetric"``) the body's side force, rolling and yawing moments
  are 0, as in a mirror-symmetric flow over it at zero sideslip; the fans' and ducts' lateral
  loads are flown as tabulated. On the 30 mm table the body's are a broken symmetry of the
  grid's wake at nose-down incidence (mu 0.15, AoA -50 deg: body Fy +3.86 N at 30 mm, +0.42 N
  at 22 mm; with a uniform disk, which has no swirl, +3.79 N and 0.000 N), where the ducts'
  agree between the grids within 0.1-0.45 N (``docs/lateral_trim.md``, session 15).
  ``body_lateral="table"`` flies the body's as tabulated.
* **Exit vanes** (notional, no data): per duct the vanes turn the jet by delta_i; by momentum
  theory with exit velocity V_jet = sqrt(2 T / (rho A)) and mass flow mdot = rho A V_jet / 2
  (an ideal ducted fan of exit area ratio 1/2, so that mdot V_jet = T)::

      Y_i  = eta mdot_i V_jet,i sin(delta_i) = eta T_i sin(delta_i)        along y_h
      dZ_i = eta T_i (1 - cos(delta_i))                                     along +z_h

  (the turned momentum is lost from the thrust), eta = 0.8, |delta_i| <= 20 deg, acting at the
  duct exit r_i + C_bh (0, 0, chord - rotor_depth), below the CG: a common deflection gives a
  side force and a roll moment, a differential one a yaw moment (2 x_hub Y).
  T_i = thrust along the shaft from the table, made positive smoothly (:func:`smooth_pos`).
* **Sideslip ram drag** (approximation; the table has no lateral axis): F_y,i = -mdot_i v_y,i
  at each hub, mdot_i = sqrt(rho A T_i / 2), v_y,i the local lateral air velocity (gives sway and
  yaw damping). The table is evaluated with (u, w) only: lateral velocity does not change mu.
* **Gravity** m g along NED z, the rotor angular momentum and motor reaction torques: see
  :mod:`ductuav.dynamics.rigid_body`. Table moments are about the reference point (body
  origin); the CG offset r_cg is applied as M_cg = M_ref - r_cg x F.

Motors
------
First order with rate limit, commands saturated smoothly::

    Omega_c   = sat(omega_cmd, Omega_min, Omega_max)          (RPM limits of the file)
    dOmega/dt = sat((Omega_c - Omega) / tau_m, -S, S)          (S = slew limit [rad/s^2])

sat(x, lo, hi) = lo + s softplus((x - lo)/s) - s softplus((x - hi)/s) with sharpness s
(``rpm_sharpness`` = 20 RPM for the command, 1 % of S for the slew, 0.2 deg for vanes and
tilt): C-infinity, within s exp(-d/s) of the hard clip at a distance d inside the limits, so
trim and IPOPT see exact derivatives. The motor power limit is not a dynamic limit: results
report each fan's shaft power and flag it against ``power_max``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import ConfigError
from ..tables.store import StaleTableWarning  # noqa: F401  (raised by load_flight_model)
from .rigid_body import (
    FAN,
    G0,
    N_STATE,
    QUAT,
    RATE,
    VEL,
    cross,
    euler_from_quat,
    rigid_body_derivative,
)

CONTROL_NAMES: tuple[str, ...] = ("omega_cmd_front", "omega_cmd_aft", "vane_common",
                                  "vane_diff", "tilt")
N_CONTROL = 5
RPM = np.pi / 30.0  # rad/s per RPM


def softplus(z):
    """log(1 + e^z), overflow-safe: max(z, 0) + log(1 + e^-|z|)."""
    return ca.fmax(z, 0) + ca.log(1 + ca.exp(-ca.fabs(z)))


def smooth_clip(x, lo, hi, s):
    """Smooth saturation lo + s softplus((x-lo)/s) - s softplus((x-hi)/s) (sharpness s > 0)."""
    return lo + s * softplus((x - lo) / s) - s * softplus((x - hi) / s)


def smooth_pos(x, s):
    """Smooth max(x, 0): (x + sqrt(x^2 + s^2)) / 2 (> 0 everywhere, s in x's units)."""
    return 0.5 * (x + ca.sqrt(x * x + s * s))


def rot_y(a):
    """Active rotation by a [rad] about y: R_y(a) e_x = (cos a, 0, -sin a)."""
    c, s = ca.cos(a), ca.sin(a)
    return ca.vertcat(ca.horzcat(c, 0, s), ca.horzcat(0, 1, 0), ca.horzcat(-s, 0, c))


@dataclass(frozen=True)
class Effectors:
    """Notional effector model (no D1A data): exit vanes and fan tilt.

    vane_eta: jet-turning efficiency [-]; vane_limit, tilt_limit [rad]; tilt_limit = 0 removes
    the tilt effector; *_sharpness: smooth-saturation widths [rad].
    """

    vane_eta: float = 0.8
    vane_limit: float = float(np.radians(20.0))
    tilt_limit: float = float(np.radians(10.0))
    vane_sharpness: float = float(np.radians(0.2))
    tilt_sharpness: float = float(np.radians(0.2))

    def __post_init__(self):
        if not 0.0 <= self.vane_eta <= 1.0:
            raise ConfigError(f"effectors: vane_eta = {self.vane_eta} outside [0, 1]")
        if not 0.0 < self.vane_limit <= np.radians(45.0):
            raise ConfigError(f"effectors: vane_limit = {np.degrees(self.vane_limit):g} deg "
                              "outside (0, 45]")
        if not 0.0 <= self.tilt_limit <= np.radians(30.0):
            raise ConfigError(f"effectors: tilt_limit = {np.degrees(self.tilt_limit):g} deg "
                              "outside [0, 30]")


#: the body's lateral table loads: "symmetric" (0, :meth:`AeroTable.with_symmetric_body`; the
#: default) or "table" (as tabulated)
BODY_LATERAL = ("symmetric", "table")


class FlightModel:
    """The vehicle's equations of motion as casadi Functions (built once).

    vehicle: :class:`ductuav.vehicle.Vehicle` (fans "front", "aft"); table:
    :class:`ductuav.tables.AeroTable`; rho [kg/m^3] (default the table's); g [m/s^2];
    k_q [1/s] quaternion-norm correction gain; rpm_sharpness [RPM] of the command saturation;
    body_lateral: :data:`BODY_LATERAL` (the default "symmetric": the body's side force,
    rolling and yawing moments of the table are taken as 0; the fans' and ducts' as tabulated).

    Attributes: ``f`` casadi Function (x, u, wind_b) -> xdot; ``outputs_fn`` (x, u, wind_b) ->
    the named outputs (:attr:`OUTPUT_NAMES`); limits ``omega_min``, ``omega_max`` [rad/s].
    """

    OUTPUT_NAMES: tuple[str, ...] = (
        "phi", "theta", "psi", "airspeed", "alpha", "power_front", "power_aft", "power",
        "thrust_front", "thrust_aft", "vane_front", "vane_aft", "tilt", "omega_c_front",
        "omega_c_aft", "Fx", "Fy", "Fz", "Mx", "My", "Mz", "torque_front", "torque_aft",
        "Fx_front", "Fy_front", "Fz_front", "Fx_aft", "Fy_aft", "Fz_aft",
        "Fx_body", "Fy_body", "Fz_body")
    #: vehicle keys in which the table's vehicle differs, accepted by --accept-table-mismatch
    accepted_table_mismatch: tuple[str, ...] = ()

    def __init__(self, vehicle, table, *, effectors: Effectors | None = None, rho=None,
                 g: float = G0, k_q: float = 1.0, rpm_sharpness: float = 20.0,
                 body_lateral: str = "symmetric"):
        names = tuple(f.name for f in vehicle.fans)
        if names != ("front", "aft"):
            raise ConfigError(f"{vehicle.source}: the flight model needs fans 'front', 'aft', "
                              f"got {list(names)}")
        if tuple(table.fan_names) != ("front", "aft"):
            raise ConfigError(f"{table.source}: table fans {list(table.fan_names)}")
        pos = np.array([f.position for f in vehicle.fans], float)
        if not np.allclose(np.asarray(table.fan_position_b, float), pos, atol=1e-6):
            raise ConfigError(f"{table.source}: table fan positions {table.fan_position_b.tolist()}"
                              f" differ from the vehicle file's {pos.tolist()}")
        if abs(table.radius - vehicle.rotor.radius) > 1e-9:
            raise ConfigError(f"{table.source}: table rotor radius {table.radius} m differs "
                              f"from the vehicle file's {vehicle.rotor.radius} m")
        if body_lateral not in BODY_LATERAL:
            raise ConfigError(f"body_lateral = {body_lateral!r}; use one of {BODY_LATERAL}")
        self.body_lateral = body_lateral
        self.vehicle = vehicle
        self.table = table.with_symmetric_body() if body_lateral == "symmetric" else table
        self.effectors = effectors or Effectors()
        self.rho = float(table.rho if rho is None else rho)
        self.g = float(g)
        self.k_q = float(k_q)
        self.mass = float(vehicle.mass.mass)
        self.cg = np.asarray(vehicle.mass.cg, float)
        self.inertia = np.asarray(vehicle.mass.inertia, float)
        m = vehicle.motor
        self.omega_min, self.omega_max = m.rpm_min * RPM, m.rpm_max * RPM
        self.tau_m = float(m.time_constant)
        self.slew = m.slew_rpm_per_s * RPM
        self.J_r = float(m.rotor_inertia)
        self.s_omega = rpm_sharpness * RPM
        self.spins = np.array([f.spin for f in vehicle.fans], float)
        self.hubs = pos
        self.area = float(np.pi * vehicle.rotor.radius ** 2)
        self.exit_depth = float(vehicle.duct.chord - vehicle.duct.rotor_depth)
        self.n_x, self.n_u = N_STATE, N_CONTROL
        self._build()

    # --- model -------------------------------------------------------------------------------
    def motor_command(self, omega_cmd):
        """Saturated speed command Omega_c [rad/s] (smooth)."""
        return smooth_clip(omega_cmd, self.omega_min, self.omega_max, self.s_omega)

    def motor_rate(self, omega_c, omega):
        """dOmega/dt = sat((Omega_c - Omega)/tau_m, -S, S) [rad/s^2]."""
        return smooth_clip((omega_c - omega) / self.tau_m, -self.slew, self.slew,
                           0.01 * self.slew)

    def _loads(self, x, u, wind_b):
        """(F_b, M_b about the CG, dict of named outputs) from the state, controls and wind."""
        ef = self.effectors
        tab = self.table
        v_b, w_b, omega = x[VEL], x[RATE], x[FAN]
        om_f = smooth_clip(omega[0], 0.5 * self.omega_min, 2 * self.omega_max, self.s_omega)
        om_a = smooth_clip(omega[1], 0.5 * self.omega_min, 2 * self.omega_max, self.s_omega)
        tilt = (smooth_clip(u[4], -ef.tilt_limit, ef.tilt_limit, ef.tilt_sharpness)
                if ef.tilt_limit > 0 else 0.0 * u[4])
        vanes = [u[2] + u[3], u[2] - u[3]]
        vanes = [smooth_clip(d, -ef.vane_limit, ef.vane_limit, ef.vane_sharpness) for d in vanes]
        C_bh = rot_y(-tilt)
        cg = ca.DM(self.cg)

        def v_air(r):
            return v_b + cross(w_b, ca.DM(r) - cg) - wind_b

        F = ca.DM.zeros(3)
        M = ca.DM.zeros(3)
        F_aero_body = ca.DM.zeros(3)   # ducts + fuselage, for display
        out = {}
        power = 0.0
        for i, fan in enumerate(("front", "aft")):
            r = self.hubs[i]
            rr = ca.DM(r) - cg
            va = v_air(r)
            v_h = ca.mtimes(C_bh.T, va)
            L = tab.loads(v_h[0], v_h[2], om_f, om_a, rho=self.rho,
                          owners=(fan, f"{fan}_duct"))
            Ff = ca.vertcat(*(L[f"{fan}_{s}"] for s in ("Fx", "Fy", "Fz")))
            Mf = ca.vertcat(*(L[f"{fan}_{s}"] for s in ("Mx", "My", "Mz")))
            Fd = ca.vertcat(*(L[f"{fan}_duct_{s}"] for s in ("Fx", "Fy", "Fz")))
            Md = ca.vertcat(*(L[f"{fan}_duct_{s}"] for s in ("Mx", "My", "Mz")))
            Md_hub = Md - cross(ca.DM(r), Fd)
            thrust = smooth_pos(-Ff[2], 1e-2)
            mdot = ca.sqrt(self.rho * self.area * thrust / 2)
            d = vanes[i]
            F_vane_h = ca.vertcat(0, ef.vane_eta * thrust * ca.sin(d),
                                  ef.vane_eta * thrust * (1 - ca.cos(d)))
            F_ram_h = ca.vertcat(0, -mdot * v_h[1], 0)
            F_unit = ca.mtimes(C_bh, Ff + Fd + F_ram_h)
            M_unit = ca.mtimes(C_bh, Mf + Md_hub) + cross(rr, F_unit)
            F_v = ca.mtimes(C_bh, F_vane_h)
            r_exit = rr + ca.mtimes(C_bh, ca.DM([0.0, 0.0, self.exit_depth]))
            F = F + F_unit + F_v
            M = M + M_unit + cross(r_exit, F_v)
            out[f"power_{fan}"] = L[f"{fan}_power"]
            out[f"torque_{fan}"] = L[f"{fan}_torque"]
            out[f"thrust_{fan}"] = thrust
            out[f"vane_{fan}"] = d
            F_rotor = ca.mtimes(C_bh, Ff)
            for j, c in enumerate("xyz"):
                out[f"F{c}_{fan}"] = F_rotor[j]
            F_aero_body = F_aero_body + ca.mtimes(C_bh, Fd)
            power = power + L[f"{fan}_power"]
        va0 = v_air(np.zeros(3))
        L0 = tab.loads(va0[0], va0[2], om_f, om_a, rho=self.rho, owners=("body",))
        Fb = ca.vertcat(*(L0[f"body_{s}"] for s in ("Fx", "Fy", "Fz")))
        Mb = ca.vertcat(*(L0[f"body_{s}"] for s in ("Mx", "My", "Mz")))
        F = F + Fb
        M = M + Mb - cross(cg, Fb)
        F_aero_body = F_aero_body + Fb
        for j, c in enumerate("xyz"):
            out[f"F{c}_body"] = F_aero_body[j]
        out.update(power=power, tilt=tilt, airspeed=L0["V"], alpha=L0["alpha"])
        return F, M, out

    def _build(self):
        x = ca.SX.sym("x", N_STATE)
        u = ca.SX.sym("u", N_CONTROL)
        wind = ca.SX.sym("wind_b", 3)
        F, M, out = self._loads(x, u, wind)
        omega = x[FAN]
        omega_c = self.motor_command(u[0:2])
        omega_dot = self.motor_rate(omega_c, omega)
        z_h = ca.mtimes(rot_y(-out["tilt"]), ca.DM([0.0, 0.0, 1.0]))
        h_r = z_h * self.J_r * (self.spins[0] * omega[0] + self.spins[1] * omega[1])
        hdot_r = z_h * self.J_r * (self.spins[0] * omega_dot[0] + self.spins[1] * omega_dot[1])
        xdot13 = rigid_body_derivative(x[0:13], F, M, self.mass, self.inertia, h_r, hdot_r,
                                       self.g, self.k_q)
        xdot = ca.vertcat(xdot13, omega_dot)
        self.f = ca.Function("flight_model", [x, u, wind], [xdot], ["x", "u", "wind_b"],
                             ["xdot"])
        phi, theta, psi = euler_from_quat(x[QUAT])
        out.update(phi=phi, theta=theta, psi=psi, omega_c_front=omega_c[0],
                   omega_c_aft=omega_c[1])
        for j, s in enumerate(("Fx", "Fy", "Fz")):
            out[s] = F[j]
        for j, s in enumerate(("Mx", "My", "Mz")):
            out[s] = M[j]
        self.outputs_fn = ca.Function("flight_outputs", [x, u, wind],
                                      [ca.vertcat(*(out[n] for n in self.OUTPUT_NAMES))],
                                      ["x", "u", "wind_b"], ["y"])
        self._x, self._u, self._wind, self._xdot = x, u, wind, xdot

    # --- numeric helpers ---------------------------------------------------------------------
    def xdot(self, x, u, wind_b=None) -> np.ndarray:
        """State derivative (numpy) at one point."""
        wind_b = np.zeros(3) if wind_b is None else wind_b
        return np.asarray(self.f(x, u, wind_b)).ravel()

    def outputs(self, x, u, wind_b=None) -> dict[str, np.ndarray]:
        """Named outputs (SI) at one point or at columns of points (x (15, n), u (5, n))."""
        x = np.asarray(x, float)
        u = np.asarray(u, float)
        wind_b = np.zeros((3,) + x.shape[1:]) if wind_b is None else np.asarray(wind_b, float)
        if x.ndim == 1:
            y = np.asarray(self.outputs_fn(x, u, wind_b)).ravel()
            return {n: float(y[i]) for i, n in enumerate(self.OUTPUT_NAMES)}
        fn = self.outputs_fn.map(x.shape[1])
        y = np.asarray(fn(x, u, wind_b))
        return {n: y[i] for i, n in enumerate(self.OUTPUT_NAMES)}

    def hover_guess(self) -> float:
        """Fan speed [rad/s] at which the table's hover thrust (equal RPM) carries the weight:
        Omega_ref sqrt(m g / (-Fz(Omega_ref))), thrust ~ Omega^2 by the table scaling."""
        om = self.table.reference_rpm * RPM
        fz = float(np.asarray(self.table.loads(0.0, 0.0, om, om, rho=self.rho)["Fz"]))
        if fz >= 0:
            raise ConfigError(f"{self.table.source}: the table gives no upward force in hover "
                              f"(Fz = {fz:g} N at {self.table.reference_rpm:g} RPM)")
        return float(om * np.sqrt(self.mass * self.g / -fz))


DEFAULT_TABLE = "d1a_default.nc"


def default_table_path():
    """The shipped aero table ``d1a_default.nc``: installed under
    ``<prefix>/share/ductuav/aero_tables`` (pip install), else the source tree's
    ``aero_tables/`` (editable install), else ``./aero_tables``. ConfigError when none exists."""
    import sys
    from pathlib import Path
    candidates = [Path(sys.prefix) / "share" / "ductuav" / "aero_tables" / DEFAULT_TABLE,
                  Path(__file__).resolve().parents[3] / "aero_tables" / DEFAULT_TABLE,
                  Path.cwd() / "aero_tables" / DEFAULT_TABLE]
    for p in candidates:
        if p.is_file():
            return p
    raise ConfigError("no default aero table: looked for " + ", ".join(map(str, candidates))
                      + "; build one with 'ductuav tables build' or pass --table PATH")


def load_flight_model(table=None, vehicle=None, *, accept_table_mismatch: bool = False,
                      **kwargs) -> FlightModel:
    """FlightModel from a table path (default :func:`default_table_path`) or AeroTable, and a
    vehicle file path (default the bundled D1A) or Vehicle. The table is checked against the
    vehicle (:func:`ductuav.tables.store.check_table_vehicle`): a ConfigError naming the keys
    that differ, unless ``accept_table_mismatch`` (recorded as the model's
    ``accepted_table_mismatch``); a :class:`StaleTableWarning` for an older table whose
    ``vehicle_sha256`` differs."""
    from ..tables import load_table
    from ..tables.store import check_table_vehicle
    from ..vehicle import Vehicle, load_vehicle
    if table is None:
        table = default_table_path()
    name = "in memory" if hasattr(table, "loads") else str(table)
    if not hasattr(table, "loads"):
        table = load_table(table)
    if not isinstance(vehicle, Vehicle):
        vehicle = load_vehicle(vehicle)
    accepted = check_table_vehicle(table, vehicle, name, accept=accept_table_mismatch)
    model = FlightModel(vehicle, table, **kwargs)
    model.accepted_table_mismatch = accepted
    return model
