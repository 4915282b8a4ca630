import math

import pytest

from hrc_bench import plugins
from hrc_bench.scenario import CATEGORIES

IDS = plugins.names("scenarios")
BUILTIN = [f"HRC-S{i}{j}-v0" for i in (1, 2, 3) for j in (1, 2, 3)]


def spec(sid):
    return plugins.load("scenarios", sid)


def test_nine_builtin_scenarios_three_per_category():
    """The built-ins are registered (a third-party plugin may add more) and split 3-3-3 by category."""
    assert set(BUILTIN) <= set(IDS), sorted(set(BUILTIN) - set(IDS))
    cats = [spec(s).category for s in BUILTIN]
    assert all(cats.count(c) == 3 for c in CATEGORIES)
    assert [spec(s).category for s in BUILTIN[::3]] == list(CATEGORIES)  # S1x, S2x, S3x in CATEGORIES' order


@pytest.mark.parametrize("sid", IDS)
def test_dimensions_are_realistic(sid):
    s = spec(sid)
    assert s.time_limit > 0 and 0 < s.goal_pos_tol <= 0.5
    if s.category == "SLH":
        assert 2.5 <= s.object.size[0] <= 3.5  # "~3 m long object"
    assert 1.0 <= s.object.mass <= 30.0
    assert 0.4 <= s.object.carry_height <= 1.0
    # grasp points lie on the object (within 2 cm of its footprint)
    hx, hy, _ = (d / 2 for d in s.object.size)
    for pl in (s.g1, s.human):
        for gp in (pl.grasp_left, pl.grasp_right):
            assert abs(gp[0]) <= hx + 0.02 and abs(gp[1]) <= hy + 0.02, (sid, gp)
    if s.yaw_matters:
        assert s.goal_yaw_tol is not None and s.goal_yaw_tol < math.radians(30)


def test_bad_spec_is_rejected():
    from hrc_bench.scenario import ScenarioSpec
    s = spec("HRC-S11-v0")
    with pytest.raises(ValueError, match="HRC-S11-v0"):
        ScenarioSpec(**{**s.__dict__, "id": "S11"})
