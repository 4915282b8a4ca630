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
