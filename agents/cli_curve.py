"""``hrc-bench curve RUN [RUN …]``: a training run's learning curve in evaluation SR (docs/TRAINING.md, "Tracks").

A run keeps a checkpoint at the first iteration at or past 25, 50 and 75 % of its budget and at its end
(common/trainer.py ``MILESTONES``). Each of those milestone checkpoints is evaluated with the evaluation
runner (``hrc-bench evaluate``) in the board's ``eval`` profile on a fixed subset of the protocol-v2
``test-id`` manifest: the first ``--episodes`` episodes of every scenario (default 7, one block: one episode per
partner model, 63 episodes; the same episodes for every run and checkpoint). Each evaluation is its own
resumable run folder, ``RUN/curve/iter_NNNNNN/``; ``RUN/curve/curve.json`` gathers them:

    {"format": "hrc-bench-curve/1", "run": RUN, "agent", "track", "seed", "total_steps", "split", "episodes",
     "baseline": {"record": path, "agent": id} | null,
     "points": [{"fraction", "iteration", "global_step", "checkpoint", "result", "n", "successes", "sr",
                 "wilson": [lo, hi], "partner_bootstrap": [lo, hi],
                 "vs_baseline": {"baseline_sr", "b", "c", "p"} | null}]}

SR intervals are 95 %: Wilson's (episodes as independent) and the partner-resampling bootstrap (partners,
then their episodes; evaluation/stats.py). ``vs_baseline`` pairs the point's episodes with the same episodes
of a committed record (default: robot-script's test-id record), exact McNemar, uncorrected (one test per
point; a claim over several points needs Holm's correction). Milestones a run has not reached yet are
reported and skipped; ``--plot FILE`` draws every run's points (SR with its partner-resampling interval
against env steps), one colour per agent, with the baseline's SR on the same episodes. ``--trend`` prints, per
agent, the slope of SR per doubling of env steps over all its runs' points (:func:`trend`).

A RUN may also be a gathered curve alone, a ``curve.json`` or a folder holding one without a ``config.json``
(the committed docs/curves/*/): it is read as it stands, not evaluated, so figures are redrawn from a clean
clone (``hrc-bench curve docs/curves/track100k-happo-mix-s* --plot FILE.png``).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

FORMAT = "hrc-bench-curve/1"
FRACTIONS = (0.25, 0.5, 0.75, 1.0)
DEFAULT_BASELINE = "leaderboard/results/robot-script-v0__oracle__test-id.json"


def milestones(run: str | Path) -> tuple[dict, list[dict], list[float]]:
    """``(config, points, missing)`` of a training run folder: its ``config.json``; for each fraction of
    :data:`FRACTIONS` whose checkpoint exists, ``{"fraction", "iteration", "global_step", "checkpoint"}`` (the
    first checkpoint at or past it); the fractions not reached yet."""
    from hrc_bench.errors import HRCError
    from hrc_bench_agents.common.trainer import load_checkpoint

    run = Path(run)
    try:
        cfg = json.loads((run / "config.json").read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise HRCError(f"{run} is not a training run folder (no readable config.json: {exc})") from exc
    done = finished_points(run)
    steps = []
    for path in sorted((run / "checkpoints").glob("iter_*.pt")):
        ck = load_checkpoint(path, cfg.get("agent"))
        steps.append((int(ck["global_step"]), int(ck["iteration"]), str(path)))
    points, missing = [], []
    for f in FRACTIONS:
        if f in done:
            points.append(done[f])
            continue
        due = [s for s in steps if s[0] >= f * cfg["total_steps"]]
        if not due:
            missing.append(f)
            continue
        step, it, path = min(due)
        points.append({"fraction": f, "iteration": it, "global_step": step, "checkpoint": path})
    return cfg, points, missing


def finished_points(run: str | Path) -> dict[float, dict]:
    """The points of ``RUN/curve/curve.json`` whose evaluation is finished (its ``result.json`` exists), by
    fraction, as :func:`milestones` gives them (plus ``result``). Such a point no longer needs its checkpoint:
    :func:`curve` scores it from its record, so a parked run (scripts/park_runs.py) leaves that checkpoint out."""
    path = Path(run) / "curve" / "curve.json"
    if not path.is_file():
        return {}
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError:
        return {}                                   # rebuilt from the checkpoints and the evaluations' logs
    out = {}
    for p in doc.get("points", []):
        result = point_dir(run, p["iteration"]) / "result.json"     # where curve() wrote it, from any cwd
        if result.is_file():
            out[p["fraction"]] = {"fraction": p["fraction"], "iteration": p["iteration"],
                                  "global_step": p["global_step"], "result": str(result),
                                  "checkpoint": str(Path(run) / "checkpoints" / Path(p["checkpoint"]).name)}
    return out


def gathered(path: str | Path) -> dict | None:
    """The curve document at ``path`` when it is a gathered curve alone (a ``curve.json``, or a folder with one
    and no ``config.json``), else None; HRCError when that file is not a curve of :data:`FORMAT`."""
    from hrc_bench.errors import HRCError

    path = Path(path)
    if path.is_dir() and not (path / "config.json").exists() and (path / "curve.json").is_file():
        path = path / "curve.json"
    if not path.is_file():
        return None
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise HRCError(f"{path}: not a readable curve document ({exc})") from exc
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise HRCError(f"{path}: not a {FORMAT} document (format {doc.get('format') if isinstance(doc, dict) else None!r})")
    return doc


def point_dir(run: str | Path, iteration: int) -> Path:
    """The evaluation run folder of the curve point at ``iteration``: ``RUN/curve/iter_NNNNNN``."""
    return Path(run) / "curve" / f"iter_{iteration:06d}"


def score(record: dict, baseline: dict | None) -> dict:
    """A point's figures from its evaluation record (module docstring)."""
    from hrc_bench.evaluation import stats

    eps = record["episodes"]
    y = [stats.succeeded(e) for e in eps]
    n, k = len(y), int(sum(y))
    out = {"n": n, "successes": k, "sr": k / n, "wilson": list(stats.wilson_interval(k, n)),
           "partner_bootstrap": list(stats.partner_bootstrap_ci(y, [e["partner_id"] for e in eps])[1:]),
           "vs_baseline": None}
    if baseline is not None:
        pairs = stats.pair_within(eps, baseline["episodes"])
        mc = stats.mcnemar_exact([stats.succeeded(a) for a, _ in pairs], [stats.succeeded(b) for _, b in pairs])
        out["vs_baseline"] = {"baseline_sr": sum(stats.succeeded(b) for _, b in pairs) / len(pairs),
                              "b": mc.b, "c": mc.c, "p": mc.p}
    return out


