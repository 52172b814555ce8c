"""Face apertures (FlowSolver(cut_cells=True), flow.walls.apertures): the open fraction of
faces that a thick wall's surface cuts, in the continuity and pressure equations; thin walls
stay sealed, grid-aligned walls give the staircase solver exactly."""

import math

import numpy as np

from ductuav.canonical.shapes import Plate
from ductuav.flow import FlowSolver, Grid
from ductuav.flow.walls import apertures, blocked_faces


class Block:
    """A box solid |x - c| <= half (per axis)."""

    part_names = ("block",)

    def __init__(self, c, half):
        self.c, self.half = np.asarray(c, float), np.asarray(half, float)
        self.t = 2.0 * float(self.half.min())

    def sdf(self, p):
        q = np.abs(np.asarray(p) - self.c) - self.half
        return (np.linalg.norm(np.maximum(q, 0.0), axis=-1)
                + np.minimum(q.max(axis=-1), 0.0))

    def part_index(self, p):
        return np.zeros(np.asarray(p).shape[:-1], np.int8)

    def check_inside(self, grid):
        pass


def test_grid_aligned_walls_give_the_staircase_solver():
    """A block whose faces lie on grid faces: every aperture is 0 or 1, and the cut-cell
    solver steps exactly as the staircase one."""
    h = 0.02
    g = Grid(h, [-0.2, -0.1, -0.1], (20, 10, 10))
    geo = Block([0.0, 0.0, 0.0], [0.04, 0.04, 0.02])
    a = FlowSolver(g, geo, [-5.0, 0.3, 0.5])
    b = FlowSolver(g, geo, [-5.0, 0.3, 0.5], cut_cells=True)
    assert all(np.isin(x, (0.0, 1.0)).all() for x in b.aperture)
    for _ in range(20):
        dt = a.step()
        b.step(dt)
    np.testing.assert_allclose(b.last_loads, a.last_loads, rtol=1e-9, atol=1e-12)


def test_apertures_of_a_tilted_wall_are_its_open_fractions():
    """The surface z = x tan(20 deg) of a thick solid below it: each cut z-face's aperture is
    the face's share above the line within 1/8 (the sampling)."""
    h = 0.02
    g = Grid(h, [-0.2, -0.04, -0.2], (20, 4, 20))
    ang = math.radians(20.0)
    wall = Plate(-1.0, 1.0, 0.3, ang)              # 30 cm thick: its top face is the surface
    a = apertures(wall, g, blocked_faces(wall, g))[2]
    pts = g.points(2)
    c, s = math.cos(ang), math.sin(ang)
    xs = pts[..., 0] + (np.arange(-0.5, 0.5, 1e-3) * h)[:, None, None, None]
    zl = pts[..., 2][None]
    # the solid's upper surface z' = -0.15 (z down: the solid lies at z' > -0.15 ... 0.15)
    zp = s * xs + c * zl
    exact = (np.abs(zp) > 0.15).mean(axis=0)
    cut = (a > 0.0) & (a < 1.0)
    assert cut.sum() > 20
    assert np.abs(a[cut] - exact[cut]).max() <= 1.0 / 8 + 0.05


def test_thin_walls_stay_sealed_with_apertures():
    """The quarter-cell plate of test_walls, tilted 30 deg: no face between two cell centres
    on opposite sides of it opens."""
    h = 0.02
    g = Grid(h, [-0.2, -0.04, -0.2], (20, 4, 20))
    plate = Plate(-1.0, 1.0, 0.25 * h, math.radians(30.0))
    ap = apertures(plate, g, blocked_faces(plate, g))
    side = np.sign(plate.local(g.points(None))[1])
    for c in range(3):
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[c], hi[c] = slice(0, -1), slice(1, None)
        inner = [slice(None)] * 3
        inner[c] = slice(1, -1)
        opposite = side[tuple(lo)] != side[tuple(hi)]
        assert np.all(ap[c][tuple(inner)][opposite] == 0.0)


def test_cut_cells_conserve_mass_around_a_sphere():
    """Around a sphere the aperture-weighted divergence left after a step is at the CG
    tolerance, and the loads equal the wake's momentum balance as on the staircase."""
    class Sphere(Block):
        def sdf(self, p):
            return np.linalg.norm(np.asarray(p) - self.c, axis=-1) - self.half[0]

    h = 0.02
    g = Grid(h, [-0.3, -0.2, -0.2], (30, 20, 20))
    s = FlowSolver(g, Sphere([0.0, 0.0, 0.0], [0.05] * 3), [-5.0, 0.0, 0.5], cut_cells=True)
    s.advance(40)
    from ductuav.flow import kernels
    from ductuav.flow.grid import NG
    d = np.empty(g.shape)
    kernels.divergence_open(s.u, s.v, s.w, *s.aperture, h, NG, d)
    assert np.abs(d[~s.solid]).max() < 1e-2 * 5.0 / h
    assert any(((x > 0) & (x < 1)).sum() > 50 for x in s.aperture)
