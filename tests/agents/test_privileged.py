"""The privileged reference: integral action on the lateral offset, waiting for stopped partners, and
evaluation handing it (and only it) the episode's partner."""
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


def test_it_waits_only_for_a_stopped_hesitant_or_fatigued_partner():
    assert PrivilegedReference().hold == 0.0                          # off by default (measured: it hurts)
    agent = PrivilegedReference(hold=1.0)
    agent.reset(0)
    assert agent.act(obs())["g1"][0] == 0.0                            # no partner known: never waits
    agent.observe_partner({"model": "hesitant", "params": {}})
    assert agent.act(obs(ptn_v=(0.01, 0.0)))["g1"][0] == -1.0
    assert agent.act(obs(ptn_v=(0.3, 0.0)))["g1"][0] == 0.0
    agent.observe_partner({"model": "follower", "params": {}})
    assert agent.act(obs())["g1"][0] == 0.0
