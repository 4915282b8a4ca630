"""MAPPO: PPO for each learner's own actor with one centralized critic (Yu et al. 2022).

The critic sees the global state s = [o_g1, o_human] (``critic="V(s)"``, default) or s and the joint
action (``critic="V(s,a)"``, the paper's variant); its GAE advantage is shared by both actors, which are
updated simultaneously and independently from the same batch. Value normalisation is on by default.
"""
from __future__ import annotations

from hrc_bench_agents.common.algorithm import MultiAgentAlgorithm
from hrc_bench_agents.common.config import TrainConfig
from hrc_bench_agents.common.policy_agent import PolicyAgent, with_shipped_checkpoints
from hrc_bench_agents.common.trainer import run_training

NAME = "mappo"


class MAPPO(MultiAgentAlgorithm):
    name = NAME
    centralized = True

    # actors: MultiAgentAlgorithm.update_actors — simultaneous, independent PPO epochs


def train(cfg: TrainConfig, env_fns, out_dir=None, resume=None, progress=True):
    """Train MAPPO on the sub-envs ``env_fns`` (see ``common.trainer.run_training``)."""
    return run_training(MAPPO, NAME, cfg, env_fns, out_dir, resume, progress)


@with_shipped_checkpoints(NAME)
def load(checkpoint: str | None = None, **kwargs) -> PolicyAgent:
    """Agent factory (entry point ``hrc_bench.agents: mappo``)."""
    return PolicyAgent.from_checkpoint(NAME, checkpoint, **kwargs)