def curve(run: str | Path, episodes: int = 7, workers: int = 2, baseline: str | None = DEFAULT_BASELINE,
          progress: bool = True, log=print) -> dict:
    """Evaluate the run's milestone checkpoints not evaluated yet and write ``RUN/curve/curve.json``."""
    from hrc_bench.evaluation.records import load
    from hrc_bench.evaluation.runner import EvalConfig, evaluate

    run = Path(run)
    cfg, points, missing = milestones(run)
    base = load(baseline) if baseline and Path(baseline).exists() else None
    for pt in points:
        out = point_dir(run, pt["iteration"])
        log(f"{run.name}: {100 * pt['fraction']:.0f} % ({pt['global_step']} steps) → {out}")
        if not Path(pt["checkpoint"]).is_file():        # a finished point whose checkpoint was not kept
            rec = load(pt["result"])
            if rec["config"]["episodes"] != episodes or not rec.get("complete", True):
                from hrc_bench.errors import HRCError
                raise HRCError(f"{out} holds {rec['config']['episodes']} episodes per scenario and its checkpoint "
                               f"{pt['checkpoint']} is gone: rerun with --episodes {rec['config']['episodes']}")
            pt.update(**score(rec, base))
            continue
        res = evaluate(EvalConfig(agent=cfg["agent"], checkpoint=pt["checkpoint"], split="test-id", protocol="v2",
                                  episodes=episodes, workers=workers, out=str(out), train_seed=cfg.get("seed"),
                                  profile="eval"), progress=progress)
        if res.errors:
            from hrc_bench.errors import HRCError
            raise HRCError(f"{out}: {res.errors} episodes errored; rerun with the same command to resume "
                           "(hrc-bench evaluate --retry-errors in that folder retries them)")
        pt.update(result=str(res.path), **score(res.record, base))
    if missing:
        log(f"{run.name}: not reached yet: " + ", ".join(f"{100 * f:.0f} %" for f in missing))
    doc = {"format": FORMAT, "run": str(run), "agent": cfg["agent"], "track": cfg.get("track"),
           "seed": cfg.get("seed"), "total_steps": cfg["total_steps"], "split": "test-id", "episodes": episodes,
           "baseline": ({"record": str(baseline), "agent": base["agent"]["id"]} if base else None),
           "points": points}
    (run / "curve").mkdir(parents=True, exist_ok=True)
    (run / "curve" / "curve.json").write_text(json.dumps(doc, indent=2))
    return doc


