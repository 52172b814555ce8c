"""Local grid refinement (flow.refinement): a refined patch reproduces the uniform grid it
copies (ratio 1) and the uniform fine grid it stands for (ratio 2), keeps a uniform stream
uniform, and leaves no divergence on either level."""

import numpy as np
import pytest

from ductuav.errors import ConfigError
from ductuav.flow import FlowSolver, Grid, freestream_b
from ductuav.flow.refinement import Patch, RefinedFlowSolver


class Sphere:
    part_names = ("sphere",)

    def __init__(self, c, R):
        self.c, self.R, self.t = np.asarray(c, float), float(R), 2.0 * R

    def sdf(self, p):
        return np.linalg.norm(np.asarray(p) - self.c, axis=-1) - self.R

    def part_index(self, p):
        return np.zeros(np.asarray(p).shape[:-1], np.int8)

    def check_inside(self, grid):
        pass


V = freestream_b(5.0, 0.1)
SPHERE = Sphere([0.001, 0.002, 0.003], 0.05)
BOX = Patch((-0.1, -0.1, -0.1), (0.1, 0.1, 0.1), 2)


def coarse_grid(h=0.02):
    return Grid(h, [-0.3, -0.2, -0.2], (round(0.6 / h), round(0.4 / h), round(0.4 / h)))


def mean_force(s, t_start, t_avg):
    while s.t < t_start:
        s.step()
    s.reset_loads()
    t0 = s.t
    while s.t < t0 + t_avg:
        s.step()
    return s.total_load().force


def ratio_one_pair(wall_ghosts: bool):
    """The uniform solver and a ratio-1 patch over BOX, 30 equal steps each: (a, b, dt)."""
    g = coarse_grid()
    a = FlowSolver(g, SPHERE, V, wall_ghosts=wall_ghosts)
    b = RefinedFlowSolver(g, SPHERE, V, [Patch(BOX.lo, BOX.hi, 1)], wall_ghosts=wall_ghosts)
    dt = 0.5 * a.compute_dt()
    for _ in range(30):
        a.step(dt)
        b.step(dt)
    return a, b, dt


def test_ratio_one_patch_reproduces_the_uniform_solver():
    a, b, _ = ratio_one_pair(wall_ghosts=False)
    np.testing.assert_allclose(b.last_loads[0, :3], a.last_loads[0, :3], rtol=3e-3)
    assert np.abs(a.fields()[0] - b.fields()[0]).max() < 0.02      # m/s of a 5 m/s stream


def test_uniform_stream_stays_uniform_through_a_patch():
    s = RefinedFlowSolver(coarse_grid(), None, V, [BOX])
    for _ in range(10):
        s.step()
    lv = s.levels[0]
    for c in range(3):
        for arr in (s.fields()[c], lv.grid.interior((lv.u, lv.v, lv.w)[c])):
            assert np.abs(arr - V[c]).max() < 1e-9
    assert s.divergence_norm() < 1e-9


def test_patch_gives_the_fine_grid_drag_and_no_divergence():
    """The sphere's mean drag with a ratio-2 patch is the uniform 10 mm grid's within 3 %; the
    20 mm grid alone is 39 % off (measured: -0.117 / -0.0848 / -0.0842 N)."""
    T0, TA = 0.08, 0.02
    coarse = mean_force(FlowSolver(coarse_grid(), SPHERE, V), T0, TA)
    s = RefinedFlowSolver(coarse_grid(), SPHERE, V, [BOX])
    patched = mean_force(s, T0, TA)
    fine = mean_force(FlowSolver(coarse_grid(0.01), SPHERE, V), T0, TA)
    assert abs(patched[0] / fine[0] - 1.0) < 0.03
    assert abs(coarse[0] / fine[0] - 1.0) > 0.2
    assert s.divergence_norm() < 1e-4 * 5.0 / 0.01
    lv = s.levels[0]           # the coarse faces on and in the patch are the fine means
    sl = lv.coarse_slices(0)
    np.testing.assert_allclose(s.fields()[0][sl], lv.restrict(0, lv.grid.interior(lv.u)),
                               atol=1e-12)


@pytest.mark.parametrize("patch, words", [
    (Patch((-0.29, -0.1, -0.1), (0.1, 0.1, 0.1), 2), "3 between it and the box faces"),
    (Patch((-0.1, -0.1, -0.1), (0.1, 0.1, 0.1), 9), "ratio = 9"),
    (Patch((-0.1, -0.1, -0.1), (-0.09, 0.1, 0.1), 2), "at least 2 coarse cells"),
])
def test_bad_patches_are_named(patch, words):
    with pytest.raises(ConfigError, match=words):
        RefinedFlowSolver(coarse_grid(), SPHERE, V, [patch])


def disk_source(grid):
    """A down-blowing disk source of 1 N/m^3 x (1 + x) over 2 x 4 x 4 coarse w faces at the
    box's centre, and a swirl on its u faces (a rotor's: both signs, no net force)."""
    f = [np.zeros(grid.face_shape(c)) for c in range(3)]
    f[2][13:17, 8:12, 10:12] = -1.0 - np.linspace(0, 1, 4)[:, None, None]
    f[0][14:16, 8:12, 10:12] = np.array([1.0, -1.0])[:, None, None]
    return f


def test_a_source_on_a_patch_boundary_is_refused():
    s = RefinedFlowSolver(coarse_grid(), None, V, [BOX])
    f = [np.zeros(s.grid.face_shape(c)) for c in range(3)]
    f[2][15, 10, 5] = 1.0                    # a w face on the patch's top boundary (z = -0.1)
    with pytest.raises(ConfigError, match="boundary faces"):
        s.set_force(*f)


