"""The episode life cycle in both APIs: stepping with no episode running, after it ended (terminated or
truncated) and any call after close() are typed errors that say what to do."""
import dataclasses

import gymnasium
import numpy as np
import pytest

import hrc_bench
from hrc_bench.errors import EnvClosedError, EpisodeOverError, ResetNeededError

APIS = ("gymnasium", "pettingzoo")
A0 = np.zeros(11, np.float32)
# an S11 episode that ends in success at step 6 (the leader partner pulls the box to the goal)
ENDS_AT_6 = dict(human="leader", anchors="straight", config={"policy_hz": 0.5})


def _make(api, sid="HRC-S11-v0", **kw):
    if api == "gymnasium":
        return gymnasium.make(sid, **kw)
    return hrc_bench.parallel_env(sid, learners=("g1",), **kw)


def _core(api, env):
    return env.unwrapped.core if api == "gymnasium" else env.core


def _step(api, env):
    if api == "gymnasium":
        return env.step(A0)
    obs, rew, term, trunc, info = env.step({"g1": A0})
    return obs["g1"], rew["g1"], term["g1"], trunc["g1"], info["g1"]


def _play_out(api, env, limit=40):
    for _ in range(limit):
        out = _step(api, env)
        if out[2] or out[3]:
            return out
    raise AssertionError(f"no end within {limit} steps")


@pytest.mark.parametrize("api", APIS)
def test_step_after_termination_says_call_reset(api):
    env = _make(api, **ENDS_AT_6)
    try:
        env.reset(seed=0)
        _, _, term, trunc, info = _play_out(api, env)
        assert term and not trunc and info["episode"]["success"] and info["episode"]["steps"] == 6
        with pytest.raises(EpisodeOverError) as e:
            _step(api, env)
        assert str(e.value) == ("step() after the episode ended (terminated: success) at step 6; "
                                "call reset() to start a new episode")
        if api == "pettingzoo":
            assert env.agents == []
            with pytest.raises(EpisodeOverError, match=r"at step 6; call reset\(\)"):
                env.step({})  # what a loop over env.agents sends once they are all done
        env.reset(seed=0)  # a reset starts a new episode
        assert _step(api, env)[2:4] == (False, False)
    finally:
        env.close()


@pytest.mark.parametrize("api", APIS)
def test_step_after_truncation_says_call_reset(api):
    env = _make(api)
    try:
        core = _core(api, env)
        core.spec = dataclasses.replace(core.spec, time_limit=1.0)  # two policy steps at 2 Hz
        env.reset(seed=0)
        _, _, term, trunc, info = _play_out(api, env)
        assert trunc and not term and info["episode"]["failure"] == "timeout" and info["episode"]["steps"] == 2
        with pytest.raises(EpisodeOverError, match=r"^step\(\) after the episode ended \(truncated: timeout\) at "
                                                   r"step 2; call reset\(\) to start a new episode$"):
            _step(api, env)
        if api == "pettingzoo":
            with pytest.raises(EpisodeOverError, match=r"truncated.*call reset\(\)"):
                env.step({})
    finally:
        env.close()


def test_step_before_reset_says_call_reset():
    penv = hrc_bench.parallel_env("HRC-S11-v0")
    genv = gymnasium.make("HRC-S11-v0")
    try:
        for call in (lambda: penv.step({"g1": A0, "human": A0}), lambda: penv.step({}),
                     lambda: genv.unwrapped.step(A0)):
            with pytest.raises(ResetNeededError, match=r"^step\(\) before reset\(\); call reset\(\) to start"):
                call()
        with pytest.raises(ResetNeededError, match=r"state\(\) before reset\(\)"):
            penv.state()
        with pytest.raises(gymnasium.error.ResetNeeded):  # gymnasium.make's own order check comes first
            genv.step(A0)
    finally:
        penv.close()
        genv.close()


@pytest.mark.parametrize("api", APIS)
@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_every_call_after_close_says_make_a_new_env(api, render_mode):
    env = _make(api, render_mode=render_mode)
    env.reset(seed=0)
    env.close()
    env.close()  # closing again is fine
    base = env.unwrapped if api == "gymnasium" else env
    calls = {"step()": lambda: _step(api, env), "reset()": lambda: env.reset(seed=0), "render()": env.render,
             "describe()": base.describe}
    if api == "pettingzoo":
        calls["state()"] = env.state
    for name, call in calls.items():
        with pytest.raises(EnvClosedError) as e:
            call()
        assert str(e.value) == (f"{name} on a closed HRC-S11-v0 env: close() released its physics server; "
                                "make a new env (gymnasium.make / hrc_bench.parallel_env)")
