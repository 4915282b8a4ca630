"""Each reward term against a hand-computed case; v1 stays exactly the paper's three terms."""
import math

import numpy as np
import pytest

from hrc_bench.errors import UnknownNameError
from hrc_bench.task.reward import RewardConfig, RewardTracker

PATH = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
FLAT = np.zeros(4)


def tracker(version="v1", goal_yaw=None, carried=True, **kw):
    t = RewardTracker(RewardConfig(version=version, **kw), corridor=0.5, carried=carried, goal_yaw=goal_yaw)
    t.reset(PATH, np.array([0.0, 0.0]), yaw=0.0)
    return t


def test_v1_progress_tilt_and_drop_terms():
    t = tracker()
    r, terms = t.step(np.array([0.2, 0.0]), np.array([0.01, -0.01, 0.02, -0.02]), dropped=False)
    assert set(terms) == {"progress", "tilt", "drop"}
    assert terms["progress"] == pytest.approx(10 * 0.2)                  # 0.2 m closer to the anchor (1, 0)
    assert terms["tilt"] == pytest.approx(-2 * 0.06)                      # Σ|z − z̄| = 0.06 m
    assert r == pytest.approx(2.0 - 0.12)
    r, terms = t.step(np.array([0.2, 0.9]), FLAT, dropped=True)           # outside the corridor: no progress
    assert terms["progress"] == 0.0 and terms["drop"] == -50.0 and r == -50.0
    assert t.terminal(True, None) == {}                                   # v1 has no outcome terms


def test_v2_heading_term_is_the_decrease_of_the_heading_error():
    t = tracker("v2", goal_yaw=math.radians(90))
    _, terms = t.step(np.array([0.0, 0.0]), FLAT, False, yaw=math.radians(30))
    assert terms["heading"] == pytest.approx(10 * math.radians(30))     # 90° → 60° error
    _, terms = t.step(np.array([0.0, 0.0]), FLAT, False, yaw=math.radians(20))
    assert terms["heading"] == pytest.approx(-10 * math.radians(10))    # turning away costs
    _, terms = t.step(np.array([0.0, 0.0]), FLAT, False, yaw=math.radians(90 + 360))   # wraps
    assert terms["heading"] == pytest.approx(10 * math.radians(70))


def test_v2_heading_is_zero_without_a_goal_heading_and_a_replan_keeps_its_reference():
    t = tracker("v2", goal_yaw=None)
    _, terms = t.step(np.array([0.1, 0.0]), FLAT, False, yaw=1.0)
    assert terms["heading"] == 0.0 and set(terms) == {"progress", "tilt", "drop", "heading", "success", "failure"}
    t = tracker("v2", goal_yaw=0.0)
    t.step(np.array([0.0, 0.0]), FLAT, False, yaw=0.5)
    t.reset(PATH, np.array([0.0, 0.0]))                                   # a replan: no yaw passed
    _, terms = t.step(np.array([0.0, 0.0]), FLAT, False, yaw=0.3)
    assert terms["heading"] == pytest.approx(10 * 0.2)


def test_v2_outcome_terms():
    t = tracker("v2")
    assert t.terminal(True, None) == {"success": 50.0, "failure": 0.0}
    for cause in ("tilt", "collision", "balance", "timeout"):
        assert t.terminal(False, cause) == {"success": 0.0, "failure": -25.0}
    assert t.terminal(False, "drop") == {"success": 0.0, "failure": 0.0}   # the drop term already charged it
    custom = tracker("v2", success_bonus=7.0, failure_penalty={"timeout": 3.0})
    assert custom.terminal(True, None)["success"] == 7.0 and custom.terminal(False, "timeout")["failure"] == -3.0
    assert t.zero_terms() == dict.fromkeys(("progress", "tilt", "drop", "heading", "success", "failure"), 0.0)
    assert tracker().zero_terms() == {"progress": 0.0, "tilt": 0.0, "drop": 0.0}


