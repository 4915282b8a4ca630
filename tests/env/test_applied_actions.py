"""The replay seam of the driver: ``applied_actions()`` reports what a step applied (the partner model's output
included), and feeding it back through ``step(actions, human_yield)`` with the human driven from outside plays
the same episode, bit for bit."""
import numpy as np
import pytest

import hrc_bench
from hrc_bench.errors import ActionError, ResetNeededError

SID, PARTNER, PARAMS = "HRC-S11-v0", "hesitant", {"plant": 0.6, "stop_s": (0.5, 1.0), "go_s": (0.5, 1.0)}


def _play(env, actions_at, steps=4):
    env.reset(seed=3)
    for k in range(steps):
        acts, y = actions_at(k)
        env.step(acts, **({} if y is None else {"human_yield": y}))
        yield env.applied_actions(), env.poses(), env.state()


def test_applied_actions_fed_back_play_the_same_steps():
    led = hrc_bench.parallel_env(SID, human=PARTNER, human_params=PARAMS, learners=("g1",))
    g1 = [np.full(11, 0.1 * k) for k in range(4)]
    try:
        with pytest.raises(ResetNeededError):
            led.applied_actions()
        led.reset(seed=3)
        assert led.applied_actions() is None       # nothing applied yet this episode
        first = list(_play(led, lambda k: ({"g1": g1[k]}, None)))
    finally:
        led.close()
    applied = [a for a, _, _ in first]
    assert all(a["g1"].dtype == np.float64 and a["human"].shape == (11,) for a in applied)
    assert np.array_equal(applied[2]["g1"], np.clip(g1[2], -1, 1))
    assert any(a["human_yield"] != 1.0 for a in applied)   # the planted feet are part of what a step applied
    both = hrc_bench.parallel_env(SID, human=PARTNER, human_params=PARAMS, learners=("g1", "human"))
    try:
        again = list(_play(both, lambda k: ({"g1": applied[k]["g1"], "human": applied[k]["human"]},
                                            applied[k]["human_yield"])))
    finally:
        both.close()
    for (a1, p1, s1), (a2, p2, s2) in zip(first, again):
        assert p1 == p2 and s1.tobytes() == s2.tobytes()
        assert all(np.array_equal(a1[k], a2[k]) for k in ("g1", "human")) and a1["human_yield"] == a2["human_yield"]


def test_human_yield_is_checked():
    env = hrc_bench.parallel_env(SID, learners=("g1",))
    try:
        env.reset(seed=0)
        with pytest.raises(ActionError, match="with the human's action only"):
            env.step({"g1": np.zeros(11)}, human_yield=0.5)
    finally:
        env.close()
    env = hrc_bench.parallel_env(SID, learners=("g1", "human"))
    try:
        env.reset(seed=0)
        with pytest.raises(ActionError, match=r"in \[0, 1\]"):
            env.step({"g1": np.zeros(11), "human": np.zeros(11)}, human_yield=float("nan"))
    finally:
        env.close()


def test_a_wrong_override_applies_nothing():
    """human_yield and human_grip are read together: a wrong grip leaves the yield as it was (and the step
    can be taken again)."""
    env = hrc_bench.parallel_env(SID, learners=("g1", "human"))
    try:
        env.reset(seed=0)
        body = env.core.world.body("human")
        both = {"g1": np.zeros(11), "human": np.zeros(11)}
        with pytest.raises(ActionError, match="human_grip must be True, False or None"):
            env.step(both, human_yield=0.25, human_grip="yes")
        assert body.yield_gain == 1.0 and body.holds
        env.step(both, human_yield=0.25, human_grip=False)
        assert body.yield_gain == 0.25 and env.applied_actions()["human_grip"] is False
    finally:
        env.close()
