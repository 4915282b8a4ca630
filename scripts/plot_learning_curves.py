"""Learning curves from a training run's TensorBoard log: episode return and success rate vs env steps.

    python scripts/plot_learning_curves.py runs/train/*-s* --baseline 0.794 --out docs/img/learning_curves.png
    python scripts/plot_learning_curves.py docs/curves/track100k-*/training --table   # landed track runs (a table, no figure)

Runs of the same agent (from their config.json) are drawn as one curve: the mean over seeds of the
EMA-smoothed per-iteration values, with the min–max band across seeds.
"""
import argparse
import functools
import glob
import os

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator  # noqa: E402


@functools.lru_cache(maxsize=None)
def _events(run: str) -> tuple[dict, float]:
    """Every scalar of a run's event files, read once: ``({tag: {step: value}}, wall seconds)``.

    Where a resumed run logged a step again (the iterations after the last checkpoint of an interrupted
    run), the newer file's value wins. The wall time is the sum over files of last − first event time, so
    the gap between a kill and the restart is not counted."""
    by_tag, wall = {}, 0.0
    for f in sorted(glob.glob(os.path.join(run, "tb", "events*"))):  # the file names start with a timestamp
        ea = EventAccumulator(f)
        ea.Reload()
        times = []
        for tag in ea.Tags()["scalars"]:
            for e in ea.Scalars(tag):
                by_tag.setdefault(tag, {})[e.step] = e.value
                times.append(e.wall_time)
        if times:
            wall += max(times) - min(times)
    return by_tag, wall


def scalars(run: str, tag: str):
    """(steps, values) of one tag, in step order."""
    by_step = _events(run)[0].get(tag, {})
    steps = sorted(by_step)
    return steps, [by_step[k] for k in steps]


# rsl-rl (ppo) logs its own tags, per 0-based iteration, each written after that iteration's rollout
RSL_TAGS = {"episode/return": "Train/mean_reward", "perf/steps_per_s": "Perf/total_fps",
            "perf/collect_s": "Perf/collection_time", "perf/update_s": "Perf/learning_time"}


def curve(run: str, tag: str):
    """(env steps, values); rsl-rl's per-iteration x axis is converted with the run's batch size."""
    x, y = scalars(run, tag)
    if x or tag not in RSL_TAGS:
        return x, y
    import json
    cfg = json.load(open(os.path.join(run, "config.json")))
    x, y = scalars(run, RSL_TAGS[tag])
    return [(i + 1) * cfg["rollout_steps"] * cfg["num_envs"] for i in x], y


def smooth(y, weight):
    """Exponential moving average (TensorBoard's smoothing), bias-corrected at the start."""
    out, acc, norm = [], 0.0, 0.0
    for v in y:
        acc = weight * acc + (1 - weight) * v
        norm = weight * norm + (1 - weight)
        out.append(acc / norm)
    return np.asarray(out)


def agent_of(run: str) -> str:
    cfg_path = os.path.join(run, "config.json")
    if os.path.exists(cfg_path):
        import json
        return json.load(open(cfg_path))["agent"]
    return run_name(run).rsplit("-s", 1)[0]