def test_a_source_inside_a_patch_acts_on_the_fine_faces_with_its_force_and_moment():
    """Each coarse face's density over the fine faces of its control volume: the total force
    and its moment about the origin are the coarse ones (to round-off: the fine faces of a
    control volume are symmetric about its coarse face)."""
    s = RefinedFlowSolver(coarse_grid(), None, V, [BOX])
    s.set_force(*disk_source(s.grid))
    lv = s.levels[0]
    F, M = np.zeros(3), np.zeros(3)
    for c in range(3):
        pts = lv.grid.points(c)
        F[c] = lv.f[c].sum() * lv.grid.dV
        Fc = np.zeros(pts.shape)
        Fc[..., c] = lv.f[c] * lv.grid.dV
        M += np.cross(pts, Fc).sum(axis=(0, 1, 2))
    np.testing.assert_allclose(F, s.applied_force, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(M, s.applied_moment, rtol=1e-10, atol=1e-15)
    assert np.count_nonzero(lv.f[2]) == 8 * np.count_nonzero(s.f[2]) + 4 * 16   # r^3 each,
    # and the shared fine faces between the source's two rows of w faces (2 x 2 per coarse
    # face pair, 16 pairs) take the mean


def test_ratio_one_patch_with_a_source_reproduces_the_uniform_solver():
    g = coarse_grid()
    a = FlowSolver(g, None, V)
    b = RefinedFlowSolver(g, None, V, [Patch(BOX.lo, BOX.hi, 1)])
    for s in (a, b):
        s.set_force(*disk_source(g))
    dt = 0.5 * a.compute_dt()
    for _ in range(30):
        a.step(dt)
        b.step(dt)
    for c in range(3):
        assert np.abs(a.fields()[c] - b.fields()[c]).max() < 1e-6, c


def test_ratio_one_patch_reproduces_the_uniform_solver_with_wall_ghosts():
    a, b, dt = ratio_one_pair(wall_ghosts=True)
    np.testing.assert_allclose(b.last_loads[0, :3], a.last_loads[0, :3], rtol=3e-3,
                               atol=1e-3 * abs(a.last_loads[0, 0]))
    plain = FlowSolver(coarse_grid(), SPHERE, V, wall_ghosts=False)
    for _ in range(30):
        plain.step(dt)
    assert abs(plain.last_loads[0, 0] / a.last_loads[0, 0] - 1.0) > 0.01   # ghosts act


def test_a_warm_start_resumes_both_levels():
    """To round-off (threaded reductions need not sum in one order): a warm start that
    dropped the fine level, or its pressure guess, would differ by 1e-4 or more."""
    g = coarse_grid()
    a = RefinedFlowSolver(g, SPHERE, V, [BOX])
    for _ in range(10):
        a.step()
    st = a.state()
    b = RefinedFlowSolver(g, SPHERE, V, [BOX])
    b.set_state(st)
    dt = a.compute_dt()
    assert b.compute_dt() == pytest.approx(dt, rel=1e-12)
    for _ in range(3):
        a.step(dt)
        b.step(dt)
    for la, lb in zip(a.levels, b.levels, strict=True):
        for x, y in ((la.u, lb.u), (la.w, lb.w), (la.p, lb.p)):
            assert np.max(np.abs(x - y)) <= 1e-8 * max(np.max(np.abs(x)), 1.0)
    assert np.max(np.abs(a.u - b.u)) <= 1e-8 * np.max(np.abs(a.u))


def test_a_state_without_the_patch_is_refused_by_name():
    g = coarse_grid()
    st = FlowSolver(g, SPHERE, V).state()
    with pytest.raises(ConfigError, match="patch 0's 'u' is missing"):
        RefinedFlowSolver(g, SPHERE, V, [BOX]).set_state(st)


def test_a_source_set_on_the_fine_faces_acts_as_the_same_source_from_the_coarse_ones():
    """set_force(..., patch=0) on a ratio-1 patch with the coarse source's patch part gives
    the coarse path's flow, force and moment (coupling.case puts the rotors there)."""
    g = coarse_grid()
    src = disk_source(g)
    a = RefinedFlowSolver(g, None, V, [Patch(BOX.lo, BOX.hi, 1)])
    b = RefinedFlowSolver(g, None, V, [Patch(BOX.lo, BOX.hi, 1)])
    a.set_force(*src)
    lv = b.levels[0]
    b.set_force(*(src[c][lv.coarse_slices(c)] for c in range(3)), patch=0)
    np.testing.assert_allclose(b.applied_force, a.applied_force, rtol=1e-12)
    np.testing.assert_allclose(b.applied_moment, a.applied_moment, rtol=1e-10, atol=1e-15)
    assert all(not np.any(f) for f in b.f)              # nothing on the coarse faces
    dt = 0.5 * a.compute_dt()
    for _ in range(10):
        a.step(dt)
        b.step(dt)
    for x, y in zip(a.level_fields(0), b.level_fields(0), strict=True):
        assert np.abs(x - y).max() < 1e-9
    edge = [np.zeros(lv.grid.face_shape(c)) for c in range(3)]
    edge[2][3, 3, 0] = 1.0                               # a w face on the patch's boundary
    with pytest.raises(ConfigError, match="boundary faces"):
        b.set_force(*edge, patch=0)
    with pytest.raises(ConfigError, match="patch 0's u has shape"):
        b.set_force(*src, patch=0)
    with pytest.raises(ConfigError, match="patch = 1"):
        b.set_force(*edge, patch=1)
