"""Which body met a wall, and where: re-simulate replays and print the wall-contact force per body per step.

    hrc-bench evaluate --agent crossplay --checkpoint G.pt,H.pt --protocol v2 --split test-id \\
        --scenarios S33 --episodes 7 --replays --out runs/trace/ippo__ippo
    python scripts/trace_walls.py runs/trace/ippo__ippo/replays/*.json.gz [--all]

A `collision` failure (hrc_bench/task/transport.py) is the mean wall-contact normal force of the object, the
G1 or the human above `EnvConfig.collision_force_n` (hrc_bench/env/config.py) over one policy step; the record says only that one
happened. This replays each file through `hrc_bench.evaluation.replay.replay` (so it also checks the episode
reproduces bit for bit) with an env that logs, after every step, the wall force of each body [N] and the
base positions (x, y) [m, world frame] of the object, the G1 and the human. It prints, per episode, the
outcome and the first step with any wall contact and, for the last steps (all with --all), one line each.

    python scripts/trace_walls.py --summary runs/A/replays/*.json.gz

prints one line per episode instead (what two agents' runs on the same manifest block are compared by, episode
against episode): the outcome, the first step with a wall contact, the largest wall force over the episode and
the body that had it, and the base positions at that first contact.

    python scripts/trace_walls.py runs/A/replays/*.json.gz --versus runs/B/replays [--steps 10,12,14,15,16]

pairs each of A's episodes with B's episode of the same file name (the same manifest entry: same scenario,
partner and seed) and prints, per pair of outcomes (A's, B's), how far apart the two runs' bodies are at those
policy steps: the mean offset A − B in x and y [cm] of each body's base over the pairs that lasted that long,
and the range of the y offsets. It is how one agent's path is told from another's on the same episodes.
"""
import argparse
import sys
from pathlib import Path


def traced_factory(log: list):
    """The replay's env seam: the real env, whose every step appends ``(wall_force, poses)`` to ``log``."""
    from hrc_bench.evaluation.episode import default_env_factory

    def factory(spec, **kw):
        env = default_env_factory(spec, **kw)
        step = env.step

        def logged_step(*args, **kwargs):
            out = step(*args, **kwargs)
            log.append((dict(env.core.readings.wall_force), {b: tuple(p[:2]) for b, p in env.poses().items()}))
            return out

        env.step = logged_step
        return env

    return factory


def summary(log: list, threshold: float) -> dict:
    """One episode's wall contacts: ``first`` (1-based step of the first wall force above ``threshold`` [N], or
    None), ``peak`` [N] and ``peak_body`` (the largest force over the episode and whose it was), and ``poses``
    (base (x, y) [m] per body at the first contact, or at the last step when there was none)."""
    first = next((k + 1 for k, (w, _) in enumerate(log) if max(w.values()) > threshold), None)
    peak_body, peak = max(((b, f) for w, _ in log for b, f in w.items()), key=lambda bf: bf[1], default=(None, 0.0))
    return {"first": first, "peak": peak, "peak_body": peak_body,
            "poses": log[(first or len(log)) - 1][1] if log else {}}


def offsets(pairs: list, steps: list) -> dict:
    """Path offsets between paired runs. ``pairs``: ``(outcome_a, outcome_b, log_a, log_b)`` per episode pair,
    logs as ``traced_factory`` writes them. Returns ``{(outcome_a, outcome_b): {"n": pairs, step: {body: (n,
    mean dx, mean dy, min dy, max dy)}}}`` [m], A − B, over the pairs whose two episodes both reached ``step``."""
    out: dict = {}
    for oa, ob, la, lb in pairs:
        cls = out.setdefault((oa, ob), {"n": 0})
        cls["n"] += 1
        for k in steps:
            if len(la) < k or len(lb) < k:
                continue
            for body, (xa, ya) in la[k - 1][1].items():
                xb, yb = lb[k - 1][1][body]
                cls.setdefault(k, {}).setdefault(body, []).append((xa - xb, ya - yb))
    for cls in out.values():
        for k in steps:
            for body, d in cls.get(k, {}).items():
                dy = [v for _, v in d]
                cls[k][body] = (len(d), sum(u for u, _ in d) / len(d), sum(dy) / len(d), min(dy), max(dy))
    return out