def run_table(runs) -> str:
    """Markdown: per run, env steps, wall time, throughput, learner cost, the host probe and the training success
    (all finished episodes, and apart beside the scripted partners and the learned human where the run logged
    them, ``--scripted-partner-envs``) over its last 20 iterations."""
    import json
    rows = ["| run | agent | seed | env steps | wall (min) | env steps/s | collect s/iter | update s/iter "
            "| host probe µs (median) | training SR, last 20 iters: all / scripted / learned human |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for run in runs:
        cfg = json.load(open(os.path.join(run, "config.json")))
        x, _ = curve(run, "episode/return")
        mean = lambda tag: (lambda v: f"{np.mean(v):.1f}" if v else "–")(curve(run, tag)[1])
        probe = scalars(run, "perf/host_probe_us")[1]
        last = lambda tag: (lambda v: f"{100 * np.mean(v[-20:]):.1f} %" if v else "–")(scalars(run, tag)[1])
        sr = (" / ".join(last(t) for t in SUCCESS_TAGS) if scalars(run, SUCCESS_TAGS[0])[1]
              else "– (rsl-rl logs none)")
        rows.append(f"| {run_name(run)} | {cfg['agent']} | {cfg['seed']} | "
                    f"{x[-1] if x else 0:,} | {_events(run)[1] / 60:.0f} | {mean('perf/steps_per_s')} | "
                    f"{mean('perf/collect_s')} | {mean('perf/update_s')} | "
                    f"{f'{np.median(probe):.0f}' if probe else '–'} | {sr} |")
    return "\n".join(rows)


# training success: every finished episode, then apart by the G1's partner (logged with --scripted-partner-envs)
SUCCESS_TAGS = ("episode/success_rate", "episode/success_rate/scripted_partner",
                "episode/success_rate/learned_human")


def run_name(run: str) -> str:
    """A run's name: its folder's, or for a landed run's training log (docs/curves/NAME/training) NAME."""
    path = os.path.normpath(run)
    return os.path.basename(os.path.dirname(path)) if os.path.basename(path) == "training" else os.path.basename(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="training output folders (runs/train/<agent>-s<seed>), or a landed "
                    "track run's training log (docs/curves/track<TRACK>-<NAME>/training)")
    ap.add_argument("--out", default=None, help="figure to write (default docs/img/learning_curves.png; with "
                    "--table, none unless given)")
    ap.add_argument("--baseline", type=float, default=None, help="robot-script success rate to draw [0-1]")
    ap.add_argument("--smooth", type=float, default=0.6, help="EMA weight per logged point (0: raw)")
    ap.add_argument("--table", action="store_true", help="also print a Markdown table of the runs")
    a = ap.parse_args()
    if a.table:
        print(run_table(a.runs))
        if a.out is None:
            return
    a.out = a.out or "docs/img/learning_curves.png"
    groups = {}
    for run in a.runs:
        groups.setdefault(agent_of(run), []).append(run)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for (agent, runs), color in zip(sorted(groups.items()), plt.rcParams["axes.prop_cycle"].by_key()["color"]):
        panels = [(axes[0], "episode/return", "-", ""), (axes[1], SUCCESS_TAGS[0], "-", ""),
                  (axes[1], SUCCESS_TAGS[1], "--", ", beside scripted partners"),
                  (axes[1], SUCCESS_TAGS[2], ":", ", beside its learned human")]
        for ax, tag, ls, what in panels:
            curves = [c for c in (curve(r, tag) for r in runs) if c[0]]
            if not curves:
                continue
            n = min(len(x) for x, _ in curves)       # seeds cut to the shortest, on its x axis
            x = np.asarray(curves[0][0][:n])
            ys = np.stack([smooth(y[:n], a.smooth) for _, y in curves])
            label = f"{agent} ({len(curves)} seed{'s' if len(curves) > 1 else ''}){what}"
            ax.plot(x, ys.mean(0), color=color, ls=ls, label=label)
            if len(curves) > 1 and ls == "-":
                ax.fill_between(x, ys.min(0), ys.max(0), color=color, alpha=0.2, lw=0)
    axes[0].set(title="episode return of training episodes, stochastic policy\n(ppo: scripted train partners; the others: a learned human)", xlabel="env steps")
    axes[1].set(title="success rate of finished training episodes\n(not logged by rsl-rl)", xlabel="env steps",
                ylim=(0, 1))
    if a.baseline is not None:
        axes[1].axhline(a.baseline, color="k", ls="--", lw=1, label="robot-script (test partners)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"mean over seeds (band: min–max), EMA smoothing {a.smooth}", fontsize=9)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
