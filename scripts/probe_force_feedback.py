"""Item-5 probe (#17): does easing off the internal force win episodes robot-script loses to partners letting go?

    python scripts/probe_force_feedback.py                       # the curve's 63 test-id episodes, b = 100, 50
    python scripts/probe_force_feedback.py --gains 100 --split train --episodes 7
    python scripts/probe_force_feedback.py --mode slow --gains 0.05   # slow down instead (k per N)

Drops and releases, partners letting go when the internal force through the object stays above their
tolerance, are most of robot-script's protocol-v2 losses (152 of 232 on test-id). This probe adds one
admittance term to the nominal controller: the G1 walks along the grasp axis so as to relieve the force,

    v = −sign(F) · max(|F| − deadband, 0) / b · axis,   |v| ≤ v_max,   a_{vx,vy} = v / M_{vx,vy},

or, with ``--mode slow``, walks slower the harder the force: the share of its nominal command u_base it keeps,

    s ← clip(1 − k · max(|F| − deadband, 0), s_min, 1), changed by at most 0.2 per policy step,
    a_{vx,vy,ω} = −(1 − s) · u_base / M,

with F [N] the internal force of the last policy period (> 0 the two push against each other, < 0 they pull
apart) and ``axis`` the unit line from the G1's grasp to the human's, both read from the env's privileged
state (env/readout.py); every other channel is 0. It reads only the force and the axis (and, slowing down,
its own nominal command), which the G1's observation holds too, the force linearly (scripts/probe_force_observability.py: R² 0.87): if it wins nothing, no
observation-only policy wins those episodes by easing off, and if it does, the headroom is within a
contestant's reach. It prints wins, failures by cause and the exact McNemar test against a = 0 on the same
episodes. A diagnostic, not an agent; docs/TRAINING.md reports what it showed.
"""
from __future__ import annotations

import argparse

import numpy as np
from probe_drifters import paired_table, play     # scripts/ is on sys.path when this file runs as a script

from hrc_bench.evaluation.manifest import build_manifest
from hrc_bench.task.action import ActionConfig

M = np.asarray(ActionConfig().scale, dtype=np.float64)


class ForceFeedback:
    """Admittance on the privileged internal force along the grasp axis (module docstring)."""

    id = "force-feedback-probe"
    controls = ("g1",)
    privileged = True

    def __init__(self, b: float = 100.0, deadband: float = 2.0, v_max: float = 0.2, mode: str = "admittance",
                 k: float = 0.05, s_min: float = 0.3, max_change: float = 0.2):
        if mode not in ("admittance", "slow"):
            raise SystemExit(f"unknown mode {mode!r}; valid: admittance, slow")
        self.b, self.deadband, self.v_max, self.mode = float(b), float(deadband), float(v_max), mode
        self.k, self.s_min, self.max_change = float(k), float(s_min), float(max_change)
        self.config = {"mode": mode, "b_n_s_m": self.b, "deadband_n": self.deadband, "v_max_m_s": self.v_max,
                       "k_1_n": self.k, "s_min": self.s_min, "max_change": self.max_change}
        self.state: dict | None = None
        self.share = 1.0

    def reset(self, seed: int) -> None:
        self.state, self.share = None, 1.0

    def observe_partner(self, partner: dict) -> None:
        pass

    def observe_privileged(self, state: dict | None) -> None:
        self.state = state

    def velocity(self, force: float, axis) -> np.ndarray:
        """The planar velocity [m/s] (G1 heading frame) that relieves ``force`` [N] along unit ``axis``."""
        excess = max(abs(force) - self.deadband, 0.0)
        speed = min(excess / self.b, self.v_max)
        return -np.sign(force) * speed * np.asarray(axis, dtype=np.float64)[:2]

    def slow_share(self, force: float) -> float:
        """The share of the nominal command to keep after a period of internal force ``force`` [N]."""
        target = float(np.clip(1.0 - self.k * max(abs(force) - self.deadband, 0.0), self.s_min, 1.0))
        self.share += float(np.clip(target - self.share, -self.max_change, self.max_change))
        return self.share

    def act(self, observations: dict) -> dict:
        a = np.zeros(11, dtype=np.float64)
        if self.state is not None and self.mode == "admittance":
            v = self.velocity(float(self.state["internal_force"]), self.state["grasp_axis"])
            a[:2] = np.clip(v / M[:2], -1.0, 1.0)
        elif self.state is not None:
            share = self.slow_share(float(self.state["internal_force"]))
            a[:3] = np.clip(-(1.0 - share) * np.asarray(self.state["g1_nominal"], float)[:3] / M[:3], -1.0, 1.0)
        return {"g1": a.astype(np.float32)}


def force_feedback(checkpoint: str | None = None, **kwargs) -> ForceFeedback:
    """Agent factory for ``EpisodeWorker("__main__:force_feedback", checkpoint="GAIN[@slow]")``: b [N·s/m] of
    the admittance, or k [1/N] of slowing down."""
    gain, _, mode = (checkpoint or "100").partition("@")
    if mode == "slow":
        return ForceFeedback(mode="slow", k=float(gain))
    return ForceFeedback(b=float(gain))


def committed_baseline(specs: list, split: str) -> list[dict] | None:
    """robot-script's episodes of ``specs`` from its committed record of ``split`` (it is deterministic: the
    README's one-block check replays them identically), or None when a spec is not in it."""
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "leaderboard" / "results" / f"robot-script-v0__oracle__{split}.json"
    if not path.is_file():
        return None
    import json
    done = {(e["scenario_id"], e["episode"]): e for e in json.loads(path.read_text())["episodes"]}
    eps = [done.get((s.scenario_id, s.episode)) for s in specs]
    return None if any(e is None or e["partner_id"] != s.partner_id for e, s in zip(eps, specs)) else eps


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", default="all")
    ap.add_argument("--split", default="test-id", help="protocol-v2 split (default test-id)")
    ap.add_argument("--episodes", type=int, default=7, help="episodes per scenario (default 7: the curve's block)")
    ap.add_argument("--mode", default="admittance", choices=("admittance", "slow"))
    ap.add_argument("--gains", default="100,50", help="comma list of admittance dampings b [N·s/m], or with "
                    "--mode slow of k [1/N]")
    args = ap.parse_args(argv)
    specs = build_manifest(args.scenarios, split=args.split, episodes_per_scenario=args.episodes, protocol="v2")
    runs = {"robot-script (a = 0)": committed_baseline(specs, args.split) or play("robot-script", specs, "robot-script")}
    for g in args.gains.split(","):
        if args.mode == "slow":
            runs[f"slowing down, k = {float(g):g} /N"] = play("__main__:force_feedback", specs, f"k {g}", f"{g}@slow")
        else:
            runs[f"force feedback, b = {float(g):g} N·s/m"] = play("__main__:force_feedback", specs, f"b {g}", g)
    print(f"\n{len(specs)} protocol-v2 {args.split} episodes ({args.episodes} per scenario)\n")
    print(paired_table(runs, "robot-script (a = 0)"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
