"""scripts/land_run.sh: what it copies onto the board and into docs/curves, in a copy of the script beside a fake
`hrc-bench`."""
import hashlib
import json
import os
import shutil
import subprocess
from pathlib import Path

from agents import cli_curve

ROOT = Path(__file__).resolve().parents[2]
SPLITS = ("test-id", "test-ood", "train")


def _tree(tmp_path: Path, *, tb: bool = True) -> tuple[Path, Path]:
    """A checkout with the script and a finished, evaluated run folder (what track_runs.sh EVALS=1 leaves)."""
    repo = tmp_path / "repo"
    (repo / "scripts").mkdir(parents=True)
    shutil.copy2(ROOT / "scripts" / "land_run.sh", repo / "scripts")
    run = tmp_path / "clone" / "runs" / "track100k" / "pcgrad-mix-s0"
    (run / "curve" / "iter_000049").mkdir(parents=True)
    (run / "config.json").write_text(json.dumps({"agent": "pcgrad", "seed": 0, "track": "100k"}))
    (run / "export.pt").write_bytes(b"weights")
    (run / "curve" / "curve.json").write_text(json.dumps({"format": cli_curve.FORMAT, "points": []}))
    (run / "curve" / "iter_000049" / "result.json").write_text("{}")
    sha = hashlib.sha256(b"weights").hexdigest()
    for split in SPLITS:
        (run / "eval" / split).mkdir(parents=True)
        (run / "eval" / split / "result.json").write_text(json.dumps({"agent": {"checkpoint_sha256": sha}}))
    if tb:
        (run / "tb").mkdir()
        (run / "tb" / "events.out.tfevents.1.vm.1.0").write_bytes(b"log")
    bin_ = tmp_path / "bin"
    bin_.mkdir()
    (bin_ / "hrc-bench").write_text(f'#!/bin/sh\necho "$@" >> {tmp_path}/calls.txt\n')
    (bin_ / "hrc-bench").chmod(0o755)
    return repo, run


def _land(repo: Path, run: Path, tmp_path: Path) -> tuple[subprocess.CompletedProcess, list[str]]:
    env = {**os.environ, "PATH": f"{tmp_path / 'bin'}:{os.environ['PATH']}"}
    p = subprocess.run(["bash", "scripts/land_run.sh", str(run)], cwd=repo, capture_output=True, text=True, env=env)
    calls = (tmp_path / "calls.txt").read_text().splitlines() if (tmp_path / "calls.txt").exists() else []
    return p, calls


def test_landing_copies_the_checkpoint_submits_every_split_and_keeps_the_curve_and_the_training_log(tmp_path):
    repo, run = _tree(tmp_path)
    p, calls = _land(repo, run, tmp_path)
    assert p.returncode == 0, p.stderr
    assert (repo / "agents/checkpoints/100k/pcgrad-s0.pt").read_bytes() == b"weights"
    assert json.loads((repo / "agents/checkpoints/100k/pcgrad-s0.config.json").read_text())["agent"] == "pcgrad"
    assert calls == [f"submit {run}/eval/{split}" for split in SPLITS]
    curves = repo / "docs/curves/track100k-pcgrad-mix-s0"
    assert (curves / "iter_000049.json").is_file()
    assert (curves / "training/tb/events.out.tfevents.1.vm.1.0").read_bytes() == b"log"
    assert json.loads((curves / "training/config.json").read_text())["seed"] == 0
    assert not (curves / "config.json").exists()            # the folder still reads as a gathered curve
    assert cli_curve.gathered(curves)["format"] == cli_curve.FORMAT


def test_a_run_without_a_training_log_lands_and_says_so(tmp_path):
    repo, run = _tree(tmp_path, tb=False)
    p, _ = _land(repo, run, tmp_path)
    assert p.returncode == 0, p.stderr
    assert "the training log is not kept" in p.stderr
    assert not (repo / "docs/curves/track100k-pcgrad-mix-s0/training").exists()


def test_an_evaluation_of_another_checkpoint_stops_before_anything_is_copied(tmp_path):
    repo, run = _tree(tmp_path)
    (run / "eval" / "train" / "result.json").write_text(json.dumps({"agent": {"checkpoint_sha256": "0" * 64}}))
    p, calls = _land(repo, run, tmp_path)
    assert p.returncode == 2 and "eval/train names checkpoint 000000000000" in p.stderr
    assert calls == [] and not (repo / "agents").exists()
