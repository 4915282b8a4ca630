import pytest

import _eval_fakes


@pytest.fixture
def fake_partners(monkeypatch):
    """Inject the test split: hrc_bench.humans.splits may not exist yet in this tree."""
    import sys
    import types

    mod = types.ModuleType("hrc_bench.humans.splits")
    mod.partners = lambda split: [dict(p) for p in _eval_fakes.PARTNERS]
    monkeypatch.setitem(sys.modules, "hrc_bench.humans.splits", mod)
    import hrc_bench.humans

    monkeypatch.setattr(hrc_bench.humans, "splits", mod, raising=False)
    return _eval_fakes.PARTNERS
