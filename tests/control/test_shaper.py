import numpy as np

from hrc_bench.control.shaper import CommandShaper


def test_rate_and_acceleration_limits_hold_and_the_target_is_reached_without_overshoot():
    s = CommandShaper(rate=np.full(11, 0.5), accel=np.full(11, 2.0))
    s.reset(np.zeros(11))
    dt = 1 / 120
    target = np.linspace(-1, 1, 11)
    s.set_target(target)
    prev_v = s.velocity.copy()
    prev_x = s.value.copy()
    for _ in range(600):
        x = s.step(dt).copy()
        v = (x - prev_x) / dt
        assert np.all(np.abs(v) <= 0.5 + 1e-9)
        assert np.all(np.abs(s.velocity - prev_v) <= 2.0 * dt + 1e-9)
        # never past the target
        assert np.all((x - target) * np.sign(target) <= 1e-12)
        prev_v, prev_x = s.velocity.copy(), x
    np.testing.assert_allclose(s.value, target, atol=1e-9)
    np.testing.assert_allclose(s.velocity, 0.0, atol=1e-9)


def test_commands_are_saturated():
    s = CommandShaper(lower=-np.ones(11), upper=np.ones(11))
    s.set_target(np.full(11, 5.0))
    assert np.all(s.target == 1.0)


def _twin_runs(make, targets, dt):
    """The same command sequence through step() and through the array code, value and velocity per tick."""
    a, b = make(), make()
    for u in targets:
        a.set_target(u)
        b.set_target(u)
        for _ in range(40):
            xa, xb = a.step(dt).copy(), b._step_arrays(dt).copy()
            yield xa, xb, a.velocity.copy(), b.velocity.copy()


def test_the_per_channel_step_is_the_array_step_to_the_last_bit():
    rng = np.random.default_rng(5)
    # new targets every 40 ticks: some channels move, some hold (the human's wrists and posture often do),
    # signed zeros and targets within one tick of the value included
    targets = [np.where(rng.random(11) < 0.5, rng.normal(0, 0.5, 11), 0.0) for _ in range(30)]
    targets += [np.full(11, -0.0), np.full(11, 1e-7), np.zeros(11)]
    make = lambda: CommandShaper(lower=-np.ones(11), upper=np.ones(11))   # noqa: E731
    n = 0
    for xa, xb, va, vb in _twin_runs(make, targets, 1 / 240):
        assert xa.tobytes() == xb.tobytes() and va.tobytes() == vb.tobytes()
        n += 1
    assert n == 40 * len(targets)


def test_non_finite_and_zero_acceleration_take_the_array_code():
    s = CommandShaper(accel=np.zeros(11))
    s.set_target(np.ones(11))
    with np.errstate(all="ignore"):
        x = s.step(0.01).copy()
        ref = CommandShaper(accel=np.zeros(11))
        ref.set_target(np.ones(11))
        assert x.tobytes() == ref._step_arrays(0.01).tobytes()
    s = CommandShaper()
    s.set_target(np.full(11, np.nan))
    x = s.step(0.01)
    assert np.isnan(x).all()
