"""A partner with a ``tolerance_n`` lets go when pushed or pulled harder for longer (humans/base.py
ForceTolerance); the episode then fails by ``drop`` (a carried object falls) or ``release`` (a pushed cart)."""
import numpy as np
import pytest

import hrc_bench
from hrc_bench import plugins
from hrc_bench.control import command as C
from hrc_bench.humans.base import ForceTolerance, PartnerContext
from hrc_bench.humans.splits import v2_models
from hrc_bench.task.action import ActionConfig

SCALE = np.asarray(ActionConfig().scale)


def ctx(t, f_int, fz=20.0):
    """The G1 pushes against the person with an internal force f_int [N] (a pull if negative); both hands
    also carry fz of the load."""
    u = C.zeros()
    u[C.VX], u[C.HCOM] = 0.3, 0.97
    f = np.array([[f_int / 2, 0.0, fz], [f_int / 2, 0.0, fz]])
    return PartnerContext(t=t, dt=0.5, u_base=u, scale=SCALE, hand_force=f, heading=0.0, internal_force=f_int)


def test_it_lets_go_only_after_patience_above_the_limit_and_for_good():
    tol = ForceTolerance(limit_n=30.0, patience_s=1.0)
    assert tol.feel(ctx(0.5, 40.0)) is None            # 0.5 s over: still holds
    assert tol.feel(ctx(1.0, 20.0)) is None            # below again: the count restarts
    assert tol.feel(ctx(1.5, 40.0)) is None
    assert tol.feel(ctx(2.0, -40.0)) is False          # 1.0 s over (a pull counts as a push does): lets go
    assert tol.feel(ctx(2.5, 0.0)) is False            # for good
    tol.reset()
    assert tol.feel(ctx(0.5, 0.0)) is None


def test_restart_counts_again_but_a_partner_that_let_go_stays_let_go():
    tol = ForceTolerance(limit_n=30.0, patience_s=1.0)
    assert tol.feel(ctx(0.5, 40.0)) is None
    tol.restart()                                      # it stopped resisting for a while
    assert tol.feel(ctx(1.0, 40.0)) is None            # so 0.5 s over, not 1.0
    assert tol.feel(ctx(1.5, 40.0)) is False
    tol.restart()
    assert tol.feel(ctx(2.0, 0.0)) is False


def test_a_role_switch_partner_lets_go_only_while_it_follows():
    spec = plugins.load("scenarios", "HRC-S22-v0")
    lead = plugins.load("humans", "role-switch")(tolerance_n=10.0, start_as="leader", mean_switch_s=1e6)
    lead.reset(spec, np.random.default_rng(0))
    for k in range(6):
        lead.act(np.zeros(210, np.float32), ctx(0.5 * k, 60.0))
    assert lead.role == "leader" and lead.grip is None         # a leader pushed hard holds on
    m = plugins.load("humans", "role-switch")(tolerance_n=10.0, start_as="leader", mean_switch_s=2.0)
    m.reset(spec, np.random.default_rng(3))
    roles = []
    for k in range(40):
        m.act(np.zeros(210, np.float32), ctx(0.5 * k, 60.0))
        roles.append(m.role)
        if m.grip is False:
            break
    assert m.grip is False and roles[-1] == "follower"         # it let go once it had followed for 1 s
    assert roles[-2] == "follower" and "leader" in roles


def test_only_the_internal_force_is_felt_and_none_never_lets_go():
    tol = ForceTolerance(limit_n=30.0, patience_s=0.5)
    assert tol.feel(ctx(0.5, 10.0, fz=200.0)) is None  # carrying weight is not being pushed
    hard = PartnerContext(t=1.0, dt=0.5, u_base=C.zeros(), scale=SCALE, heading=0.0, internal_force=0.0,
                          hand_force=np.array([[40.0, 0.0, 0.0], [40.0, 0.0, 0.0]]))
    assert tol.feel(hard) is None                      # its own effort of moving the object is not felt
    never = ForceTolerance(limit_n=None, patience_s=0.5)
    assert all(never.feel(ctx(0.5 * k, 500.0)) is None for k in range(10))


TOLERANT = sorted(n for n in plugins.names("humans")
                  if "tolerance_n" in getattr(getattr(plugins.load("humans", n), "Params", None), "__dataclass_fields__", {}))


def test_every_built_in_model_but_the_drifter_may_let_go():
    assert set(TOLERANT) == set(v2_models()) - {"drifter"}


WHILE = {"role-switch": {"start_as": "follower", "mean_switch_s": 1e6}}
"""What a model needs to feel the push: a role-switch partner lets go only while it follows."""


