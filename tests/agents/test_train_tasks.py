"""The training sub-envs cover every scenario and every train partner, whatever the number of sub-envs."""
import numpy as np
import pytest
from fake_marl_env import FakeParallelEnv

from hrc_bench_agents import cli_train
from hrc_bench_agents.common.config import SCENARIOS, TrainConfig

PARTNERS = [{"id": f"p{j}", "model": "follower", "params": {}} for j in range(3)]


def test_tasks_are_every_scenario_partner_pair_scenario_major():
    tasks = cli_train.training_tasks(("A", "B"), PARTNERS, ("g1",))
    assert tasks == [("A", PARTNERS[0]), ("B", PARTNERS[0]), ("A", PARTNERS[1]), ("B", PARTNERS[1]),
                     ("A", PARTNERS[2]), ("B", PARTNERS[2])]
    # a learning human replaces the scripted partner: only the scenarios cycle
    assert cli_train.training_tasks(("A", "B"), PARTNERS, ("g1", "human")) == [("A", PARTNERS[0]), ("B", PARTNERS[0])]


@pytest.mark.parametrize("num_envs", [1, 4, 9])
def test_sub_envs_together_visit_every_task(monkeypatch, num_envs):
    built = []

    def fake_make_env(scenario, partner, anchors, learners, profile="eval", reward="v1"):
        built.append((scenario, partner["id"]))
        return FakeParallelEnv(learners, scenario=scenario)

    monkeypatch.setattr(cli_train, "make_env", fake_make_env)
    tasks = cli_train.training_tasks(SCENARIOS, PARTNERS, ("g1",))     # 27 tasks
    envs = [cli_train.TaskCycleEnv(tasks, i, num_envs, "oracle", ("g1",)) for i in range(num_envs)]
    seen = []
    for _ in range(-(-len(tasks) // num_envs)):                       # enough rounds for every task
        for env in envs:
            env.reset(seed=0)
            seen.append((env.env.scenario, tasks[env.task][1]["id"]))
            env.step({"g1": np.zeros(11, np.float32)})
    assert {(s, p["id"]) for s, p in tasks} <= set(seen)
    assert seen[:len(tasks)] == [(s, p["id"]) for s, p in tasks]      # in order across the sub-envs
    # rebuilt only on a change of task: one sub-env with one task builds once
    built.clear()
    one = cli_train.TaskCycleEnv(tasks[:1], 0, 1, "oracle", ("g1",))
    for _ in range(3):
        one.reset(seed=0)
    assert len(built) == 1 and one.possible_agents == ["g1"]


def test_default_env_fns_cover_all_nine_scenarios_with_four_envs(monkeypatch):
    monkeypatch.setattr(cli_train, "make_env",
                        lambda scenario, partner, anchors, learners, profile="eval", reward="v1": FakeParallelEnv(learners, scenario=scenario))
    fns = cli_train.default_env_fns(TrainConfig(num_envs=4, learners=("g1",)))
    envs = [f() for f in fns]
    scenarios, partners = set(), set()
    for _ in range(21 * 9 // 4 + 1):
        for env in envs:
            env.reset(seed=0)
            scenarios.add(env.env.scenario)
            partners.add(env.tasks[env.task][1]["id"])
    assert scenarios == set(SCENARIOS) and len(partners) == 21


def test_real_sub_env_changes_scenario_between_episodes():
    env = cli_train.default_env_fns(TrainConfig(num_envs=2, learners=("g1",)))[1]()
    seen = []
    for _ in range(2):
        obs, _ = env.reset(seed=3)
        assert set(obs) == {"g1"} and obs["g1"].shape == (210,)
        d = env.describe()
        seen.append((d["scenario_id"], d["partner"]["id"]))
    env.close()
    assert seen == [(SCENARIOS[1], "drifter-train-0"), (SCENARIOS[3], "drifter-train-0")]


def test_partner_weights_repeat_a_models_partners_spread_out():
    partners = PARTNERS + [{"id": f"d{j}", "model": "drifter", "params": {}} for j in range(2)]
    listed = [p["id"] for p in cli_train.weighted_partners(partners, {"drifter": 3})]
    assert listed == ["p0", "p1", "p2", "d0", "d1", "d0", "d1", "d0", "d1"]
    assert cli_train.weighted_partners(partners, None) == partners
    tasks = cli_train.training_tasks(("A", "B"), partners, ("g1",), {"drifter": 3})
    assert len(tasks) == 2 * 9 and sum(p["model"] == "drifter" for _, p in tasks) == 2 * 6
    with pytest.raises(Exception, match="drifter.*follower|follower.*drifter") as err:
        cli_train.weighted_partners(partners, {"drifterr": 2})
    assert "drifterr" in str(err.value)


def test_partner_weights_are_validated_and_recorded():
    cfg = TrainConfig(learners=("g1",), partner_weights={"drifter": 2})
    assert TrainConfig.from_dict(cfg.to_dict()).partner_weights == {"drifter": 2}
    assert TrainConfig.from_dict({k: v for k, v in cfg.to_dict().items() if k != "partner_weights"}).partner_weights == {}
    with pytest.raises(ValueError, match="integer >= 1"):
        TrainConfig(learners=("g1",), partner_weights={"drifter": 0})
    with pytest.raises(ValueError, match="human learns"):
        TrainConfig(learners=("g1", "human"), partner_weights={"drifter": 2})
    assert cli_train.parse_partner_weights("drifter=3, follower=2") == {"drifter": 3, "follower": 2}
    import argparse
    for bad in ("drifter", "drifter=x", "drifter=0"):
        with pytest.raises(argparse.ArgumentTypeError, match="MODEL=N"):
            cli_train.parse_partner_weights(bad)


def test_default_env_fns_pass_the_profile_to_every_env(monkeypatch):
    seen = []
    monkeypatch.setattr(cli_train, "make_env", lambda scenario, partner, anchors, learners, profile="eval", reward="v1":
                        seen.append(profile) or FakeParallelEnv(learners, scenario=scenario))
    for f in cli_train.default_env_fns(TrainConfig(num_envs=2, learners=("g1",), profile="train")):
        f()
    assert seen == ["train", "train"]


def test_default_env_fns_oversample_the_weighted_model(monkeypatch):
    monkeypatch.setattr(cli_train, "make_env",
                        lambda scenario, partner, anchors, learners, profile="eval", reward="v1": FakeParallelEnv(learners, scenario=scenario))
    env = cli_train.default_env_fns(TrainConfig(num_envs=1, learners=("g1",), partner_weights={"drifter": 4}))[0]()
    models = []
    for _ in range(len(env.tasks)):
        env.reset(seed=0)
        models.append(env.tasks[env.task][1]["model"])
    assert len(env.tasks) == 9 * (21 + 3 * 3)        # 7 models × 3 partners, drifters listed 4 times
    assert models.count("drifter") == 9 * 12 and models.count("follower") == 9 * 3


TOUCHY = {"id": "touchy", "model": "follower", "params": {"tolerance_n": 0.5, "patience_s": 0.5}}


def _pull_apart(env, steps=6):
    """Step the G1 forward and the human back (a = ±1 on v_x) until the episode ends; (steps, last info,
    the human grips asked)."""
    env.reset(seed=0)
    grips, info = [], {}
    for k in range(steps):
        a = np.zeros(11, np.float32)
        _, _, term, trunc, info = env.step({"g1": a + np.eye(11, dtype=np.float32)[0],
                                            "human": a - np.eye(11, dtype=np.float32)[0]})
        grips.append(env.env.applied_actions()["human_grip"])
        if term["g1"] or trunc["g1"]:
            return k + 1, info, grips
    return steps, info, grips


def test_a_learned_human_lets_go_as_the_tasks_partner_would_only_when_asked():
    """human_lets_go: the task's partner model's tolerance judges the internal force of each period; once it
    lets go, the learner's human is made to let go on the next step, and the episode fails as a scripted
    partner's would. Without it, the same pull changes nothing."""
    kept = cli_train.TaskCycleEnv([("HRC-S11-v0", TOUCHY)], 0, 1, "oracle", ("g1", "human"), human_lets_go=True)
    n, info, grips = _pull_apart(kept)
    assert grips[0] is None and False in grips and info["g1"]["failure"] in ("drop", "release")
    assert n < 6
    kept.close()
    plain = cli_train.TaskCycleEnv([("HRC-S11-v0", TOUCHY)], 0, 1, "oracle", ("g1", "human"))
    _, info, grips = _pull_apart(plain, steps=n)
    assert set(grips) == {None} and info["g1"].get("failure") not in ("drop", "release")
    plain.close()


def test_human_lets_go_keeps_each_tasks_partner_draw_and_needs_a_learned_human():
    tasks = cli_train.v2_training_tasks(("HRC-S11-v0",), ("g1", "human"), episodes=7, keep_partners=True)
    assert len(tasks) == 7 and len({p["id"] for _, p in tasks}) == 7         # one draw per episode, kept
    assert len(cli_train.v2_training_tasks(("HRC-S11-v0",), ("g1", "human"), episodes=7)) == 1
    cfg = TrainConfig(learners=("g1", "human"), human_lets_go=True, partner_protocol="v2", num_envs=2)
    assert TrainConfig.from_dict(cfg.to_dict()).human_lets_go is True
    assert TrainConfig.from_dict({k: v for k, v in cfg.to_dict().items() if k != "human_lets_go"}).human_lets_go is False
    env = cli_train.default_env_fns(cfg)[0]
    assert env.keywords["human_lets_go"] is True and len(env.args[0]) > len(cfg.scenarios)
    with pytest.raises(ValueError, match="human does not learn"):
        TrainConfig(learners=("g1",), human_lets_go=True)
    with pytest.raises(ValueError, match="needs a learned human"):
        cli_train.TaskCycleEnv([("HRC-S11-v0", TOUCHY)], 0, 1, "oracle", ("g1",), human_lets_go=True)


def test_a_scripted_human_sub_env_exposes_the_human_but_its_partner_model_acts():
    """scripted_human: the learner sees both agents, but the human's action is dropped and the task's partner
    model drives the human, so the G1 side is exactly a G1-only env's, whatever the learned human does."""
    task = [("HRC-S11-v0", {"id": "f", "model": "follower", "params": {}})]
    mixed = cli_train.TaskCycleEnv(task, 0, 1, "oracle", ("g1", "human"), scripted_human=True)
    alone = cli_train.TaskCycleEnv(task, 0, 1, "oracle", ("g1",))
    assert mixed.possible_agents == ["g1", "human"] and alone.possible_agents == ["g1"]
    o_m, _ = mixed.reset(seed=3)
    o_a, _ = alone.reset(seed=3)
    assert mixed.agents == ["g1", "human"] and o_m["human"].shape == (210,) and o_m["human"].dtype == np.float32
    np.testing.assert_array_equal(o_m["g1"], o_a["g1"])
    rng = np.random.default_rng(0)
    for _ in range(3):
        g1 = rng.uniform(-0.3, 0.3, 11).astype(np.float32)
        pulled = np.full(11, -1.0, np.float32)                     # the learner's human pulls back hard
        o_m, r_m, t_m, tr_m, i_m = mixed.step({"g1": g1, "human": pulled})
        o_a, r_a, *_ = alone.step({"g1": g1})
        np.testing.assert_array_equal(o_m["g1"], o_a["g1"])
        assert r_m["g1"] == r_a["g1"] == r_m["human"] and t_m["human"] == t_m["g1"]
        np.testing.assert_array_equal(o_m["human"], mixed.env.core.obs["human"])
        assert not np.allclose(mixed.env.applied_actions()["human"], pulled)   # the partner model's action
    mixed.close()
    alone.close()
    with pytest.raises(ValueError, match="scripted_human needs a learned human"):
        cli_train.TaskCycleEnv(task, 0, 1, "oracle", ("g1",), scripted_human=True)


def test_scripted_partner_envs_split_the_sub_envs_and_are_validated():
    cfg = TrainConfig(learners=("g1", "human"), partner_protocol="v2", num_envs=4, scripted_partner_envs=2)
    fns = cli_train.default_env_fns(cfg)
    assert [f.keywords["scripted_human"] for f in fns] == [True, True, False, False]
    assert [f.args[1:3] for f in fns] == [(0, 2), (1, 2), (0, 2), (1, 2)]        # each group cycles its own tasks
    assert len(fns[0].args[0]) == len(cfg.scenarios) * cli_train.V2_TRAIN_EPISODES   # every train partner draw
    assert len(fns[2].args[0]) == len(cfg.scenarios)                           # self-play: the scenarios alone
    assert TrainConfig.from_dict(cfg.to_dict()).scripted_partner_envs == 2
    assert TrainConfig.from_dict({k: v for k, v in cfg.to_dict().items()
                                  if k != "scripted_partner_envs"}).scripted_partner_envs == 0
    with pytest.raises(ValueError, match="the human does not learn"):
        TrainConfig(learners=("g1",), scripted_partner_envs=1)
    for k in (4, -1):
        with pytest.raises(ValueError, match=r"in \[1, num_envs - 1 = 3\]"):
            TrainConfig(learners=("g1", "human"), num_envs=4, scripted_partner_envs=k)
