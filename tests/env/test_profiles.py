"""Fidelity profiles (env/config.py PROFILES): what each sets, that it is recorded, and the board's rule."""
import json
from pathlib import Path

import numpy as np
import pytest

import hrc_bench
from hrc_bench.env.config import PROFILES, EnvConfig
from hrc_bench.errors import ResultFileError, UnknownNameError


def test_eval_is_the_default_and_sets_nothing():
    assert EnvConfig().profile == "eval" and PROFILES["eval"] == {}
    assert EnvConfig().physics.physics_hz == 240.0 and EnvConfig().wbc == {}


def test_train_sets_its_fields_whatever_was_given():
    c = EnvConfig.from_any({"profile": "train", "physics": {"physics_hz": 240.0}, "settle_s": 0.5})
    assert c.physics.physics_hz == 120.0 and c.wbc["wbc_rate"] == 40.0 and c.human.figure is False
    assert c.settle_s == 0.5                       # fields the profile leaves alone keep the value given
    assert c.to_dict()["profile"] == "train"


def test_train_v2_keeps_the_eval_physics_and_lowers_only_the_qp_rate():
    c, e = EnvConfig(profile="train-v2"), EnvConfig()
    assert c.physics == e.physics and c.wbc == {"wbc_rate": 40.0} and c.human.figure is False
    assert c.human.figure_hz == e.human.figure_hz and c.settle_s == e.settle_s and c.to_dict()["profile"] == "train-v2"


def test_an_unknown_profile_names_the_valid_ones():
    with pytest.raises(UnknownNameError, match="valid: eval, train, train-v2"):
        EnvConfig(profile="fast")


def test_a_train_env_ticks_at_its_rate_and_describes_its_profile():
    env = hrc_bench.parallel_env("HRC-S11-v0", human="leader", learners=("g1",), config={"profile": "train"})
    env.reset(seed=0)
    assert env.core.world.n_sub == 60 and env.core.world.dt == pytest.approx(1 / 120)
    _, _, term, trunc, info = env.step({"g1": np.zeros(11, np.float32)})
    assert info["g1"]["t"] == pytest.approx(0.5)
    assert env.describe()["config"]["profile"] == "train"
    env.close()


def test_the_board_refuses_a_record_of_another_profile(tmp_path):
    from hrc_bench.evaluation.submit import submit
    rec = json.loads((Path(__file__).parents[2] / "leaderboard/results/robot-script-v0__oracle.json").read_text())
    rec["config"]["profile"] = "train"
    run = tmp_path / "run"
    run.mkdir()
    (run / "result.json").write_text(json.dumps(rec))
    with pytest.raises(ResultFileError, match="'train' fidelity profile; the board takes the 'eval'"):
        submit(run, tmp_path / "board", allow_dirty=True)
