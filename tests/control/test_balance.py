import numpy as np

from hrc_bench.control.balance import BalanceMonitor, convex_hull, margin, zmp

SQUARE = convex_hull(np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], float))


def test_margin_is_signed_distance_to_the_boundary():
    assert len(SQUARE) == 4
    assert np.isclose(margin(np.array([0.5, 0.5]), SQUARE), 0.5)
    assert np.isclose(margin(np.array([0.9, 0.5]), SQUARE), 0.1)
    assert np.isclose(margin(np.array([1.5, 0.5]), SQUARE), -0.5)
    assert np.isclose(margin(np.array([2.0, 2.0]), SQUARE), -np.sqrt(2))


def test_zmp_without_hand_forces_is_the_com_projection_and_forces_move_it():
    com = np.array([0.1, 0.2, 0.7])
    hands = np.array([[0.4, 0.2, 0.8], [0.4, -0.2, 0.8]])
    np.testing.assert_allclose(zmp(com, 33.0, hands, np.zeros((2, 3))), com[:2])
    # carrying a weight in front of the robot moves the ZMP forward (weighted average)
    f = np.array([[0, 0, -50.0], [0, 0, -50.0]])
    z = zmp(com, 33.0, hands, f)
    mg = 33.0 * 9.81
    assert np.isclose(z[0], (mg * 0.1 + 100 * 0.4) / (mg + 100))
    # pulling the hands forward tips the robot forward
    assert zmp(com, 33.0, hands, np.array([[20.0, 0, 0], [20.0, 0, 0]]))[0] > com[0]


def test_monitor_needs_the_margin_negative_for_longer_than_the_grace_time():
    m = BalanceMonitor(grace=0.1)
    for _ in range(10):
        m.update(-0.01, 0.01)
    assert not m.lost
    m.update(-0.01, 0.02)
    assert m.lost
    m.update(0.05, 0.01)
    assert not m.lost


def test_support_margin_of_two_feet_matches_the_generic_hull():
    from hrc_bench.control.balance import sole_polygon, support_margin
    feet = np.array([[0.0, 0.12], [0.05, -0.12]])
    yaw = np.array([0.1, -0.2])
    com = np.array([0.03, 0.01, 0.7])
    hands = np.zeros((2, 3))
    poly = convex_hull(np.vstack([sole_polygon(feet[i], yaw[i]) for i in range(2)]))
    m = support_margin(com, 33.0, hands, np.zeros((2, 3)), feet, yaw)
    assert np.isclose(m, margin(com[:2], poly))
    assert 0.0 < m < 0.1
    from hrc_bench.control.balance import zmp_xy
    hands = np.array([[0.4, 0.2, 0.8], [0.4, -0.2, 0.8]])
    f = np.array([[10.0, -3.0, -40.0], [5.0, 2.0, -20.0]])
    np.testing.assert_allclose(zmp_xy(com, 33.0, hands, f), zmp(com, 33.0, hands, f))
