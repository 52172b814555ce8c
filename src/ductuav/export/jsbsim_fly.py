"""Fly an exported aircraft (:mod:`ductuav.export.jsbsim`) in the ``jsbsim`` package.

``ductuav jsbsim trim`` sets JSBSim's state and controls to a trim of ``ductuav trim`` and reads
JSBSim's accelerations there (they should vanish); ``ductuav jsbsim run`` flies a scenario
file's inputs from its trim and records the response. SI in and out; the conversion to
JSBSim's English units happens here (:func:`set_state`, :func:`read_state`) and in the XML.

Time alignment with ``ductuav simulate`` (RK4, controls held over each step): JSBSim's
``run()`` first integrates with the derivatives of the previous frame and then evaluates the
FCS and the forces at the new state; the controls of sample n + 1 are therefore set before
the ``run()`` that produces the state at t_{n+1}, so that the derivative at (x_n, u_n) drives
the step from t_n, as in RK4. The motor lag in JSBSim is Tustin-discretised, which reads its
input samples as a piecewise-linear signal; the fan-speed commands are therefore given to it as
the mean of consecutive held samples, (u_n + u_{n+1}) / 2, whose trapezoid integral over each
step equals the held command's (a step then starts at the same instant as in RK4; without
this the JSBSim fan speeds lead ours by half a step).
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import ConfigError, DuctUAVError
from .jsbsim import FT, SLUG_FT3

#: JSBSim integrator codes (FGPropagate: 1 Euler, 2 trapezoidal, 3 AB2, 4 AB3, 5 AB4)
INTEGRATORS = {"euler": 1, "trapezoidal": 2, "ab2": 3, "ab3": 4, "ab4": 5}
_RPM = 30.0 / math.pi


def _jsbsim():
    try:
        import jsbsim
    except ImportError:
        raise DuctUAVError("the jsbsim package is not installed (pip install "
                           "'ductuav[jsbsim]')") from None
    return jsbsim


def aircraft_name(out_dir: str | Path) -> str:
    """The aircraft name recorded in ``out_dir/ductuav_jsbsim.json``."""
    rec = Path(out_dir) / "ductuav_jsbsim.json"
    if not rec.is_file():
        raise ConfigError(f"{out_dir}: not an exported JSBSim aircraft (no ductuav_jsbsim.json;"
                          " write one with 'ductuav export jsbsim')")
    try:
        return str(json.loads(rec.read_text())["name"])
    except (json.JSONDecodeError, KeyError, TypeError) as exc:
        raise ConfigError(f"{rec}: bad or missing field 'name' ({exc})") from None


def load_fdm(out_dir: str | Path, dt: float, integrator: str = "ab3"):
    """A ``jsbsim.FGFDMExec`` with the exported aircraft in ``out_dir`` loaded, time step dt
    [s], rates and positions integrated by ``integrator`` (:data:`INTEGRATORS`)."""
    if integrator not in INTEGRATORS:
        raise ConfigError(f"integrator {integrator!r} is not one of {', '.join(INTEGRATORS)}")
    if not 1e-5 <= dt <= 0.1:
        raise ConfigError(f"dt = {dt} s outside [1e-5, 0.1]")
    os.environ.setdefault("JSBSIM_DEBUG", "0")      # read by FGFDMExec: no console chatter
    jsbsim = _jsbsim()
    name = aircraft_name(out_dir)
    ac = Path(out_dir).absolute() / "aircraft"
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(str(ac))
    fdm.set_engine_path(str(ac))
    fdm.set_systems_path(str(ac))
    fdm.set_dt(dt)      # before loading: the FCS filters compute their coefficients from it
    if not fdm.load_model(name):
        raise ConfigError(f"{ac / name / (name + '.xml')}: JSBSim could not load the aircraft")
    code = INTEGRATORS[integrator]
    for p in ("rate/rotational", "rate/translational", "position/rotational",
              "position/translational"):
        fdm[f"simulation/integrator/{p}"] = code
    fdm["simulation/gravity-model"] = 0
    return fdm


def set_controls(fdm, u) -> None:
    """Controls u (5, SI: rad/s, rad) -> the aircraft's fcs command properties."""
    fdm["fcs/front-rpm-cmd"] = float(u[0]) * _RPM
    fdm["fcs/aft-rpm-cmd"] = float(u[1]) * _RPM
    fdm["fcs/vane-common-cmd-rad"] = float(u[2])
    fdm["fcs/vane-diff-cmd-rad"] = float(u[3])
    fdm["fcs/tilt-cmd-rad"] = float(u[4])


