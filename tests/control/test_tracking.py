"""Model-only steady state at the corners of the posture command box, and the priority of posture over
unreachable hand targets."""
import numpy as np
import pytest

from hrc_bench.control import command as C
from hrc_bench.control.wbc import G1WholeBodyController


@pytest.fixture(scope="module")
def ctrl():
    return G1WholeBodyController()


def _settle(c, u, ticks=300):
    c.reset()
    c.set_command(u)
    for _ in range(ticks):
        c.tick()
    return c.measure(c.q_ref)


@pytest.mark.parametrize("corner", [(0, 0), (0, 1), (1, 0), (1, 1)])
def test_every_corner_of_the_posture_box_is_reached(ctrl, corner):
    lo, hi = ctrl.command_limits()
    u = C.zeros()
    u[C.HCOM] = (lo, hi)[corner[0]][C.HCOM]
    u[C.PITCH] = (lo, hi)[corner[1]][C.PITCH]
    s = _settle(ctrl, u)
    assert abs(s.com[2] - u[C.HCOM]) < 0.01
    assert abs(np.degrees(s.torso_pitch - u[C.PITCH])) < 2.0
    assert np.linalg.norm(s.wrists - ctrl.wrist_world(np.zeros(6)), axis=1).max() < 0.02
    assert ctrl.qp_failures == 0


def test_an_unreachable_hand_target_does_not_crouch_the_robot(ctrl):
    u = C.zeros()
    u[C.HCOM], u[C.PITCH] = ctrl.nominal
    u[5:11] = [0.25, 0.25, -0.25, 0.25, -0.25, -0.25]  # far below and outside the arms' reach
    s = _settle(ctrl, u)
    assert np.linalg.norm(s.wrists - ctrl.wrist_world(u[5:11]), axis=1).max() > 0.1  # indeed unreachable
    assert abs(s.com[2] - u[C.HCOM]) < 0.02
    assert abs(np.degrees(s.torso_pitch - u[C.PITCH])) < 2.0
