"""The privileged reference: integral action on the lateral offset and walking at the partner's pace (its
intent, from the env's privileged state)."""
import numpy as np
import pytest

from hrc_bench.env import inputs
from hrc_bench.task.observation import DIM
from hrc_bench_agents.privileged import PrivilegedReference


def obs():
    return {"g1": np.zeros(DIM, np.float32)}


def state(error=(0.0, 0.0), tangent=(1.0, 0.0), intent=None, u=None):
    return {"t": 0.0, "g1_nominal": np.zeros(11) if u is None else u, "partner_intent": intent,
            "path_error": np.asarray(error, float), "path_tangent": np.asarray(tangent, float)}


def test_integral_action_on_the_cross_track_error_grows_under_a_constant_offset_and_is_bounded():
    from hrc_bench_agents.privileged import M
    agent = PrivilegedReference(kp=1.0, ki=0.5, i_max=0.4, v_max=0.2)
    agent.reset(0)
    v = []
    for _ in range(5):                       # the path lies 2 cm to the object's left (G1 facing along it)
        agent.observe_privileged(state(error=(0.0, 0.02)))
        v.append(float(agent.act(obs())["g1"][1]) * M[1])
    assert v[0] == pytest.approx(0.02 + 0.5 * 0.01, rel=1e-5)          # kp·e + ki·(e·dt) [m/s], to the left
    assert all(b > c for b, c in zip(v[1:], v[:-1]))                   # the integral keeps pushing
    for _ in range(200):
        agent.observe_privileged(state(error=(0.0, 0.5)))
        agent.act(obs())
    assert agent.integral == pytest.approx(0.4) and float(agent.act(obs())["g1"][1]) * M[1] == pytest.approx(0.2)
    agent.reset(1)
    assert agent.integral == 0.0


def test_the_cross_track_correction_is_across_the_path_in_the_g1s_frame():
    """A G1 walking beside its load (the path along its y axis): the offset across the path is along its x."""
    agent = PrivilegedReference()
    agent.reset(0)
    agent.observe_privileged(state(error=(0.1, 0.3), tangent=(0.0, 1.0)))   # 0.3 m along the path: no error
    a = agent.act(obs())["g1"]
    assert a[0] > 0 and a[1] == pytest.approx(0.0, abs=1e-6)
    agent.reset(0)
    agent.observe_privileged(state(error=(0.0, 0.3), tangent=(0.0, 1.0)))
    assert not agent.act(obs())["g1"].any()


def test_it_walks_at_the_share_of_the_nominal_velocity_the_partner_means_to_walk_at():
    from hrc_bench_agents.privileged import M
    u = np.zeros(11)
    u[:3] = (0.25, 0.04, 0.1)
    agent = PrivilegedReference()
    agent.reset(0)
    assert not agent.act(obs())["g1"].any()                              # no state known: the nominal command
    agent.observe_privileged(state(u=u, intent=0.0))
    a = agent.act(obs())["g1"]
    np.testing.assert_allclose(u[:3] + M[:3] * a[:3], 0.0, atol=1e-6)    # a paused partner: the G1 stops too
    agent.observe_privileged(state(u=u, intent=1.4))
    np.testing.assert_allclose((u[:3] + M[:3] * agent.act(obs())["g1"][:3]) / u[:3], 1.4, rtol=1e-5)
    agent.observe_privileged(state(u=u, intent=None))   # a follower: no intent
    assert not agent.act(obs())["g1"].any()
    fast = 10.0 * u
    agent.observe_privileged(state(u=fast, intent=0.0))
    assert np.all(np.abs(agent.act(obs())["g1"]) <= 1.0)                   # the residual stays an action
    off = PrivilegedReference(match=0.0)
    off.reset(0)
    off.observe_privileged(state(u=u, intent=0.0))
    assert not off.act(obs())["g1"].any()