def set_state(fdm, x, u, altitude: float = 0.0, rho: float | None = None) -> None:
    """Initial condition from our state x (15) and controls u (5) [SI], then ``run_ic``.

    The fan speeds start at the clipped commands (JSBSim's lag starts at its input): x's fan
    speeds must equal them (a trim state does)."""
    import casadi as ca

    from ..dynamics.rigid_body import euler_from_quat
    x = np.asarray(x, float)
    phi, theta, psi = (float(v) for v in euler_from_quat(ca.DM(x[3:7])))
    fdm["ic/h-sl-ft"] = (altitude - x[2]) / FT
    fdm["ic/lat-geod-deg"] = 0.0
    fdm["ic/long-gc-deg"] = 0.0
    fdm["ic/phi-rad"], fdm["ic/theta-rad"], fdm["ic/psi-true-rad"] = phi, theta, psi
    for i, c in enumerate("uvw"):
        fdm[f"ic/{c}-fps"] = x[7 + i] / FT
    for i, c in enumerate("pqr"):
        fdm[f"ic/{c}-rad_sec"] = x[10 + i]
    set_controls(fdm, u)
    if not fdm.run_ic():
        raise DuctUAVError("JSBSim: run_ic failed")
    if rho is not None:
        # match the flight model's constant density at the start: a temperature offset of
        # the standard atmosphere (rho ~ 1/T at the same pressure), JSBSim's delta-T in Rankine
        r0 = fdm["atmosphere/rho-slugs_ft3"] * SLUG_FT3
        t0 = fdm["atmosphere/T-R"]
        fdm["atmosphere/delta-T"] = fdm["atmosphere/delta-T"] + t0 * (r0 / rho - 1.0)
        if not fdm.run_ic():
            raise DuctUAVError("JSBSim: run_ic failed")


def accelerations(fdm) -> np.ndarray:
    """(du, dv, dw) [m/s^2] and (dp, dq, dr) [rad/s^2], body axes, from JSBSim."""
    lin = [fdm[f"accelerations/{c}dot-ft_sec2"] * FT for c in "uvw"]
    ang = [fdm[f"accelerations/{c}dot-rad_sec2"] for c in "pqr"]
    return np.array(lin + ang)


def read_state(fdm) -> dict[str, float]:
    """Attitude [rad], body rates [rad/s], body velocity [m/s], fan speeds [rad/s]."""
    out = {n: fdm[f"attitude/{n}-rad"] for n in ("phi", "theta", "psi")}
    out.update({c: fdm[f"velocities/{c}-rad_sec"] for c in "pqr"})
    out.update({c: fdm[f"velocities/{c}-fps"] * FT for c in "uvw"})
    out["omega_front"] = fdm["fcs/front-rpm"] / _RPM
    out["omega_aft"] = fdm["fcs/aft-rpm"] / _RPM
    return out


