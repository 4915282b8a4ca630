"""Add ``package.engine_digest`` to result records made before records carried it.

    python scripts/backfill_engine_digest.py leaderboard/results/*.json

A record made from a clean checkout (``package.git_dirty: false``) names the commit whose code ran, so its
engine digest is computed from that commit's engine files (``git show COMMIT:PATH``, the same hash the
evaluation writes) and marked ``engine_digest_from: "git_commit"``. Records that already carry a digest
are left alone; a dirty or unknown checkout is reported and skipped, since its code cannot be recovered.
Nothing else in a record changes. Run it inside the git checkout that made the records.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from hrc_bench.evaluation.records import engine_digest_at
from hrc_bench.evaluation.log import atomic_write_json


def backfill(path: Path) -> str:
    rec = json.loads(path.read_text())
    pkg = rec.get("package") or {}
    if pkg.get("engine_digest"):
        return "has a digest"
    if pkg.get("git_dirty") is not False or pkg.get("git_commit", "unknown") == "unknown":
        return "skipped: made from a dirty or unknown checkout"
    pkg["engine_digest"] = engine_digest_at(pkg["git_commit"])
    pkg["engine_digest_from"] = "git_commit"
    atomic_write_json(path, rec)
    return f"engine {pkg['engine_digest'][:12]} from {pkg['git_commit'][:8]}"


def main(argv: list[str], fn=None, doc: str | None = None) -> int:
    """Run ``fn`` (default :func:`backfill`) on each record path of ``argv``, printing what it did."""
    if not argv:
        raise SystemExit(doc or __doc__)
    for p in argv:
        print(f"{p}: {(fn or backfill)(Path(p))}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
