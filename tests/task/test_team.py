"""Team metrics against hand-computed traces."""
import numpy as np
import pytest

from hrc_bench.task.team import FORCE_LIMIT_N, TeamConfig, TeamMetrics


def feed(m, g1_speeds, human_speeds, obj_v=None, forces=None):
    n = len(g1_speeds)
    obj_v = obj_v if obj_v is not None else [(0.0, 0.0)] * n
    forces = forces if forces is not None else [0.0] * n
    for g, h, o, f in zip(g1_speeds, human_speeds, obj_v, forces):
        m.add((g, 0.0), (0.0, h), o, [[f, 0.0, 0.0], [0.0, 0.0, 0.0]])


def test_concurrency_and_idle_shares():
    m = TeamMetrics(dt=0.1)
    #          both  both  g1 only  human only  neither
    feed(m, [0.3, 0.3, 0.2, 0.0, 0.0], [0.3, 0.2, 0.01, 0.4, 0.0])
    r = m.result()
    assert r["concurrent_motion"] == pytest.approx(2 / 5)
    assert r["idle_g1"] == pytest.approx(1 / 5)          # the G1 stands while the human moves
    assert r["idle_human"] == pytest.approx(1 / 5)       # the human stands while the G1 moves


def test_lead_lag_finds_the_delay_and_its_sign():
    t = np.arange(60)
    human = np.maximum(0.0, np.sin(t / 5.0))             # the human's speed profile
    g1 = np.r_[np.zeros(3), human[:-3]]                 # the G1 does the same 3 samples later
    m = TeamMetrics(dt=0.1)
    feed(m, g1, human)
    assert m.result()["lead_lag_s"] == pytest.approx(0.3)   # the human leads by 0.3 s
    m = TeamMetrics(dt=0.1)
    feed(m, human, g1)                                     # roles swapped: the G1 leads
    assert m.result()["lead_lag_s"] == pytest.approx(-0.3)
    m = TeamMetrics(dt=0.1)
    feed(m, [0.2] * 10, human[:10])
    assert m.result()["lead_lag_s"] is None                # a constant speed has no delay


def test_object_jerk_of_a_known_velocity_profile():
    dt = 0.1
    t = np.arange(20) * dt
    v = 0.5 * t ** 2                    # v = t²/2 → dv/dt = t, d²v/dt² = 1 m/s³ exactly (second difference)
    m = TeamMetrics(dt=dt)
    feed(m, [0.0] * 20, [0.0] * 20, obj_v=[(x, 0.0) for x in v])
    assert m.result()["object_jerk_rms"] == pytest.approx(1.0)
    m = TeamMetrics(dt=dt)
    feed(m, [0.0] * 20, [0.0] * 20, obj_v=[(0.3, 0.1)] * 20)
    assert m.result()["object_jerk_rms"] == pytest.approx(0.0)


def test_force_peak_p95_and_time_over_the_iso_limit():
    forces = list(range(0, 200, 10))                   # 0, 10, …, 190 N, one sample each
    m = TeamMetrics(dt=0.5)
    feed(m, [0.0] * 20, [0.0] * 20, forces=forces)
    r = m.result()
    assert r["hand_force_peak_n"] == 190.0
    assert r["hand_force_p95_n"] == pytest.approx(np.percentile(forces, 95))   # 180.5 N
    assert FORCE_LIMIT_N == 140.0
    assert r["time_over_limit_s"] == pytest.approx(5 * 0.5)                    # 150…190 N: 5 samples
    assert TeamMetrics(0.5, TeamConfig(force_limit_n=100.0)).result()["time_over_limit_s"] is None


def test_no_samples_and_bad_dt():
    assert all(v is None for v in TeamMetrics(0.1).result().values())
    with pytest.raises(ValueError):
        TeamMetrics(0.0)
    m = TeamMetrics(0.1)
    feed(m, [0.1], [0.1], forces=[3.0])
    m.reset()
    assert m.result()["hand_force_peak_n"] is None
