"""Crash-safe result files: an append-only per-episode JSONL log and atomic whole-file writes.

The log holds one JSON object per line, one line per finished episode, flushed and ``fsync``-ed before the
next episode is handed out; a run killed at any moment loses at most the episodes in flight. A line cut
short by the kill is dropped when the log is reopened. On resume the evaluation reads the log and skips
every index already in it (the last line for an index wins, which is how ``--retry-errors`` replaces an
error). Whole files (``run.json``, ``result.json``) are written to a temporary file in the same folder and
moved into place with ``os.replace``, so a reader never sees half a file.
"""
from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically (temp file in the same folder, fsync, ``os.replace``)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (temp file in the same folder, fsync, ``os.replace``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the file the mode a plain open() would
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_json(path: str | os.PathLike, obj) -> None:
    atomic_write_text(path, json.dumps(obj, indent=1, sort_keys=True, allow_nan=False) + "\n")


class EpisodeLog:
    """Append-only JSONL log of per-episode entries, each a dict with an ``"index"`` key."""

    def __init__(self, path: str | os.PathLike):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._repair()

    def _repair(self) -> None:
        """Cut a trailing partial line left by a kill mid-write, so the next append starts a fresh line."""
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            with open(self.path, "r+b") as f:
                f.truncate(data.rfind(b"\n") + 1)
                f.flush()
                os.fsync(f.fileno())

    def read(self) -> dict[int, dict]:
        """``{index: entry}``, the last entry of each index; unparsable lines are skipped."""
        return {i: entries[-1] for i, entries in self.history().items()}

    def history(self) -> dict[int, list[dict]]:
        """``{index: [entry, …]}``, every parsable entry of each index in the order logged."""
        out: dict[int, list[dict]] = {}
        if not self.path.exists():
            return out
        with open(self.path, encoding="utf-8") as f:
            for line in f:
                try:
                    entry = json.loads(line)
                    out.setdefault(int(entry["index"]), []).append(entry)
                except (ValueError, KeyError, TypeError):
                    continue
        return out

    def append(self, entry: dict) -> None:
        line = json.dumps(entry, sort_keys=True, allow_nan=False) + "\n"
        with open(self.path, "a", encoding="utf-8") as f:
            f.write(line)
            f.flush()
            os.fsync(f.fileno())
