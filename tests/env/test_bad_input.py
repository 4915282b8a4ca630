"""Bad input to both APIs: each is a typed error that says what was wrong and what is valid. Actions follow the
one rule of hrc_bench/task/action.py (NaN/inf or a wrong shape: ActionError; out of [-1, 1]: clipped)."""
import gymnasium
import numpy as np
import pytest

import hrc_bench
from hrc_bench.env import inputs
from hrc_bench.errors import ActionError, UnknownNameError
from hrc_bench.task.action import to_command

APIS = ("gymnasium", "pettingzoo")
OVER = np.array([2.0, -3.0, 0.5, 1.5, -1.5, 0.2, 7.0, -0.1, 1.0, -1.0, 0.0], np.float32)  # out of [-1, 1]


def _make(api):
    return gymnasium.make("HRC-S11-v0") if api == "gymnasium" else hrc_bench.parallel_env("HRC-S11-v0")


def _step(api, env, g1, human=np.zeros(11, np.float32)):
    if api == "gymnasium":
        return env.step(g1)
    return env.step({"g1": g1, "human": human})


@pytest.fixture(scope="module", params=APIS)
def env(request):
    e = _make(request.param)
    e.reset(seed=0)
    e.api = request.param
    yield e
    e.close()


@pytest.mark.parametrize("bad, given", [
    (np.full(11, np.nan), "non-finite values (NaN at indices [0, 1"),
    (np.r_[np.zeros(10), np.inf], "non-finite values (inf at indices [10])"),
    (np.zeros(10), "has shape (10,)"),
    (np.zeros((2, 11)), "has shape (2, 11)"),
    ("forward", "not numeric (str"),
])
def test_bad_actions_raise_value_error_naming_agent_shape_and_what_was_given(env, bad, given):
    with pytest.raises(ActionError) as e:
        _step(env.api, env, bad)
    msg = str(e.value)
    assert isinstance(e.value, ValueError)
    assert "action for 'g1'" in msg and "expected a finite float array of shape (11,)" in msg and given in msg, msg


def test_bad_human_action_names_the_human():
    e = hrc_bench.parallel_env("HRC-S11-v0")
    e.reset(seed=0)
    try:
        with pytest.raises(ActionError, match=r"action for 'human' has non-finite values \(inf.*shape \(11,\)"):
            e.step({"g1": np.zeros(11), "human": np.r_[np.zeros(10), -np.inf]})
        with pytest.raises(ActionError, match=r"no action for \['human'\]; expected one action of shape \(11,\) "
                                              r"for each of \['g1', 'human'\]"):
            e.step({"g1": np.zeros(11)})
        with pytest.raises(UnknownNameError, match="unknown acting agent 'robot2'; valid: g1, human"):
            e.step({"g1": np.zeros(11), "human": np.zeros(11), "robot2": np.zeros(11)})
    finally:
        e.close()


def test_a_scripted_agent_is_not_an_acting_agent():
    e = hrc_bench.parallel_env("HRC-S11-v0", learners=("g1",))
    e.reset(seed=0)
    try:
        with pytest.raises(UnknownNameError, match="unknown acting agent 'human'; valid: g1"):
            e.step({"g1": np.zeros(11), "human": np.zeros(11)})
    finally:
        e.close()


@pytest.mark.parametrize("api", APIS)
def test_out_of_range_is_clipped_to_exactly_the_clipped_action(api):
    """Not an error: the command the env applies, and the step that follows, are those of clip(a, -1, 1)."""
    envs = [_make(api), _make(api)]
    try:
        for e in envs:
            e.reset(seed=0)
        cores = [e.unwrapped.core if api == "gymnasium" else e.core for e in envs]
        u_base = {a: inputs.nominal(cores[0], a) for a in ("g1", "human")}
        clipped = np.clip(OVER.astype(np.float64), -1.0, 1.0)
        out_raw = _step(api, envs[0], OVER, human=-OVER)
        out_clipped = _step(api, envs[1], clipped, human=-clipped)
        expected_g1 = to_command(u_base["g1"], clipped, cores[0].cfg.action)
        assert cores[0].world.last_u["g1"].tobytes() == expected_g1.tobytes()
        assert cores[1].world.last_u["g1"].tobytes() == expected_g1.tobytes()
        if api == "pettingzoo":
            expected_h = to_command(u_base["human"], -clipped, cores[0].cfg.action)
            assert cores[0].world.last_u["human"].tobytes() == expected_h.tobytes()
        obs_raw, obs_clipped = out_raw[0], out_clipped[0]
        if api == "pettingzoo":
            obs_raw, obs_clipped = np.concatenate(list(obs_raw.values())), np.concatenate(list(obs_clipped.values()))
        assert np.all(np.isfinite(obs_raw)) and obs_raw.tobytes() == obs_clipped.tobytes()
        assert out_raw[1] == out_clipped[1]  # the same reward
    finally:
        for e in envs:
            e.close()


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
    p.resetBaseVelocity(core.world.bodies()["object"], [np.nan, 0, 0], [0, 0, 0], physicsClientId=core.world.client)
    obs, rew, term, trunc, info = e.step({a: np.zeros(11) for a in e.agents})
    assert term["g1"] and info["g1"]["failure"] == "physics"
    assert all(np.all(np.isfinite(o)) for o in obs.values()) and np.isfinite(rew["g1"])
    e.close()
