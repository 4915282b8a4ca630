import numpy as np

from hrc_bench.cognition.raycast2d import make_views
from hrc_bench.cognition.straight import StraightProvider

from hrc_bench import plugins

SCENARIOS = plugins.names("scenarios")


def spec_of(sid):
    return plugins.load("scenarios", sid)


def test_straight_line_spacing_and_goal():
    spec = spec_of("HRC-S12-v0")
    a = StraightProvider().propose(make_views(spec)["g1"])
    assert np.allclose(a[:, 0], 0.0) and np.isclose(a[-1, 1], 2.2) and np.isclose(np.cos(a[-1, 2] - spec.goal.yaw), 1.0)
    steps = np.hypot(*np.diff(np.vstack([[0, 0], a[:, :2]]), axis=0).T)
    assert steps.max() <= 0.75 + 1e-9 and np.allclose(steps, steps[0])
