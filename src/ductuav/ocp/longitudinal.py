"""The longitudinal subset of the 6-DOF model that the transition OCP optimises.

*Longitudinal subset of the 6-DOF model.* The OCP state (8), flown at a bank phi (a node
variable of the NLP), and its lift to the full state (:func:`lift_state`, heading north)::

    x_lon = (north, down, theta, u, w, q, Omega_front, Omega_aft)
    x_15  = (north, 0, down, quat(phi, theta, 0), u, w tan phi, w, 0, q, -q tan phi, Omega_f,
             Omega_a)

(the side speed w tan phi keeps the flight in the vertical plane, the yaw rate -q tan phi
keeps the heading) and d x_lon / dt = (xdot_15[0], xdot_15[2], q / cos phi, xdot_15[7],
xdot_15[9], xdot_15[11], xdot_15[13:15]) with xdot_15 = ``FlightModel.f(x_15, u, 0)`` (exact
for the lifted state: d theta/dt = q cos phi - r sin phi). Controls (5) are the model's:
omega_cmd_front, omega_cmd_aft, vane_common, vane_diff, tilt (tilt fixed or free). The
lateral-directional channels are held balanced by the vanes and the bank: the side speed,
roll and yaw rates picked up relative to the lifted plane flight, carried as states at the
nodes with one Radau defect per interval (L_k = L_{k-1} + dt Q_k(dv/dt, dp/dt, dr/dt) less
the interval's change of (w tan phi, 0, -q tan phi), Q_k the quadrature over interval k; a
running sum over all earlier intervals instead made the constraint Jacobian dense: N = 100
solve 10x slower), stay within +/- LATERAL_SPEED_BAND = 0.1 m/s and LATERAL_RATE_BAND =
0.02 rad/s, the bank follows the roll rate picked up (phi_{k+1} = phi_k + dt p_k), and
dv/dt = dp/dt = dr/dt = 0 at the final node; the counter-rotating torques differ at unequal
RPM, the rotor momentum couples q into roll, and the trims bank (-0.8 deg in hover, -4.4 deg
at 10 m/s on the shipped table) to carry the side force of the vanes that balance them.
Flown wings level (before session 10) the side force was left free: the N = 100 hover ->
10 m/s schedule drifted sideways 0.92 m/s in its open-loop re-simulation. (The first form of
the rate balance, each interval's quadrature exactly zero, made the constraints degenerate on
fine meshes, where the vanes must cancel the torque step of a motor transient inside one
short interval: the N = 100 hover -> 10 m/s solve ran out of iterations at 930 J with
multipliers ~1e8 and fell back to a 1880 J optimum; with the band it converges.)
"""

from __future__ import annotations

import casadi as ca
import numpy as np

LON_STATES: tuple[str, ...] = ("north", "down", "theta", "u", "w", "q", "omega_front",
                               "omega_aft")
N_LON = 8
N_U = 5
RPM = np.pi / 30.0


def lift_state(x8, phi=0.0):
    """Full state (15) of a longitudinal state (8) flown at bank ``phi`` [rad] (casadi or
    numpy, one column): heading north (psi = 0), attitude (phi, theta, 0), body velocity
    (u, w tan phi, w) so that the flight stays in the vertical plane (no east velocity) and
    body rates (0, q, -q tan phi) (no heading rate: d theta / dt = q / cos phi)."""
    if isinstance(x8, ca.SX | ca.MX | ca.DM) or isinstance(phi, ca.SX | ca.MX | ca.DM):
        cos, sin, tan, cat = ca.cos, ca.sin, ca.tan, ca.vertcat
    else:
        x8 = np.asarray(x8, float)
        cos, sin, tan, cat = np.cos, np.sin, np.tan, (lambda *a: np.array(a, float))
    th = x8[2]
    c, s = cos(th / 2), sin(th / 2)
    cp, sp, tp = cos(phi / 2), sin(phi / 2), tan(phi)
    return cat(x8[0], 0, x8[1], cp * c, sp * c, cp * s, -sp * s, x8[3], x8[4] * tp, x8[4], 0,
               x8[5], -x8[5] * tp, x8[6], x8[7])


