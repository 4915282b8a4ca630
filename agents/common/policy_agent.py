"""The evaluation-time agent of every learner: a checkpoint's actors, deterministic, decentralized."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch

from .config import TrainConfig
from .networks import GaussianActor
from .trainer import load_checkpoint

OBS_DIM, ACT_DIM = 210, 11
#: the committed, evaluation-only checkpoints (``<agent>-s<train seed>.pt``), shipped as package data
CHECKPOINTS = Path(__file__).resolve().parents[1] / "checkpoints"


def shipped_checkpoint(name: str, train_seed: int = 0, track: str | None = None) -> str | None:
    """Path of the committed checkpoint of ``name`` trained with ``train_seed`` (on training ``track``, kept in
    ``checkpoints/<track>/``; None: the checkpoints outside any track), or None if none ships."""
    path = (CHECKPOINTS / track if track else CHECKPOINTS) / f"{name}-s{int(train_seed)}.pt"
    return str(path) if path.is_file() else None


def with_shipped_checkpoints(name: str):
    """Decorator of an agent factory: gives it ``default_checkpoint(train_seed, track=None)`` (see
    ``hrc_bench.evaluation.episode.default_checkpoint``), so ``hrc-bench evaluate --agent NAME [--track T]``
    scores the committed checkpoint; the factory itself still builds an untrained agent when called without one."""
    def attach(factory):
        factory.default_checkpoint = lambda train_seed=0, track=None: shipped_checkpoint(name, train_seed, track)
        return factory
    return attach


class PolicyAgent:
    """Acts with each controlled agent's actor mean μ(o_i), clipped to [-1, 1]; ``reset`` does nothing.

    Each output depends on that agent's own observation only. With no checkpoint the actors keep their
    (seeded) initialisation and ``config["untrained"]`` is True.

    ``controls`` defaults to ``("g1",)``: the benchmark scores the robot's policy with the held-out test
    partners, so a MARL checkpoint's human actor (a trained partner) is left out unless asked for with
    ``controls=("g1", "human")``.
    """

    def __init__(self, name: str, actors: dict[str, GaussianActor], config: dict, untrained: bool = False):
        self.id = f"{name}-v0"
        self.controls = tuple(actors)
        self.actors = actors
        self.config = dict(config, untrained=untrained)
        for m in actors.values():
            m.eval()

    @classmethod
    def from_checkpoint(cls, name: str, checkpoint: str | None = None, *, controls=None, seed: int = 0,
                        **_ignored) -> "PolicyAgent":
        controls = tuple(controls) if controls else ("g1",)
        if checkpoint is None:
            cfg = TrainConfig(agent=name, learners=controls, seed=seed)
            torch.manual_seed(seed)
            actors = {a: GaussianActor(OBS_DIM, ACT_DIM, cfg.hidden) for a in cfg.learners}
            return cls(name, actors, {"checkpoint": None, "train_config": cfg.to_dict()}, untrained=True)
        ckpt = load_checkpoint(checkpoint, name)
        cfg = json.loads(ckpt["config_json"])
        actors = {}
        missing = [a for a in controls if a not in ckpt["controls"]]
        if missing:
            raise ValueError(f"checkpoint {checkpoint} has no actor for {missing}; it has {list(ckpt['controls'])}")
        for a in controls:
            m = GaussianActor(OBS_DIM, ACT_DIM, tuple(cfg["hidden"]))
            m.load_state_dict(ckpt["actors"][a])
            actors[a] = m
        return cls(name, actors, {"checkpoint": str(checkpoint), "global_step": ckpt["global_step"],
                                  "train_config": cfg})

    def reset(self, seed: int) -> None:
        pass

    @torch.no_grad()
    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        out = {}
        for a in self.controls:
            o = torch.as_tensor(np.asarray(observations[a], dtype=np.float32)).reshape(1, -1)
            out[a] = self.actors[a](o, deterministic=True)[0].clamp(-1.0, 1.0).numpy().astype(np.float32)
        return out
