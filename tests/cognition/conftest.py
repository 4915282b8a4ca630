import pytest


@pytest.fixture(scope="session")
def oracle():
    from hrc_bench.cognition.oracle import OracleProvider
    return OracleProvider()  # one instance: its per-scenario cache is shared by the tests