def lift_states(X8, phi=None) -> np.ndarray:
    """(n, 8) -> (n, 15); ``phi`` (n,) the banks [rad] (None: level wings)."""
    X8 = np.atleast_2d(X8)
    phi = np.zeros(len(X8)) if phi is None else np.asarray(phi, float)
    return np.array([lift_state(x, b) for x, b in zip(X8, phi, strict=True)])


def restrict_state(x15) -> np.ndarray:
    """Longitudinal state (8) of a full state (pitch from the quaternion, 3-2-1)."""
    x = np.asarray(x15, float)
    q0, q1, q2, q3 = x[3:7]
    n = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    theta = np.arcsin(np.clip(2 * (q0 * q2 - q1 * q3) / n, -1, 1))
    return np.array([x[0], x[2], theta, x[7], x[9], x[11], x[13], x[14]])


def bank_angle(x15) -> float:
    """The bank phi [rad] of a full state (3-2-1 Euler angles of its quaternion)."""
    q0, q1, q2, q3 = np.asarray(x15, float)[3:7]
    return float(np.arctan2(2 * (q0 * q1 + q2 * q3), 1 - 2 * (q1 * q1 + q2 * q2)))


class LongitudinalDynamics:
    """casadi Functions of the longitudinal subset of a :class:`FlightModel` (SX, built once).

    ``node(x8, u5, phi) -> (xdot8, lat, power, power_front, power_aft)``: at bank phi
    (:func:`lift_state`), lat = (dv/dt, dp/dt, dr/dt) of the lifted state [m/s^2, rad/s^2],
    power [W]; ``rate(x8, u5)``: (Omega_c -
    Omega) / tau_m [rad/s^2] before the slew saturation (no table: cheap).
    """

    def __init__(self, model):
        self.model = model
        x = ca.SX.sym("x", N_LON)
        u = ca.SX.sym("u", N_U)
        phi = ca.SX.sym("phi")
        x15 = lift_state(x, phi)
        w0 = ca.DM.zeros(3)
        xd = model.f(x15, u, w0)
        y = model.outputs_fn(x15, u, w0)
        names = model.OUTPUT_NAMES
        pf, pa = y[names.index("power_front")], y[names.index("power_aft")]
        xdot8 = ca.vertcat(xd[0], xd[2], x[5] / ca.cos(phi), xd[7], xd[9], xd[11], xd[13],
                           xd[14])
        lat = ca.vertcat(xd[8], xd[10], xd[12])
        omega_c = model.motor_command(u[0:2])
        opts = {"cse": True}
        self.node = ca.Function("lon_node", [x, u, phi], [xdot8, lat, pf + pa, pf, pa],
                                ["x", "u", "phi"], ["xdot", "lat", "power", "power_front",
                                                    "power_aft"], opts)
        self.rate = ca.Function("lon_rate", [x, u], [(omega_c - x[6:8]) / model.tau_m],
                                ["x", "u"], ["rate"])
        self._compiled = None

    def compiled_node(self) -> ca.Function:
        """``node`` and its Jacobian compiled to C (:func:`ductuav.dynamics.compiled.
        compiled_function`: ~2.6x faster Jacobians; first derivatives only, for L-BFGS);
        the SX ``node`` when no C compiler is available."""
        if self._compiled is None:
            from ..dynamics.compiled import CompileError, compiled_function
            try:
                self._compiled = compiled_function(self.node)
            except CompileError:
                self._compiled = self.node
        return self._compiled


__all__ = ["LON_STATES", "LongitudinalDynamics", "N_LON", "N_U", "RPM", "bank_angle",
           "lift_state", "lift_states", "restrict_state"]
