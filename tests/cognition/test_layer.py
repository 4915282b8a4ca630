import numpy as np
import pytest

from hrc_bench.cognition.raycast2d import make_views
from hrc_bench.cognition.replan import CognitionLayer, ReplanRule
from hrc_bench.cognition.straight import StraightProvider
from hrc_bench.errors import UnknownNameError

from hrc_bench import plugins

SCENARIOS = plugins.names("scenarios")


def spec_of(sid):
    return plugins.load("scenarios", sid)


@pytest.fixture(autouse=True)
def _no_vlm_endpoint(monkeypatch):
    monkeypatch.delenv("HRC_VLM_URL", raising=False)


@pytest.mark.parametrize("name", ["straight", "oracle", "vision", "vlm"])
def test_every_provider_in_every_scenario(name):
    layer = CognitionLayer.make(name)
    for sid in SCENARIOS:
        spec = spec_of(sid)
        layer.reset(spec, np.random.default_rng(0), make_views(spec))
        a = layer.anchors
        assert a.ndim == 2 and a.shape[1] == 3 and np.isfinite(a).all()
        assert np.hypot(a[-1, 0] - spec.goal.x, a[-1, 1] - spec.goal.y) < 1e-6
        nxt = layer.next_anchors(spec.start, L=5)
        assert nxt.shape == (5, 3)
        info = layer.info()
        assert info["provider_ids"] == {"g1": f"{name}-v0", "human": f"{name}-v0"}
        assert set(info["sources"]) == {"g1", "human"}
        assert info["fallbacks"] == (2 if name == "vlm" else 0)   # both agents' proposals, this one plan
    if name == "vlm":
        assert layer.info()["sources"] == {"g1": "vision", "human": "vision"}  # no endpoint: fallback


def test_mixed_providers_and_unknown_name():
    layer = CognitionLayer.make({"g1": "oracle", "human": "straight"})
    spec = spec_of("HRC-S22-v0")
    layer.reset(spec, np.random.default_rng(0), make_views(spec))
    assert layer.provider_ids == {"g1": "oracle-v0", "human": "straight-v0"}
    with pytest.raises(UnknownNameError):
        CognitionLayer.make("telepathy")


def test_replan_rule_period_stray_and_progress():
    spec = spec_of("HRC-S31-v0")
    layer = CognitionLayer({"g1": StraightProvider(), "human": StraightProvider()},
                           ReplanRule(period_s=2.0, stray_m=0.5, on_anchor_reached=False))
    views = make_views(spec)
    layer.reset(spec, np.random.default_rng(0), views)
    assert not layer.update(1.0, views, spec.start)
    assert layer.update(2.0, views, spec.start) and layer.last_reason == "period"
    off = (1.0, 1.0, 0.0)
    assert layer.update(2.5, make_views(spec, off), off) and layer.last_reason == "stray"
    layer.reset(spec, np.random.default_rng(0), views)
    first = layer.next_anchors((0.0, 0.0, 0.0))[0].copy()
    moved = layer.next_anchors((first[0], first[1], 0.0))[0]
    assert moved[0] > first[0]  # reaching an anchor moves the window on


class _FrontierStub:
    """A provider that plans only ``known`` anchors into a seen map, then a straight guess at the goal."""

    id = "frontier-stub-v0"
    frontier_replan_s = 1.0

    def __init__(self, known: int = 2):
        self.known, self.last_frontier_index, self.calls = known, 0, 0

    def reset(self, scenario, rng):
        self.scenario = scenario

    def propose(self, view):
        self.calls += 1
        o, g = view.object_pose, view.scenario.goal
        xs = np.linspace(o.x, g.x, 6)[1:]
        self.last_frontier_index = self.known
        return np.column_stack([xs, np.full(5, g.y), np.zeros(5)])


def test_frontier_providers_are_asked_again_at_the_edge_of_the_seen_map():
    spec = spec_of("HRC-S31-v0")           # start (0, 0), goal (4, 0): anchors every 0.8 m
    layer = CognitionLayer({"g1": _FrontierStub(), "human": _FrontierStub()}, ReplanRule(period_s=None))
    views = make_views(spec)
    layer.reset(spec, np.random.default_rng(0), views)
    assert layer.n_replans == 1
    assert not layer.update(0.5, views, (0.5, 0.0, 0.0))     # heading for anchor 0 of 2 known: no
    assert not layer.update(0.9, views, (0.9, 0.0, 0.0))     # past anchor 0, but under a second since the plan
    assert layer.update(1.0, views, (0.9, 0.0, 0.0)) and layer.last_reason == "frontier"
    layer.reset(spec, np.random.default_rng(0), views)
    assert layer.update(0.3, views, (1.7, 0.0, 0.0)) and layer.last_reason == "frontier"   # past it: at once
    # an object that passes the anchors wide of reach_m leaves the index behind (here at anchor 1): it is
    # past the frontier all the same, by the segment it is nearest to
    layer = CognitionLayer({"g1": _FrontierStub(), "human": _FrontierStub()}, ReplanRule(period_s=None, stray_m=5.0))
    layer.reset(spec, np.random.default_rng(0), views)
    assert layer.update(0.3, views, (1.75, 0.6, 0.0)) and layer.last_reason == "frontier"
    # a provider that does not declare frontier_replan_s is never asked for this reason
    layer = CognitionLayer({"g1": _FrontierStub(), "human": StraightProvider()}, ReplanRule(period_s=None))
    layer.reset(spec, np.random.default_rng(0), views)
    assert not layer.update(5.0, views, (0.9, 0.0, 0.0))
    # nor when the plan reached the goal inside the seen map
    stub = _FrontierStub(known=5)
    layer = CognitionLayer({"g1": stub, "human": _FrontierStub(known=5)}, ReplanRule(period_s=None))
    layer.reset(spec, np.random.default_rng(0), views)
    assert not layer.update(5.0, views, (3.9, 0.0, 0.0))


@pytest.mark.parametrize("name", plugins.names("anchor_providers"))
def test_every_registered_provider_names_itself(name):
    layer = CognitionLayer.make(name)
    spec = spec_of("HRC-S22-v0")
    layer.reset(spec, np.random.default_rng(0), make_views(spec))
    ids = layer.provider_ids
    assert ids["g1"] == ids["human"] and ids["g1"].rsplit("-v", 1)[1].isdigit()
