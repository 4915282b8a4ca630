"""pytest plugin (entry point ``pytest11``): fixtures for third-party plugin authors.

    def test_my_scenario(hrc_check_scenario):
        hrc_check_scenario("MYPKG-S01-v0")
"""
import pytest


@pytest.fixture
def hrc_check_scenario():
    from hrc_bench.testing import check_scenario
    return check_scenario
