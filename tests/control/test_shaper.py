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
