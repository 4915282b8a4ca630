"""When episodes fail: per evaluation record, each failure cause counted by the policy step it ended on.

    python scripts/failure_timing.py leaderboard/results/*test-id__track100k__seed*.json \\
        leaderboard/results/robot-script-v0__oracle__test-id.json [--cause drop] [--bins 5,15]

One line per record: its SR, then for the cause (default drop) how many episodes ended with it before each bin
edge (policy steps; a step is 0.5 s in the eval profile) and after the last. The records are the board's result
files (or a run's result.json), read as they are; nothing is evaluated.
"""
import argparse
import json
import sys
from pathlib import Path


def timing(episodes: list, cause: str, bins: list) -> dict:
    """``{"episodes": n, "sr": %, "counts": [failures with ``cause`` ending before bins[0], in [bins[0], bins[1]),
    …, at or after bins[-1]]}`` over the episode dicts of a record (``success``, ``failure``, ``steps``)."""
    counts = [0] * (len(bins) + 1)
    for e in episodes:
        if not e["success"] and e["failure"] == cause:
            counts[sum(e["steps"] >= b for b in bins)] += 1
    return {"episodes": len(episodes), "sr": 100.0 * sum(bool(e["success"]) for e in episodes) / max(len(episodes), 1),
            "counts": counts}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("records", nargs="+", type=Path, help="evaluation result files (JSON with an `episodes` list)")
    ap.add_argument("--cause", default="drop", help="the failure cause to time (a record's `failure` value)")
    ap.add_argument("--bins", default="5,15", help="bin edges in policy steps, comma-separated, increasing")
    a = ap.parse_args(argv)
    bins = [int(b) for b in a.bins.split(",")]
    if bins != sorted(bins):
        ap.error(f"--bins must increase: {a.bins}")
    edges = [f"<{bins[0]}"] + [f"{lo}-{hi - 1}" for lo, hi in zip(bins, bins[1:])] + [f"{bins[-1]}+"]
    print(f"{'record':60s} {'episodes':>8s} {'SR %':>6s}  {a.cause} by step: " + "  ".join(f"{e:>6s}" for e in edges))
    for f in a.records:
        t = timing(json.loads(f.read_text())["episodes"], a.cause, bins)
        print(f"{f.name[:60]:60s} {t['episodes']:8d} {t['sr']:6.1f}  {'':>{len(a.cause) + 10}s}"
              + "  ".join(f"{c:6d}" for c in t["counts"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
