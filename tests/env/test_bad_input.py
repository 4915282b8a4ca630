import gymnasium
import numpy as np
import pytest

import hrc_bench
from hrc_bench.errors import ActionError, UnknownNameError


@pytest.fixture(scope="module")
def env():
    e = gymnasium.make("HRC-S11-v0")
    e.reset(seed=0)
    yield e
    e.close()


@pytest.mark.parametrize("bad, match", [
    (np.full(11, np.nan), "non-finite"),
    (np.r_[np.zeros(10), np.inf], "non-finite"),
    (np.zeros(10), "shape"),
    (np.zeros((2, 11)), "shape"),
    ("forward", "not numeric|shape"),
])
def test_bad_actions_raise_value_error(env, bad, match):
    with pytest.raises(ValueError, match=match):
        env.step(bad)


def test_out_of_range_is_clipped_not_an_error(env):
    obs, *_ = env.step(np.full(11, 5.0, np.float32))
    assert np.all(np.isfinite(obs))


def test_unknown_scenario_lists_valid_ids():
    with pytest.raises(gymnasium.error.Error):
        gymnasium.make("HRC-S99-v0")
    with pytest.raises(UnknownNameError, match="HRC-S11-v0"):
        hrc_bench.parallel_env("HRC-S99-v0")


def test_unknown_partner_lists_valid_names():
    with pytest.raises(UnknownNameError, match="follower"):
        hrc_bench.parallel_env("HRC-S11-v0", human="nobody")


def test_unknown_keyword_lists_valid_ones():
    with pytest.raises(TypeError, match="human"):
        gymnasium.make("HRC-S11-v0", humen="follower")
    with pytest.raises(UnknownNameError, match="policy_hz"):
        hrc_bench.parallel_env("HRC-S11-v0", config={"policy_hzz": 2})


def test_physics_blow_up_ends_with_a_labelled_failure():
    import pybullet as p
    e = hrc_bench.parallel_env("HRC-S21-v0")
    e.reset(seed=0)
    core = e.core
    p.resetBaseVelocity(core.obj.body, [np.nan, 0, 0], [0, 0, 0], physicsClientId=core.scene.client)
    obs, rew, term, trunc, info = e.step({a: np.zeros(11) for a in e.agents})
    assert term["g1"] and info["g1"]["failure"] == "physics"
    assert all(np.all(np.isfinite(o)) for o in obs.values()) and np.isfinite(rew["g1"])
    e.close()
