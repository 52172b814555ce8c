"""State layout, quaternion kinematics and Newton-Euler equations with rotor angular momentum.

Frames: NED earth axes ``_n`` (x north, y east, z down; flat, non-rotating earth), body axes
``_b`` (x forward, y right, z down), origin of the state at the vehicle CG.

State vector x (15), SI units::

    0:3   p_n   = (north, east, down) position of the CG [m]
    3:7   q     = (q0, q1, q2, q3) unit quaternion, scalar first, body -> NED
                  (v_n = C_bn(q) v_b)
    7:10  v_b   = (u, v, w) CG velocity w.r.t. the earth, body axes [m/s]
    10:13 w_b   = (p, q, r) body angular velocity [rad/s]
    13:15 Omega = (Omega_front, Omega_aft) fan speeds [rad/s], > 0 (spin sense from the file)

Equations (Stevens & Lewis, *Aircraft Control and Simulation*, 3rd ed., eqs. 1.8-1.9, with the
rotor angular momentum of eq. 1.7-4 / Etkin, *Dynamics of Atmospheric Flight*, 5.8)::

    dp_n/dt  = C_bn v_b
    dq/dt    = 1/2 q (x) (0, w_b) + k_q (1 - |q|^2) q                      (norm drift term)
    m dv_b/dt = F_b + m C_bn^T g_n - m w_b x v_b                           (g_n = (0, 0, g))
    I dw_b/dt = M_b - w_b x (I w_b + h_r) - dh_r/dt|_b

with F_b, M_b the external (aero + effector) force and moment about the CG, and the rotor
angular momentum relative to the body h_r = sum_i s_i J_r Omega_i z_h,i (s_i = +1 "cw" seen
from above, -1 "ccw"; z_h,i the shaft axis in body axes), dh_r/dt = sum_i s_i J_r dOmega_i/dt
z_h,i (the reaction torque of the motors accelerating the rotors). The counter-rotating aero
torques enter through M_b (the table's per-fan Mz); the motor torque is internal.

The quaternion term ``k_q (1 - |q|^2) q`` (k_q [1/s]) drives |q| back to 1 without changing the
attitude (it is along q): d|q|^2/dt = 2 k_q (1 - |q|^2) |q|^2.

Every function here is written with casadi operations so it takes numbers, SX or MX (no
Python branching on values); evaluate numerically through a casadi Function.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

#: Index slices of the state vector.
POS = slice(0, 3)
QUAT = slice(3, 7)
VEL = slice(7, 10)
RATE = slice(10, 13)
FAN = slice(13, 15)
N_STATE = 15
STATE_NAMES: tuple[str, ...] = ("north", "east", "down", "q0", "q1", "q2", "q3", "u", "v", "w",
                                "p", "q", "r", "omega_front", "omega_aft")
G0 = 9.80665  # standard gravity [m/s^2]


def skew(a):
    """Cross-product matrix [a]x (a x b = skew(a) b)."""
    return ca.vertcat(ca.horzcat(0, -a[2], a[1]), ca.horzcat(a[2], 0, -a[0]),
                      ca.horzcat(-a[1], a[0], 0))


def cross(a, b):
    return ca.vertcat(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                      a[0] * b[1] - a[1] * b[0])


def quat_mul(a, b):
    """Hamilton product a (x) b, scalar first."""
    a0, av = a[0], a[1:4]
    b0, bv = b[0], b[1:4]
    return ca.vertcat(a0 * b0 - ca.dot(av, bv), a0 * bv + b0 * av + cross(av, bv))


def dcm_from_quat(q):
    """C_bn: body -> NED rotation matrix of the unit quaternion q = (q0, q1, q2, q3).

    Normalised by |q|^2 so that C is orthogonal even while |q| drifts (the kinematics correct
    the drift; C stays a rotation).
    """
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    n = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    return ca.vertcat(
        ca.horzcat(q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3),
                   2 * (q1 * q3 + q0 * q2)),
        ca.horzcat(2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3,
                   2 * (q2 * q3 - q0 * q1)),
        ca.horzcat(2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1),
                   q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3),
    ) / n


def quat_from_euler(phi, theta, psi):
    """Quaternion body -> NED of the 3-2-1 Euler angles (yaw psi, pitch theta, roll phi) [rad]."""
    cph, sph = ca.cos(phi / 2), ca.sin(phi / 2)
    cth, sth = ca.cos(theta / 2), ca.sin(theta / 2)
    cps, sps = ca.cos(psi / 2), ca.sin(psi / 2)
    return ca.vertcat(cph * cth * cps + sph * sth * sps, sph * cth * cps - cph * sth * sps,
                      cph * sth * cps + sph * cth * sps, cph * cth * sps - sph * sth * cps)


def euler_from_quat(q):
    """(phi, theta, psi) [rad] of a quaternion (3-2-1; theta clipped to +/-90 deg)."""
    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]
    n = q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3
    phi = ca.atan2(2 * (q0 * q1 + q2 * q3), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3)
    s = ca.fmin(ca.fmax(2 * (q0 * q2 - q1 * q3) / n, -1.0), 1.0)
    theta = ca.asin(s)
    psi = ca.atan2(2 * (q0 * q3 + q1 * q2), q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3)
    return phi, theta, psi


def quat_derivative(q, w_b, k_q=1.0):
    """dq/dt = 1/2 q (x) (0, w_b) + k_q (1 - |q|^2) q   [1/s]."""
    qw = ca.vertcat(0, w_b)
    return 0.5 * quat_mul(q, qw) + k_q * (1 - ca.dot(q, q)) * q


def rigid_body_derivative(x13, F_b, M_b, mass, inertia, h_r=None, hdot_r=None, g=G0,
                          k_q=1.0):
    """Newton-Euler derivative of the 13 rigid-body states (position .. rates).

    x13: (p_n, q, v_b, w_b); F_b [N], M_b [N m] external force (without gravity) and moment
    about the CG, body axes; mass [kg]; inertia: (3,) principal moments or (3, 3) tensor about
    the CG [kg m^2]; h_r [N m s] rotor angular momentum relative to the body and hdot_r its body
    rate of change [N m] (default 0); g [m/s^2] (0 for a torque-free, force-free body).
    """
    q = x13[3:7]
    v_b = x13[7:10]
    w_b = x13[10:13]
    inertia = np.asarray(inertia, float)
    J = np.diag(inertia) if inertia.ndim == 1 else inertia
    J_inv = np.linalg.inv(J)
    h_r = ca.DM.zeros(3) if h_r is None else h_r
    hdot_r = ca.DM.zeros(3) if hdot_r is None else hdot_r
    C = dcm_from_quat(q)
    g_b = ca.mtimes(C.T, ca.DM([0.0, 0.0, g]))
    pdot = ca.mtimes(C, v_b)
    qdot = quat_derivative(q, w_b, k_q)
    vdot = F_b / mass + g_b - cross(w_b, v_b)
    H_b = ca.mtimes(ca.DM(J), w_b) + h_r
    wdot = ca.mtimes(ca.DM(J_inv), M_b - cross(w_b, H_b) - hdot_r)
    return ca.vertcat(pdot, qdot, vdot, wdot)


def kinetic_energy(x13, mass, inertia):
    """T = 1/2 m |v|^2 + 1/2 w.I w [J] (numpy, principal inertia)."""
    x = np.asarray(x13, float)
    return 0.5 * mass * x[7:10] @ x[7:10] + 0.5 * np.sum(np.asarray(inertia) * x[10:13] ** 2)


def dcm_of_state(x) -> np.ndarray:
    """C_bn (3, 3) of a state's quaternion x[3:7] (numpy)."""
    return np.asarray(ca.DM(dcm_from_quat(ca.DM(np.asarray(x, float)[3:7]))))


def angular_momentum_n(x13, inertia):
    """Angular momentum about the CG in NED axes, C_bn I w [N m s] (numpy)."""
    x = np.asarray(x13, float)
    return dcm_of_state(x) @ (np.asarray(inertia) * x[10:13])
