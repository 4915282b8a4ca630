"""Park track runs in the repository so that they outlive the checkout they ran in, and bring them back (#17).

A track run trains in ``runs/trackTRACK/AGENT-sSEED/`` (scripts/track_runs.sh), which git ignores; a session's
processes and untracked files end with it, and only what was committed on main reaches the next one. Training
a 100k run costs ~1.9 h and its evaluations ~2 h more, longer than what is left of most sessions, so before a
session stops each unfinished run is parked, and committed:

    python scripts/park_runs.py park /work/fresh/runs/track100k      # → agents/checkpoints/parked/track100k/
    python scripts/park_runs.py park /work/fresh/runs/track100k/happo-s1      # that run alone
    git add agents/checkpoints/parked && git commit -m "Park ..."

``park`` copies, for every run folder under SRC, what continuing it needs and nothing the run can rebuild:

* every file of the run (config.json, DONE, the TensorBoard log, export.pt, the curve's and the evaluations'
  run folders with their episode logs), the learning-curve milestones among ``checkpoints/iter_*.pt`` as
  evaluation-only copies (common/trainer.py ``export_policy``: actors, config and step counter, about a fifth
  of a training checkpoint; ``hrc-bench curve`` evaluates them as it does the originals, and nothing resumes
  training from them), and, for a DONE run without ``export.pt`` yet, the export of its ``checkpoint_last.pt``
  as ``export.pt`` (what scripts/track_runs.sh would make from it; the restored run evaluates that file), except
* the periodic ``checkpoints/iter_*.pt`` that are not a learning-curve milestone (``hrc-bench curve`` evaluates
  only the first checkpoint at or past 25/50/75/100 % of the budget: agents/cli_curve.py ``milestones``), and
  the milestones whose curve point is finished (listed in ``curve/curve.json`` with its ``result.json``:
  ``hrc-bench curve`` then scores it from that record; a DONE run with its whole curve parks no checkpoint),
* ``checkpoint_last.pt`` once the run is DONE (it is then a copy of the 100 % milestone), and
* an evaluation's ``.writer`` lock and any ``*.tmp`` file (a write in progress), and
* an unfinished curve point's folder whose lock names the original training checkpoint (``stale_points``):
  its milestone parks as an evaluation-only copy, another file with another SHA-256, against which
  ``hrc-bench curve`` refuses to resume that folder; the point starts again from its first episode.

The parked copy replaces the one parked before. ``restore RUN`` copies ``agents/checkpoints/parked/trackTRACK/
NAME`` to a run folder RUN that does not exist yet; scripts/track_runs.sh calls it for each run it is given, so
the same queue line in a new checkout resumes training from the parked ``checkpoint_last.pt`` (iterations since
the last checkpoint are lost, as with any interruption), skips a DONE run's training, and resumes its curve and
evaluations where their episode logs end. Once a run has landed (its export committed as agents/checkpoints/
TRACK/AGENT-sSEED.pt, its records submitted, its curve under docs/curves/), ``drop`` removes its parked copy.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PARKED = ROOT / "agents" / "checkpoints" / "parked"


def parked_dir(run: Path) -> Path:
    """Where run folder ``runs/trackT/NAME`` is parked: ``agents/checkpoints/parked/trackT/NAME``."""
    return PARKED / run.parent.name / run.name


def keep(run: Path) -> list[Path]:
    """The files of ``run`` (paths relative to it) that ``park`` copies (module docstring)."""
    from hrc_bench_agents.cli_curve import finished_points, milestones

    done = (run / "DONE").exists()
    _, points, _ = milestones(run)
    scored = {Path(p["checkpoint"]).name for p in finished_points(run).values()}
    wanted = {Path(p["checkpoint"]).name for p in points} - scored
    out = []
    for f in sorted(p for p in run.rglob("*") if p.is_file()):
        rel = f.relative_to(run)
        if f.name == ".writer" or f.suffix == ".tmp":
            continue
        if rel.parts[0] == "checkpoints" and f.name not in wanted:
            continue
        if rel == Path("checkpoint_last.pt") and done:
            continue
        out.append(rel)
    return out


def stale_points(run: Path, tmp: Path) -> list[Path]:
    """The unfinished curve points of ``run`` (paths relative to it) whose folder, as copied into ``tmp``, names
    another checkpoint SHA-256 than the parked copy of its milestone: a point begun from an original training
    checkpoint, whose evaluation-only copy is another file, so ``hrc-bench curve`` could not resume it."""
    from hrc_bench.evaluation.runner import file_sha256
    from hrc_bench_agents.cli_curve import milestones, point_dir

    out = []
    for p in milestones(run)[1]:
        if "result" in p:
            continue
        rel = point_dir(run, p["iteration"]).relative_to(run)
        ck = tmp / "checkpoints" / Path(p["checkpoint"]).name
        try:
            held = json.loads((tmp / rel / "run.json").read_text()).get("checkpoint_sha256")
        except (OSError, json.JSONDecodeError):
            held = None
        if (tmp / rel).is_dir() and (held is None or not ck.is_file() or held != file_sha256(ck)):
            out.append(rel)
    return out


def park(src: Path, log=print) -> list[Path]:
    """Park every run folder directly under ``src`` (one holding a config.json), or ``src`` alone when it is
    a run folder itself; returns the parked folders."""
    from hrc_bench_agents.common.trainer import export_policy

    parked = []
    is_run = lambda p: (p / "config.json").is_file()
    runs = [src] if is_run(src) else sorted(p for p in src.iterdir() if is_run(p))
    for run in runs:
        dst = parked_dir(run)
        tmp = dst.with_name(dst.name + ".parking")
        shutil.rmtree(tmp, ignore_errors=True)
        files = keep(run)
        for rel in files:
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            if rel.parts[0] == "checkpoints":
                export_policy(run / rel, tmp / rel)
            else:
                shutil.copy2(run / rel, tmp / rel)
        for rel in stale_points(run, tmp):
            shutil.rmtree(tmp / rel)
            files = [f for f in files if rel not in f.parents]
            log(f"{run}: {rel} started from a checkpoint that parks as an evaluation-only copy (another SHA-256); "
                f"that curve point starts again when the run is restored")
        if (run / "DONE").exists() and not (run / "export.pt").exists() and (run / "checkpoint_last.pt").exists():
            export_policy(run / "checkpoint_last.pt", tmp / "export.pt")
            files.append(Path("export.pt"))
        shutil.rmtree(dst, ignore_errors=True)
        tmp.rename(dst)
        size = sum((dst / rel).stat().st_size for rel in files)
        log(f"{run} → {dst.relative_to(ROOT)}: {len(files)} files, {size / 1e6:.1f} MB"
            f"{' (DONE)' if (run / 'DONE').exists() else ''}")
        parked.append(dst)
    return parked


def restore(run: Path, log=print) -> bool:
    """Copy the parked copy of ``run`` into place when ``run`` does not exist; whether it did."""
    src = parked_dir(run)
    if run.exists() or not src.is_dir():
        return False
    shutil.copytree(src, run)
    log(f"{src.relative_to(ROOT)} → {run} (restored)")
    return True


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("park", help="park every run folder under SRC, or SRC alone when it is a run folder").add_argument(
        "src", type=Path)
    sub.add_parser("restore", help="restore RUN from its parked copy if RUN does not exist").add_argument(
        "run", type=Path)
    sub.add_parser("drop", help="remove RUN's parked copy (once it has landed)").add_argument("run", type=Path)
    a = ap.parse_args(argv)
    if a.cmd == "park":
        if not a.src.is_dir():
            ap.error(f"{a.src} is not a folder")
        park(a.src)
    elif a.cmd == "restore":
        restore(a.run)
    else:
        shutil.rmtree(parked_dir(a.run), ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
