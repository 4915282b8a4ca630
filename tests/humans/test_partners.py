import math

import numpy as np
import pytest

import hrc_bench
from hrc_bench.env import inputs
from hrc_bench import plugins
from hrc_bench.control import command as C
from hrc_bench.humans import splits
from hrc_bench.humans.base import PartnerContext
from hrc_bench.task.action import ActionConfig

MODELS = plugins.names("humans")
SCALE = np.asarray(ActionConfig().scale)


def ctx(t, force=np.zeros((2, 3)), u_base=None):
    if u_base is None:
        u_base = C.zeros()
        u_base[C.VX], u_base[C.HCOM] = 0.3, 0.97
    return PartnerContext(t=t, dt=0.5, u_base=u_base, scale=SCALE, hand_force=force, heading=0.0)


def run(model, seed, n=40):
    spec = plugins.load("scenarios", "HRC-S22-v0")
    model.reset(spec, np.random.default_rng(seed))
    obs = np.zeros(210, np.float32)
    return np.array([model.act(obs, ctx(0.5 * k)) for k in range(n)])


@pytest.mark.parametrize("name", MODELS)
def test_every_model_is_deterministic_per_seed_and_in_range(name):
    cls = plugins.load("humans", name)
    a, b, c = run(cls(), 1), run(cls(), 1), run(cls(), 2)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (40, 11) and np.all(np.abs(a) <= 1.0)
    assert cls.id.endswith("-v0")
    if name in ("noisy", "role-switch", "hesitant"):
        assert not np.array_equal(a, c)  # the seed matters for the stochastic ones


def test_follower_admittance_follows_the_force_direction():
    f = plugins.load("humans", "follower")()
    f.reset(plugins.load("scenarios", "HRC-S21-v0"), np.random.default_rng(0))
    push = np.array([[15.0, 0.0, 0.0], [15.0, 0.0, 0.0]])  # the object pushes both hands forward (heading +x)
    u_base = C.zeros()
    u_base[C.HCOM] = 0.97
    for k in range(6):
        a = f.act(np.zeros(210), ctx(0.5 * k, push, u_base))
    assert a[C.VX] > 0.2 and abs(a[C.VY]) < 0.05
    side = np.array([[0.0, -15.0, 0.0], [0.0, -15.0, 0.0]])
    for k in range(6):
        a = f.act(np.zeros(210), ctx(3 + 0.5 * k, side, u_base))
    assert a[C.VY] < -0.2


def test_follower_in_the_env_moves_with_the_robots_push():
    """S21: the G1 behind the table pushes it forward; the follower in front, feeling it, walks forward."""
    env = hrc_bench.parallel_env("HRC-S21-v0", human="follower", anchors="straight", learners=("g1",))
    env.reset(seed=0)
    x0 = env.core.world.human.state().base_xy[0]
    a = np.zeros(11, np.float32)
    for _ in range(3):
        _, _, term, trunc, info = env.step({"g1": a})
        if term["g1"] or trunc["g1"]:
            break
    assert env.core.world.human.state().base_xy[0] - x0 > 0.05
    env.close()


def test_role_switch_switches():
    m = plugins.load("humans", "role-switch")(mean_switch_s=3.0)
    run(m, 4, n=80)  # 40 s
    roles = {r for _, r in m.switches}
    assert len(m.switches) >= 3 and roles == {"leader", "follower"}
    times = [t for t, _ in m.switches]
    assert times == sorted(times)


def test_fatigued_slows_and_lowers_its_hands():
    m = plugins.load("humans", "fatigued")(tau_s=10.0)
    m.reset(plugins.load("scenarios", "HRC-S22-v0"), np.random.default_rng(0))
    early, late = m.act(None, ctx(3.0)), m.act(None, ctx(60.0))
    assert late[C.VX] < early[C.VX] and late[C.LEFT.start + 2] < early[C.LEFT.start + 2]


def test_train_and_test_parameter_ranges_are_disjoint():
    for model, params in splits.RANGES.items():
        for name, r in params.items():
            (a0, a1), (b0, b1) = r["train"], r["test"]
            w = splits._PAIR.get(name, 0.0)
            assert a1 + w < b0 or b1 + w < a0, (model, name)
    train, test = splits.partners("train"), splits.partners("test")
    assert len(train) == len(test) == 3 * len(splits.RANGES)
    assert {p["id"] for p in train}.isdisjoint({p["id"] for p in test})
    for p in train + test:
        cls = plugins.load("humans", p["model"])
        cls(**p["params"])  # every partner's parameters are valid for its model
    assert splits.partners("test") == test  # fixed lists


def test_unknown_split_names_the_valid_ones():
    with pytest.raises(KeyError, match="train"):
        splits.partners("validation")


@pytest.mark.parametrize("name", MODELS)
def test_every_model_drives_the_human_in_the_env(name):
    env = hrc_bench.parallel_env("HRC-S32-v0", human=name, anchors="straight", learners=("g1",))
    env.reset(seed=3)
    _, _, _, _, info = env.step({"g1": np.zeros(11, np.float32)})
    assert info["g1"]["t"] == 0.5
    assert env.describe()["partner"]["model"] == name
    env.close()


def test_leader_reaches_the_goal_of_a_straight_scenario_with_a_passive_robot():
    """S31 is a straight 4 m carry. The G1 commands zero velocity (a = −u_base/M on the base channels), so
    only its admittance to the hand forces moves it: the leader drags the formation to the goal."""
    env = hrc_bench.parallel_env("HRC-S31-v0", human="leader", anchors="straight", learners=("g1",))
    env.reset(seed=0)
    for _ in range(90):
        ub = inputs.nominal(env.core, "g1")
        a = np.zeros(11, np.float32)
        a[:3] = np.clip(-ub[:3] / SCALE[:3], -1, 1)
        _, _, term, trunc, info = env.step({"g1": a})
        if term["g1"] or trunc["g1"]:
            break
    ep = info["g1"]["episode"]
    assert ep["success"], ep
    env.close()


@pytest.mark.slow
@pytest.mark.parametrize("sid", plugins.names("scenarios"))
@pytest.mark.parametrize("name", MODELS)
def test_every_model_drives_the_human_in_every_scenario(name, sid):
    env = hrc_bench.parallel_env(sid, human=name, anchors="straight", learners=("g1",))
    env.reset(seed=1)
    x0 = env.core.world.human.state().base_xy.copy()
    for _ in range(4):
        _, _, term, trunc, _ = env.step({"g1": np.zeros(11, np.float32)})
        if term["g1"] or trunc["g1"]:
            break
    assert np.all(np.isfinite(env.core.world.human.state().base_xy))
    env.close()
