import math
import time

import numpy as np
import pytest

from hrc_bench.cognition.footprint import Formation, FormationChecker, wrap
from hrc_bench.cognition.raycast2d import make_views

from hrc_bench import plugins

SCENARIOS = plugins.names("scenarios")


def spec_of(sid):
    return plugins.load("scenarios", sid)


@pytest.mark.parametrize("sid", SCENARIOS)
def test_oracle_anchors_collision_free_and_reach_goal(oracle, sid):
    spec = spec_of(sid)
    t = time.perf_counter()
    a = oracle.propose(make_views(spec)["g1"])
    dt = time.perf_counter() - t
    assert dt < 3.0, f"{sid}: first plan took {dt:.2f} s"  # ~0.1-0.6 s measured; slack for loaded CI
    assert a.ndim == 2 and a.shape[1] == 3 and len(a) >= 1 and np.isfinite(a).all()
    # an independent checker, no margin: every anchor and the motion between consecutive ones is free
    chk = FormationChecker(spec.walls, Formation.from_scenario(spec), arena=spec.arena)
    start = np.array([spec.start.x, spec.start.y, spec.start.yaw])
    assert chk.path_free(np.vstack([start, a]))
    g = spec.goal
    assert math.hypot(a[-1, 0] - g.x, a[-1, 1] - g.y) < 1e-9
    if spec.goal_yaw_tol is not None:
        assert abs(wrap(a[-1, 2] - g.yaw)) <= spec.goal_yaw_tol
    steps = np.hypot(*np.diff(np.vstack([start, a])[:, :2], axis=0).T)
    assert steps.max() <= 0.75 + 1e-9


@pytest.mark.parametrize("sid", ["HRC-S21-v0", "HRC-S33-v0"])
def test_oracle_replans_from_midway_and_caches(oracle, sid):
    spec = spec_of(sid)
    a = oracle.plan(spec, spec.start)
    mid = a[len(a) // 2]
    t = time.perf_counter()
    b = oracle.plan(spec, mid)
    assert time.perf_counter() - t < 0.5  # the cost-to-go tree is cached per scenario
    chk = oracle.checker(spec)
    assert chk.path_free(np.vstack([mid, b]))
    np.testing.assert_array_equal(oracle.plan(spec, mid), b)


def test_checker_sees_walls():
    spec = spec_of("HRC-S21-v0")
    chk = FormationChecker(spec.walls, Formation.from_scenario(spec))
    assert chk.collides((2.5, 2.0, 0.0))           # inside the gate's wall
    assert not chk.collides((2.5, 0.6, 0.0))       # in the gate
    assert chk.collides((2.5, 0.6, math.pi / 2))   # across the gate
    assert not chk.segment_free((1.0, 2.0, 0.0), (4.0, 2.0, 0.0))
