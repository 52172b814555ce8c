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


def test_a_source_inside_a_patch_is_refused():
    s = RefinedFlowSolver(coarse_grid(), None, V, [BOX])
    f = [np.zeros(s.grid.face_shape(c)) for c in range(3)]
    f[2][15, 10, 10] = 1.0                   # a coarse face inside the patch
    with pytest.raises(ConfigError, match="patches carry no rotor sources"):
        s.set_force(*f)


def test_ratio_one_patch_reproduces_the_uniform_solver_with_wall_ghosts():
    a, b, dt = ratio_one_pair(wall_ghosts=True)
    np.testing.assert_allclose(b.last_loads[0, :3], a.last_loads[0, :3], rtol=3e-3,
                               atol=1e-3 * abs(a.last_loads[0, 0]))
    plain = FlowSolver(coarse_grid(), SPHERE, V, wall_ghosts=False)
    for _ in range(30):
        plain.step(dt)
    assert abs(plain.last_loads[0, 0] / a.last_loads[0, 0] - 1.0) > 0.01   # ghosts act
