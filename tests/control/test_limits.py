"""No hard limit is violated over 1000 ticks of random commands (model only, no simulator)."""
import numpy as np

from hrc_bench.control.wbc import G1WholeBodyController


def test_random_commands_respect_joint_position_and_velocity_limits():
    c = G1WholeBodyController()
    c.reset()
    lo, hi = c.command_limits()
    m = c.model
    qlo, qhi = m.lowerPositionLimit[7:], m.upperPositionLimit[7:]
    vmax = c.cfg.joint_velocity_scale * m.velocityLimit[6:]
    rng = np.random.default_rng(0)
    per_command = int(round(c.cfg.wbc_rate / 2))  # 2 Hz commands
    for k in range(1000):
        if k % per_command == 0:
            c.set_command(rng.uniform(lo - 0.2 * (hi - lo), hi + 0.2 * (hi - lo)))  # also beyond the bounds
        q = c.tick()
        assert np.isfinite(q).all()
        assert np.all(q[7:] >= qlo - 1e-9) and np.all(q[7:] <= qhi + 1e-9)
        assert np.all(np.abs(c.v_ref[6:]) <= vmax + 1e-12)  # exact: the solution is projected on the bounds
    assert c.qp_failures == 0
