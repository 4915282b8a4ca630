"""Each anchor provider runs through the env's ``anchors=`` option; which one made the anchors is in info."""
import numpy as np
import pytest

import hrc_bench
from hrc_bench import plugins

PROVIDERS = plugins.names("anchor_providers")
FALLBACK = {"vlm": "vision", "vlm-v1": "vision-v1"}


def _check_provider_through_env(provider, sid):
    env = hrc_bench.parallel_env(sid, anchors=provider, learners=("g1",))
    try:
        _, info = env.reset(seed=0)
        anchors = np.asarray(info["g1"]["anchors"])
        assert anchors.ndim == 2 and anchors.shape[1] == 3 and np.all(np.isfinite(anchors))
        goal = env.core.spec.goal
        assert np.hypot(anchors[-1, 0] - goal.x, anchors[-1, 1] - goal.y) < 0.05  # the sequence ends at the goal
        obs, rew, _, _, info = env.step({"g1": np.zeros(11, np.float32)})
        assert np.all(np.isfinite(obs["g1"])) and np.isfinite(rew["g1"])
        src = info["g1"]["cognition"]["sources"]
        expected = FALLBACK.get(provider, provider)   # no endpoint: a vlm provider's fallback made them
        assert set(src.values()) == {expected}, src
    finally:
        env.close()


@pytest.mark.parametrize("provider", PROVIDERS)
@pytest.mark.parametrize("sid", ["HRC-S13-v0", "HRC-S33-v0"])
def test_provider_selected_by_the_env_option(provider, sid, monkeypatch):
    monkeypatch.delenv("HRC_VLM_URL", raising=False)  # no endpoint: the vlm providers must fall back
    _check_provider_through_env(provider, sid)


@pytest.mark.slow
@pytest.mark.parametrize("provider", PROVIDERS)
@pytest.mark.parametrize("sid", plugins.names("scenarios"))
def test_every_provider_in_every_scenario_through_the_env(provider, sid, monkeypatch):
    monkeypatch.delenv("HRC_VLM_URL", raising=False)
    _check_provider_through_env(provider, sid)
