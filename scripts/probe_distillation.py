"""Item-5 probe (#17): how much of the privileged reference's margin can an observation-only policy reach?

    python scripts/probe_distillation.py --workers 2 --out docs/experiments/distillation-probe.json

The privileged reference (agents/privileged.py, a reference row, not a contestant) wins 90.8 % of test-id
where robot-script wins 59 %; it reads the partner's intent and tolerance from the env's
``privileged_state()``. Every track run so far has stayed at a = 0 (docs/TRAINING.md, item 5). Before more
compute goes into reinforcement learning this probe asks the question underneath: is the reference's
behaviour a function of what a contestant observes? It fits the ``ppo`` actor's network (210 → 256 → 256 →
128 → 11, ELU) to the reference's actions, by regression, on the G1's own observations:

1. **Behaviour cloning.** The reference plays ``--train-episodes`` protocol-v2 **train** episodes (whole blocks
   of 7 per scenario, the manifest's seeds and start perturbations, ``eval`` profile); each policy step gives
   one (observation (210,), action (11,)) pair. The student is fitted to them (mean squared error, inputs
   standardized by the data's mean and std).
2. **DAgger** (Ross et al., 2011), ``--dagger`` rounds: the student plays the same train episodes, the
   reference labels every state the student visits (it observes the same privileged state at each step; its
   action is recorded, not played), the pairs are added and the student refitted on all of them.

A check first: the reference, played through this loop on the first 7 test-id episodes, must repeat its
committed record (outcome and length), so that the pairing below is the evaluation's. After each fit the
student plays the curve's 63 test-id episodes (the first block of 7 per scenario:
``hrc-bench curve``'s episodes) in the ``eval`` profile, and the table pairs it, episode by episode, with
robot-script's and the reference's committed test-id records on the same episodes (exact McNemar). The
student is a diagnostic, not a contestant: it learned from a privileged teacher. What it shows is whether
the policy class, fed the observation, can carry the behaviour that wins, and with how many G1 env steps
of teacher data (printed with every row, against the 100k track's budget).
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from probe_drifters import paired_table     # scripts/ is on sys.path when this file runs as a script
from probe_training_baseline import progress_map

from hrc_bench.evaluation.manifest import build_manifest_v2

ROOT = Path(__file__).resolve().parents[1]
RECORDS = {"robot-script": ROOT / "leaderboard/results/robot-script-v0__oracle__test-id.json",
           "privileged": ROOT / "leaderboard/results/privileged-v5__oracle__test-id.json"}
HIDDEN = (256, 256, 128)
"""The student's hidden layers: the ``ppo`` actor's (TrainConfig.hidden)."""


class Student:
    """The fitted policy as an agent (hrc_bench/agent.py): ``Student(checkpoint=PATH)``; deterministic."""

    id = "distilled-student-v0"
    controls = ("g1",)

    def __init__(self, checkpoint: str | None = None):
        import torch
        blob = torch.load(checkpoint, weights_only=False)
        self.net, self.mean, self.std = build_net(), blob["mean"], blob["std"]
        self.net.load_state_dict(blob["state"])
        self.net.eval()
        self.config = {"checkpoint": str(checkpoint), "samples": blob["samples"]}

    def reset(self, seed: int) -> None:
        pass

    def act(self, observations: dict) -> dict:
        import torch
        x = (np.asarray(observations["g1"], np.float32) - self.mean) / self.std
        with torch.no_grad():
            a = self.net(torch.from_numpy(x[None])).numpy()[0]
        return {"g1": np.clip(a, -1.0, 1.0).astype(np.float32)}


def build_net():
    import torch.nn as nn
    layers, width = [], 210
    for h in HIDDEN:
        layers += [nn.Linear(width, h), nn.ELU()]
        width = h
    return nn.Sequential(*layers, nn.Linear(width, 11))


def play(job) -> dict:
    """One episode of ``spec`` (the evaluation's env, seed and start perturbation) driven by the reference, or
    by the student at ``student`` while the reference labels each state (``label``). Returns the outcome and,
    when labelling, the (observation, reference action) pairs."""
    spec, student, label = job
    import torch
    torch.set_num_threads(1)
    from hrc_bench.evaluation.episode import EpisodeLoop, default_env_factory
    from hrc_bench_agents.privileged import PrivilegedReference
    teacher = PrivilegedReference() if (label or student is None) else None
    driver = Student(student) if student else None
    env = default_env_factory(spec, learners=("g1",), anchors="oracle")
    xs, ys = [], []

    def start():
        if teacher is not None:
            teacher.reset(spec.agent_seed)
            teacher.observe_partner(dict(spec.partner))

    def act(obs):
        if teacher is not None:
            teacher.observe_privileged(env.privileged_state())
            t = teacher.act(obs)["g1"]
            if label:
                xs.append(np.asarray(obs["g1"], np.float32).copy())
                ys.append(np.asarray(t, np.float32).copy())
            if driver is None:
                return {"g1": t}
        return driver.act(obs)

    try:
        ep = EpisodeLoop(env).play(spec, act, start=start)
    finally:
        env.close()
    success = bool(ep.get("success"))
    return {"scenario": spec.scenario_id, "seed": spec.seed, "success": success,
            "failure": None if success else ep.get("failure") or "timeout", "steps": int(ep.get("steps") or 0),
            "x": np.array(xs), "y": np.array(ys)}


def play_all(specs, student, label, workers, what) -> list[dict]:
    return progress_map(play, [(s, student, label) for s in specs], workers, what)


def fit(x: np.ndarray, y: np.ndarray, path: Path, epochs: int, seed: int = 0) -> dict:
    """Fit the student to (x (N, 210), y (N, 11)); 10 % held out to report the fit. Saves to ``path``."""
    import torch
    torch.set_num_threads(1)    # two threads on two busy cores ran ~7x slower here
    torch.manual_seed(seed)
    mean, std = x.mean(0), x.std(0) + 1e-3
    xs = torch.from_numpy((x - mean) / std).float()
    ys = torch.from_numpy(y).float()
    perm = np.random.default_rng(seed).permutation(len(x))
    held, train = perm[: len(x) // 10], perm[len(x) // 10:]
    net = build_net()
    opt = torch.optim.Adam(net.parameters(), lr=1e-3, weight_decay=1e-5)
    for _ in range(epochs):
        for b in np.array_split(np.random.default_rng(seed + _).permutation(train), max(1, len(train) // 256)):
            loss = ((net(xs[b]) - ys[b]) ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    with torch.no_grad():
        mse = {k: float(((net(xs[i]) - ys[i]) ** 2).mean()) for k, i in (("train", train), ("held_out", held))}
    var = float(((ys[held] - ys[held].mean(0)) ** 2).mean())
    torch.save({"state": net.state_dict(), "mean": mean.astype(np.float32), "std": std.astype(np.float32),
                "samples": int(len(x))}, path)
    return {"samples": int(len(x)), "mse": mse, "held_out_r2": 1.0 - mse["held_out"] / var if var > 0 else None}


def committed(specs, name: str) -> list[dict]:
    """A committed test-id record's outcomes on ``specs``, in their order (matched by scenario and seed)."""
    eps = {(e["scenario_id"], e["seed"]): e for e in json.loads(RECORDS[name].read_text())["episodes"]}
    out = []
    for s in specs:
        e = eps[(s.scenario_id, s.seed)]
        out.append({"success": bool(e["success"]), "failure": e.get("failure") or (None if e["success"] else "timeout"),
                    "steps": e.get("steps") or 0})
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", default="all", help="'all' or a comma list (a smaller run to try it)")
    ap.add_argument("--train-episodes", type=int, default=14, help="train episodes per scenario (blocks of 7)")
    ap.add_argument("--dagger", type=int, default=1, help="DAgger rounds after behaviour cloning")
    ap.add_argument("--epochs", type=int, default=150)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--work", default="runs/probe_distillation", help="folder for the students' weights")
    ap.add_argument("--out", help="write the rounds' fits and per-episode outcomes to this JSON file")
    args = ap.parse_args(argv)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    train_specs = build_manifest_v2(args.scenarios, "train", args.train_episodes)
    test_specs = build_manifest_v2(args.scenarios, "test-id", 7)
    runs = {name: committed(test_specs, name) for name in RECORDS}
    # this loop is the evaluation's: the reference played through it repeats its committed record
    check = play_all(test_specs[:7], None, False, args.workers, "reference on test-id, the check")
    same = [(e["success"], e["steps"]) == (c["success"], c["steps"]) for e, c in zip(check, runs["privileged"])]
    print(f"check: the reference repeats its committed record on {sum(same)}/{len(same)} test-id episodes "
          f"(outcome and length)", file=sys.stderr)
    rounds = []
    data = play_all(train_specs, None, True, args.workers, "reference on train")
    x, y = np.concatenate([d["x"] for d in data]), np.concatenate([d["y"] for d in data])
    teacher_train = [{k: d[k] for k in ("scenario", "seed", "success", "failure", "steps")} for d in data]
    for r in range(args.dagger + 1):
        name = "behaviour cloning" if r == 0 else f"DAgger {r}"
        path = work / f"student_{r}.pt"
        info = fit(x, y, path, args.epochs)
        print(f"{name}: fitted on {info['samples']} pairs, held-out R² {info['held_out_r2']:.3f}", file=sys.stderr)
        test = play_all(test_specs, str(path), False, args.workers, f"{name} on test-id")
        runs[f"student, {name} ({info['samples']} steps)"] = test
        rounds.append({"round": name, "fit": info, "test_id": [{k: e[k] for k in ("scenario", "seed", "success",
                                                                              "failure", "steps")} for e in test]})
        if r < args.dagger:
            more = play_all(train_specs, str(path), True, args.workers, f"{name} on train, labelled")
            rounds[-1]["train"] = [{k: d[k] for k in ("scenario", "seed", "success", "failure", "steps")} for d in more]
            x = np.concatenate([x] + [d["x"] for d in more])
            y = np.concatenate([y] + [d["y"] for d in more])
    table = paired_table(runs, "robot-script", steps=True)
    if args.out:
        Path(args.out).write_text(json.dumps({"train_episodes_per_scenario": args.train_episodes,
                                              "hidden": HIDDEN, "epochs": args.epochs,
                                              "check_repeats_record": f"{sum(same)}/{len(same)}",
                                              "reference_on_train": teacher_train, "rounds": rounds,
                                              "table": table}, indent=1))
    print(f"\n{len(test_specs)} test-id episodes (the curve's block); students fitted on protocol-v2 train "
          f"episodes ({args.train_episodes} per scenario); paired against robot-script's committed record\n")
    print(table)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