def point_episodes(source: str | Path, pt: dict) -> list[dict]:
    """The episodes of one curve point: from a gathered curve's folder (``iter_NNNNNN.json`` beside its
    curve.json, docs/curves/*/) or from a run's ``RUN/curve/iter_NNNNNN/result.json`` (``source`` the run
    folder, or its ``curve/curve.json``)."""
    from hrc_bench.errors import HRCError
    from hrc_bench.evaluation.records import load

    src = Path(source)
    folder = src.parent if src.is_file() else src
    name = f"iter_{pt['iteration']:06d}"
    for path in (folder / f"{name}.json", folder / name / "result.json",
                 point_dir(src, pt["iteration"]) / "result.json"):
        if path.is_file():
            return load(path)["episodes"]
    raise HRCError(f"{source}: no record of the point at iteration {pt['iteration']} (looked for {path.name} and "
                   f"curve/iter_{pt['iteration']:06d}/result.json)")


def trend(runs: list[list[tuple[int, list[dict]]]], n_resamples: int | None = None, seed: int = 0) -> dict:
    """How SR moves with training: the common slope of SR against log2(env steps) over the points of several
    runs, one intercept per run (least squares on the points' SRs), per doubling of env steps.

    runs: per run, its points as ``(global_step, episodes)``; the slope uses the episodes every point of every
    run shares (the curve's fixed block), so all points are paired. Its 95 % interval resamples those episodes
    two-stage (partners, then their episodes; evaluation/stats.py) with one draw applied to every point, so
    it carries the episodes' noise, not the variance between training seeds (the runs' intercepts absorb their
    levels). Returns ``{"slope", "ci": (lo, hi), "runs", "points", "episodes", "steps": (min, max)}``, SR as
    fractions per doubling. HRCError when fewer than two distinct step counts or no shared episode.
    """
    import numpy as np

    from hrc_bench.errors import HRCError
    from hrc_bench.evaluation import stats

    runs = [r for r in runs if r]
    shared = set.intersection(*({stats.episode_key(e) for e in eps} for r in runs for _, eps in r)) if runs else set()
    steps = sorted({s for r in runs for s, _ in r})
    if len(steps) < 2 or not shared:
        raise HRCError(f"a trend needs points at two or more step counts on shared episodes (got {len(steps)} step "
                       f"count(s), {len(shared)} shared episodes)")
    keys = sorted(shared)
    x, y = [], []                                  # per point: centred log2 steps within its run; outcomes (K,)
    for r in runs:
        xs = np.log2([s for s, _ in r])
        xs = xs - xs.mean()
        for xi, (_, eps) in zip(xs, r):
            by = {stats.episode_key(e): stats.succeeded(e) for e in eps}
            x.append(xi)
            y.append([by[k] for k in keys])
    x, y = np.array(x), np.array(y, dtype=float)  # (P,), (P, K)
    if not np.any(x):
        raise HRCError("a trend needs some run with points at two or more step counts")
    sxx = float(x @ x)
    slope = float(x @ y.mean(axis=1)) / sxx      # the run means drop out: x is centred within each run
    n_resamples = n_resamples or stats.N_RESAMPLES
    partners = np.array([k[stats.EPISODE_KEY.index("partner_id")] for k in keys])
    rng = np.random.default_rng(seed)
    groups = [np.flatnonzero(partners == p) for p in np.unique(partners)]
    dist = np.empty(n_resamples)
    for i in range(n_resamples):
        picked = [groups[j] for j in rng.integers(len(groups), size=len(groups))]
        idx = np.concatenate([g[rng.integers(g.size, size=g.size)] for g in picked])
        dist[i] = float(x @ y[:, idx].mean(axis=1)) / sxx
    lo, hi = np.percentile(dist, [100 * (1 - stats.CONFIDENCE) / 2, 100 * (1 + stats.CONFIDENCE) / 2])
    return {"slope": slope, "ci": (float(lo), float(hi)), "runs": len(runs), "points": len(x),
            "episodes": len(keys), "steps": (steps[0], steps[-1])}