def test_evaluation_hands_it_the_real_envs_privileged_state():
    import hrc_bench
    env = hrc_bench.parallel_env("HRC-S21-v0", human="hesitant", learners=("g1",))
    try:
        obs_, _ = env.reset(seed=3)
        st = env.privileged_state()
        np.testing.assert_allclose(st["g1_nominal"], inputs.nominal(env.core, "g1"))
        assert st["t"] == 0.0 and st["partner_intent"] == pytest.approx(0.0)   # its ramp starts at rest
        assert np.linalg.norm(st["path_tangent"]) == pytest.approx(1.0)
        assert np.linalg.norm(st["path_error"]) < 0.15                        # it starts near the path
        assert st["object_kind"] == "box"                                      # S21 carries a table
        assert st["internal_force"] == 0.0                                     # nothing felt before a step
        assert np.linalg.norm(st["grasp_axis"]) == pytest.approx(1.0)
        assert st["time_left_s"] == env.core.spec.time_limit and st["path_left_m"] > 2.0
        left = st["path_left_m"]
        env.step({"g1": np.zeros(11, np.float32)})
        assert env.privileged_state()["time_left_s"] == env.core.spec.time_limit - 0.5
        assert env.privileged_state()["path_left_m"] < left
        st = env.privileged_state()
        assert st["partner_intent"] > 0.0
        assert st["internal_force"] != 0.0 and np.isfinite(st["internal_force"])
        assert st["partner_velocity_ahead"] is None                           # a hesitant partner adds nothing
    finally:
        env.close()
    noisy = hrc_bench.parallel_env("HRC-S31-v0", human="noisy", learners=("g1",))
    try:                                       # S31: the two face each other, so the partner's x is the G1's −x
        noisy.reset(seed=3)
        n = noisy.core.partner.velocity_ahead()[:2]
        yaw = {k: np.arctan2(2 * (q[6] * q[5] + q[3] * q[4]), 1 - 2 * (q[4] ** 2 + q[5] ** 2))
               for k, q in noisy.poses().items()}
        d = yaw["human"] - yaw["g1"]                  # the partner's frame seen from the G1's (≈ π here)
        assert abs(abs(d) - np.pi) < 0.2
        rot = np.array([[np.cos(d), -np.sin(d)], [np.sin(d), np.cos(d)]])
        np.testing.assert_allclose(noisy.privileged_state()["partner_velocity_ahead"], rot @ n, atol=1e-6)
    finally:
        noisy.close()
    follower = hrc_bench.parallel_env("HRC-S21-v0", human="follower", learners=("g1",))
    try:
        follower.reset(seed=3)
        assert follower.privileged_state()["partner_intent"] is None
    finally:
        follower.close()


def test_it_leads_a_damped_follower_firmly_only_when_pushing_a_cart():
    from hrc_bench_agents.privileged import M
    u = np.zeros(11)
    u[0] = 0.3
    agent = PrivilegedReference(b_ref=30.0, lead_max=1.8)
    for damping, kind, share in ((45.0, "cart", 1.5), (120.0, "cart", 1.8), (20.0, "cart", 1.0),
                                 (120.0, "box", 1.0), (None, "cart", 1.0)):
        agent.reset(0)
        agent.observe_partner({"model": "follower", "params": {} if damping is None else {"damping": damping}})
        st = state(u=u, intent=None)
        st["object_kind"] = kind
        agent.observe_privileged(st)
        a = agent.act(obs())["g1"]
        assert (u[0] + M[0] * a[0]) / u[0] == pytest.approx(share, rel=1e-5), (damping, kind)



def test_with_a_follower_that_lets_go_it_regulates_the_internal_force_and_speeds_up_gently():
    """A follower with a known tolerance T: the G1 speeds up by at most accel_share·T/m per second from rest,
    slows down when the internal force of the last period exceeds gentle·T, and never stops (v_min)."""
    from hrc_bench_agents.privileged import M
    u = np.zeros(11)
    u[0] = 0.3
    agent = PrivilegedReference(gentle=0.7, v_min=0.08, accel_share=0.2, force_gain=0.01, cap=False)  # the law
    agent.reset(0)
    agent.observe_partner({"model": "follower", "params": {"tolerance_n": 20.0, "damping": 45.0, "mass": 40.0}})

    def speed(f_int):
        st = state(u=u, intent=None)
        st.update(object_kind="box", internal_force=f_int)
        agent.observe_privileged(st)
        return u[0] + M[0] * float(agent.act(obs())["g1"][0])

    v = [speed(0.0) for _ in range(4)]
    assert v[0] == pytest.approx(0.08, rel=1e-4)                          # from rest: v_min first
    assert v[1] - v[0] == pytest.approx(0.2 * 20.0 / 40.0 * 0.5, rel=1e-3)  # then accel-limited: 0.05 m/s
    v.extend(speed(0.0) for _ in range(10))
    assert v[-1] == pytest.approx(0.3, rel=1e-4)                          # up to the plan's pace, no further
    slower = speed(24.0)                                                  # 10 N above gentle·T
    assert slower == pytest.approx(0.3 - 0.01 * 10.0 * 0.5, rel=1e-3)
    for _ in range(100):
        low = speed(60.0)
    assert low == pytest.approx(0.08, rel=1e-4)
    other = PrivilegedReference()                                         # no tolerance: as privileged-v1
    other.reset(0)
    other.observe_partner({"model": "follower", "params": {"damping": 45.0}})
    st = state(u=u, intent=None)
    st.update(object_kind="box", internal_force=60.0)
    other.observe_privileged(st)
    assert not other.act(obs())["g1"].any()


