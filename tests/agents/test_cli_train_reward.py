"""`hrc-bench train --reward`: the sub-envs pay the reward version the TrainConfig names, and it is recorded."""
import argparse

import numpy as np
import pytest

from hrc_bench.errors import UnknownNameError
from hrc_bench.task.reward import EXTRA_TERMS
from hrc_bench_agents import cli_train
from hrc_bench_agents.common.config import TrainConfig


@pytest.mark.parametrize("version", ["v2", "v3"])
def test_a_reward_version_reaches_every_sub_env_and_its_terms_and_the_config(version):
    cfg = TrainConfig(agent="ppo", scenarios=("HRC-S11-v0",), num_envs=2, learners=("g1",), reward=version)
    envs = [f() for f in cli_train.default_env_fns(cfg)]
    try:
        for env in envs:
            assert env.describe()["config"]["reward"]["version"] == version
            env.reset(seed=3)
            _, _, _, _, infos = env.step({"g1": np.zeros(11, np.float32)})
            assert set(infos["g1"]["reward_terms"]) == {"progress", "tilt", "drop", *EXTRA_TERMS[version]}
    finally:
        for env in envs:
            env.close()
    assert TrainConfig.from_dict(cfg.to_dict()).reward == version


def test_default_reward_is_v1_and_builds_the_env_as_evaluation_does():
    assert TrainConfig().reward == "v1"
    assert cli_train.env_overrides("eval", "v1") is None
    assert cli_train.env_overrides("train", "v2") == {"profile": "train", "reward": {"version": "v2"}}
    old = {k: v for k, v in TrainConfig().to_dict().items() if k != "reward"}   # a checkpoint from before the field
    assert TrainConfig.from_dict(old).reward == "v1"


def test_reward_flag_is_parsed_and_an_unknown_version_refused_with_the_valid_ones():
    parser = argparse.ArgumentParser()
    cli_train.add_arguments(parser)
    args = parser.parse_args(["--agent", "ppo", "--track", "100k", "--reward", "v2"])
    assert cli_train.config_from_args(args).reward == "v2"
    with pytest.raises(SystemExit):
        parser.parse_args(["--agent", "ppo", "--steps", "8", "--reward", "v9"])
    with pytest.raises(UnknownNameError, match="valid: v1, v2, v3"):
        TrainConfig(reward="v9")


def test_make_env_takes_further_overrides_under_the_profiles_own_fields():
    partner = {"model": "follower", "params": {}, "id": "follower"}
    env = cli_train.make_env("HRC-S11-v0", partner, "oracle", ("g1",), "eval", config={"wbc": {"wbc_rate": 40.0}})
    try:
        cfg = env.describe()["config"]
        assert cfg["wbc"] == {"wbc_rate": 40.0} and cfg["physics"]["physics_hz"] == 240.0
    finally:
        env.close()
    env = cli_train.make_env("HRC-S11-v0", partner, "oracle", ("g1",), "train", config={"wbc": {"wbc_rate": 120.0}})
    try:
        cfg = env.describe()["config"]
        assert cfg["wbc"] == {"wbc_rate": 40.0} and cfg["physics"]["physics_hz"] == 120.0    # the profile wins
    finally:
        env.close()
