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
