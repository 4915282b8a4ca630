"""``hrc-bench train`` as the engine will call it: COMMAND = (add_arguments, run)."""
import argparse
import importlib.metadata as md

import pytest
from fake_marl_env import FakeParallelEnv

from hrc_bench_agents import cli_train
from hrc_bench_agents.cli_train import config_from_args
from hrc_bench.evaluation import tracks


def _parse(argv):
    add_arguments, run = {ep.name: ep for ep in md.entry_points(group="hrc_bench.commands")}["train"].load()
    p = argparse.ArgumentParser(prog="hrc-bench train")
    add_arguments(p)
    return p.parse_args(argv), run


def test_cli_trains_checkpoints_and_resumes(tmp_path, monkeypatch):
    made = []

    def fake_fns(cfg):
        made.append(cfg)
        return [lambda: FakeParallelEnv(cfg.learners) for _ in range(cfg.num_envs)]

    monkeypatch.setattr(cli_train, "default_env_fns", fake_fns)
    out = tmp_path / "run"
    args, run = _parse(["--agent", "mappo", "--steps", "64", "--envs", "2", "--workers", "0",
                        "--rollout-steps", "16", "--scenarios", "HRC-S11-v0", "HRC-S33-v0",
                        "--out", str(out)])   # with the progress bar
    assert run(args) == 0
    assert (out / "checkpoint_last.pt").exists() and (out / "config.json").exists()
    assert made[0].scenarios == ("HRC-S11-v0", "HRC-S33-v0") and made[0].learners == ("g1", "human")
    args, run = _parse(["--agent", "mappo", "--steps", "96", "--envs", "2", "--workers", "0",
                        "--out", str(tmp_path / "more"), "--resume", str(out / "checkpoint_last.pt"),
                        "--no-progress"])
    assert run(args) == 0
    from hrc_bench_agents.common.trainer import load_checkpoint
    assert load_checkpoint(tmp_path / "more" / "checkpoint_last.pt")["global_step"] == 96


def test_cli_ppo_uses_single_learner():
    args, _ = _parse(["--agent", "ppo", "--steps", "10"])
    assert cli_train.config_from_args(args).learners == ("g1",)


def test_a_track_fixes_the_budget_profile_and_partners():
    args, _ = _parse(["--agent", "ppo", "--track", "100k"])
    cfg = config_from_args(args)
    assert (cfg.total_steps, cfg.profile, cfg.partner_protocol, cfg.track) == (100_000, "train-v2", "v2", "100k")
    args, _ = _parse(["--agent", "ppo", "--track", "1M", "--profile", "eval"])
    assert config_from_args(args).profile == "eval"                     # eval is allowed on a track
    args, _ = _parse(["--agent", "ppo", "--track", "100k", "--profile", "train-v2"])
    assert config_from_args(args).profile == "train-v2"
    with pytest.raises(ValueError, match="trains in profile"):                # a profile no track allows
        tracks.get("100k").check(100_000, "turbo")
    with pytest.raises(ValueError, match="exactly 100000"):
        config_from_args(_parse(["--agent", "ppo", "--track", "100k", "--steps", "5000"])[0])
    with pytest.raises(ValueError, match="protocol-v2 train partners"):
        config_from_args(_parse(["--agent", "ppo", "--track", "100k", "--partners", "v1"])[0])
    from hrc_bench.errors import UnknownNameError
    with pytest.raises(UnknownNameError, match="100k"):
        config_from_args(_parse(["--agent", "ppo", "--track", "10M"])[0])
    with pytest.raises(SystemExit, match="--track"):
        config_from_args(_parse(["--agent", "ppo"])[0])
    assert config_from_args(_parse(["--agent", "ppo", "--steps", "10"])[0]).track is None


def test_v2_training_tasks_draw_the_train_split_and_change_scenario_every_task():
    from hrc_bench.evaluation.manifest import build_manifest_v2
    from hrc_bench_agents.cli_train import v2_training_tasks
    tasks = v2_training_tasks(("HRC-S11-v0", "HRC-S21-v0"), ("g1",), episodes=14)
    assert len(tasks) == 28 and all(a[0] != b[0] for a, b in zip(tasks, tasks[1:]))
    test_seeds = {s.seed for s in build_manifest_v2("S11,S21", "test-id", 14)}
    train = build_manifest_v2("S11,S21", "train", 14)
    assert not test_seeds & {s.seed for s in train}                      # disjoint from test-id
    assert {t[1]["model"] for t in tasks} == {s.partner["model"] for s in train}
    assert all("params" in t[1] and "stratum" in t[1] for t in tasks)
    weighted = v2_training_tasks(("HRC-S11-v0",), ("g1",), {"drifter": 3}, episodes=7)
    assert sum(t[1]["model"] == "drifter" for t in weighted) == 3 and len(weighted) == 9
    assert len(v2_training_tasks(("HRC-S11-v0", "HRC-S21-v0"), ("g1", "human"), episodes=7)) == 2
