"""rsl-rl-lib 5.x and 6.x report PPO's losses differently; the ppo agent reads both the same way."""
import math

import pytest
from fake_marl_env import env_fns

from hrc_bench_agents import ppo_rsl


def test_mean_losses_reads_5x_dict():
    out = ppo_rsl.mean_losses({"value": 0.5, "surrogate": -0.1, "entropy": 1.2})
    assert out == {"value": 0.5, "surrogate": -0.1, "entropy": 1.2}


def test_mean_losses_reads_6x_pair_and_flips_the_entropy_loss():
    losses, stats = {"value": 0.5, "surrogate": -0.1, "entropy": -1.2}, {"Optimizer/learning_rate": 3e-4}
    out = ppo_rsl.mean_losses((losses, stats))
    assert out == {"value": 0.5, "surrogate": -0.1, "entropy": pytest.approx(1.2)}
    assert losses["entropy"] == -1.2          # the runner's own dict is not altered


def test_training_logs_a_positive_entropy_for_a_gaussian_policy(tiny_cfg, tmp_path):
    """A Gaussian over 11 actions with std e^init_log_std has entropy 11·(½ln(2πe) + init_log_std) > 0
    for the default std; whatever the rsl-rl major, the history shows H, not −H."""
    cfg = tiny_cfg(total_steps=128, learners=("g1",))
    res = ppo_rsl.train(cfg, env_fns(8, ("g1",)), progress=False)
    expected = 11 * (0.5 * math.log(2 * math.pi * math.e) + cfg.init_log_std)
    h = res.history[0]["g1/entropy"]
    assert h == pytest.approx(expected, abs=0.5)
    assert res.history[0]["g1/policy_loss"] == pytest.approx(
        res.history[0]["g1/surrogate"] - cfg.entropy_coef * h)