@pytest.mark.parametrize("name", TOLERANT)
def test_every_model_with_a_tolerance_lets_go_when_pushed_and_not_by_default(name):
    cls = plugins.load("humans", name)
    spec = plugins.load("scenarios", "HRC-S22-v0")
    for params, expect in (({"tolerance_n": 25.0}, False), ({}, None)):
        m = cls(**params, **WHILE.get(name, {}))
        m.reset(spec, np.random.default_rng(0))
        for k in range(4):
            m.act(np.zeros(210, np.float32), ctx(0.5 * k, 60.0))
        assert m.grip is expect, (name, params)
        m.reset(spec, np.random.default_rng(0))
        assert m.grip is None                           # a new episode holds on again


def test_a_partner_that_lets_go_of_a_carried_table_drops_it():
    """S21 with a hesitant partner that tolerates nothing: it lets go and the table falls (failure drop)."""
    env = hrc_bench.parallel_env("HRC-S21-v0", human="hesitant", human_params={"tolerance_n": 0.0, "patience_s": 0.5},
                                 learners=("g1",))
    env.reset(seed=0)
    for _ in range(20):
        _, _, term, trunc, info = env.step({"g1": np.zeros(11, np.float32)})
        if term["g1"] or trunc["g1"]:
            break
    assert info["g1"]["failure"] == "drop" and info["g1"]["t"] <= 3.0
    env.close()


def test_a_partner_that_lets_go_of_a_pushed_cart_ends_the_episode_as_a_release():
    """S11: the cart does not fall, so letting go ends the episode ``release_s`` after the last hand opened."""
    env = hrc_bench.parallel_env("HRC-S11-v0", human="leader", human_params={"tolerance_n": 0.0, "patience_s": 0.5},
                                 learners=("g1",))
    env.reset(seed=0)
    held = []
    for _ in range(20):
        held.append(env.core.world.human.holds)
        _, _, term, trunc, info = env.step({"g1": np.zeros(11, np.float32)})
        if term["g1"] or trunc["g1"]:
            break
    assert info["g1"]["failure"] == "release" and info["g1"]["episode"]["success"] is False
    assert not env.core.world.human.holds and held[0]
    env.close()


@pytest.mark.parametrize("regrip, failure", [(True, None), (False, "release")])
def test_a_person_may_let_go_and_grip_again_within_release_s(regrip, failure):
    """release_s = 1 s = two policy steps: letting go for one step and gripping again is no failure."""
    env = hrc_bench.parallel_env("HRC-S11-v0", human="person", learners=("g1", "human"))
    env.reset(seed=0)
    zero = {a: np.zeros(11, np.float32) for a in ("g1", "human")}
    _, _, term, _, info = env.step(zero, human_grip=False)
    assert not term["g1"] and info["g1"]["failure"] is None
    _, _, term, _, info = env.step(zero, human_grip=True if regrip else None)
    assert info["g1"]["failure"] == failure and term["g1"] == (failure is not None)
    env.close()


def test_internal_force_is_the_part_of_the_two_agents_forces_that_moves_nothing():
    from hrc_bench.task.team import grasp_axis, internal_force
    spec = plugins.load("scenarios", "HRC-S21-v0")                 # G1 at the table's −x end, human at +x
    e = grasp_axis(spec, 0.0)
    np.testing.assert_allclose(e, [1.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(grasp_axis(spec, np.pi / 2), [0.0, 1.0], atol=1e-9)   # turns with the object
    on = lambda fx, fy=0.0: np.array([[fx / 2, fy / 2, -30.0], [fx / 2, fy / 2, -30.0]])   # noqa: E731
    # the G1 pushes the table toward the person with 20 N and the person pushes back with 20 N: a squeeze
    assert internal_force(on(-20.0), on(20.0), e) == pytest.approx(20.0)
    assert internal_force(on(20.0), on(-20.0), e) == pytest.approx(-20.0)   # both pull: tension
    # both push it the same way (+x, against friction): all of it moves the table, nothing is internal
    assert internal_force(on(-15.0), on(-15.0), e) == pytest.approx(0.0)
    # sideways forces and the load's weight are not along the grasp line
    assert internal_force(on(0.0, 12.0), on(0.0, -12.0), e) == pytest.approx(0.0)


def test_the_env_feeds_the_partner_the_internal_force_of_its_step():
    """A hesitant partner that stops and plants its feet while the script walks on is squeezed."""
    env = hrc_bench.parallel_env("HRC-S21-v0", human="hesitant",
                                 human_params={"go_s": (1.0, 1.0), "stop_s": (3.0, 3.0), "plant": 1.0},
                                 learners=("g1",))
    seen = []
    orig = env.core.partner.act
    env.core.partner.act = lambda obs, c: (seen.append(c.internal_force), orig(obs, c))[1]
    env.reset(seed=0)
    for _ in range(8):
        env.step({"g1": np.zeros(11, np.float32)})
    env.close()
    assert seen[0] == 0.0 and max(seen[3:]) > 20.0             # the G1 pushes the table into the paused person