def test_pushed_objects_have_no_tilt_term_and_unknown_versions_are_named():
    t = tracker(carried=False)
    assert t.step(np.array([0.1, 0.0]), np.array([0.1, -0.1, 0.1, -0.1]), False)[1]["tilt"] == 0.0
    with pytest.raises(UnknownNameError, match="v3"):
        RewardConfig(version="v9")


def test_v3_force_term_charges_the_internal_force_above_its_deadband_either_sign():
    t = tracker("v3")
    for force, cost in ((0.0, 0.0), (5.0, 0.0), (-4.9, 0.0), (15.0, 0.5), (-25.0, 1.0)):
        r, terms = t.step(np.array([0.0, 0.0]), FLAT, False, internal_force_n=force)
        assert set(terms) == {"progress", "tilt", "drop", "force"}
        assert terms["force"] == pytest.approx(-cost) and r == pytest.approx(sum(terms.values()))
    _, terms = tracker("v3", eta=0.2, force_deadband_n=10.0).step(np.array([0.2, 0.0]), FLAT, False,
                                                                  internal_force_n=12.0)
    assert terms["force"] == pytest.approx(-0.4) and terms["progress"] == pytest.approx(2.0)
    assert t.terminal(True, None) == {} and t.zero_terms() == dict.fromkeys(("progress", "tilt", "drop", "force"), 0.0)
    _, terms = tracker("v1").step(np.array([0.0, 0.0]), FLAT, False, internal_force_n=50.0)
    assert "force" not in terms                                           # v1 and v2 never see it


def test_v3_charges_the_force_the_partner_feels():
    """In the env, the force term is of the internal force the privileged state reports for the same step
    (what the partner's tolerance is judged on at its next act)."""
    import hrc_bench
    env = hrc_bench.parallel_env("HRC-S21-v0", human="follower", learners=("g1",),
                                 config={"reward": {"version": "v3", "force_deadband_n": 0.0}})
    try:
        env.reset(seed=0)
        seen = []
        for k in range(12):
            a = np.zeros(11, np.float32)
            a[0] = 1.0 if k % 4 < 2 else -1.0                            # surge forward and back: the grip works
            _, rew, term, trunc, info = env.step({"g1": a})
            force = env.privileged_state()["internal_force"]
            seen.append(abs(force))
            assert info["g1"]["reward_terms"]["force"] == pytest.approx(-0.05 * abs(force))
            assert rew["g1"] == pytest.approx(sum(info["g1"]["reward_terms"].values()))
            if term["g1"] or trunc["g1"]:
                break
    finally:
        env.close()
    assert max(seen) > 1.0                                                # a real force was charged


def test_v2_reaches_the_env_and_its_info():
    import hrc_bench
    env = hrc_bench.parallel_env("HRC-S11-v0", human="leader", learners=("g1",),
                                 config={"reward": {"version": "v2"}})
    try:
        env.reset(seed=0)
        steps = []
        for _ in range(40):
            obs, rew, term, trunc, info = env.step({"g1": np.zeros(11, np.float32)})
            steps.append((rew["g1"], info["g1"]))
            if term["g1"] or trunc["g1"]:
                break
    finally:
        env.close()
    for rew, info in steps:
        assert set(info["reward_terms"]) == {"progress", "tilt", "drop", "heading", "success", "failure"}
        assert rew == pytest.approx(sum(info["reward_terms"].values()))
    last = steps[-1][1]
    assert last["success"] and last["reward_terms"]["success"] == 50.0   # the script with a leader finishes S11
    team = last["episode"]                  # the team metrics close the episode too (task/team.py)
    assert team["concurrent_motion"] > 0.5 and team["idle_g1"] + team["idle_human"] < 0.5   # they move together
    assert 0 < team["hand_force_p95_n"] <= team["hand_force_peak_n"] and team["time_over_limit_s"] == 0.0
