"""A partner model's ``intent(t)`` (humans/base.py) is the share of the nominal velocity its next act() walks
at: what the privileged reference (agents/privileged.py) matches its pace to."""
import numpy as np
import pytest

from hrc_bench.control import command as C
from hrc_bench.humans.base import PartnerContext, make_partner
from hrc_bench.scenario import load_scenario
from hrc_bench.task.action import ActionConfig

SCALE = np.asarray(ActionConfig().scale)
U_BASE = C.zeros()
U_BASE[C.VX], U_BASE[C.VY], U_BASE[C.WZ], U_BASE[C.HCOM] = 0.25, 0.05, 0.2, 0.97


def walked_share(model, t, fx=0.0):
    """Call intent(t), then act at t; return (intent, the share of u_base's v_x the action asks for)."""
    f = np.array([[fx / 2, 0.0, 20.0], [fx / 2, 0.0, 20.0]])
    ctx = PartnerContext(t=t, dt=0.5, u_base=U_BASE.copy(), scale=SCALE, hand_force=f, heading=0.0)
    intent = model.intent(t)
    u = U_BASE + SCALE * model.act(np.zeros(210, np.float32), ctx)
    return intent, u[:3] / U_BASE[:3]


def start(name, **params):
    m = make_partner(name, params)
    m.reset(load_scenario("HRC-S21-v0"), np.random.default_rng(7))
    return m


@pytest.mark.parametrize("name, params", [
    ("leader", {"speed_scale": 1.3, "ramp_s": 1.5}),
    ("hesitant", {"go_s": (1.0, 1.6), "stop_s": (1.0, 2.0)}),
    ("fatigued", {"tau_s": 6.0, "min_speed": 0.2}),
    ("drifter", {}),
])
def test_intent_is_the_share_of_the_nominal_velocity_the_next_act_walks_at(name, params):
    m = start(name, **params)
    shares = []
    for k in range(40):                       # 20 s: ramps, pauses and their ends, tiring
        intent, share = walked_share(m, 0.5 * k)
        assert intent == pytest.approx(share[0], abs=1e-9)
        if name != "drifter":                 # a drifter adds its own line and early turn to v_y and ω
            assert intent == pytest.approx(share[1], abs=1e-9) and intent == pytest.approx(share[2], abs=1e-9)
        shares.append(intent)
    if name == "hesitant":
        assert 0.0 in shares and max(shares) == pytest.approx(1.0)   # it paused and walked again
    if name == "fatigued":
        assert shares[-1] < 0.5 < shares[5]


def test_a_follower_has_no_intent_and_a_role_switcher_only_while_it_leads():
    assert start("follower").intent(3.0) is None
    m = start("role-switch", mean_switch_s=2.0)
    seen = set()
    for k in range(60):
        t = 0.5 * k
        intent = m.intent(t)
        walked_share(m, t, fx=8.0)                 # act: it switches roles as the time comes
        seen.add(m.role)
        assert (intent is None) == (m.role == "follower")   # the intent was the role this act() took
    assert seen == {"leader", "follower"}


def test_noisy_intent_is_its_ramp_the_noise_is_not_known_in_advance():
    m = start("noisy", vel_std=0.1, tremor_m=0.0)
    intent, share = walked_share(m, 5.0)
    assert intent == pytest.approx(1.0) and share[0] != pytest.approx(1.0)


def test_velocity_ahead_is_the_noise_the_next_act_adds_and_reading_it_changes_nothing():
    """A noisy partner's ``velocity_ahead()`` is the velocity its next act() adds to the leader's command
    (the privileged reference moves with it); reading it twice, or not at all, gives the same acts."""
    peeked, plain = start("noisy", vel_std=0.2), start("noisy", vel_std=0.2)
    for k in range(6):
        t = 0.5 * (k + 4)                   # past the ramp: the plan's command is lead_factor(t) = 1
        ahead = peeked.velocity_ahead()
        assert np.array_equal(ahead, peeked.velocity_ahead())
        ctx = PartnerContext(t=t, dt=0.5, u_base=U_BASE.copy(), scale=SCALE, hand_force=np.zeros((2, 3)),
                             heading=0.0)
        a = peeked.act(np.zeros(210, np.float32), ctx)
        u = U_BASE + SCALE * a
        assert np.allclose(u[:3] - U_BASE[:3], np.clip(ahead, -SCALE[:3], SCALE[:3]))
        assert np.array_equal(a, plain.act(np.zeros(210, np.float32), ctx))
    assert start("leader").velocity_ahead() is None
