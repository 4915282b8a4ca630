"""The committed checkpoints are what `hrc-bench evaluate --agent NAME [--train-seed S]` scores by default."""
import re

import pytest

from hrc_bench import plugins
from hrc_bench.evaluation.episode import default_checkpoint, load_agent
from hrc_bench_agents.common.policy_agent import CHECKPOINTS

SHIPPED = sorted(CHECKPOINTS.glob("*.pt"))
TRACKED = sorted(CHECKPOINTS.glob("*/*.pt"))     # checkpoints/<track>/<agent>-s<seed>.pt


def test_there_are_shipped_checkpoints_and_each_is_named_agent_seed():
    assert SHIPPED, f"no checkpoints in {CHECKPOINTS}"
    learned = set(plugins.names("agents")) - {"robot-script"}
    for path in SHIPPED:
        m = re.fullmatch(r"(.+)-s(\d+)\.pt", path.name)
        assert m and m.group(1) in learned, f"{path.name}: expected <agent>-s<seed>.pt, agent one of {learned}"
        assert (path.parent / f"{path.stem}.config.json").is_file(), f"{path.name} has no config.json beside it"


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_default_checkpoint_resolves_and_loads_trained_weights(path):
    name, seed = re.fullmatch(r"(.+)-s(\d+)\.pt", path.name).groups()
    ck = default_checkpoint(name, int(seed))
    assert ck is not None and ck == str(path.resolve())
    agent = load_agent(name, ck)
    assert not agent.config["untrained"] and agent.config["global_step"] > 0
    assert agent.config["train_config"]["seed"] == int(seed) and agent.controls == ("g1",)


@pytest.mark.parametrize("path", TRACKED, ids=[f"{p.parent.name}-{p.stem}" for p in TRACKED])
def test_each_committed_track_checkpoint_resolves_by_track_and_was_trained_on_its_budget(path):
    from hrc_bench.evaluation import tracks
    name, seed = re.fullmatch(r"(.+)-s(\d+)\.pt", path.name).groups()
    track = path.parent.name
    assert track in tracks.TRACKS, f"{path}: folder {track!r} is no track; tracks: {list(tracks.TRACKS)}"
    assert default_checkpoint(name, int(seed), track) == str(path.resolve())
    assert (path.parent / f"{path.stem}.config.json").is_file(), f"{path} has no config.json beside it"
    cfg = load_agent(name, str(path)).config
    assert cfg["train_config"]["track"] == track and cfg["train_config"]["seed"] == int(seed)
    assert cfg["global_step"] >= tracks.TRACKS[track].env_steps and not cfg["untrained"]


def test_no_shipped_checkpoint_means_none():
    assert default_checkpoint("happo", 999) is None
    assert default_checkpoint("robot-script", 0) is None   # needs no weights: its factory has no default


def test_a_track_resolves_its_own_committed_checkpoints(tiny_cfg, tmp_path, monkeypatch):
    """`hrc-bench evaluate --agent NAME --track T` scores checkpoints/T/NAME-sS.pt; none there is an error that
    says how to get one, and a checkpoint trained on another budget is refused."""
    from fake_marl_env import env_fns

    from hrc_bench.errors import HRCError, UnknownNameError
    from hrc_bench.evaluation.runner import EvalConfig, evaluate
    from hrc_bench_agents import ppo_rsl
    from hrc_bench_agents.common import policy_agent

    monkeypatch.setattr(policy_agent, "CHECKPOINTS", tmp_path)
    import json

    import torch

    from hrc_bench_agents.common.trainer import export_policy
    res = ppo_rsl.train(tiny_cfg(total_steps=128, learners=("g1",)), env_fns(8, ("g1",)),
                        out_dir=str(tmp_path / "run"), progress=False)
    (tmp_path / "100k").mkdir()
    shipped = tmp_path / "100k" / "ppo-s0.pt"
    export_policy(res.checkpoint, shipped)
    ck = torch.load(shipped, weights_only=False)     # as if trained on the track (a real one takes hours)
    ck["config_json"] = json.dumps(dict(json.loads(ck["config_json"]), track="100k"))
    torch.save(ck, shipped)
    assert default_checkpoint("ppo", 0, "100k") == str(shipped)
    assert default_checkpoint("ppo", 0) is None and default_checkpoint("ppo", 1, "100k") is None
    assert load_agent("ppo", str(shipped)).config["train_config"]["track"] == "100k"

    with pytest.raises(UnknownNameError, match="100k"):
        evaluate(EvalConfig(agent="ppo", track="200k", out=str(tmp_path / "e0")), progress=False)
    with pytest.raises(HRCError, match="ships no checkpoint trained on track 1M"):
        evaluate(EvalConfig(agent="ppo", track="1M", out=str(tmp_path / "e1")), progress=False)
    other = ppo_rsl.train(tiny_cfg(total_steps=128, learners=("g1",)), env_fns(8, ("g1",)),
                          out_dir=str(tmp_path / "run2"), progress=False)
    with pytest.raises(HRCError, match="trained on no track"):
        evaluate(EvalConfig(agent="ppo", track="100k", checkpoint=other.checkpoint, out=str(tmp_path / "e2")),
                 progress=False)