def trend_line(agent: str, t: dict) -> str:
    return (f"{agent} trend over {t['runs']} run(s), {t['points']} points on {t['episodes']} shared episodes "
            f"({t['steps'][0]}–{t['steps'][1]} env steps): SR {100 * t['slope']:+.1f} pp per doubling of env steps "
            f"[{100 * t['ci'][0]:+.1f}, {100 * t['ci'][1]:+.1f}] (least squares, one intercept per run; "
            "partner-resampling 95 % over the episodes, not the training seeds); a straight line in log steps over "
            "this range, descriptive, not a forecast")


def plot(curves: list[dict], path: str | Path) -> None:
    """SR against env steps for every curve (partner-resampling 95 % bars), one colour and legend entry per
    run, named by its folder (two recipes of one agent and seed stay apart); the baseline's SR on the same
    episodes as a dashed line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for k, c in enumerate(curves):
        col = f"C{k}"
        xs = [p["global_step"] for p in c["points"]]
        ys = [100 * p["sr"] for p in c["points"]]
        err = [[100 * (p["sr"] - p["partner_bootstrap"][0]) for p in c["points"]],
               [100 * (p["partner_bootstrap"][1] - p["sr"]) for p in c["points"]]]
        ax.errorbar(xs, ys, yerr=err, color=col, marker="o", capsize=3, alpha=0.85,
                    label=f"{Path(c['run']).name} ({c['agent']} seed {c['seed']})")
    base = [p["vs_baseline"]["baseline_sr"] for c in curves for p in c["points"] if p.get("vs_baseline")]
    if base:
        ax.axhline(100 * base[0], color="k", ls="--", lw=1, label=f"{curves[0]['baseline']['agent']}, same episodes")
    n = {p["n"] for c in curves for p in c["points"]}
    ax.set_xlabel("G1-policy env steps")
    ax.set_ylabel(f"SR on test-id, first {curves[0]['episodes']} episodes per scenario [%]")
    ax.set_title(f"Learning curves in evaluation SR ({'/'.join(map(str, sorted(n)))} episodes per point, "
                 "partner-resampling 95 %)", fontsize=9)
    ax.set_ylim(0, 100)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("runs", nargs="+", help="training run folders (hrc-bench train --out), or gathered curves "
                                           "(a curve.json, or a folder holding one: read, not evaluated)")
    p.add_argument("--episodes", type=int, default=7,
                   help="episodes per scenario of test-id (default 7: one block, 63 episodes)")
    p.add_argument("--workers", type=int, default=2, help="evaluation worker processes (default 2)")
    p.add_argument("--baseline", default=DEFAULT_BASELINE,
                   help=f"record paired with every point (default {DEFAULT_BASELINE}; 'none': no test)")
    p.add_argument("--plot", default=None, metavar="FILE.png", help="draw every run's curve into FILE.png")
    p.add_argument("--trend", action="store_true",
                   help="per agent, the slope of SR per doubling of env steps over all its runs' points, with a "
                        "partner-resampling 95 %% interval")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def run(a: argparse.Namespace) -> int:
    baseline = None if a.baseline == "none" else a.baseline
    curves = [gathered(r) or curve(r, a.episodes, a.workers, baseline, progress=not a.no_progress,
                                   log=lambda m: print(m, file=sys.stderr)) for r in a.runs]
    for c in curves:
        for p in c["points"]:
            vs = p["vs_baseline"]
            print(f"{c['agent']} seed {c['seed']} {100 * p['fraction']:.0f} % ({p['global_step']} steps): "
                  f"SR {100 * p['sr']:.1f} % [{100 * p['partner_bootstrap'][0]:.1f}, "
                  f"{100 * p['partner_bootstrap'][1]:.1f}] of {p['n']}"
                  + (f"; vs baseline {100 * vs['baseline_sr']:.1f} %: b={vs['b']} c={vs['c']} p={vs['p']:.3g}"
                     if vs else ""))
    if a.trend:
        for agent in sorted({c["agent"] for c in curves}):
            mine = [(src, c) for src, c in zip(a.runs, curves) if c["agent"] == agent]
            print(trend_line(agent, trend([[(p["global_step"], point_episodes(src, p)) for p in c["points"]]
                                           for src, c in mine])))
    if a.plot:
        plot(curves, a.plot)
        print(f"plot → {a.plot}")
    return 0


COMMAND = (add_arguments, run)
