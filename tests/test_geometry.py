"""hrc_bench/geometry.py: polyline helpers the reference and the task read."""
import numpy as np
import pytest

from hrc_bench.geometry import path_left, path_offset


def test_path_left_is_the_length_from_the_closest_point_to_the_end():
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 3.0]])           # 2 m east, then 3 m north
    assert path_left(path, np.array([0.0, 0.0])) == pytest.approx(5.0)
    assert path_left(path, np.array([1.5, 0.4])) == pytest.approx(0.5 + 3.0)   # beside the first leg
    assert path_left(path, np.array([2.3, 1.0])) == pytest.approx(2.0)          # beside the second
    assert path_left(path, np.array([5.0, 9.0])) == pytest.approx(0.0)          # past the end
    off, tangent = path_offset(path, np.array([1.5, 0.4]))
    np.testing.assert_allclose(off, [0.0, -0.4]) and np.testing.assert_allclose(tangent, [1.0, 0.0])


def test_norm_beyond_is_none_within_the_bound_and_the_array_norm_to_the_bit_beyond_it():
    import math

    import numpy as np

    from hrc_bench.geometry import norm_beyond
    rng = np.random.default_rng(3)
    for _ in range(2000):
        v = rng.normal(0, 1, 3)
        exact = math.sqrt(v.dot(v))
        bound = exact * rng.choice([0.5, 0.9995, 1.0, 1.0005, 2.0])   # far, just under and just over the bound
        n = norm_beyond(bound, *v.tolist())
        assert (n is None) == (exact <= bound)
        assert n is None or n == exact
    assert norm_beyond(1.0, 3.0, 4.0) == 5.0 and norm_beyond(5.0, 3.0, 4.0) is None
