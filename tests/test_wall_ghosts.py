"""Wall ghosts (FlowSolver(wall_ghosts=True)): blocked faces next to the air hold the mean of
their open neighbours in the advection stencils, so the near-wall flow along a staircase does
not stagnate on every step (docs/flow_walls.md item 8); the loads stay the fluid's momentum
balance, and the option acts on walls only."""

import sys
from pathlib import Path

import numpy as np

from ductuav.flow import FlowSolver, Grid
from ductuav.flow.grid import NG
from ductuav.flow.walls import blocked_faces, wall_ghost_maps

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from section_2d import section_case  # noqa: E402
from test_apertures import Block  # noqa: E402


def test_ghosts_are_the_mean_of_the_open_neighbours():
    h = 0.02
    g = Grid(h, [-0.2, -0.1, -0.1], (20, 10, 10))
    geo = Block([0.0, 0.0, 0.0], [0.05, 0.05, 0.05])
    s = FlowSolver(g, geo, [-5.0, 0.0, 0.0], wall_ghosts=True)
    s.advance(5)
    s._fill_wall_ghosts()
    u = s.u
    b = s.chi[0] > 0.5
    maps = wall_ghost_maps(blocked_faces(geo, g), g)
    targets = np.unravel_index(maps[0][0], u.shape)
    i, j, k = (t[0] for t in targets)                      # one ghost face, padded index
    nb = [(i + d[0], j + d[1], k + d[2]) for d in np.vstack([np.eye(3, dtype=int),
                                                            -np.eye(3, dtype=int)])]
    open_nb = [u[p] for p in nb if not b[tuple(np.array(p) - NG)]]
    assert b[i - NG, j - NG, k - NG] and open_nb
    assert u[i, j, k] == np.mean(open_nb)
    inner = np.zeros(u.shape, bool)                       # faces deep in the block stay 0
    inner[NG:-NG, NG:-NG, NG:-NG] = b
    inner.reshape(-1)[maps[0][0]] = False
    assert np.all(u[inner] == 0.0)


def test_ghosts_act_on_walls_only():
    """Without a solid the option is inert (the same fields bit for bit); with one it changes
    the loads."""
    h = 0.02
    g = Grid(h, [-0.2, -0.1, -0.1], (20, 10, 10))
    free = [FlowSolver(g, None, [-5.0, 0.3, 0.5], wall_ghosts=x) for x in (False, True)]
    geo = Block([0.0, 0.0, 0.0], [0.05, 0.05, 0.03])
    solid = [FlowSolver(g, geo, [-5.0, 0.3, 0.5], wall_ghosts=x) for x in (False, True)]
    for _ in range(10):
        for a, b in (free, solid):
            dt = a.step()
            b.step(dt)
    for x, y in zip(free[0].fields(), free[1].fields(), strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.allclose(solid[0].last_loads, solid[1].last_loads)


def test_ghosts_keep_the_momentum_balance_and_cut_the_forebody_drag():
    """The 2-D ellipse (t/c 0.24) at 10 mm: with ghosts the loads equal the wake's momentum
    balance within 2 % and the drag falls by more than a quarter (measured: 0.244 -> 0.14)."""
    plain = section_case(0.0, 0.01, 0.0, 0.0, shape="ellipse")
    ghost = section_case(0.0, 0.01, 0.0, 0.0, shape="ellipse", wall_ghosts=True)
    assert abs(ghost["Cd"] / ghost["Cd_box"] - 1.0) < 0.02
    assert ghost["Cd"] < 0.75 * plain["Cd"]
    assert ghost["Cd_front"] < 0.6 * plain["Cd_front"]


def test_baffle_faces_keep_their_zero():
    """A plate thinner than a cell is a row of baffle faces (air on both sides along their
    own axis): they get no ghost, so the wall-normal velocity there stays 0; a block several
    cells thick has none, and every blocked face on its surface is a ghost."""
    from ductuav.canonical.shapes import Plate
    from ductuav.flow.walls import baffle_faces
    g = Grid(0.02, [-0.1, -0.1, -0.1], (10, 4, 10))
    plate = blocked_faces(Plate(-0.05, 0.05, 0.002), g)
    bw = plate[2] > 0.5
    assert bw.sum() == 5 * 4 and np.array_equal(baffle_faces(bw, 2), bw)
    assert wall_ghost_maps(plate, g)[2] is None
    block = blocked_faces(Block([0.0, 0.0, 0.0], [0.05, 0.05, 0.05]), g)
    assert not any(baffle_faces(b > 0.5, c).any() for c, b in enumerate(block))
    assert all(m is not None for m in wall_ghost_maps(block, g))
