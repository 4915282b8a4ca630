"""scripts/crossplay_matrix.sh: which cells it evaluates, in a copy of the script beside a fake `hrc-bench`."""
import hashlib
import json
import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _tree(tmp_path: Path) -> Path:
    """A checkout with the script, two finished runs' exports and a fake ``hrc-bench`` that logs its calls."""
    repo = tmp_path / "repo"
    (repo / "scripts").mkdir(parents=True)
    shutil.copy2(ROOT / "scripts" / "crossplay_matrix.sh", repo / "scripts")
    for name in ("happo-mix-s0", "ippo-mix-s0"):
        (repo / "runs" / "track100k" / name).mkdir(parents=True)
        (repo / "runs" / "track100k" / name / "export.pt").write_bytes(name.encode())
    (repo / "leaderboard" / "results").mkdir(parents=True)
    bin_ = tmp_path / "bin"
    bin_.mkdir()
    (bin_ / "hrc-bench").write_text(f'#!/bin/sh\necho "$@" >> {tmp_path}/calls.txt\n')
    (bin_ / "hrc-bench").chmod(0o755)
    return repo


def _record(repo: Path, g: str, h: str, track: str = "100k") -> None:
    sha = lambda n: hashlib.sha256((repo / "runs" / "track100k" / n / "export.pt").read_bytes()).hexdigest()
    side = lambda n: {"agent": n.split("-")[0], "checkpoint_sha256": sha(n), "train_seed": 0}
    (repo / "leaderboard" / "results" / f"xp-{g}-{h}-v0__oracle__test-id__track{track}.json").write_text(
        json.dumps({"agent": {"config": {"crossplay": {"g1": side(g), "human": side(h)}}}}))


def _run(repo: Path, tmp_path: Path, *entries: str) -> tuple[subprocess.CompletedProcess, list[str]]:
    env = {**os.environ, "PATH": f"{tmp_path / 'bin'}:{os.environ['PATH']}"}
    p = subprocess.run(["bash", str(repo / "scripts" / "crossplay_matrix.sh"), "100k", *entries],
                       capture_output=True, text=True, env=env)
    calls = (tmp_path / "calls.txt").read_text().splitlines() if (tmp_path / "calls.txt").exists() else []
    return p, [c.split("--checkpoint ")[1].split()[0] for c in calls]


def test_every_ordered_pair_is_evaluated_and_a_cell_on_the_board_with_these_exports_is_skipped(tmp_path):
    repo = _tree(tmp_path)
    _record(repo, "happo-mix-s0", "ippo-mix-s0")
    p, cells = _run(repo, tmp_path, "happo-mix:0", "ippo-mix:0")
    assert p.returncode == 0, p.stderr
    run = lambda n: f"runs/track100k/{n}/export.pt"
    assert cells == [f"{run('happo-mix-s0')},{run('happo-mix-s0')}", f"{run('ippo-mix-s0')},{run('happo-mix-s0')}",
                     f"{run('ippo-mix-s0')},{run('ippo-mix-s0')}"]
    assert "happo-mix-s0 × human ippo-mix-s0: on the board already" in p.stdout


def test_a_record_of_other_checkpoints_does_not_skip_the_cell(tmp_path):
    repo = _tree(tmp_path)
    _record(repo, "happo-mix-s0", "ippo-mix-s0")
    (repo / "runs" / "track100k" / "ippo-mix-s0" / "export.pt").write_bytes(b"retrained")    # another ippo
    p, cells = _run(repo, tmp_path, "happo-mix:0", "ippo-mix:0")
    assert p.returncode == 0, p.stderr and len(cells) == 4


def test_a_missing_export_stops_before_any_cell(tmp_path):
    repo = _tree(tmp_path)
    p, cells = _run(repo, tmp_path, "happo-mix:0", "mappo-mix:0")
    assert p.returncode == 2 and "mappo-mix-s0/export.pt is missing" in p.stderr
