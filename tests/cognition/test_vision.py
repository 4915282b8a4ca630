import dataclasses

import numpy as np
import pytest

from hrc_bench.cognition.raycast2d import make_views
from hrc_bench.cognition.vision import VisionProvider

from hrc_bench import plugins

SCENARIOS = plugins.names("scenarios")


def spec_of(sid):
    return plugins.load("scenarios", sid)

MAX_DEV_M = 1.3   # documented in docs/COGNITION.md: vision anchors inside the sensed map vs the oracle path
MEAN_DEV_M = 0.7


def _dist_to_polyline(p, poly):
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(((p - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-12), 0, 1)
    return np.hypot(*(a + t[:, None] * ab - p).T).min()


@pytest.mark.parametrize("sid", SCENARIOS)
def test_vision_near_oracle(oracle, sid):
    spec = spec_of(sid)
    views = make_views(spec)
    start = np.array([spec.start.x, spec.start.y])
    poly = np.vstack([start, oracle.plan(spec, spec.start)[:, :2]])
    for agent in ("g1", "human"):
        v = VisionProvider()
        a = v.propose(views[agent])
        assert np.hypot(a[-1, 0] - spec.goal.x, a[-1, 1] - spec.goal.y) < 1e-9  # ends at the goal
        known = a[: v.last_frontier_index, :2]
        if len(known):
            d = np.array([_dist_to_polyline(p, poly) for p in known])
            assert d.max() <= MAX_DEV_M and d.mean() <= MEAN_DEV_M, (agent, d.round(2))


def test_vision_does_not_read_the_walls():
    spec = spec_of("HRC-S22-v0")
    views = make_views(spec)
    blind = dataclasses.replace(spec, walls=(), arena=(-50.0, 50.0, -50.0, 50.0))
    v = views["g1"]
    v2 = dataclasses.replace(v, scenario=blind, partner=dataclasses.replace(v.partner, scenario=blind))
    np.testing.assert_array_equal(VisionProvider().propose(v), VisionProvider().propose(v2))
