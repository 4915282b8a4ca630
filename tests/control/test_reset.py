"""The controller's reset depends on its arguments only: what an earlier episode left (a balance offset, a
cached origin stance) changes nothing, so a rebuilt world that keeps its controller plays as a new one."""
import numpy as np

from hrc_bench.control.wbc import G1WholeBodyController

BASE = (0.4, -0.2, 0.3)


def test_a_reset_ignores_the_balance_offset_an_episode_left():
    fresh = G1WholeBodyController().reset(BASE)
    used = G1WholeBodyController()
    used.reset(BASE)
    used.balance_offset[:] = (0.08, -0.05)   # what regulate_balance may have integrated by an episode's end
    again = used.reset(BASE)
    np.testing.assert_array_equal(again, fresh)
    assert not used.balance_offset.any()


def test_the_origin_stance_is_the_reset_at_the_origin_and_is_kept():
    c = G1WholeBodyController()
    q0 = c.origin_stance()
    np.testing.assert_array_equal(q0, G1WholeBodyController().reset((0.0, 0.0, 0.0)))
    c.reset(BASE)
    q1 = c.origin_stance()   # kept: no IK now, and not moved by the reset at BASE
    np.testing.assert_array_equal(q1, q0)
    q1[:] = 0.0               # a copy each call
    np.testing.assert_array_equal(c.origin_stance(), q0)
