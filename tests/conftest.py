import os

os.environ.setdefault("OMP_NUM_THREADS", "1")


import pytest  # noqa: E402


@pytest.fixture
def extra_entry_point(monkeypatch):
    """``extra_entry_point(group, name, "module:attr")`` makes importlib.metadata list one more entry point
    in ``group`` (e.g. "hrc_bench.humans") for the rest of the test: a third-party or broken plugin."""
    import importlib.metadata as md
    real, added = md.entry_points, []

    def fake(group=None, **kw):
        eps = list(real(group=group, **kw))
        eps += [md.EntryPoint(n, v, g) for g, n, v in added if g == group]
        return md.EntryPoints(eps)

    monkeypatch.setattr(md, "entry_points", fake)
    return lambda group, name, value: added.append((group, name, value))
