"""IPPO: independent PPO. Each learner has its own actor and its own critic V(o_i) on its own observation;
nothing is shared or centralized (de Witt et al. 2020). Both agents learn at the same time from the
same rollout, each maximising its own advantage.
"""
from __future__ import annotations

from hrc_bench_agents.common.algorithm import MultiAgentAlgorithm
from hrc_bench_agents.common.config import TrainConfig
from hrc_bench_agents.common.policy_agent import PolicyAgent, with_shipped_checkpoints
from hrc_bench_agents.common.trainer import run_training

NAME = "ippo"


class IPPO(MultiAgentAlgorithm):
    name = NAME
    centralized = False

    # actors: MultiAgentAlgorithm.update_actors — simultaneous, independent PPO epochs


def train(cfg: TrainConfig, env_fns, out_dir=None, resume=None, progress=True):
    """Train IPPO on the sub-envs ``env_fns`` (see ``common.trainer.run_training``)."""
    return run_training(IPPO, NAME, cfg, env_fns, out_dir, resume, progress)


@with_shipped_checkpoints(NAME)
def load(checkpoint: str | None = None, **kwargs) -> PolicyAgent:
    """Agent factory (entry point ``hrc_bench.agents: ippo``)."""
    return PolicyAgent.from_checkpoint(NAME, checkpoint, **kwargs)
