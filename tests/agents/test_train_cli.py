"""``hrc-bench train`` as the engine will call it: COMMAND = (add_arguments, run)."""
import argparse
import importlib.metadata as md

from fake_marl_env import FakeParallelEnv

from hrc_bench_agents import cli_train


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
