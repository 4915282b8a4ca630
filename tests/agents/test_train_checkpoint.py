"""Checkpoint → resume continues the counters; the evaluation-time agent loads and acts."""
import importlib.metadata as md

import numpy as np
import pytest
import torch
from fake_marl_env import env_fns

from hrc_bench_agents import happo, ppo_rsl
from hrc_bench_agents.common.trainer import CheckpointError, load_checkpoint


def test_resume_continues_step_counter(tiny_cfg, tmp_path):
    cfg = tiny_cfg(total_steps=128 * 4, checkpoint_every=2)
    first = happo.train(cfg, env_fns(8), out_dir=str(tmp_path / "a"), progress=False)
    assert first.iteration == 4 and first.global_step == 512
    ck = load_checkpoint(first.checkpoint, "happo")
    assert ck["global_step"] == 512 and ck["iteration"] == 4
    more = happo.train(cfg.replace(total_steps=128 * 6), env_fns(8), out_dir=str(tmp_path / "b"),
                       resume=first.checkpoint, progress=False)
    assert more.iteration == 6 and more.global_step == 768 and len(more.history) == 2
    assert more.history[0]["global_step"] == 640
    with pytest.raises(CheckpointError):
        load_checkpoint(first.checkpoint, "mappo")


def test_ppo_resume(tiny_cfg, tmp_path):
    cfg = tiny_cfg(total_steps=128 * 2, learners=("g1",))
    first = ppo_rsl.train(cfg, env_fns(8, ("g1",)), out_dir=str(tmp_path / "a"), progress=False)
    more = ppo_rsl.train(cfg.replace(total_steps=128 * 3), env_fns(8, ("g1",)), out_dir=str(tmp_path / "b"),
                         resume=first.checkpoint, progress=False)
    assert (first.global_step, more.global_step, more.iteration) == (256, 384, 3)


@pytest.mark.parametrize("name", ["ppo", "happo"])
def test_policy_agent_loads_and_acts_deterministically(name, tiny_cfg, tmp_path):
    from hrc_bench_agents.cli_train import algorithm_module, learners_of
    mod = algorithm_module(name)
    learners = learners_of(mod)
    res = mod.train(tiny_cfg(total_steps=128, learners=learners), env_fns(8, learners), out_dir=str(tmp_path),
                    progress=False)
    factory = {ep.name: ep for ep in md.entry_points(group="hrc_bench.agents")}[name].load()
    agent = factory(checkpoint=res.checkpoint, controls=learners)
    assert agent.controls == learners and agent.id == f"{name}-v0"
    # by default only the robot's actor is evaluated (the test partners drive the human)
    assert factory(checkpoint=res.checkpoint).controls == ("g1",)
    agent.reset(seed=3)
    obs = {a: (5 * np.random.default_rng(1).standard_normal(210)).astype(np.float32) for a in ("g1", "human")}
    a1, a2 = agent.act(obs), agent.act(obs)
    assert set(a1) == set(learners)
    for a in learners:
        assert a1[a].shape == (11,) and a1[a].dtype == np.float32
        assert np.all(np.abs(a1[a]) <= 1.0) and np.array_equal(a1[a], a2[a])
    # the loaded weights are the trained ones
    ck = torch.load(res.checkpoint, weights_only=False)
    assert torch.equal(agent.actors["g1"].mlp[0].weight, ck["actors"]["g1"]["mlp.0.weight"])


def test_untrained_factory_and_worker_processes(tiny_cfg):
    agent = happo.load()
    assert agent.config["untrained"] and agent.controls == ("g1",)
    assert happo.load(controls=("g1", "human")).controls == ("g1", "human")
    res = happo.train(tiny_cfg(total_steps=128 * 2, workers=2), env_fns(8), progress=False)
    assert res.global_step == 256


class _Broken:
    possible_agents = ["g1", "human"]

    def reset(self, seed=None, options=None):
        raise RuntimeError("boom")


def test_worker_errors_are_reported():
    from hrc_bench_agents.common.rollout import EnvWorkerError, VecMultiAgentEnv
    vec = VecMultiAgentEnv([lambda: _Broken(), lambda: _Broken()], workers=1)
    with pytest.raises(EnvWorkerError, match="boom"):
        vec.reset()


@pytest.mark.parametrize("name", ["ppo", "happo"])
def test_checkpoints_kept_at_the_budget_quarters(name, tiny_cfg, tmp_path):
    """Besides every checkpoint_every iterations, the first iteration at or past 25, 50 and 75 % of the budget
    writes one (a track's learning curve), and the last iteration always does."""
    from hrc_bench_agents.cli_train import algorithm_module, learners_of
    mod = algorithm_module(name)
    learners = learners_of(mod)
    cfg = tiny_cfg(total_steps=128 * 8, checkpoint_every=100, learners=learners)   # batch 128: 8 iterations
    mod.train(cfg, env_fns(8, learners), out_dir=str(tmp_path), progress=False)
    kept = sorted(p.name for p in (tmp_path / "checkpoints").glob("iter_*.pt"))
    assert kept == [f"iter_{i:06d}.pt" for i in (2, 4, 6, 8)]
    assert load_checkpoint(tmp_path / "checkpoints" / "iter_000002.pt", name)["global_step"] == 256
