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


def main(argv=None) -> int:
    from hrc_bench.evaluation import replay as rp

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("replays", nargs="+", help="replay files (<run>/replays/<episode>.json.gz)")
    ap.add_argument("--all", action="store_true", help="print every step, not only the last five")
    ap.add_argument("--summary", action="store_true", help="one line per episode (outcome, first contact, peak)")
    ap.add_argument("--threshold", type=float, default=1.0, help="a contact is a wall force above this [N]")
    a = ap.parse_args(argv)
    worst = 0
    for path in a.replays:
        log: list = []
        report = rp.replay(path, env_factory=traced_factory(log))
        out = rp.read(path)["outcome"]
        worst = max(worst, 0 if report.ok else 1)
        if a.summary:
            s = summary(log, a.threshold)
            where = "  ".join(f"{b} ({x:+.2f}, {y:+.2f})" for b, (x, y) in s["poses"].items())
            print(f"{Path(path).name}  {'success' if out['success'] else out['failure']:>9} {out['steps']:3d} steps  "
                  f"first contact {s['first'] or '-':>3}  peak {s['peak']:6.1f} N ({s['peak_body']})  {where}"
                  f"{'' if report.ok else '  REPLAY DIFFERS'}")
            continue
        first = summary(log, a.threshold)["first"]
        print(f"== {path}: {'success' if out['success'] else out['failure']} after {out['steps']} steps; "
              f"first wall contact > {a.threshold:g} N at step {first}; {report.verdict().splitlines()[0]}")
        for k, (w, poses) in enumerate(log):
            if a.all or k >= len(log) - 5:
                forces = "  ".join(f"{b} {f:7.1f} N" for b, f in w.items())
                where = "  ".join(f"{b} ({x:+.2f}, {y:+.2f})" for b, (x, y) in poses.items())
                print(f"  step {k + 1:3d}  {forces}   {where}")
    return worst


if __name__ == "__main__":
    sys.exit(main())
