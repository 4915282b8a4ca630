import math

import numpy as np
import pytest

from hrc_bench.cognition.footprint import Formation
from hrc_bench.cognition.lattice import LatticeConfig, LatticeSpace, footprint_kernels, lattice_step

FORM = Formation(box=(1.2, 0.6), discs=((-0.88, 0.0, 0.25), (0.7, 0.0, 0.25)))   # a table carried end-on
RES = 0.05


def wall_with_gap(gap_m: float, size_m: float = 8.0):
    """A raster of ``size_m`` square (origin (0, 0)) with its border blocked and a wall across x = 4 m that
    has a gap of ``gap_m`` centred on y = 4 m."""
    n = int(round(size_m / RES)) + 1
    obst = np.zeros((n, n), np.uint8)
    obst[:3, :], obst[-3:, :], obst[:, :3], obst[:, -3:] = 1, 1, 1, 1
    xs = np.arange(n) * RES
    wall_cols = np.abs(xs - 4.0) <= 0.05
    blocked_rows = np.abs(xs - 4.0) > gap_m / 2
    obst[np.ix_(blocked_rows, wall_cols)] = 1
    return obst


def plan(obst, start=(2.0, 4.0, 0.0), goal=(6.0, 4.0)):
    cfg = LatticeConfig(n_yaw=24, clearance=0.0)
    space = LatticeSpace(obst, (0.0, 0.0), FORM, cfg)
    s = space.nearest(np.array(start), space.lat_free.ravel())
    assert s is not None
    dist, pred = space.search([s])
    X, Y = space.node_xy()
    near = np.broadcast_to(np.hypot(X - goal[0], Y - goal[1])[None] <= 0.15, space.shape).ravel()
    goals = np.flatnonzero(near & space.lat_free.ravel() & np.isfinite(dist))
    if not len(goals):
        return space, None
    path = [space.node_pose(n) for n in space.walk(pred, int(goals[np.argmin(dist[goals])]))[::-1]]
    return space, np.array(path)


def test_the_formation_passes_a_gate_wider_than_it_and_not_one_narrower():
    space, path = plan(wall_with_gap(1.1))
    assert path is not None
    for a, b in zip(path[:-1], path[1:]):
        assert space.raster_clearance(a, b) >= 0          # every move stays in the free C-space
    through = path[np.argmin(np.abs(path[:, 0] - 4.0))]
    # end-on through the gap: a 2.08 m long formation turned more than ~15° would not fit 1.1 m
    assert abs(math.remainder(through[2], math.pi)) <= math.radians(15.0 + 1e-6)
    assert plan(wall_with_gap(0.5))[1] is None             # 0.6 m wide: no way through 0.5 m


def test_the_lattice_checks_moves_at_their_midpoint_and_ends():
    space, path = plan(wall_with_gap(1.1))
    obst = wall_with_gap(1.1)
    for p in path:                                         # the formation at each state touches no obstacle
        px = np.round(np.array(p[:2]) / RES).astype(int)
        assert not obst[px[1], px[0]]
        b = int(round((p[2] % (2 * math.pi)) / (2 * math.pi / space.free.shape[0]))) % space.free.shape[0]
        assert space.free[b, px[1], px[0]]


def test_kernels_are_cached_and_read_only():
    cfg = LatticeConfig(n_yaw=24)
    kr, ks = footprint_kernels(FORM, cfg)
    assert footprint_kernels(FORM, LatticeConfig(n_yaw=24))[1] is ks
    assert len(ks) == 2 * cfg.n_yaw and ks[0].shape == (2 * kr + 1, 2 * kr + 1)
    with pytest.raises(ValueError):
        ks[0][0, 0] = 2.0
    # the slice at heading 0 holds the formation's tip on +x, the one at 90° on +y
    c = kr
    tip = int(round(0.9 / cfg.raster_res))
    assert ks[0][c, c + tip] and not ks[0][c + tip, c]
    assert ks[cfg.n_yaw // 2][c + tip, c] and not ks[cfg.n_yaw // 2][c, c + tip]


def test_lattice_resolution_must_be_an_even_multiple_of_the_raster():
    with pytest.raises(ValueError, match="even multiple"):
        lattice_step(LatticeConfig(lattice_res=0.15, raster_res=0.05))
    assert lattice_step(LatticeConfig()) == 2


def test_clearance_can_be_measured_from_other_obstacles_than_those_that_bound_the_free_space():
    """``clear_obst``: the free space is the same, the clearance is measured from those obstacles only (a map
    whose unknown space blocks the path but should not push it away as a seen wall does)."""
    obst = wall_with_gap(1.6)
    seen = np.zeros_like(obst)
    seen[:, : obst.shape[1] // 2] = obst[:, : obst.shape[1] // 2]   # only the left half's walls were seen
    cfg = LatticeConfig(n_yaw=24, clearance=0.0)
    a = LatticeSpace(obst, (0.0, 0.0), FORM, cfg)
    b = LatticeSpace(obst, (0.0, 0.0), FORM, cfg, clear_obst=seen)
    np.testing.assert_array_equal(a.free, b.free)
    assert (b.clear >= a.clear - 1e-6).all() and (b.clear > a.clear + 0.5).any()
    assert (b.clear[~b.free] == 0).all()
