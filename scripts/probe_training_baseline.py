"""Item-5 probe (#17): what does a = 0 (robot-script) win in the env a track run trains in?

    python scripts/probe_training_baseline.py                      # the first train block, three conditions
    python scripts/probe_training_baseline.py --sigma 0.05         # with a training rollout's noise
    python scripts/probe_training_baseline.py --conditions eval-unperturbed,wbc40-unperturbed,physics120-unperturbed

A track run's training SR (TensorBoard ``episode/success_rate``) has no baseline of its own: the σ ≈ 0.05 run
logs 43–51 % while robot-script wins 45 of the first 63 protocol-v2 train episodes in the evaluation. The
training env differs from an evaluation episode in two ways (agents/cli_train.py ``TaskCycleEnv``): it is
built in the ``train`` fidelity profile, and it is reset without the manifest's start perturbation (the env
draws its start jitter from its seed, ``ScenarioSpec.start_pose``). This
probe plays the first block of the train tasks (7 per scenario, one per partner model: the same 63
(scenario, partner) draws that ``cli_train.v2_training_tasks`` puts first) with a = 0, or a = clip(σ·ε,
−1, 1), under three conditions, every one with the episode's manifest seed so that all are paired:

- ``eval-perturbed``: the evaluation's episode (eval profile, the manifest's start perturbation);
- ``eval-unperturbed``: the eval profile, reset as training resets;
- ``train-unperturbed``: what a training rollout meets at a = 0;
- ``physics120-unperturbed`` and ``wbc40-unperturbed`` (not run by default): each of the ``train`` profile's two
  changes alone, physics at 120 Hz or the whole-body QP at 40 Hz;
- ``train-v2-unperturbed`` (not run by default): the ``train-v2`` profile, the QP at 40 Hz without the
  partner's figure (which changes no physics), what a track run in that profile meets.

It prints wins, mean steps, failures by cause and the exact McNemar test of each condition against the
first. A diagnostic, not an agent; docs/TRAINING.md reports what it showed.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from probe_drifters import paired_table     # scripts/ is on sys.path when this file runs as a script

from hrc_bench.evaluation.manifest import build_manifest_v2
from hrc_bench_agents.cli_train import make_env

CONDITIONS = {"eval-perturbed": ("eval", {}, True), "eval-unperturbed": ("eval", {}, False),
              "train-unperturbed": ("train", {}, False),
              "physics120-unperturbed": ("eval", {"physics": {"physics_hz": 120.0}}, False),
              "wbc40-unperturbed": ("eval", {"wbc": {"wbc_rate": 40.0}}, False),
              "train-v2-unperturbed": ("train-v2", {}, False)}
"""name: (fidelity profile, further EnvConfig overrides, whether the reset takes the manifest's start
perturbation; otherwise the env's own seeded start jitter, as a training reset). ``physics120-`` and
``wbc40-unperturbed`` split the ``train`` profile into its two changes (hrc_bench/env/config.py);
``train-v2-unperturbed`` is the profile that keeps only the second."""
DEFAULT_CONDITIONS = ("eval-perturbed", "eval-unperturbed", "train-unperturbed")


def play_env(spec, profile: str, perturbed: bool, sigma: float = 0.0, config: dict | None = None) -> dict:
    """One episode of ``spec`` in the training env (``cli_train.make_env``, G1 learner, scripted partner),
    reset with the manifest's seed; G1 action clip(σ·ε, −1, 1), ε ~ N(0, I) seeded by the agent seed.
    Returns ``{"success", "failure", "steps"}``."""
    env = make_env(spec.scenario_id, spec.partner, "oracle", ("g1",), profile, config=config)
    rng = np.random.default_rng(spec.agent_seed)
    try:
        options = {"start_perturbation": list(spec.start_perturbation)} if perturbed else None
        env.reset(seed=spec.seed, options=options)
        steps, info = 0, {}
        while env.agents:
            a = np.clip(sigma * rng.standard_normal(11), -1.0, 1.0).astype(np.float32)
            _, _, term, trunc, infos = env.step({"g1": a})
            steps += 1
            info = infos.get("g1", {})
            if any(term.values()) or any(trunc.values()):
                break
        success = bool(info.get("success"))
        return {"success": success, "failure": None if success else info.get("failure") or "timeout", "steps": steps}
    finally:
        env.close()


def _play_one(job) -> dict:
    spec, name, sigma = job
    profile, config, perturbed = CONDITIONS[name]
    return play_env(spec, profile, perturbed, sigma, config)


def play_condition(name: str, specs: list, sigma: float = 0.0, workers: int = 1) -> list[dict]:
    """``play_env`` on every spec under condition ``name``, in ``workers`` processes; outcomes in spec order
    (each episode is seeded by its spec, so the worker count changes no outcome)."""
    return progress_map(_play_one, [(spec, name, sigma) for spec in specs], workers, name)


def progress_map(fn, jobs: list, workers: int, what: str) -> list:
    """``[fn(job) for job in jobs]`` in ``workers`` processes (in this one for 1), in order, printing progress
    to stderr; the item-5 probes' one pool."""
    t0, out = time.time(), []
    with ProcessPoolExecutor(workers) if workers > 1 else _Serial() as pool:
        for k, e in enumerate(pool.map(fn, jobs)):
            out.append(e)
            print(f"  {what}: {k + 1}/{len(jobs)} ({time.time() - t0:.0f} s)", file=sys.stderr, flush=True)
    return out


class _Serial:
    """``map`` in this process: a stand-in for the pool when ``workers`` is 1."""
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    map = staticmethod(map)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenarios", default="all")
    ap.add_argument("--episodes", type=int, default=7, help="train episodes per scenario (whole blocks of 7)")
    ap.add_argument("--sigma", type=float, default=0.0, help="G1 action noise σ (default 0: robot-script)")
    ap.add_argument("--conditions", default=",".join(DEFAULT_CONDITIONS),
                    help=f"comma list of conditions, the first the base (default {','.join(DEFAULT_CONDITIONS)}; "
                         f"valid: {', '.join(CONDITIONS)})")
    ap.add_argument("--workers", type=int, default=1, help="processes (outcomes do not depend on it)")
    ap.add_argument("--out", help="also write every episode's outcome per condition to this JSON file")
    args = ap.parse_args(argv)
    names = [c.strip() for c in args.conditions.split(",")]
    for n in names:
        if n not in CONDITIONS:
            raise SystemExit(f"unknown condition {n!r}; valid: {', '.join(CONDITIONS)}")
    specs = build_manifest_v2(args.scenarios, "train", args.episodes)
    runs = {name: play_condition(name, specs, args.sigma, args.workers) for name in names}
    if args.out:
        with open(args.out, "w") as f:     # per-episode outcomes, so that later probes can pair against them
            json.dump({"episodes_per_scenario": args.episodes, "sigma": args.sigma, "base": names[0],
                       "episodes": [{"scenario": s.scenario_id, "partner": s.partner, "seed": s.seed,
                                     **{name: runs[name][k] for name in names}} for k, s in enumerate(specs)]},
                      f, indent=1)
    print(f"\n{len(specs)} protocol-v2 train episodes ({args.episodes} per scenario), G1 action noise σ = "
          f"{args.sigma:g}; paired against {names[0]!r}\n")
    print(paired_table(runs, names[0], steps=True))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
