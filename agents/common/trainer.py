"""The generic training loop: rollout → ``algorithm.update`` → TensorBoard → periodic checkpoint (and one at
25, 50 and 75 % of the budget, :func:`checkpoint_due`).

Checkpoint file (``torch.save`` of a dict, written atomically via ``<path>.tmp`` + ``os.replace``)::

    format       "hrc-bench-checkpoint/1"
    agent        algorithm name ("happo", …);  id  "happo-v0"
    controls     tuple of learners, e.g. ("g1", "human")
    config_json  TrainConfig as a JSON string (also in <out>/config.json)
    actors       {agent: GaussianActor state dict}          ← all the evaluation-time agent needs
    algorithm    the learner's full state (critics, value norms, optimisers, its RNGs)
    iteration, global_step, rng {torch, numpy, python}
"""
from __future__ import annotations

import json
import os
import random
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import torch

from hrc_bench.env.timing import HostProbe
from hrc_bench.errors import HRCError

from .buffer import RolloutBuffer
from .config import TrainConfig, learning_rate
from .rollout import EpisodeStats, collect, make_vec_env

FORMAT = "hrc-bench-checkpoint/1"


class CheckpointError(HRCError, ValueError):
    """A checkpoint file that is not an hrc-bench checkpoint, or belongs to another agent."""


@dataclass
class TrainResult:
    """What ``train()`` returns: per-iteration logs, the last checkpoint written, the step counter."""

    history: list[dict] = field(default_factory=list)
    checkpoint: str | None = None
    global_step: int = 0
    iteration: int = 0


MILESTONES = (0.25, 0.5, 0.75)
"""Fractions of ``total_steps`` at which a checkpoint is always kept (with the last one, a track's learning
curve in evaluation SR: docs/TRAINING.md, "Tracks")."""


def checkpoint_due(cfg: TrainConfig, iteration: int, global_step: int) -> bool:
    """Whether the iteration that just brought the step counter to ``global_step`` writes a checkpoint: every
    ``cfg.checkpoint_every`` iterations, and at the first iteration boundary at or past each of
    :data:`MILESTONES` of ``cfg.total_steps``."""
    before = global_step - cfg.batch_size
    return iteration % cfg.checkpoint_every == 0 or any(
        before < f * cfg.total_steps <= global_step for f in MILESTONES)


def atomic_save(obj, path: str | os.PathLike) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)


def load_checkpoint(path: str | os.PathLike, agent: str | None = None) -> dict:
    """Read a checkpoint; ``agent`` checks that it was written by that algorithm."""
    ckpt = torch.load(path, map_location="cpu", weights_only=False)
    if not isinstance(ckpt, dict) or ckpt.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not an hrc-bench checkpoint (expected format {FORMAT!r})")
    if agent is not None and ckpt["agent"] != agent:
        raise CheckpointError(f"{path} holds a {ckpt['agent']!r} agent, not {agent!r}")
    return ckpt


def rng_state() -> dict:
    return {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate()}


def set_rng_state(s: dict) -> None:
    torch.set_rng_state(s["torch"])
    np.random.set_state(s["numpy"])
    random.setstate(s["python"])


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


class TBWriter:
    """TensorBoard SummaryWriter, or nothing when there is no output directory."""

    def __init__(self, out_dir: Path | None):
        self.tb = None
        if out_dir is not None:
            from torch.utils.tensorboard import SummaryWriter
            self.tb = SummaryWriter(log_dir=str(out_dir / "tb"))

    def log(self, scalars: dict, step: int) -> None:
        if self.tb is not None:
            for k, v in scalars.items():
                self.tb.add_scalar(k, v, step)

    def close(self) -> None:
        if self.tb is not None:
            self.tb.close()


def make_checkpoint(name: str, cfg: TrainConfig, actors: dict, algo_state: dict, iteration: int,
                    global_step: int) -> dict:
    return {"format": FORMAT, "agent": name, "id": f"{name}-v0", "controls": tuple(cfg.learners),
            "config_json": json.dumps(cfg.to_dict()), "actors": actors, "algorithm": algo_state,
            "iteration": iteration, "global_step": global_step, "rng": rng_state()}


def resume_config(cfg: TrainConfig, resume: str | None, name: str) -> tuple[TrainConfig, dict | None]:
    """The config to continue with: the checkpoint's, with this run's ``total_steps``, ``workers``, ``backend``,
    ``ray_address`` and ``checkpoint_every`` (where the envs run may change between a run and its resumption)."""
    if resume is None:
        return cfg, None
    ckpt = load_checkpoint(resume, name)
    old = TrainConfig.from_dict(json.loads(ckpt["config_json"]))
    return old.replace(total_steps=cfg.total_steps, workers=cfg.workers, backend=cfg.backend,
                       ray_address=cfg.ray_address, checkpoint_every=cfg.checkpoint_every), ckpt


