"""Item-5 probe (#17): what does the training policy's own exploration noise cost with protocol-v2 partners?

    python scripts/probe_exploration_noise.py                     # σ = 0.2 and 0.1 on one train block
    python scripts/probe_exploration_noise.py --sigmas 0.2,0.1,0.05 --split test-id
    python scripts/probe_exploration_noise.py --sigmas 0.2@base,0.2@wrists    # noise on some channels only

A Gaussian actor explores with a ~ N(μ(s), σ²) on all 11 action channels; every track run starts at σ ≈ 0.2
(``TrainConfig.init_log_std`` −1.6). Protocol v2's partners let go when the internal force through the object
stays above their tolerance (humans/base.py ``ForceTolerance``), and noise on the G1's velocity command jerks
the object. This probe plays the same episodes with robot-script (a = 0) and with "noise-only": a = clip(σ·ε,
−1, 1), ε ~ N(0, I) drawn afresh at every policy step (seeded by the episode's agent seed), i.e. robot-script
as a training rollout sees it when the policy mean is still 0; ``σ@GROUP`` puts the noise on one group of
channels only (``GROUPS``: base velocities 0–2, posture 3–4, wrists 5–10). It prints wins, failures by cause and mean
episode length per policy, and the exact McNemar test of each noise level against a = 0 on the same episodes.
A diagnostic, not an agent; docs/TRAINING.md reports what it showed.
"""
from __future__ import annotations

import argparse

import numpy as np
from probe_drifters import paired_table, play     # scripts/ is on sys.path when this file runs as a script

from hrc_bench.evaluation.manifest import build_manifest


GROUPS = {"all": tuple(range(11)), "base": (0, 1, 2), "posture": (3, 4), "wrists": tuple(range(5, 11))}
"""Action channels (task/action.py): v_x, v_y, ω_yaw; H_com, α_torso; the two wrists' Δp."""


class NoiseOnly:
    """a = clip(σ·ε, −1, 1) on the channels of ``group`` (0 elsewhere), ε ~ N(0, I) per step."""

    id = "noise-only-probe"
    controls = ("g1",)

    def __init__(self, sigma: float, group: str = "all"):
        if group not in GROUPS:
            raise SystemExit(f"unknown channel group {group!r}; valid: {', '.join(GROUPS)}")
        self.sigma, self.group, self.rng = float(sigma), group, np.random.default_rng(0)
        self.mask = np.isin(np.arange(11), GROUPS[group])
        self.config = {"sigma": self.sigma, "group": group}

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)

    def act(self, observations: dict) -> dict:
        eps = self.rng.standard_normal(11) * self.mask
        return {"g1": np.clip(self.sigma * eps, -1.0, 1.0).astype(np.float32)}


def noise_only(checkpoint: str | None = None, **kwargs) -> NoiseOnly:
    """Agent factory for ``EpisodeWorker("__main__:noise_only", checkpoint="SIGMA[@GROUP]")``."""
    sigma, _, group = (checkpoint or "0.2").partition("@")
    return NoiseOnly(float(sigma), group or "all")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", default="all")
    ap.add_argument("--split", default="train", help="protocol-v2 split (default train: what training meets)")
    ap.add_argument("--episodes", type=int, default=7, help="episodes per scenario (whole blocks of 7)")
    ap.add_argument("--sigmas", default="0.2,0.1", help="comma list of noise levels σ[@GROUP] (default 0.2,0.1)")
    args = ap.parse_args(argv)
    specs = build_manifest(args.scenarios, split=args.split, episodes_per_scenario=args.episodes, protocol="v2")
    runs = {"robot-script (a = 0)": play("robot-script", specs, "robot-script")}
    for item in args.sigmas.split(","):
        sigma, _, group = item.partition("@")
        name = f"noise-only, σ = {float(sigma):g}" + (f" on {group}" if group else "")
        runs[name] = play("__main__:noise_only", specs, name, item)
    print(f"\n{len(specs)} protocol-v2 {args.split} episodes ({args.episodes} per scenario)\n")
    print(paired_table(runs, "robot-script (a = 0)", steps=True))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
