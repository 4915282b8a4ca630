"""Item-5 probe (#17): can the G1 walk at its partner's pace from what it observes, as the privileged reference
does from the partner's intent?

    python scripts/probe_pace_match.py --models hesitant --episodes 63     # the 81 hesitant test-id episodes
    python scripts/probe_pace_match.py --floors 0.3,0.1                     # the curve's 63 test-id episodes

Every contestant record of the 100k board loses 38 of the 81 hesitant test-id episodes, and the privileged
reference wins 36 of those (leaderboard/README.md, "How much the policy decides"): it walks at the share of
the plan's pace the partner means to walk at (its intent, privileged). This probe puts in the intent's place
the partner's pace the G1 sees, its base speed (observation slice ``ptn_vel``, heading frame) over the speed
of the G1's nominal command u_base:

    f̂ = clip(|v_ptn| / |u_base|, f_min, 1), changed by at most ``max_change`` per policy step,
    a_{vx,vy,ω} = (f̂ − 1) · u_base / M,

the reference's pace term with f̂ for f; every other channel 0. The floor f_min keeps the G1 moving when its
partner stands (at the start, or a follower that waits to be pushed). By default u_base is read from the env's
privileged state (``g1_nominal``): it is the nominal controller's output, a function of the anchors and
poses the observation holds, so a contestant could compute it; nothing else privileged is read. With
``@observed`` after a floor (``--floors 0.3@observed``) nothing privileged is read at all: the planar u_base is
estimated from the observation as the G1's own velocity less the residual it commanded the step before,

    û = R(ego_yaw) · v_ego − M_{vx,vy} · a_prev,   a_{vx,vy} = (f̂ − 1) · û / M,   a_ω = 0,

(``ego_vel`` is in the goal frame, ``ptn_vel`` in the heading frame; R(ego_yaw) turns the first into the
second). If this wins
the episodes the reference wins, the headroom is within a contestant's reach by a rule of one line; if not,
the observed velocity (which the partner's grip couples to the G1's own) does not carry the intent. It prints
wins, failures by cause and the exact McNemar test against a = 0 on the same episodes. A diagnostic, not an
agent; docs/TRAINING.md reports what it showed.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from probe_drifters import paired_table, play     # scripts/ is on sys.path when this file runs as a script
from probe_force_feedback import committed_baseline

from hrc_bench.evaluation.manifest import build_manifest
from hrc_bench.task.action import ActionConfig
from hrc_bench.task.observation import SLICES, heading_rotation

M = np.asarray(ActionConfig().scale, dtype=np.float64)


class PaceMatch:
    """The reference's pace term with the partner's observed pace for its intent (module docstring)."""

    id = "pace-match-probe"
    controls = ("g1",)
    privileged = True          # for u_base (g1_nominal) only

    def __init__(self, f_min: float = 0.3, max_change: float = 0.5, nominal: str = "privileged"):
        if nominal not in ("privileged", "observed"):
            raise SystemExit(f"unknown nominal {nominal!r}; valid: privileged, observed")
        self.f_min, self.max_change, self.nominal = float(f_min), float(max_change), nominal
        self.privileged = nominal == "privileged"
        self.config = {"f_min": self.f_min, "max_change": self.max_change, "nominal": nominal}
        self.state: dict | None = None
        self.share = 1.0
        self.last = np.zeros(11)

    def reset(self, seed: int) -> None:
        self.state, self.share, self.last = None, 1.0, np.zeros(11)

    def observe_partner(self, partner: dict) -> None:
        pass

    def observe_privileged(self, state: dict | None) -> None:
        self.state = state

    def pace(self, v_ptn, u_base) -> float:
        """f̂ after this step, from the partner's observed planar velocity ``v_ptn`` [m/s] and the nominal
        command ``u_base`` (its planar speed, [m/s]); 1 when the command stands still."""
        speed = float(np.hypot(*np.asarray(u_base, float)[:2]))
        target = 1.0 if speed < 1e-6 else float(np.clip(np.hypot(*np.asarray(v_ptn, float)[:2]) / speed, self.f_min, 1.0))
        self.share += float(np.clip(target - self.share, -self.max_change, self.max_change))
        return self.share

    def observed_nominal(self, o: np.ndarray) -> np.ndarray:
        """û (3,): the planar u_base estimated from the observation ``o`` (module docstring), ω 0."""
        v = heading_rotation(float(o[SLICES["ego_yaw"]][0])) @ o[SLICES["ego_vel"]]
        return np.array([*(v - M[:2] * self.last[:2]), 0.0])

    def act(self, observations: dict) -> dict:
        a = np.zeros(11, dtype=np.float64)
        o = np.asarray(observations["g1"], float)
        if self.nominal == "observed":
            u = self.observed_nominal(o)
        else:
            u = None if self.state is None else np.asarray(self.state["g1_nominal"], float)[:3]
        if u is not None:
            f = self.pace(o[SLICES["ptn_vel"]], u)
            a[:3] = np.clip((f - 1.0) * u[:3] / M[:3], -1.0, 1.0)
        self.last = a
        return {"g1": a.astype(np.float32)}


def pace_match(checkpoint: str | None = None, **kwargs) -> PaceMatch:
    """Agent factory for ``EpisodeWorker("__main__:pace_match", checkpoint="F_MIN[@observed]")``: the probe
    has no weights, so its "checkpoint" is the floor f_min, as a string, and where u_base comes from."""
    f_min, _, nominal = (checkpoint or "0.3").partition("@")
    return PaceMatch(f_min=float(f_min), nominal=nominal or "privileged")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", default="all")
    ap.add_argument("--split", default="test-id", help="protocol-v2 split (default test-id)")
    ap.add_argument("--episodes", type=int, default=7, help="episodes per scenario (default 7: the curve's block)")
    ap.add_argument("--models", default="all", help="comma list of partner models to keep, or 'all'")
    ap.add_argument("--floors", default="0.3", help="comma list of floors f_min, each optionally @observed "
                    "(u_base estimated from the observation instead of read from the env)")
    ap.add_argument("--out", type=Path, help="also write every policy's episodes here (JSON: {policy: [episode]})")
    args = ap.parse_args(argv)
    specs = build_manifest(args.scenarios, split=args.split, episodes_per_scenario=args.episodes, protocol="v2")
    if args.models != "all":
        keep = set(args.models.split(","))
        specs = [s for s in specs if s.partner["model"] in keep]
        if not specs:
            raise SystemExit(f"no episodes of models {sorted(keep)} in this manifest")
    runs = {"robot-script (a = 0)": committed_baseline(specs, args.split) or play("robot-script", specs, "robot-script")}
    for g in args.floors.split(","):
        f_min, _, nominal = g.partition("@")
        runs[f"pace match, f_min = {float(f_min):g}" + (f", u_base {nominal}" if nominal else "")] = play(
            "__main__:pace_match", specs, f"f_min {g}", g)
    print(f"\n{len(specs)} protocol-v2 {args.split} episodes ({args.episodes} per scenario, models {args.models})\n")
    print(paired_table(runs, "robot-script (a = 0)"))
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps({"split": args.split, "episodes_per_scenario": args.episodes,
                                        "models": args.models, "runs": runs}, indent=1, default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
