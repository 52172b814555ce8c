"""Verification of the BEMT: analytic momentum-theory limits and CCBlade.jl's reference outputs.

* Ideal twist theta = theta_tip R / r, constant chord, thin airfoil (cl = 2 pi alpha, cd = 0),
  no tip loss: uniform inflow with lambda^2 + (sigma a / 8) lambda - sigma a theta_tip / 8 = 0
  (small angles; Leishman, Principles of Helicopter Aerodynamics, 2nd ed., sec. 3.3) and the
  ideal induced power T^1.5 / sqrt(2 rho A) (kappa = 1). Both within 1 %.
* Constant chord, constant cl = CL (any alpha), cd = 0, no tip loss, no swirl: the annulus
  balance sin^2 phi = (sigma' CL / 4) cos phi has the closed form cos phi = (sqrt(k^2 + 4) - k)
  / 2, k = sigma' CL / 4 (exact); in the small-angle limit v_i = Omega sqrt(N_b c CL r / 8 pi)
  and the induced power over the ideal power is kappa = (T^1.5 / sqrt(2 rho A)) ^ -1 P, with
  T ~ (R^3 - r_h^3) / 3 and P ~ (R^3.5 - r_h^3.5) / 3.5 (1.0498 without a hub). Within 1 %.
* CCBlade.jl (byuflowlab/CCBlade.jl, test/runtests.jl, "verification: propellers", itself
  checked against the blade-element propeller script of aerodynamics4students.com): D = 1.6 m,
  two blades, chord 0.10 m, pitch 1 m, cl = 6.2 alpha, cd = 0.008 - 0.003 cl + 0.01 cl^2,
  2100 RPM, 11 stations r = R/10 .. R summed as rectangles, no tip or hub loss, with swirl.
  Thrust and torque at V = 1 .. 30 m/s, CT, CQ and efficiency at 20 m/s, and the cambered
  variant (cl = 6.2 (alpha + 3 deg)) at 5 m/s with its station-4 outputs. Required within 2 %;
  asserted within 1e-4 (the agreement is about 2e-6, CCBlade's stated solver tolerance).
"""

import numpy as np
import pytest

from ductuav.rotor.bemt import solve_bemt
from ductuav.rotor.disk import DiskGrid, disk_grid
from ductuav.vehicle import Rotor

RHO = 1.225


class LinearPolar:
    """cl = a (alpha - alpha0), cd = d0 + d1 cl + d2 cl^2 (no Reynolds dependence)."""

    def __init__(self, a=2 * np.pi, alpha0=0.0, d=(0.0, 0.0, 0.0)):
        self.a, self.alpha0, self.d = a, alpha0, d

    def coefficients(self, alpha, reynolds=None):
        cl = self.a * (np.asarray(alpha, dtype=float) - self.alpha0)
        return cl, self.d[0] + self.d[1] * cl + self.d[2] * cl * cl


class ConstantLift:
    """cl = CL at every alpha, cd = 0."""

    def __init__(self, cl):
        self.cl = cl

    def coefficients(self, alpha, reynolds=None):
        a = np.asarray(alpha, dtype=float)
        return np.full_like(a, self.cl), np.zeros_like(a)


def _rotor(R, hub, blades, chord, theta_of_r, polar, n=200):
    r = np.linspace(hub, R, n)
    return Rotor(R, hub, blades, r, np.full_like(r, chord), theta_of_r(r), polar)


# ------------------------------------------------------------ analytic momentum-theory limits


def test_ideal_twist_uniform_inflow_thrust_and_power_from_momentum_theory():
    R, hub, Nb, c, th_tip, omega = 0.5, 0.125, 2, 0.03, np.radians(6.0), 200.0
    rotor = _rotor(R, hub, Nb, c, lambda r: th_tip * R / r, LinearPolar())
    grid = disk_grid(hub, R, 200, 8, spacing="uniform")
    res = solve_bemt(rotor, grid, omega, tip_loss=False, swirl=False)
    sa8 = Nb * c / (np.pi * R) * 2 * np.pi / 8.0
    lam = 0.5 * (-sa8 + np.sqrt(sa8**2 + 4 * sa8 * th_tip))
    area = np.pi * (R**2 - hub**2)
    T_mt = 2 * RHO * area * (lam * omega * R) ** 2
    assert res.thrust == pytest.approx(T_mt, rel=0.01)
    assert res.v_i == pytest.approx(np.full_like(res.v_i, lam * omega * R), rel=0.01)
    P_ideal = res.thrust**1.5 / np.sqrt(2 * RHO * area)
    assert res.power == pytest.approx(P_ideal, rel=0.01)  # cd = 0: all power is induced


def test_constant_lift_closed_form_annuli_and_induced_power_factor():
    R, hub, Nb, c, CL, omega = 0.5, 0.05, 3, 0.025, 0.6, 150.0
    rotor = _rotor(R, hub, Nb, c, lambda r: np.full_like(r, 0.1), ConstantLift(CL))
    grid = disk_grid(hub, R, 400, 8, spacing="uniform")
    res = solve_bemt(rotor, grid, omega, tip_loss=False, swirl=False)
    r = grid.r
    k = Nb * c * CL / (8 * np.pi * r)                   # sigma' CL / 4
    cphi = 0.5 * (np.sqrt(k * k + 4) - k)               # exact annulus solution
    np.testing.assert_allclose(np.cos(res.phi), cphi, rtol=1e-10)
    dT = 0.5 * RHO * Nb * c * CL * (omega * r) ** 2 / cphi * grid.dr
    assert res.thrust == pytest.approx(dT.sum(), rel=1e-9)
    # momentum theory (small angles): T and P as integrals of v ~ r^1/2
    T_mt = Nb * RHO * omega**2 * c * CL * (R**3 - hub**3) / 6
    assert res.thrust == pytest.approx(T_mt, rel=0.01)
    area = np.pi * (R**2 - hub**2)
    kappa = ((4 / 3.5) * (R**3.5 - hub**3.5) * np.sqrt(2 * area / np.pi)
             / ((4 / 3) * (R**3 - hub**3)) ** 1.5)
    assert 1.04 < kappa < 1.06
    P_ideal = res.thrust**1.5 / np.sqrt(2 * RHO * area)
    assert res.power / P_ideal == pytest.approx(kappa, rel=0.01)