@dataclass(frozen=True)
class TrimCheck:
    """JSBSim's accelerations at our trim state: ``jsbsim`` (6,) (m/s^2, rad/s^2), ``ours``
    (6,) from the flight model at the same state, the trim."""

    speed: float
    jsbsim: np.ndarray
    ours: np.ndarray
    trim: object = field(repr=False)

    @property
    def linear_max(self) -> float:
        return float(np.max(np.abs(self.jsbsim[:3])))

    @property
    def angular_max(self) -> float:
        return float(np.max(np.abs(self.jsbsim[3:])))

    def to_dict(self) -> dict:
        names = ("du_m_s2", "dv_m_s2", "dw_m_s2", "dp_rad_s2", "dq_rad_s2", "dr_rad_s2")
        return {"speed_m_s": self.speed, "rpm_front": self.trim.rpm_front,
                "rpm_aft": self.trim.rpm_aft,
                "theta_deg": math.degrees(self.trim.theta),
                "jsbsim": dict(zip(names, self.jsbsim.tolist(), strict=True)),
                "ductuav": dict(zip(names, self.ours.tolist(), strict=True)),
                "linear_max_m_s2": self.linear_max, "angular_max_rad_s2": self.angular_max}


def check_trim(model, out_dir, speed: float = 0.0, *, climb: float = 0.0, tilt: float = 0.0,
               dt: float = 0.005) -> TrimCheck:
    """Trim our model (``trim_point``: cold, else continued from hover), set JSBSim to that
    state, return both accelerations."""
    from ..dynamics.rigid_body import RATE, VEL
    from ..dynamics.trim import trim_point
    tr = trim_point(model, speed, climb, tilt=tilt)
    fdm = load_fdm(out_dir, dt)
    set_state(fdm, tr.state, tr.control, rho=model.rho)
    xd = model.xdot(tr.state, tr.control)
    ours = np.concatenate([xd[VEL], xd[RATE]])
    return TrimCheck(float(speed), accelerations(fdm), ours, tr)


@dataclass(frozen=True, eq=False)
class JSBSimRun:
    """A JSBSim flight: t (N+1,) [s], states: :func:`read_state` names -> (N+1,) arrays (SI),
    u (N+1, 5) the controls flown, wall_s: seconds spent in ``run()``."""

    t: np.ndarray
    states: dict
    u: np.ndarray
    wall_s: float

    def columns(self) -> dict[str, np.ndarray]:
        s, d = self.states, np.degrees
        return {"time_s": self.t, "roll_deg": d(s["phi"]), "pitch_deg": d(s["theta"]),
                "yaw_deg": d(s["psi"]), "p_dps": d(s["p"]), "q_dps": d(s["q"]),
                "r_dps": d(s["r"]), "u_m_s": s["u"], "v_m_s": s["v"], "w_m_s": s["w"],
                "rpm_front": s["omega_front"] * _RPM, "rpm_aft": s["omega_aft"] * _RPM,
                "rpm_cmd_front": self.u[:, 0] * _RPM, "rpm_cmd_aft": self.u[:, 1] * _RPM,
                "vane_common_deg": d(self.u[:, 2]), "vane_diff_deg": d(self.u[:, 3]),
                "tilt_deg": d(self.u[:, 4])}


def fly(out_dir, x0, U, dt: float, *, integrator: str = "ab3",
        rho: float | None = None) -> JSBSimRun:
    """Fly controls U (N+1, 5) [SI] from x0 (a trim state) at step dt; N JSBSim steps; rho
    [kg/m^3]: JSBSim's density at the start (default its standard atmosphere's)."""
    U = np.asarray(U, float)
    fdm = load_fdm(out_dir, dt, integrator)
    set_state(fdm, x0, U[0], rho=rho)
    n = U.shape[0] - 1
    names = tuple(read_state(fdm))
    rec = {k: np.empty(n + 1) for k in names}
    for k, v in read_state(fdm).items():
        rec[k][0] = v
    wall = 0.0
    for i in range(n):
        u = U[i + 1].copy()
        u[:2] = 0.5 * (U[i, :2] + U[i + 1, :2])     # the motor lag's Tustin sample
        set_controls(fdm, u)
        t0 = time.perf_counter()
        fdm.run()
        wall += time.perf_counter() - t0
        for k, v in read_state(fdm).items():
            rec[k][i + 1] = v
    bad = [k for k, v in rec.items() if not np.all(np.isfinite(v))]
    if bad:
        raise DuctUAVError(f"JSBSim flight diverged (non-finite {', '.join(bad)})")
    return JSBSimRun(np.arange(n + 1) * dt, rec, U, wall)


