import numpy as np
import pytest
from _eval_fakes import BothAgent, FakeEnvFactory

import hrc_bench.testing
from hrc_bench.evaluation.check_agent import check_agent


def _failed(rep):
    return {c.name for c in rep.checks if not c.passed}


def test_robot_script_passes_and_is_the_nominal_controller():
    from hrc_bench import plugins
    agent = plugins.load("agents", "robot-script")()
    assert agent.id == "robot-script-v0" and agent.controls == ("g1",)
    a = agent.act({"g1": np.ones(210, np.float32)})
    assert set(a) == {"g1"} and a["g1"].shape == (11,) and not a["g1"].any()
    rep = hrc_bench.testing.check_agent("robot-script", env_factory=FakeEnvFactory())
    assert rep.ok, str(rep)
    assert "decision time" in str(rep)


@pytest.mark.parametrize("agent,seed,failed", [
    ("_eval_fakes:BothAgent", 2, set()),
    ("_eval_fakes:CouplingAgent", 2, {"decentralized"}),
    ("_eval_fakes:RandomAgent", 2, {"deterministic under a seed"}),
    ("_eval_fakes:NaNAgent", 2, {"valid actions"}),    # even seeds: NaN
    ("_eval_fakes:NaNAgent", 3, set()),                # odd seeds: 5.0, which the env clips (a note)
    ("_eval_fakes:CrashingAgent", 2, {"acts without raising"}),
    ("_eval_fakes:NoSuchAgent", 2, {"loads"}),
])
def test_check_agent_finds_each_problem(agent, seed, failed):
    rep = check_agent(agent, "HRC-S21-v0", env_factory=FakeEnvFactory(), seed=seed)
    assert _failed(rep) == failed, str(rep)


def test_check_agent_applies_the_env_action_rule():
    """The one action rule decides: NaN fails with the rule's message; out of range is a note, not a failure."""
    rep = check_agent("_eval_fakes:NaNAgent", "HRC-S21-v0", env_factory=FakeEnvFactory(), seed=2)
    detail = {c.name: c.detail for c in rep.checks}["valid actions"]
    assert "'g1'" in detail and "NaN" in detail and "(11,)" in detail, detail
    rep = check_agent("_eval_fakes:NaNAgent", "HRC-S21-v0", env_factory=FakeEnvFactory(), seed=3)
    assert rep.ok and any("outside [-1, 1]" in n and "clips" in n for n in rep.notes), str(rep)
    assert "[note]" in str(rep)


def test_check_agent_takes_an_object_and_checks_the_interface():
    bad = BothAgent()
    bad.id, bad.controls = "unversioned", ("g1", "robot2")
    assert {"versioned id", "controls"} <= _failed(check_agent(bad, env_factory=FakeEnvFactory()))


def test_cli_check_agent(monkeypatch, capsys):
    from hrc_bench import cli
    from hrc_bench.evaluation import episode
    monkeypatch.setattr(episode, "default_env_factory", FakeEnvFactory())
    assert cli.main(["check-agent", "robot-script"]) == 0
    assert cli.main(["check-agent", "_eval_fakes:RandomAgent"]) == 1
    assert "FAIL] deterministic" in capsys.readouterr().out
