"""DiskTransfer: force conservation of spread, exact sampling of linear fields, the azimuth
convention (psi from the rear, in the direction of rotation)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ductuav.coupling.transfer import DiskTransfer, hub_to_body
from ductuav.flow import Geometry, Grid

R = 0.119


TILT_AFT = math.radians(6.0)


def two_fans(h=0.022, tilt=(0.0, TILT_AFT), chi=None, nr=16, npsi=128):
    g = Grid(h, [-0.5, -0.3, -0.25], (int(1.0 / h) + 1, int(0.6 / h) + 1, int(0.5 / h) + 1))
    centers = np.array([[0.22, 0.0, 0.0], [-0.22, 0.0, 0.0]])
    R_hb = np.array([hub_to_body(t) for t in tilt])
    tr = DiskTransfer(g, centers, R_hb, [1, -1], np.linspace(0.019, R, nr + 1), npsi, chi=chi)
    return g, tr


def test_spread_conserves_each_fan_force():
    geo = Geometry("fuselage", [("front", (0.22, 0, 0)), ("aft", (-0.22, 0, 0))],
                   inner_radius=0.1214, thickness=0.024, chord=0.10, lip_radius=0.012,
                   rotor_depth=0.035, length=0.74, width=0.30, height=0.10, corner_radius=0.08,
                   edge_radius=0.02)
    g0, _ = two_fans()
    g, tr = two_fans(chi=geo.fractions(g0))
    rng = np.random.default_rng(3)
    F = rng.normal(size=(2, 16, 128, 3))
    F[..., 2] += 0.5
    f = tr.spread(F)
    tot = tr.spread_fan_totals(f)
    ref = F.sum(axis=(1, 2))
    err = np.abs(tot - ref).max() / np.abs(ref).max()
    print(f"spread: max relative error of fan totals {err:.1e}")
    assert err < 1e-12
    # no force in the solid
    for c in range(3):
        assert np.all(f[c][geo.fractions(g)[c] >= 1.0] == 0.0)


def test_spread_fine_elements_coarse_grid_still_conserves():
    g, tr = two_fans(h=0.04, npsi=256)
    F = np.zeros((2, 16, 256, 3))
    F[0, :, 10, 0] = 1.0  # a single sector of in-plane force
    F[1, 3, :, 2] = 2.0
    tot = tr.spread_fan_totals(tr.spread(F))
    np.testing.assert_allclose(tot, F.sum(axis=(1, 2)), rtol=1e-12, atol=1e-12)


def test_sample_linear_field_is_exact():
    g, tr = two_fans()
    a0 = np.array([1.0, -2.0, 0.5])
    G = np.array([[0.3, -1.2, 2.0], [0.7, 0.1, -0.4], [-1.5, 0.9, 0.25]])  # d u_c / d x_a
    fields = []
    for c in range(3):
        P = g.points(c)
        fields.append(a0[c] + P @ G[c])
    for off in (None, 0.0, 0.03):
        V = tr.sample(fields, offset=off)
        pts = tr.element_points_b(tr.default_offset if off is None else off)
        exact = a0 + pts @ G.T
        assert np.abs(V - exact).max() < 1e-12


def test_psi_convention():
    g, tr = two_fans(tilt=(0.0, 0.0), npsi=4)  # psi_c = 45, 135, 225, 315 deg
    assert np.allclose(np.degrees(tr.psi_c), [45, 135, 225, 315])
    ph = tr.element_points_h()
    # element at psi = 45 deg: rear (-x) and, for cw, left (-y); for ccw right (+y)
    assert ph[0, 0, 0, 0] < 0 and ph[0, 0, 0, 1] < 0
    assert ph[1, 0, 0, 0] < 0 and ph[1, 0, 0, 1] > 0
    # psi = 90 deg exactly: the general formula and its inverse
    g, tr = two_fans(tilt=(0.0, 0.0), npsi=2)  # psi_c = 90, 270 deg
    ph = tr.element_points_h()
    r = tr.r_c[0]
    np.testing.assert_allclose(ph[0, 0, 0], [0.0, -r, 0.0], atol=1e-15)  # cw: left
    np.testing.assert_allclose(ph[1, 0, 0], [0.0, r, 0.0], atol=1e-15)   # ccw: right
    for k in range(2):
        np.testing.assert_allclose(tr.azimuth(k, ph[k]), tr.psi_c[None, :] * np.ones((16, 1)))


def test_tilt_and_offset_direction():
    R_hb = hub_to_body(math.radians(10.0))
    thrust_b = R_hb @ np.array([0.0, 0.0, -1.0])
    assert thrust_b[0] > 0 and thrust_b[2] < 0  # positive tilt: thrust forward
    g, tr = two_fans(tilt=(0.0, 0.0))
    pb = tr.element_points_b(0.05)
    assert np.allclose(pb[..., 2], -0.05)  # sample offset is upstream (above, -z)
    assert tr.thickness == pytest.approx(max(2 * g.h, 0.02))


def test_sample_reads_the_air_beside_a_wall():
    """The inflow next to a duct wall is the air's, not an average with the wall's zeros:
    sampling renormalises the trilinear weights over the fluid faces."""
    g0, _ = two_fans(tilt=(0.0, 0.0))
    chi = []
    for c in range(3):
        P = g0.points(c).reshape(g0.face_shape(c) + (3,))
        rho = np.minimum(np.hypot(P[..., 0] - 0.22, P[..., 1]),
                         np.hypot(P[..., 0] + 0.22, P[..., 1]))
        chi.append((rho > 0.1214).astype(float))        # the bores open, all else solid
    fields = [np.zeros(g0.face_shape(c)) for c in range(3)]
    fields[2] = 7.0 * (1.0 - chi[2])                     # 7 m/s down the bores, 0 in the walls
    _, walled = two_fans(tilt=(0.0, 0.0), chi=chi)
    _, plain = two_fans(tilt=(0.0, 0.0))
    w_walled = walled.sample(fields)[..., 2]
    w_plain = plain.sample(fields)[..., 2]
    print(f"tip annulus: {w_walled[:, -1].mean():.3f} m/s with fluid weights, "
          f"{w_plain[:, -1].mean():.3f} plain")
    np.testing.assert_allclose(w_walled, 7.0, rtol=1e-12)
    assert w_plain[:, -1].mean() < 6.0                    # the plain weights read the wall
    assert walled.default_offset == 0.0                   # the disk plane (docs/flow_walls.md 9)
