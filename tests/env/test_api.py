"""Both env APIs on every registered scenario: gymnasium's checker and PettingZoo's API and seed tests."""
import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

import hrc_bench
from hrc_bench import plugins

IDS = plugins.names("scenarios")


@pytest.mark.parametrize("sid", IDS)
def test_gymnasium_check_env(sid):
    env = gymnasium.make(sid)
    try:
        check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()


@pytest.mark.parametrize("sid", IDS)
def test_pettingzoo_parallel_api(sid):
    env = hrc_bench.parallel_env(sid)
    try:
        parallel_api_test(env, num_cycles=3)
    finally:
        env.close()


@pytest.mark.parametrize("sid", IDS)
def test_pettingzoo_seed_test(sid):
    parallel_seed_test(lambda: hrc_bench.parallel_env(sid), num_cycles=3)


def test_make_with_namespace_prefix_without_import():
    import subprocess
    import sys
    code = "import gymnasium; e = gymnasium.make('hrc_bench:HRC-S33-v0'); o, _ = e.reset(seed=0); print(o.shape)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "(210,)" in out.stdout


def test_parallel_env_has_two_learnable_agents_and_shared_reward():
    env = hrc_bench.parallel_env("HRC-S21-v0")
    obs, info = env.reset(seed=1)
    assert env.agents == ["g1", "human"]
    obs, rew, term, trunc, info = env.step({a: np.zeros(11, np.float32) for a in env.agents})
    assert rew["g1"] == rew["human"]
    assert set(info["g1"]) >= {"t", "success", "failure", "anchors", "anchor_provider", "hand_force", "reward_terms"}
    env.close()


def test_rgb_array_render_headless():
    env = gymnasium.make("HRC-S31-v0", render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.std() > 5  # not a blank image
    env.close()


def test_episode_ends_with_metrics_and_a_cause():
    """The leader pulls the OSP box to the goal: success at the 6th step (12 s at 0.5 Hz), judged once, in info."""
    env = gymnasium.make("HRC-S11-v0", human="leader", anchors="straight", config={"policy_hz": 0.5})
    env.reset(seed=0)
    for _ in range(40):
        _, _, term, trunc, info = env.step(np.zeros(11, np.float32))
        if term or trunc:
            break
    spec = env.unwrapped.core.spec
    assert term and not trunc
    ep = info["episode"]
    assert ep["success"] is True and ep["failure"] is None and ep["drop"] is False
    assert info["success"] is True and info["failure"] is None
    assert ep["steps"] == 6 and ep["duration_s"] == 12.0
    assert ep["final_pos_error_m"] <= spec.goal_pos_tol and ep["final_yaw_error_deg"] <= np.degrees(spec.goal_yaw_tol)
    assert ep["tilt_rate_deg_s"] is None and ep["max_tilt_deg"] is None  # OSP: nothing carried, tilt undefined
    env.close()
