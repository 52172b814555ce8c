"""The longitudinal subset of the 6-DOF model that the transition OCP optimises.

*Longitudinal subset of the 6-DOF model.* The OCP state (8) and its lift to the full state::

    x_lon = (north, down, theta, u, w, q, Omega_front, Omega_aft)
    x_15  = (north, 0, down, cos(theta/2), 0, sin(theta/2), 0, u, 0, w, 0, q, 0, Omega_f, Omega_a)

and d x_lon / dt = (xdot_15[0], xdot_15[2], q, xdot_15[7], xdot_15[9], xdot_15[11],
xdot_15[13:15]) with xdot_15 = ``FlightModel.f(x_15, u, 0)`` (exact for phi = psi = 0: d
theta/dt = q). Controls (5) are the model's: omega_cmd_front, omega_cmd_aft, vane_common,
vane_diff, tilt (tilt fixed or free). The lateral-directional channels are held balanced by the
vanes: the roll and yaw rates picked up, carried as states at the nodes with one Radau defect
per interval, p_k = p_{k-1} + dt Q_k(dp/dt) with Q_k the quadrature over interval k (r_k the
same; a running sum over all earlier intervals instead made the constraint Jacobian dense:
N = 100 solve 10x slower), stay within +/- LATERAL_RATE_BAND = 0.02 rad/s, and
dp/dt = dr/dt = 0 at the final node; the counter-rotating torques differ at unequal RPM and the
rotor momentum couples q into roll. (The first form, each interval's quadrature exactly zero,
made the constraints degenerate on fine meshes, where the vanes must cancel the torque step
of a motor transient inside one short interval: the N = 100 hover -> 10 m/s solve ran out of
iterations at 930 J with multipliers ~1e8 and fell back to a 1880 J optimum; with the band it
converges to 901 J in 73 iterations.) dv/dt is left free (a small side force, seen in the
re-simulation).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

LON_STATES: tuple[str, ...] = ("north", "down", "theta", "u", "w", "q", "omega_front",
                               "omega_aft")
N_LON = 8
N_U = 5
RPM = np.pi / 30.0


def lift_state(x8):
    """Full state (15) of a longitudinal state (8) (casadi or numpy, one column)."""
    if isinstance(x8, ca.SX | ca.MX | ca.DM):
        th = x8[2]
        return ca.vertcat(x8[0], 0, x8[1], ca.cos(th / 2), 0, ca.sin(th / 2), 0, x8[3], 0,
                          x8[4], 0, x8[5], 0, x8[6], x8[7])
    x = np.asarray(x8, float)
    th = x[2]
    return np.array([x[0], 0, x[1], np.cos(th / 2), 0, np.sin(th / 2), 0, x[3], 0, x[4], 0,
                     x[5], 0, x[6], x[7]])


def lift_states(X8) -> np.ndarray:
    """(n, 8) -> (n, 15)."""
    return np.array([lift_state(x) for x in np.atleast_2d(X8)])


def restrict_state(x15) -> np.ndarray:
    """Longitudinal state (8) of a full state (pitch from the quaternion, 3-2-1)."""
    x = np.asarray(x15, float)
    q0, q1, q2, q3 = x[3:7]
    n = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    theta = np.arcsin(np.clip(2 * (q0 * q2 - q1 * q3) / n, -1, 1))
    return np.array([x[0], x[2], theta, x[7], x[9], x[11], x[13], x[14]])


class LongitudinalDynamics:
    """casadi Functions of the longitudinal subset of a :class:`FlightModel` (SX, built once).

    ``node(x8, u5) -> (xdot8, lat, power, power_front, power_aft)``: lat = (dv/dt, dp/dt,
    dr/dt) of the lifted state [m/s^2, rad/s^2], power [W]; ``rate(x8, u5)``: (Omega_c -
    Omega) / tau_m [rad/s^2] before the slew saturation (no table: cheap).
    """

    def __init__(self, model):
        self.model = model
        x = ca.SX.sym("x", N_LON)
        u = ca.SX.sym("u", N_U)
        x15 = lift_state(x)
        w0 = ca.DM.zeros(3)
        xd = model.f(x15, u, w0)
        y = model.outputs_fn(x15, u, w0)
        names = model.OUTPUT_NAMES
        pf, pa = y[names.index("power_front")], y[names.index("power_aft")]
        xdot8 = ca.vertcat(xd[0], xd[2], x[5], xd[7], xd[9], xd[11], xd[13], xd[14])
        lat = ca.vertcat(xd[8], xd[10], xd[12])
        omega_c = model.motor_command(u[0:2])
        opts = {"cse": True}
        self.node = ca.Function("lon_node", [x, u], [xdot8, lat, pf + pa, pf, pa],
                                ["x", "u"], ["xdot", "lat", "power", "power_front",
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


__all__ = ["LON_STATES", "LongitudinalDynamics", "N_LON", "N_U", "RPM", "lift_state",
           "lift_states", "restrict_state"]
