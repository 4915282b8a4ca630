"""One path from an evaluation to the board: validate a run's record and place it in ``leaderboard/results/``.

    hrc-bench submit runs/eval/robot-script-oracle-test-id      # or the result.json itself
    hrc-bench evaluate --agent robot-script --split test-id --submit

The record must be valid (schema and aggregates, ``records.load``), complete, made on an evaluation split
and from a clean checkout (``package.git_dirty`` false: the board's rows name the code that made them).
Its file name comes from :func:`record_name` — the only naming rule — and a file of that name already on
the board is replaced only by a newer record of the same agent, anchors, split, seed and scenarios
(``created``); the same record again is a no-op. Nothing else copies records onto the board.
"""
from __future__ import annotations

import json
from pathlib import Path

from hrc_bench.errors import ResultFileError
from hrc_bench.evaluation import records
from hrc_bench.evaluation.leaderboard import is_training_record, record_protocol
from hrc_bench.evaluation.log import atomic_write_text

BOARD = Path("leaderboard") / "results"


def record_name(rec: dict) -> str:
    """``<agent id>__<anchors>[__<split>][__track<T>][__seed<k>][__<S11-S12…>].json``: the split when it is not
    protocol v1's ``test``, the training track of a learned agent trained on one (a 100k record never replaces
    an untracked one), the training seed of a learned agent, and the scenarios when the record covers only
    some of the registered ones."""
    from hrc_bench import plugins
    from hrc_bench.evaluation.tracks import trained_on
    parts = [rec["agent"]["id"], rec["anchors"]]
    if rec["split"] != "test":
        parts.append(rec["split"])
    track = trained_on(rec["agent"])
    if track:
        parts.append(f"track{track}")
    seed = rec["agent"].get("train_seed")
    if seed is not None:
        parts.append(f"seed{seed}")
    sids = sorted(rec["scenarios"])
    if set(sids) != set(plugins.names("scenarios")):
        parts.append("-".join(s.split("-")[1] for s in sids))
    return "__".join(parts) + ".json"


def _record_path(run: str | Path) -> Path:
    p = Path(run)
    return p / "result.json" if p.is_dir() else p


def submit(run: str | Path, board: str | Path = BOARD, allow_dirty: bool = False) -> tuple[Path, str]:
    """Validate ``run`` (a run folder or its result.json) and write it to ``board``; returns
    ``(destination, what happened)``. Raises ResultFileError naming the reason when it is refused."""
    src = _record_path(run)
    if not src.exists():
        raise ResultFileError(f"{src}: no result.json here (run `hrc-bench evaluate` first)")
    rec = records.load(src)
    if not rec["complete"]:
        n, total = len(rec["episodes"]), rec["manifest"]["count"]
        raise ResultFileError(f"{src}: incomplete run ({n} of {total} episodes); resume it with the same "
                              "`hrc-bench evaluate` command")
    if is_training_record(rec) and record_protocol(rec) == "v1":
        raise ResultFileError(f"{src}: split {rec['split']!r} is protocol v1's training split; the board takes "
                              "evaluation splits, and protocol v2's train split (--protocol v2 --split train) "
                              "for its partner-generalization table")
    profile = (rec.get("config") or {}).get("profile", "eval")
    if profile != "eval":
        raise ResultFileError(f"{src}: made with the {profile!r} fidelity profile; the board takes the 'eval' "
                              "profile only (re-evaluate without --profile)")
    from hrc_bench.humans.base import is_interactive
    interactive = sorted({e.get("partner_model") for e in rec["episodes"] if is_interactive(e.get("partner_model"))})
    if interactive:
        raise ResultFileError(f"{src}: played with an interactive partner ({', '.join(interactive)}, e.g. "
                              "`hrc-bench play`); the board takes the scripted splits only")
    if rec["package"].get("git_dirty") is not False and not allow_dirty:
        raise ResultFileError(f"{src}: made from a dirty or unknown checkout (package.git_dirty = "
                              f"{rec['package'].get('git_dirty')}); commit, re-evaluate, then submit")
    dest = Path(board) / record_name(rec)
    if dest.exists():
        old = json.loads(dest.read_text())
        if old == rec:
            return dest, "unchanged (the same record is on the board)"
        if str(old.get("created", "")) >= str(rec["created"]):
            raise ResultFileError(f"{dest}: the board holds a record as new or newer ({old.get('created')}) "
                                  f"than {src} ({rec['created']})")
        what = f"replaced the record of {old.get('created')}"
    else:
        what = "added"
    dest.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(dest, json.dumps(rec, indent=1, sort_keys=True) + "\n")
    return dest, what