# ------------------------------------------------------------ CCBlade.jl reference outputs

CCB_T = 1e3 * np.array([
    1.045361193032356, 1.025630300048415, 1.005234466788998, 0.984163367036026,
    0.962407923825140, 0.939960208707079, 0.916813564966455, 0.892962691000145,
    0.868403981825492, 0.843134981103815, 0.817154838249790, 0.790463442573673,
    0.763063053839278, 0.734956576558370, 0.706148261507327, 0.676643975451150,
    0.646450304160057, 0.615575090105131, 0.584027074365864, 0.551815917391907,
    0.518952127358381, 0.485446691671386, 0.451311288662196, 0.416557935286392,
    0.381199277009438, 0.345247916141561, 0.308716772800348, 0.271618894441869,
    0.233967425339051, 0.195775319296371])
CCB_Q = 1e2 * np.array([
    0.803638686218187, 0.806984572453978, 0.809709290183008, 0.811743686838315,
    0.813015017103876, 0.813446921530685, 0.812959654049620, 0.811470393912576,
    0.808893852696513, 0.805141916379142, 0.800124489784850, 0.793748780791057,
    0.785921727832179, 0.776548246109426, 0.765532528164390, 0.752778882688809,
    0.738190986274448, 0.721673076180745, 0.703129918771009, 0.682467282681955,
    0.659592296506578, 0.634413303042323, 0.606840565246423, 0.576786093366321,
    0.544164450503912, 0.508891967461804, 0.470887571011192, 0.430072787279711,
    0.386371788290446, 0.339711042057184])
CCB_OMEGA = 2100 * np.pi / 30
CCB_D = 1.6


def ccblade_propeller(alpha0=0.0):
    """The CCBlade.jl verification propeller: annuli centred on its 11 stations, each of width
    dr (its rectangle sum), exact pitch atan(1 m / 2 pi r) at every station."""
    R = CCB_D / 2
    r = np.linspace(R / 10, R, 11)
    dr = r[1] - r[0]
    edges = np.r_[r - dr / 2, r[-1] + dr / 2]
    nodes = np.sort(np.r_[edges, r])
    polar = LinearPolar(6.2, alpha0, (0.008, -0.003, 0.01))
    rotor = Rotor(edges[-1], edges[0], 2, nodes, np.full_like(nodes, 0.10),
                  np.arctan(1.0 / (2 * np.pi * nodes)), polar)
    return rotor, DiskGrid(edges, 8)


def test_ccblade_propeller_thrust_and_torque_over_speed():
    rotor, grid = ccblade_propeller()
    for V, T_ref, Q_ref in zip(range(1, 31), CCB_T, CCB_Q, strict=True):
        res = solve_bemt(rotor, grid, CCB_OMEGA, float(V), tip_loss=False, swirl=True)
        assert res.thrust == pytest.approx(T_ref, rel=1e-4), V
        assert res.torque == pytest.approx(Q_ref, rel=1e-4), V


def test_ccblade_propeller_coefficients_at_20_m_s():
    rotor, grid = ccblade_propeller()
    res = solve_bemt(rotor, grid, CCB_OMEGA, 20.0, tip_loss=False, swirl=True)
    n = CCB_OMEGA / (2 * np.pi)
    CT = res.thrust / (RHO * n**2 * CCB_D**4)
    CQ = res.torque / (RHO * n**2 * CCB_D**5)
    eta = 20.0 * res.thrust / (CCB_OMEGA * res.torque)
    assert CT == pytest.approx(0.056110238632657, rel=1e-4)
    assert CQ == pytest.approx(0.004337202960642, rel=1e-4)
    assert eta == pytest.approx(0.735350632777002, rel=1e-4)


def test_ccblade_cambered_propeller_totals_and_station_4():
    rotor, grid = ccblade_propeller(alpha0=np.radians(-3.0))
    res = solve_bemt(rotor, grid, CCB_OMEGA, 5.0, tip_loss=False, swirl=True)
    assert res.thrust == pytest.approx(1223.0506862888788, rel=1e-4)
    assert res.torque == pytest.approx(113.79919472569034, rel=1e-4)
    k = 3  # CCBlade's out[4]
    assert res.phi[k] == pytest.approx(0.2596455971546484, rel=1e-4)
    assert res.alpha[k] == pytest.approx(0.23369406105568025, rel=1e-4)
    assert res.v_i[k] == pytest.approx(11.422756238105471, rel=1e-4)     # u = a Vx
    assert res.v_swirl[k] == pytest.approx(3.2709314141649575, rel=1e-4)  # v = a' Vy
    assert res.cl[k] == pytest.approx(1.773534419416163, rel=1e-4)
    assert np.hypot(res.U_P[k], res.U_T[k]) == pytest.approx(63.96697566502531, rel=1e-4)