def test_a_fatigued_partner_is_pulled_along_faster_than_it_means_only_when_late_and_under_its_tolerance():
    """privileged-v4: with a tiring partner that lets go above T and that would run out of time at its own
    pace, the G1 walks at least at the partner's intent, faster by at most pull_accel per second while the
    internal force stays below gentle·T, and back to the intent when the force is high; on schedule, or with
    a fatigued partner that never lets go, it walks at the partner's intent."""
    from hrc_bench_agents.privileged import M
    u = np.zeros(11)
    u[0] = 0.3
    agent = PrivilegedReference(gentle=0.7, force_gain=0.01, pull_accel=0.02, deadline_margin=0.8)
    agent.reset(0)
    agent.observe_partner({"model": "fatigued", "params": {"tolerance_n": 10.0, "min_speed": 0.2, "tau_s": 10.0}})
    left = {"path_left_m": 6.0, "time_left_s": 40.0}     # at t = 0 its pace is 0.3 m/s: 20 s, on schedule
    assert not agent.late(0.0, 0.3, **left) and agent.late(30.0, 0.3, **left)   # tired at 30 s: 0.07 m/s
    assert not agent.late(30.0, 0.3, None, None)

    def speed(f_int, intent=0.2, t=30.0, **where):
        st = state(u=u, intent=intent)
        st.update(internal_force=f_int, t=t, **(where or left))
        agent.observe_privileged(st)
        return u[0] + M[0] * float(agent.act(obs())["g1"][0])

    assert speed(0.0, t=0.0) == pytest.approx(0.06, rel=1e-4)        # on schedule: at its pace
    agent.reset(0)
    agent.observe_partner({"model": "fatigued", "params": {"tolerance_n": 10.0, "min_speed": 0.2, "tau_s": 10.0}})

    v = [speed(0.0) for _ in range(3)]
    assert v[0] == pytest.approx(0.2 * 0.3 + 0.02 * 0.5, rel=1e-4)    # its pace, plus one accel-limited step
    assert v[2] - v[1] == pytest.approx(0.01, rel=1e-3)
    assert speed(6.0) - v[2] == pytest.approx(0.01 * (7.0 - 6.0) * 0.5, rel=1e-3)   # near gentle·T: slower gain
    for _ in range(50):
        high = speed(30.0)
    assert high == pytest.approx(0.2 * 0.3, rel=1e-4)                # pulled hard: back to the partner's pace
    for _ in range(200):
        top = speed(0.0)
    assert top == pytest.approx(0.3, rel=1e-4)                       # never past the plan's pace
    plain = PrivilegedReference()
    plain.reset(0)
    plain.observe_partner({"model": "fatigued", "params": {}})
    st = state(u=u, intent=0.2)
    st.update(internal_force=0.0)
    plain.observe_privileged(st)
    assert u[0] + M[0] * float(plain.act(obs())["g1"][0]) == pytest.approx(0.06, rel=1e-4)


def test_a_follower_is_never_led_faster_than_it_walks_feeling_gentle_T():
    """privileged-v3's cap: a follower of damping b walks at (F - deadband) / b, so the G1 walks at most at
    (gentle·T - deadband) / b; a role-switch partner that starts to follow is met at that speed at once."""
    from hrc_bench_agents.privileged import M
    u = np.zeros(11)
    u[0] = 0.3
    agent = PrivilegedReference(gentle=0.7, v_min=0.05)
    agent.reset(0)
    agent.observe_partner({"model": "role-switch", "params": {"tolerance_n": 12.0, "damping": 60.0, "mass": 30.0}})
    cap = (0.7 * 12.0 - 3.0) / 60.0
    assert agent.follower_cap(12.0) == pytest.approx(cap)

    def speed(intent, f_int=0.0):
        st = state(u=u, intent=intent)
        st.update(object_kind="box", internal_force=f_int)
        agent.observe_privileged(st)
        return u[0] + M[0] * float(agent.act(obs())["g1"][0])

    assert speed(1.0) == pytest.approx(0.3)                # leading: at its pace
    assert speed(None) == pytest.approx(cap)               # it follows now: down to the cap at once
    assert max(speed(None) for _ in range(20)) == pytest.approx(cap)
    assert agent.follower_cap(3.0) == 0.05                 # a tolerance below the deadband: v_min


def test_v5_walks_with_a_noisy_partners_coming_velocity_on_a_carried_load_only():
    """privileged-v5: the velocity a noisy partner is about to add (privileged state, G1 frame) is added to
    the G1's command with the long board; with a cart or a table, or with comply=0 (privileged-v4), not."""
    from hrc_bench_agents.privileged import M
    agent = PrivilegedReference()
    agent.reset(0)
    agent.observe_partner({"id": "noisy-test-id-0", "model": "noisy", "params": {"vel_std": 0.2}})
    st = {**state(), "partner_velocity_ahead": np.array([0.06, -0.04]), "object_kind": "long"}
    agent.observe_privileged(st)
    np.testing.assert_allclose(agent.act(obs())["g1"][:2] * M[:2], [0.06, -0.04], atol=1e-6)
    for kind in ("cart", "box"):
        agent.observe_privileged({**st, "object_kind": kind})
        assert not agent.act(obs())["g1"].any()
    v4 = PrivilegedReference(comply=0.0)
    v4.reset(0)
    v4.observe_privileged(st)
    assert not v4.act(obs())["g1"].any()
