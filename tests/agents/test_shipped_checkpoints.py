"""The committed checkpoints are what `hrc-bench evaluate --agent NAME [--train-seed S]` scores by default."""
import re

import pytest

from hrc_bench import plugins
from hrc_bench.evaluation.episode import default_checkpoint, load_agent
from hrc_bench_agents.common.policy_agent import CHECKPOINTS

SHIPPED = sorted(CHECKPOINTS.glob("*.pt"))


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


def test_no_shipped_checkpoint_means_none():
    assert default_checkpoint("happo", 999) is None
    assert default_checkpoint("robot-script", 0) is None   # needs no weights: its factory has no default
