"""The engine digest: what it covers, and that the evaluation's digest equals the one read from git."""
import importlib.util
import json
import shutil
import subprocess
from pathlib import Path

import pytest

from hrc_bench.evaluation import records


def test_digest_covers_engine_files_only():
    base = [("hrc_bench/world/g1.py", b"a"), ("hrc_bench/scenario.py", b"b")]
    d = records.engine_digest(base)
    assert d == records.engine_digest(list(reversed(base)))                          # order-free
    assert d == records.engine_digest(base + [("hrc_bench/evaluation/leaderboard.py", b"x"),
                                              ("hrc_bench/world/notes.txt", b"y")])  # not engine files
    assert d != records.engine_digest([("hrc_bench/world/g1.py", b"a2"), ("hrc_bench/scenario.py", b"b")])
    assert d != records.engine_digest(base + [("hrc_bench/task/new.py", b"")])
    assert records.is_engine_file("hrc_bench/control/wbc.py") and not records.is_engine_file("hrc_bench/cli.py")
    assert not records.is_engine_file("hrc_bench/worldly.py")


@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_digest_from_a_commit_equals_the_installed_one_and_backfill_uses_it(tmp_path, monkeypatch):
    import hrc_bench
    src = Path(hrc_bench.__file__).resolve().parent
    repo = tmp_path / "repo"
    shutil.copytree(src, repo / "hrc_bench", ignore=shutil.ignore_patterns("__pycache__"))
    git = lambda *a: subprocess.run(["git", *a], cwd=repo, check=True, capture_output=True, text=True).stdout
    git("init", "-q")
    git("add", "hrc_bench")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q", "-m", "engine")
    commit = git("rev-parse", "HEAD").strip()
    assert records.engine_digest_at(commit, repo) == records.installed_engine_digest()

    spec = importlib.util.spec_from_file_location(
        "backfill", Path(__file__).resolve().parents[2] / "scripts" / "backfill_engine_digest.py")
    backfill = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(backfill)
    rec = {"package": {"git_commit": commit, "git_dirty": False}, "episodes": []}
    dirty = {"package": {"git_commit": commit, "git_dirty": True}}
    (repo / "r.json").write_text(json.dumps(rec))
    (repo / "d.json").write_text(json.dumps(dirty))
    monkeypatch.chdir(repo)
    assert "from" in backfill.backfill(repo / "r.json")
    assert "skipped" in backfill.backfill(repo / "d.json")
    assert backfill.backfill(repo / "r.json") == "has a digest"
    out = json.loads((repo / "r.json").read_text())["package"]
    assert out["engine_digest"] == records.installed_engine_digest() and out["engine_digest_from"] == "git_commit"
    assert "engine_digest" not in json.loads((repo / "d.json").read_text())["package"]


def test_metric_names_are_defined_once_and_the_schema_knows_each():
    from hrc_bench.evaluation.episode import METRIC_KEYS
    from hrc_bench.task.metrics import episode_metric_names
    names = episode_metric_names()
    assert METRIC_KEYS == names and set(names) <= set(records.EPISODE_KEYS)
    props = records.schema()["properties"]["episodes"]["items"]["properties"]
    assert set(records.EPISODE_KEYS) - {"video"} <= set(props), set(records.EPISODE_KEYS) - set(props)