def _traced(path) -> tuple:
    """Replay one file through the traced env: ``(report, outcome name, steps, log)``; the outcome name is
    "success" or the failure cause."""
    from hrc_bench.evaluation import replay as rp
    log: list = []
    report = rp.replay(path, env_factory=traced_factory(log))
    out = rp.read(path)["outcome"]
    return report, "success" if out["success"] else out["failure"], out["steps"], log


def _versus(paths: list, other: Path, steps: list) -> int:
    pairs, worst = [], 0
    for path in paths:
        twin = other / Path(path).name
        if not twin.exists():
            print(f"{Path(path).name}: no episode of that name in {other}, skipped", file=sys.stderr)
            continue
        (ra, oa, _, la), (rb, ob, _, lb) = _traced(path), _traced(twin)
        worst = max(worst, 0 if ra.ok and rb.ok else 1)
        pairs.append((oa, ob, la, lb))
    for (oa, ob), cls in sorted(offsets(pairs, steps).items(), key=lambda kv: -kv[1]["n"]):
        print(f"== A {oa}, B {ob}: {cls['n']} pairs")
        for k in steps:
            if k in cls:
                print(f"  step {k:3d}  " + "  ".join(
                    f"{b} dx {mx * 100:+5.1f} dy {my * 100:+5.1f} [{lo * 100:+5.1f}, {hi * 100:+5.1f}] cm (n {n})"
                    for b, (n, mx, my, lo, hi) in cls[k].items()))
    return worst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("replays", nargs="+", help="replay files (<run>/replays/<episode>.json.gz)")
    ap.add_argument("--all", action="store_true", help="print every step, not only the last five")
    ap.add_argument("--summary", action="store_true", help="one line per episode (outcome, first contact, peak)")
    ap.add_argument("--versus", type=Path, help="a folder of replays of the same episodes to pair with")
    ap.add_argument("--steps", default="10,12,14,15,16", help="policy steps --versus compares at (comma-separated)")
    ap.add_argument("--threshold", type=float, default=1.0, help="a contact is a wall force above this [N]")
    a = ap.parse_args(argv)
    if a.versus:
        return _versus(a.replays, a.versus, [int(k) for k in a.steps.split(",")])
    worst = 0
    for path in a.replays:
        report, outcome, n_steps, log = _traced(path)
        worst = max(worst, 0 if report.ok else 1)
        if a.summary:
            s = summary(log, a.threshold)
            where = "  ".join(f"{b} ({x:+.2f}, {y:+.2f})" for b, (x, y) in s["poses"].items())
            print(f"{Path(path).name}  {outcome:>9} {n_steps:3d} steps  "
                  f"first contact {s['first'] or '-':>3}  peak {s['peak']:6.1f} N ({s['peak_body']})  {where}"
                  f"{'' if report.ok else '  REPLAY DIFFERS'}")
            continue
        first = summary(log, a.threshold)["first"]
        print(f"== {path}: {outcome} after {n_steps} steps; "
              f"first wall contact > {a.threshold:g} N at step {first}; {report.verdict().splitlines()[0]}")
        for k, (w, poses) in enumerate(log):
            if a.all or k >= len(log) - 5:
                forces = "  ".join(f"{b} {f:7.1f} N" for b, f in w.items())
                where = "  ".join(f"{b} ({x:+.2f}, {y:+.2f})" for b, (x, y) in poses.items())
                print(f"  step {k + 1:3d}  {forces}   {where}")
    return worst


if __name__ == "__main__":
    sys.exit(main())