def fly_scenario(scenario, out_dir, model=None, *, integrator: str = "ab3"):
    """Trim as the scenario says, fly its inputs in JSBSim. Returns (JSBSimRun, trim).
    Turbulence, the steady wind and the SAS are not flown (ConfigError if the scenario has
    them)."""
    from ..dynamics.scenario import initial_state, load_scenario
    from ..dynamics.simulate import control_history
    if not hasattr(scenario, "signals"):
        scenario = load_scenario(scenario)
    if scenario.kind != "simulation":
        raise ConfigError(f"{scenario.source}: jsbsim run needs a simulation scenario")
    present = {"turbulence": scenario.turbulence is not None, "sas": scenario.sas is not None,
               "wind": any(scenario.wind_n)}
    for what in (w for w, there in present.items() if there):
        raise ConfigError(f"{scenario.source}: [{what}] is not exported to JSBSim; "
                          "remove it to fly the scenario there")
    if model is None:
        from ..dynamics.vehicle_model import load_flight_model
        model = load_flight_model(scenario.table)
    x0, u0, tr = initial_state(model, scenario.initial)
    if tr is None or scenario.initial.perturbation:
        raise ConfigError(f"{scenario.source}: jsbsim run starts from an unperturbed trim "
                          "([initial] mode = 'trim', no perturbation)")
    n = round(scenario.duration / scenario.dt)
    t = np.arange(n + 1) * scenario.dt
    U = control_history(u0, scenario.signals, t)
    return fly(out_dir, x0, U, scenario.dt, integrator=integrator, rho=model.rho), tr


def compare(run: JSBSimRun, sim) -> dict[str, float]:
    """Max |JSBSim - ductuav| / max |ductuav response| of the body rates and attitude (the
    response: the change from the initial value), same time samples. ``attitude``: the angle
    of the rotation between the two attitudes over the largest rotation from the initial one
    (well defined everywhere; phi and psi alone are not near theta = +/-90 deg)."""
    import casadi as ca
    from scipy.spatial.transform import Rotation

    from ..dynamics.rigid_body import euler_from_quat
    if run.t.size != sim.t.size or not np.allclose(run.t, sim.t):
        raise ConfigError("compare: the runs have different time samples")
    eul = np.array([[float(v) for v in euler_from_quat(ca.DM(q))] for q in sim.x[:, 3:7]])
    ours = {"p": sim.x[:, 10], "q": sim.x[:, 11], "r": sim.x[:, 12],
            "phi": eul[:, 0], "theta": eul[:, 1], "psi": eul[:, 2]}
    out = {}
    for k, a in ours.items():
        b = run.states[k]
        if k in ("phi", "psi"):                          # wrapped to +/-pi
            b = a + np.angle(np.exp(1j * (b - a)))
        peak = float(np.max(np.abs(a - a[0])))
        out[k] = float(np.max(np.abs(b - a)) / peak) if peak > 1e-9 else float("nan")
        out[k + "_peak"] = peak
    R_ours = Rotation.from_euler("ZYX", eul[:, ::-1])
    R_jsb = Rotation.from_euler("ZYX", np.stack([run.states[k] for k in ("psi", "theta", "phi")],
                                                axis=1))
    peak = float(np.max((R_ours[0].inv() * R_ours).magnitude()))
    out["attitude"] = (float(np.max((R_ours.inv() * R_jsb).magnitude())) / peak
                       if peak > 1e-9 else float("nan"))
    out["attitude_peak"] = peak
    return out
