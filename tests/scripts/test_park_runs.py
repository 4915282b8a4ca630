"""scripts/park_runs.py: what a parked run keeps, and that a restored run resumes from what was parked."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
import torch

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import park_runs  # noqa: E402
from hrc_bench_agents.common.trainer import FORMAT, checkpoint_due, load_checkpoint  # noqa: E402
from hrc_bench_agents.common.config import TrainConfig  # noqa: E402


@pytest.fixture
def parked(tmp_path, monkeypatch):
    monkeypatch.setattr(park_runs, "PARKED", tmp_path / "parked")
    monkeypatch.setattr(park_runs, "ROOT", tmp_path)
    return tmp_path / "parked"


def fake_run(run: Path, last_iter: int, total: int = 10_240, batch: int = 512, done: bool = False) -> list[int]:
    """A run folder as hrc-bench train leaves it after ``last_iter`` iterations: the checkpoints that
    ``checkpoint_due`` writes (every 4 iterations here, and the milestones), checkpoint_last.pt, a TB log, an
    evaluation folder with its lock; returns the iterations that have a checkpoint."""
    cfg = TrainConfig(total_steps=total, checkpoint_every=4)
    run.mkdir(parents=True)
    (run / "config.json").write_text(json.dumps({"agent": "happo", "total_steps": total, "seed": 0}))
    its = [i for i in range(1, last_iter + 1) if checkpoint_due(cfg, i, i * batch)]
    if done and its[-1] != last_iter:
        its.append(last_iter)
    for i in its:
        state = {"format": FORMAT, "agent": "happo", "id": "happo-v0", "controls": ["g1", "human"], "config_json": "{}",
                 "actors": {"g1": {"w": torch.ones(3) * i}}, "iteration": i, "global_step": i * batch,
                 "critic": torch.zeros(1000), "optimizer": {"lr": 1e-3}}
        (run / "checkpoints").mkdir(exist_ok=True)
        torch.save(state, run / "checkpoints" / f"iter_{i:06d}.pt")
        torch.save(state, run / "checkpoint_last.pt")
    (run / "tb").mkdir()
    (run / "tb" / "events.out.tfevents.1").write_bytes(b"tb")
    ev = run / "eval" / "test-id"
    ev.mkdir(parents=True)
    (ev / "episodes.jsonl").write_text('{"episode": 0}\n')
    (ev / ".writer").write_text("123")
    (ev / "result.json.tmp").write_text("{")
    if done:
        (run / "DONE").touch()
    return its


def test_park_keeps_milestones_last_checkpoint_logs_and_evaluations_and_nothing_else(tmp_path, parked):
    run = tmp_path / "runs" / "track100k" / "happo-s0"
    its = fake_run(run, last_iter=13)         # 13 × 512 = 6,656 of 10,240 steps: 25 and 50 % reached
    assert its == [4, 5, 8, 10, 12]           # every 4 iterations, and the first at or past 25 % (5) and 50 % (10)
    park_runs.park(run.parent, log=lambda *_: None)
    dst = parked / "track100k" / "happo-s0"
    got = sorted(str(p.relative_to(dst)) for p in dst.rglob("*") if p.is_file())
    assert got == ["checkpoint_last.pt", "checkpoints/iter_000005.pt", "checkpoints/iter_000010.pt",
                   "config.json", "eval/test-id/episodes.jsonl", "tb/events.out.tfevents.1"]
    assert load_checkpoint(dst / "checkpoint_last.pt")["iteration"] == 12
    assert "optimizer" in load_checkpoint(dst / "checkpoint_last.pt")            # it resumes training


def test_milestones_park_as_evaluation_only_copies_that_the_curve_reads_as_the_originals(tmp_path, parked):
    from hrc_bench_agents.cli_curve import milestones

    run = tmp_path / "runs" / "track100k" / "happo-s0"
    fake_run(run, last_iter=13)
    park_runs.park(run.parent, log=lambda *_: None)
    dst = parked / "track100k" / "happo-s0"
    for it in (5, 10):
        full, slim = (load_checkpoint(d / "checkpoints" / f"iter_{it:06d}.pt") for d in (run, dst))
        assert "optimizer" not in slim and "critic" not in slim
        assert torch.equal(slim["actors"]["g1"]["w"], full["actors"]["g1"]["w"])
    _, orig, _ = milestones(run)
    _, back, missing = milestones(dst)
    assert [(p["fraction"], p["iteration"], p["global_step"]) for p in back] == [
        (p["fraction"], p["iteration"], p["global_step"]) for p in orig] == [(0.25, 5, 2560), (0.5, 10, 5120)]
    assert missing == [0.75, 1.0]
    before = (dst / "checkpoints" / "iter_000005.pt").read_bytes()
    park_runs.park(dst, log=lambda *_: None)                  # parking a restored run again: same bytes
    assert (dst / "checkpoints" / "iter_000005.pt").read_bytes() == before


def test_a_done_run_parked_before_its_export_parks_the_export_track_runs_would_make(tmp_path, parked):
    from hrc_bench_agents.common.trainer import export_policy

    run = tmp_path / "runs" / "track100k" / "happo-s2"
    fake_run(run, last_iter=20, done=True)
    park_runs.park(run.parent, log=lambda *_: None)
    dst = parked / "track100k" / "happo-s2"
    assert not (dst / "checkpoint_last.pt").exists() and load_checkpoint(dst / "export.pt")["iteration"] == 20
    export_policy(run / "checkpoint_last.pt", run / "export.pt")      # what the original clone makes later
    assert (run / "export.pt").read_bytes() == (dst / "export.pt").read_bytes()


def test_a_done_run_parks_without_checkpoint_last_and_parking_again_replaces_the_copy(tmp_path, parked):
    run = tmp_path / "runs" / "track100k" / "ppo-s1"
    fake_run(run, last_iter=20, done=True)
    dst = parked / "track100k" / "ppo-s1"
    (dst / "stale").mkdir(parents=True)
    (dst / "stale" / "old.pt").write_bytes(b"x")
    park_runs.park(run.parent, log=lambda *_: None)
    got = sorted(str(p.relative_to(dst)) for p in dst.rglob("*") if p.is_file())
    assert "DONE" in got and "checkpoint_last.pt" not in got and not (dst / "stale").exists()
    assert [p for p in got if p.startswith("checkpoints/")] == [
        f"checkpoints/iter_{i:06d}.pt" for i in (5, 10, 15, 20)]


def test_a_milestone_whose_curve_point_is_finished_is_not_parked(tmp_path, parked, monkeypatch):
    run = tmp_path / "runs" / "track100k" / "ippo-s0"
    fake_run(run, last_iter=20, done=True)
    points = []
    for frac, it in ((0.25, 5), (0.5, 10), (0.75, 15), (1.0, 20)):
        (run / "curve" / f"iter_{it:06d}").mkdir(parents=True)
        if it != 15:                                   # 75 %: its evaluation is still running
            (run / "curve" / f"iter_{it:06d}" / "result.json").write_text("{}")
        points.append({"fraction": frac, "iteration": it, "global_step": it * 512,
                       "checkpoint": f"runs/track100k/ippo-s0/checkpoints/iter_{it:06d}.pt"})
    (run / "curve" / "curve.json").write_text(json.dumps({"points": points}))
    monkeypatch.chdir(tmp_path / "runs")              # parked from another folder than the clone's root
    park_runs.park(run.parent, log=lambda *_: None)
    dst = parked / "track100k" / "ippo-s0"
    assert sorted(p.name for p in (dst / "checkpoints").iterdir()) == ["iter_000015.pt"]
    assert (dst / "curve" / "iter_000020" / "result.json").is_file() and (dst / "curve" / "curve.json").is_file()


def test_an_unfinished_curve_point_begun_from_the_original_checkpoint_starts_again(tmp_path, parked):
    from hrc_bench.evaluation.runner import file_sha256

    run = tmp_path / "runs" / "track100k" / "hatrpo-s0"
    fake_run(run, last_iter=20, done=True)
    point = run / "curve" / "iter_000005"                # 25 %: 12 episodes in, begun from the original file
    point.mkdir(parents=True)
    (point / "run.json").write_text(json.dumps({"checkpoint_sha256": file_sha256(run / "checkpoints" / "iter_000005.pt")}))
    (point / "episodes.jsonl").write_text('{"episode": 0}\n' * 12)
    park_runs.park(run, log=lambda *_: None)
    dst = parked / "track100k" / "hatrpo-s0"
    assert not (dst / "curve" / "iter_000005").exists()                 # it could not resume against the copy
    assert (dst / "checkpoints" / "iter_000005.pt").is_file()           # which the curve evaluates instead

    back = tmp_path / "clone" / "runs" / "track100k" / "hatrpo-s0"      # restored, its point begun again
    park_runs.restore(back, log=lambda *_: None)
    (back / "curve" / "iter_000005").mkdir(parents=True)
    (back / "curve" / "iter_000005" / "run.json").write_text(json.dumps(
        {"checkpoint_sha256": file_sha256(back / "checkpoints" / "iter_000005.pt")}))
    (back / "curve" / "iter_000005" / "episodes.jsonl").write_text('{"episode": 0}\n' * 3)
    park_runs.park(back, log=lambda *_: None)                            # parked again: this point resumes
    assert (dst / "curve" / "iter_000005" / "episodes.jsonl").read_text() == '{"episode": 0}\n' * 3


def test_a_run_folder_given_alone_parks_that_run_and_no_other(tmp_path, parked):
    runs = tmp_path / "runs" / "track100k"
    fake_run(runs / "happo-s0", last_iter=20, done=True)      # landed: must not come back by a park of s1
    fake_run(runs / "happo-s1", last_iter=13)
    assert park_runs.park(runs / "happo-s1", log=lambda *_: None) == [parked / "track100k" / "happo-s1"]
    assert sorted(p.name for p in (parked / "track100k").iterdir()) == ["happo-s1"]
    assert load_checkpoint(parked / "track100k" / "happo-s1" / "checkpoint_last.pt")["iteration"] == 12


def test_restore_brings_a_parked_run_back_only_where_none_is(tmp_path, parked, monkeypatch):
    run = tmp_path / "runs" / "track100k" / "happo-s0"
    fake_run(run, last_iter=13)
    park_runs.park(run.parent, log=lambda *_: None)
    assert park_runs.restore(run, log=lambda *_: None) is False      # the run is there: nothing is touched
    other = tmp_path / "clone" / "runs" / "track100k" / "happo-s0"
    assert park_runs.restore(other, log=lambda *_: None) is True
    assert load_checkpoint(other / "checkpoint_last.pt")["iteration"] == 12
    assert (other / "eval" / "test-id" / "episodes.jsonl").read_text() == '{"episode": 0}\n'
    assert park_runs.restore(tmp_path / "runs" / "track100k" / "never-parked", log=lambda *_: None) is False


def test_the_cli_refuses_a_missing_source(tmp_path):
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "park_runs.py"), "park", str(tmp_path / "nope")],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "is not a folder" in p.stderr
