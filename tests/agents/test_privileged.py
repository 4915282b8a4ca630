"""The privileged reference: integral action on the lateral offset and walking at the partner's pace (its
intent, from the env's privileged state)."""
import numpy as np
import pytest

from hrc_bench.task.observation import DIM, SLICES
from hrc_bench_agents.privileged import PrivilegedReference


def obs(y0=0.0, ptn_v=(0.0, 0.0)):
    o = np.zeros(DIM, np.float32)
    o[SLICES["anchors"].start + 1] = y0
    o[SLICES["ptn_vel"]] = ptn_v
    return {"g1": o}


def test_integral_action_grows_under_a_constant_offset_and_is_bounded():
    agent = PrivilegedReference(kp=1.0, ki=0.5, i_max=0.4)
    agent.reset(0)
    a = [float(agent.act(obs(0.02))["g1"][1]) for _ in range(5)]
    assert a[0] == pytest.approx((0.02 + 0.5 * 0.01) / 0.2)            # kp·y0 + ki·(y0·dt), per 0.2 m
    assert all(b > c for b, c in zip(a[1:], a[:-1]))                   # the integral keeps pushing
    for _ in range(200):
        agent.act(obs(0.5))
    assert agent.integral == pytest.approx(0.4) and float(agent.act(obs(0.5))["g1"][1]) == 1.0
    agent.reset(1)
    assert agent.integral == 0.0


def test_it_walks_at_the_share_of_the_nominal_velocity_the_partner_means_to_walk_at():
    from hrc_bench_agents.privileged import M
    u = np.zeros(11)
    u[:3] = (0.25, 0.04, 0.1)
    agent = PrivilegedReference()
    agent.reset(0)
    assert not agent.act(obs())["g1"].any()                              # no state known: the nominal command
    agent.observe_privileged({"t": 3.0, "g1_nominal": u, "partner_intent": 0.0})
    a = agent.act(obs())["g1"]
    np.testing.assert_allclose(u[:3] + M[:3] * a[:3], 0.0, atol=1e-6)    # a paused partner: the G1 stops too
    agent.observe_privileged({"t": 3.5, "g1_nominal": u, "partner_intent": 1.4})
    np.testing.assert_allclose((u[:3] + M[:3] * agent.act(obs())["g1"][:3]) / u[:3], 1.4, rtol=1e-5)
    agent.observe_privileged({"t": 4.0, "g1_nominal": u, "partner_intent": None})   # a follower: no intent
    assert not agent.act(obs())["g1"].any()
    fast = 10.0 * u
    agent.observe_privileged({"t": 4.5, "g1_nominal": fast, "partner_intent": 0.0})
    assert np.all(np.abs(agent.act(obs())["g1"]) <= 1.0)                   # the residual stays an action
    off = PrivilegedReference(match=0.0)
    off.reset(0)
    off.observe_privileged({"t": 3.0, "g1_nominal": u, "partner_intent": 0.0})
    assert not off.act(obs())["g1"].any()


def test_evaluation_hands_it_the_real_envs_privileged_state():
    import hrc_bench
    env = hrc_bench.parallel_env("HRC-S21-v0", human="hesitant", learners=("g1",))
    try:
        obs_, _ = env.reset(seed=3)
        state = env.privileged_state()
        np.testing.assert_allclose(state["g1_nominal"], env.core.nominal("g1"))
        assert state["t"] == 0.0 and state["partner_intent"] == pytest.approx(0.0)   # its ramp starts at rest
        env.step({"g1": np.zeros(11, np.float32)})
        assert env.privileged_state()["partner_intent"] > 0.0
    finally:
        env.close()
    follower = hrc_bench.parallel_env("HRC-S21-v0", human="follower", learners=("g1",))
    try:
        follower.reset(seed=3)
        assert follower.privileged_state()["partner_intent"] is None
    finally:
        follower.close()
