"""Every registered scenario starts collision-free and has a clear goal (the public conformance checks)."""
import pytest

import hrc_bench
from hrc_bench import plugins
from hrc_bench.testing import goal_clear, start_contacts

IDS = plugins.names("scenarios")


@pytest.mark.parametrize("sid", IDS)
def test_start_is_collision_free_and_goal_is_clear(sid):
    env = hrc_bench.parallel_env(sid, anchors="straight")
    for seed in (0, 1):
        env.reset(seed=seed)
        assert start_contacts(env.core) == [], sid
    assert goal_clear(env.core)
    env.close()


def test_public_scenario_check_through_the_pytest_fixture(hrc_check_scenario):
    report = hrc_check_scenario("HRC-S32-v0")
    assert report == {"scenario": "HRC-S32-v0", "gym": "ok", "pettingzoo": "ok"}
