"""Learning curves from a training run's TensorBoard log: episode return and success rate vs env steps.

    python scripts/plot_learning_curves.py runs/train/happo-s0 [more runs ...] --out docs/img/curves.png
"""
import argparse
import glob
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from tensorboard.backend.event_processing.event_accumulator import EventAccumulator  # noqa: E402


def scalars(run: str, tag: str):
    xs, ys = [], []
    for f in sorted(glob.glob(os.path.join(run, "tb", "events*"))):
        ea = EventAccumulator(f)
        ea.Reload()
        if tag in ea.Tags()["scalars"]:
            for s in ea.Scalars(tag):
                xs.append(s.step)
                ys.append(s.value)
    return xs, ys


RSL_TAGS = {"episode/return": "Train/mean_reward"}  # rsl-rl (ppo) logs its own tags, per iteration


def curve(run: str, tag: str):
    """(env steps, values); rsl-rl's per-iteration x axis is converted with the run's batch size."""
    x, y = scalars(run, tag)
    if x or tag not in RSL_TAGS:
        return x, y
    import json
    cfg = json.load(open(os.path.join(run, "config.json")))
    x, y = scalars(run, RSL_TAGS[tag])
    return [i * cfg["rollout_steps"] * cfg["num_envs"] for i in x], y


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out", default="docs/img/learning_curves.png")
    ap.add_argument("--baseline", type=float, default=None, help="robot-script success rate to draw [0-1]")
    a = ap.parse_args()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    for run in a.runs:
        label = os.path.basename(os.path.normpath(run))
        for ax, tag in zip(axes, ("episode/return", "episode/success_rate")):
            x, y = curve(run, tag)
            if x:
                ax.plot(x, y, label=label)
    axes[0].set(title="episode return (train partners, stochastic policy)", xlabel="env steps")
    axes[1].set(title="success rate of finished training episodes\n(not logged by rsl-rl)", xlabel="env steps", ylim=(0, 1))
    if a.baseline is not None:
        axes[1].axhline(a.baseline, color="k", ls="--", lw=1, label="robot-script (test partners)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=110)
    print(a.out)


if __name__ == "__main__":
    main()
