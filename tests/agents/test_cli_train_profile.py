"""`hrc-bench train --profile`: the sub-envs run the fidelity profile the TrainConfig names, and it is recorded."""
import pytest

from hrc_bench.errors import UnknownNameError
from hrc_bench_agents.cli_train import default_env_fns
from hrc_bench_agents.common.config import TrainConfig


@pytest.mark.parametrize("profile, physics_hz", [("train", 120.0), ("train-v2", 240.0)])
def test_train_profile_reaches_every_sub_env_and_the_config(profile, physics_hz):
    cfg = TrainConfig(agent="mappo", scenarios=("HRC-S11-v0",), num_envs=2, profile=profile)
    envs = [f() for f in default_env_fns(cfg)]
    try:
        for env in envs:
            described = env.describe()["config"]
            assert described["profile"] == profile
            assert described["physics"]["physics_hz"] == physics_hz
            assert described["wbc"]["wbc_rate"] == 40.0
    finally:
        for env in envs:
            env.close()
    assert TrainConfig.from_dict(cfg.to_dict()).profile == profile
    assert TrainConfig().profile == "eval"


def test_an_unknown_profile_is_refused_with_the_valid_ones():
    with pytest.raises(UnknownNameError, match="valid: eval, train"):
        TrainConfig(profile="turbo")
