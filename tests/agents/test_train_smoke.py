"""Each of the six learners trains a few iterations on the fake env: its loss changes, its return improves."""
import importlib

import numpy as np
import pytest
from fake_marl_env import env_fns

from hrc_bench_agents.cli_train import algorithms, learners_of

MODULES = algorithms()


def test_the_trainable_agents_are_read_from_the_registry():
    assert {"ppo", "ippo", "mappo", "happo", "hatrpo", "pcgrad"} <= set(MODULES)
    assert "robot-script" not in MODULES and "privileged" not in MODULES      # nothing to train


@pytest.mark.parametrize("name", sorted(MODULES))
def test_agent_trains_and_improves(name, tiny_cfg, tmp_path):
    mod = importlib.import_module(MODULES[name])
    learners = learners_of(mod)
    cfg = tiny_cfg(learners=learners)
    res = mod.train(cfg, env_fns(8, learners), out_dir=str(tmp_path), progress=False)
    assert res.global_step == cfg.total_steps and res.iteration == 12
    losses = [h["g1/policy_loss"] for h in res.history]
    assert np.std(losses) > 0
    rets = [h["episode/return"] for h in res.history]
    probes = [h["perf/host_probe_us"] for h in res.history]     # the host's speed, once per iteration
    assert len(probes) == res.iteration and all(np.isfinite(probes)) and min(probes) > 0
    assert np.mean(rets[-3:]) > np.mean(rets[:3]) + 0.5, rets
    assert (tmp_path / "checkpoint_last.pt").exists()
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator
    tags = set()
    for f in (tmp_path / "tb").rglob("events.out.tfevents*"):   # ppo: rsl-rl's file and ours
        ea = EventAccumulator(str(f))
        ea.Reload()
        tags |= set(ea.Tags()["scalars"])
    assert {"episode/return", "episode/length", "g1/policy_loss"} <= tags, sorted(tags)


def test_v_s_a_critic_option_trains(tiny_cfg):
    from hrc_bench_agents import mappo
    cfg = tiny_cfg(critic="V(s,a)", total_steps=128 * 3)
    res = mappo.train(cfg, env_fns(8), progress=False)
    assert res.iteration == 3 and np.isfinite(res.history[-1]["critic/central/value_loss"])