def run_training(algo_cls, name: str, cfg: TrainConfig, env_fns: list[Callable], out_dir: str | None = None,
                 resume: str | None = None, progress: bool = True) -> TrainResult:
    """Train ``algo_cls`` (a :class:`MultiAgentAlgorithm`) on the sub-envs ``env_fns``.

    ``cfg.total_steps`` counts environment steps over all sub-envs; training stops at the first iteration
    boundary at or past it. ``resume`` continues a checkpoint: weights, optimisers, value norms, RNGs,
    iteration and step counter (the sub-envs restart from fresh episodes).
    """
    cfg, ckpt = resume_config(cfg.replace(agent=name, num_envs=len(env_fns)), resume, name)
    seed_everything(cfg.seed)
    out = Path(out_dir) if out_dir is not None else None
    algo = algo_cls(cfg)
    result = TrainResult()
    if ckpt is not None:
        algo.load_state_dict(ckpt["algorithm"])
        result.iteration, result.global_step = ckpt["iteration"], ckpt["global_step"]
        set_rng_state(ckpt["rng"])
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "config.json").write_text(json.dumps(cfg.to_dict(), indent=2))
    vec = make_vec_env(env_fns, cfg, seed=cfg.seed + 7919 * result.iteration)
    if tuple(vec.agents) != tuple(cfg.learners):
        vec.close()
        raise HRCError(f"the envs expose agents {tuple(vec.agents)} but the config trains {tuple(cfg.learners)}")
    writer = TBWriter(out)
    probe = HostProbe()                 # the host's speed, logged beside perf/collect_s (rates hours apart)
    scripted = {"human": range(cfg.scripted_partner_envs)} if cfg.scripted_partner_envs else None
    buf = RolloutBuffer(cfg.rollout_steps, vec.num_envs, algo.agents, algo.obs_dim, algo.act_dim, algo.heads,
                        inactive=scripted)
    k = cfg.scripted_partner_envs
    stats = EpisodeStats(vec.num_envs, {"scripted_partner": list(range(k)),
                                        "learned_human": list(range(k, vec.num_envs))} if k else None)
    term_names = tuple(cfg.reward_terms)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=cfg.total_steps, initial=min(result.global_step, cfg.total_steps), unit="step",
                   desc=name, dynamic_ncols=True)

    def save() -> str:
        state = make_checkpoint(name, cfg, {a: m.state_dict() for a, m in algo.actors.items()},
                                algo.state_dict(), result.iteration, result.global_step)
        path = out / "checkpoints" / f"iter_{result.iteration:06d}.pt"
        atomic_save(state, path)
        atomic_save(state, out / "checkpoint_last.pt")
        return str(path)

    try:
        obs = vec.reset()
        while result.global_step < cfg.total_steps:
            t0 = time.perf_counter()
            lr = learning_rate(cfg, result.global_step)
            algo.set_lr(lr)
            obs = collect(vec, algo, buf, obs, stats, term_names)
            t1 = time.perf_counter()
            info = algo.update(buf)
            t2 = time.perf_counter()
            info["perf/host_probe_us"] = probe.measure()
            result.global_step += cfg.batch_size
            result.iteration += 1
            info.update(stats.pop())
            info.update({"train/lr": lr, "perf/collect_s": t1 - t0, "perf/update_s": t2 - t1,
                         "perf/steps_per_s": cfg.batch_size / (t2 - t0), "train/iteration": result.iteration,
                         "train/reward_per_step": float(buf.rewards.mean())})
            writer.log(info, result.global_step)
            result.history.append(dict(info, global_step=result.global_step))
            if bar is not None:
                bar.update(min(cfg.batch_size, cfg.total_steps - bar.n))
                if "episode/return" in info:
                    bar.set_postfix(ret=f"{info['episode/return']:.3g}")
            if out is not None and checkpoint_due(cfg, result.iteration, result.global_step):
                result.checkpoint = save()
        if out is not None and (result.checkpoint is None or not result.checkpoint.endswith(
                f"iter_{result.iteration:06d}.pt")):
            result.checkpoint = save()
    finally:
        if bar is not None:
            bar.close()
        probe.close()
        writer.close()
        vec.close()
    return result


def export_policy(src: str | os.PathLike, dst: str | os.PathLike) -> dict:
    """Write an evaluation-only copy of a checkpoint: the actors, the config and the step counter, without
    critics, optimiser state and RNGs (what gets committed under ``agents/checkpoints/``). It loads with
    the same agent factories; it cannot resume training."""
    ckpt = load_checkpoint(src)
    slim = {k: ckpt[k] for k in ("format", "agent", "id", "controls", "config_json", "actors", "iteration",
                                 "global_step")}
    slim["exported_from"] = os.path.basename(str(src))
    tmp = f"{dst}.tmp"
    os.makedirs(os.path.dirname(os.path.abspath(dst)), exist_ok=True)
    torch.save(slim, tmp)
    os.replace(tmp, dst)
    return slim
