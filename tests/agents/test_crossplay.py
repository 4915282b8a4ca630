"""The crossplay agent: one run's learned G1 beside another run's learned human, evaluated as one agent."""
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from fake_marl_env import env_fns

from hrc_bench.evaluation.episode import load_agent
from hrc_bench_agents import happo, ippo, ppo_rsl

sys.path.insert(0, str(Path(__file__).parents[1] / "evaluation"))
from _eval_fakes import FakeEnvFactory  # noqa: E402


@pytest.fixture
def runs(tiny_cfg, tmp_path):
    cfg = tiny_cfg(total_steps=128)
    return {"happo": happo.train(cfg, env_fns(8), out_dir=str(tmp_path / "happo"), progress=False).checkpoint,
            "ippo": ippo.train(cfg.replace(seed=1), env_fns(8), out_dir=str(tmp_path / "ippo"),
                               progress=False).checkpoint,
            "ppo": ppo_rsl.train(cfg.replace(learners=("g1",)), env_fns(8, ("g1",)), out_dir=str(tmp_path / "ppo"),
                                 progress=False).checkpoint}


def test_the_pair_acts_with_each_sides_own_actor(runs):
    agent = load_agent("crossplay", f"{runs['happo']},{runs['ippo']}")
    assert agent.id == "xp-happo-s0-ippo-s1-v0" and agent.controls == ("g1", "human")
    src = agent.config["crossplay"]
    assert (src["g1"]["agent"], src["human"]["agent"], src["human"]["train_seed"]) == ("happo", "ippo", 1)
    assert len(src["g1"]["checkpoint_sha256"]) == 64
    for side, key in (("g1", "happo"), ("human", "ippo")):
        ck = torch.load(runs[key], weights_only=False)
        assert torch.equal(agent.actors[side].mlp[0].weight, ck["actors"][side]["mlp.0.weight"])
    obs = {a: np.random.default_rng(i).uniform(-1, 1, 210).astype(np.float32) for i, a in enumerate(("g1", "human"))}
    act = agent.act(obs)
    assert set(act) == {"g1", "human"} and all(v.shape == (11,) for v in act.values())
    self_play = load_agent("crossplay", f"{runs['happo']},{runs['happo']}")
    assert self_play.id == "xp-happo-s0-happo-s0-v0"


@pytest.mark.parametrize("bad, match", [("one.pt", "G1_CKPT,HUMAN_CKPT"), (",", "G1_CKPT,HUMAN_CKPT"),
                                        (None, "G1_CKPT,HUMAN_CKPT")])
def test_a_pair_that_is_not_two_checkpoints_is_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        load_agent("crossplay", bad)


def test_a_side_without_that_actor_is_refused(runs):
    with pytest.raises(ValueError, match="has no human actor"):
        load_agent("crossplay", f"{runs['happo']},{runs['ppo']}")


def test_a_crossplay_evaluation_records_both_sources(runs, tmp_path, monkeypatch):
    from hrc_bench.evaluation import crossplay, episode
    from hrc_bench.evaluation.runner import EvalConfig, evaluate
    monkeypatch.setattr(episode, "default_env_factory", FakeEnvFactory())
    res = evaluate(EvalConfig(agent="crossplay", checkpoint=f"{runs['happo']},{runs['ippo']}", split="test-id",
                              episodes=7, scenarios="S11,S21", workers=0, out=str(tmp_path / "xp")), progress=False)
    rec = res.record
    assert rec["agent"]["id"] == "xp-happo-s0-ippo-s1-v0" and rec["agent"]["controls"] == ["g1", "human"]
    assert crossplay.is_crossplay(rec) and len(rec["episodes"]) == 14 and res.errors == 0
    import hashlib
    both = Path(runs["happo"]).read_bytes() + Path(runs["ippo"]).read_bytes()
    assert rec["agent"]["checkpoint_sha256"] == hashlib.sha256(both).hexdigest()   # the pair, in order
    m, = crossplay.matrices([rec])
    assert (m.rows, m.cols) == (["happo-s0"], ["ippo-s1"]) and m.cells[("happo-s0", "ippo-s1")][1] == 14
