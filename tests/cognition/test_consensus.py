import numpy as np

from hrc_bench.cognition.consensus import reconcile
from hrc_bench.cognition.footprint import Formation, FormationChecker
from hrc_bench.scenario import Wall


def _line(y, n=6):
    x = np.linspace(0.75, 4.0, n)
    return np.column_stack([x, np.full(n, y), np.zeros(n)])


def test_identical_proposals_pass_through():
    a = _line(0.0)
    np.testing.assert_array_equal(reconcile([a, a.copy()]), a)


def test_agreeing_proposals_are_averaged():
    out = reconcile([_line(0.1), _line(-0.1)], start=np.zeros(3))
    assert np.allclose(out[:, 1], 0.0, atol=1e-9)
    assert np.isclose(out[-1, 0], 4.0)


def test_disagreeing_proposals_deterministic_and_symmetric():
    left = np.array([[1.0, 1.5, 0.0], [3.0, 1.5, 0.0], [4.0, 0.0, 0.0]])
    right = np.array([[1.0, -1.2, 0.0], [3.0, -1.2, 0.0], [4.0, 0.0, 0.0]])
    start = np.zeros(3)
    r1 = reconcile([left, right], start=start)
    r2 = reconcile([right, left], start=start)
    np.testing.assert_array_equal(r1, r2)
    np.testing.assert_array_equal(r1, right)     # shorter wins (no checker)
    for _ in range(3):
        np.testing.assert_array_equal(reconcile([left, right], start=start), r1)
    # with a collision check, the colliding (shorter) proposal loses
    chk = FormationChecker([Wall((2.0, -1.2), (0.4, 0.4))], Formation((0.5, 0.3), ()))
    r3 = reconcile([right, left], start=start, checker=chk)
    np.testing.assert_array_equal(r3, left)
    np.testing.assert_array_equal(reconcile([left, right], start=start, checker=chk), r3)
