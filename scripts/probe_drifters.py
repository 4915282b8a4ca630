"""Headroom probe: can any G1 action win the drifter episodes that every reference agent loses?

    python scripts/probe_drifters.py                        # the 27 test-drifter episodes of the protocol
    python scripts/probe_drifters.py --models all --gains 1 --no-baseline  # all 180 protocol episodes
    python scripts/probe_drifters.py --slope ppo=agents/checkpoints/ppo-s0.pt  # a policy's lateral gain

It plays the standard protocol's episodes (same manifest, seeds and start perturbations as
``hrc-bench evaluate``, filtered to the partner models asked for) with robot-script (a = 0) and with
"lateral-hold": a one-parameter residual that pushes the G1's base sideways toward the path,

    a_vy = clip(gain · y_0 / 0.2 m, −1, 1),

where y_0 is the lateral component of the first anchor relative to the object (observation slice
``anchors``, heading frame), so a_vy = ±1 (±0.2 m/s) when the object is 0.2 m/gain off the path. It
prints wins per policy and per scenario as markdown. It is a diagnostic written by hand, not a learned
agent and not a leaderboard entry; docs/TRAINING.md reports what it showed.
"""
from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict

import numpy as np

from hrc_bench.evaluation.episode import EpisodeWorker
from hrc_bench.evaluation.manifest import build_manifest
from hrc_bench.task.observation import SLICES


class LateralHold:
    """G1 residual a_vy = clip(gain · y_0 / norm_m, −1, 1); every other channel 0."""

    id = "lateral-hold-probe"
    controls = ("g1",)

    def __init__(self, gain: float = 1.0, norm_m: float = 0.2):
        self.gain, self.norm_m = float(gain), float(norm_m)
        self.config = {"gain": self.gain, "norm_m": self.norm_m}

    def reset(self, seed: int) -> None:
        pass

    def act(self, observations: dict) -> dict:
        a = np.zeros(11, dtype=np.float32)
        y0 = float(observations["g1"][SLICES["anchors"]][1])
        a[1] = np.clip(self.gain * y0 / self.norm_m, -1.0, 1.0)
        return {"g1": a}


def lateral_hold(checkpoint: str | None = None, **kwargs) -> LateralHold:
    """Agent factory for ``EpisodeWorker("__main__:lateral_hold", checkpoint=GAIN)``: the probe has no
    weights, so its "checkpoint" is the gain, as a string."""
    return LateralHold(gain=float(checkpoint or 1.0))


