"""Add ``package.behaviour_digest`` to result records made before records carried it.

    python scripts/backfill_behaviour_digest.py leaderboard/results/*.json

A record gets the behaviour digest of the installed engine only when it provably ran the same engine:
its ``package.engine_digest`` (the engine's source files) equals the installed one, it was made from a
clean checkout whose scenario package (``envs/``) is the same tree as this checkout's, and its ``versions``
of the simulation stack equal the installed ones. Such a record is marked
``behaviour_digest_from: "engine_digest"`` with ``protocol`` set to the current protocol version. Any
other record is reported and left alone (re-evaluate it instead). Nothing else in a record changes. Run it
inside the git checkout that made the records, with that engine installed.
"""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from hrc_bench.evaluation.behaviour import PROTOCOL_VERSION, installed_behaviour_digest
from hrc_bench.evaluation.log import atomic_write_json
from hrc_bench.evaluation.records import SIMULATION_STACK, installed_engine_digest
from hrc_bench.versions import installed


def _tree(rev: str, path: str = "envs") -> str | None:
    """The git tree id of ``path`` at ``rev``; for ``"HEAD"`` only when the working copy of it is clean."""
    if rev == "HEAD" and subprocess.run(["git", "diff", "--quiet", "HEAD", "--", path]).returncode != 0:
        return None
    out = subprocess.run(["git", "rev-parse", f"{rev}:{path}"], capture_output=True, text=True)
    return out.stdout.strip() if out.returncode == 0 else None


def backfill(path: Path) -> str:
    rec = json.loads(path.read_text())
    pkg = rec.get("package") or {}
    if pkg.get("behaviour_digest"):
        return "has a behaviour digest"
    if pkg.get("engine_digest") != installed_engine_digest():
        return f"skipped: engine {str(pkg.get('engine_digest'))[:12]} is not the installed one"
    if pkg.get("git_dirty") is not False or _tree(pkg.get("git_commit", "")) != _tree("HEAD"):
        return "skipped: made from a dirty checkout or another scenario package (envs/)"
    have, ran = installed(SIMULATION_STACK), rec.get("versions") or {}
    moved = [d for d in SIMULATION_STACK if ran.get(d) != have[d]]
    if moved:
        return f"skipped: made with other versions of {', '.join(moved)}"
    pkg.update(behaviour_digest=installed_behaviour_digest(), behaviour_digest_from="engine_digest",
               protocol=PROTOCOL_VERSION)
    atomic_write_json(path, rec)
    return f"behaviour {pkg['behaviour_digest'][:12]} (engine {pkg['engine_digest'][:12]})"


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).parent))
    from backfill_engine_digest import main
    raise SystemExit(main(sys.argv[1:], backfill, __doc__))