def play(agent_ref: str, specs: list, label: str, checkpoint: str | None = None) -> list[dict]:
    worker = EpisodeWorker(agent_ref, checkpoint, act_timeout_s=None)
    out = []
    t0 = time.time()
    try:
        for k, spec in enumerate(specs):
            e = worker.run(spec)
            if e.get("error"):
                raise SystemExit(f"{label}: episode {spec.index} failed: {e['error']}")
            out.append(e)
            print(f"  {label}: {k + 1}/{len(specs)} ({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    finally:
        worker.close()
    return out


def paired_table(runs: dict[str, list[dict]], base: str, steps: bool = False) -> str:
    """A markdown table of each policy's wins, (mean steps,) failures by cause and the exact McNemar test
    against policy ``base`` on the same episodes; ``runs`` maps a policy's name to its episodes, in one order."""
    from hrc_bench.evaluation.stats import mcnemar_exact
    ref = [bool(e["success"]) for e in runs[base]]
    lines = ["| policy | wins | " + ("mean steps | " if steps else "") + f"failures | b / c against {base} | McNemar p |",
             "|---|---|" + ("---|" if steps else "") + "---|---|---|"]
    for name, eps in runs.items():
        won = [bool(e["success"]) for e in eps]
        causes = defaultdict(int)
        for e in eps:
            if not e["success"]:
                causes[e["failure"]] += 1
        m = mcnemar_exact(won, ref)
        test = "— | —" if name == base else f"{m.b} / {m.c} | {m.p:.3g}"
        mean_steps = f"{np.mean([e['steps'] for e in eps]):.1f} | " if steps else ""
        lines.append(f"| {name} | {sum(won)}/{len(won)} | {mean_steps}"
                     f"{', '.join(f'{k} {v}' for k, v in sorted(causes.items())) or '—'} | {test} |")
    return "\n".join(lines)


def lateral_slope(agent_ref: str, checkpoint: str | None, shifts=(-0.3, -0.15, 0.0, 0.15, 0.3)) -> list[float]:
    """The G1's deterministic a_vy when every anchor of one real S11 observation (after 2 s at a = 0, the
    default partner) is shifted sideways by each of ``shifts`` [m]; lateral-hold's slope is gain / 0.2 m."""
    import gymnasium as gym

    from hrc_bench.evaluation.episode import load_agent
    env = gym.make("HRC-S11-v0")
    obs, _ = env.reset(seed=1)
    for _ in range(4):
        obs, *_ = env.step(np.zeros(11, np.float32))
    env.close()
    agent = load_agent(agent_ref, checkpoint)
    agent.reset(0)
    out = []
    for dy in shifts:
        o = obs.copy()
        o[SLICES["anchors"]][1::2] += dy
        out.append(float(agent.act({"g1": o})["g1"][1]))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", default="drifter", help="comma list of partner models, or 'all' (default: drifter)")
    ap.add_argument("--scenarios", default="all")
    ap.add_argument("--split", default="test", choices=("test", "train"))
    ap.add_argument("--gains", default="0.5,1,3", help="comma list of lateral-hold gains (default: 0.5,1,3)")
    ap.add_argument("--no-baseline", action="store_true", help="skip the robot-script row")
    ap.add_argument("--slope", nargs="+", metavar="AGENT[=CHECKPOINT]",
                    help="instead: print each agent's a_vy against a sideways shift of the anchors")
    args = ap.parse_args(argv)
    if args.slope:
        shifts = (-0.3, -0.15, 0.0, 0.15, 0.3)
        print("| agent | checkpoint | " + " | ".join(f"a_vy at {d:+.2f} m" for d in shifts) + " | slope (1/m) |")
        print("|---|---|" + "---|" * (len(shifts) + 1))
        for item in args.slope:
            ref, _, ckpt = item.partition("=")
            a = lateral_slope(ref, ckpt or None, shifts)
            slope = float(np.polyfit(shifts, a, 1)[0])
            print(f"| {ref} | {ckpt or '—'} | " + " | ".join(f"{x:+.3f}" for x in a) + f" | {slope:+.3f} |")
        return 0
    manifest = build_manifest(args.scenarios, split=args.split)
    models = None if args.models == "all" else set(args.models.split(","))
    specs = [s for s in manifest if models is None or s.partner["model"] in models]
    if not specs:
        raise SystemExit(f"no episodes of models {sorted(models)}; models: "
                         f"{sorted({s.partner['model'] for s in manifest})}")
    runs = {} if args.no_baseline else {"robot-script (a = 0)": play("robot-script", specs, "robot-script")}
    for g in (float(x) for x in args.gains.split(",")):
        runs[f"lateral-hold, gain {g:g}"] = play("__main__:lateral_hold", specs, f"gain {g:g}", str(g))
    scen = sorted({s.scenario_id for s in specs})
    print(f"\n{len(specs)} protocol episodes ({args.split} split, models: {args.models})\n")
    print("| policy | wins | " + " | ".join(s.replace("HRC-", "").replace("-v0", "") for s in scen) + " | failures |")
    print("|---|---|" + "---|" * len(scen) + "---|")
    for name, eps in runs.items():
        per = defaultdict(lambda: [0, 0])
        fails = defaultdict(int)
        for e in eps:
            per[e["scenario_id"]][0] += bool(e["success"])
            per[e["scenario_id"]][1] += 1
            if not e["success"]:
                fails[e["failure"]] += 1
        wins = sum(v[0] for v in per.values())
        cells = " | ".join(f"{per[s][0]}/{per[s][1]}" for s in scen)
        fail_txt = ", ".join(f"{k} {v}" for k, v in sorted(fails.items())) or "—"
        print(f"| {name} | {wins}/{len(eps)} | {cells} | {fail_txt} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
