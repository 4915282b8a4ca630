"""HAPPO: heterogeneous-agent PPO (Kuba et al. 2022), sequential updates with the ratio product.

Each iteration draws a random order of the learners. Agent i_m (m-th in the order) maximises the clipped
surrogate of M · A, where A is the shared centralized advantage and

    M(s, a) = Π_{j < m}  π_new^{i_j}(a^{i_j} | o^{i_j}) / π_old^{i_j}(a^{i_j} | o^{i_j})

is the product of the ratios of the agents already updated this iteration (evaluated on the whole batch
after each update, without gradient). The critic (V(s) by default) is trained after the actors. With one
learner, M ≡ 1 and HAPPO is PPO.
"""
from __future__ import annotations

import torch

from hrc_bench_agents.common.algorithm import MultiAgentAlgorithm
from hrc_bench_agents.common.config import TrainConfig
from hrc_bench_agents.common.policy_agent import PolicyAgent, with_shipped_checkpoints
from hrc_bench_agents.common.trainer import run_training

NAME = "happo"


class HAPPO(MultiAgentAlgorithm):
    name = NAME
    centralized = True

    def __init__(self, cfg, *args, **kw):
        super().__init__(cfg, *args, **kw)
        self.last_order: list[str] = []
        self.last_factors: dict[str, torch.Tensor] = {}   #: {agent: (T·N,) M used for that agent}

    def agent_step(self, agent, buf, adv, factor):
        """Update one agent given the factor M of the agents before it; returns its loss stats."""
        return self.ppo_epochs(agent, buf, adv, weight=factor)

    def update_actors(self, buf):
        order = [self.agents[i] for i in self.rng.permutation(len(self.agents))]
        adv = self.policy_advantage(buf, self.agents[0])    # centralized: the same for every agent
        factor = torch.ones_like(adv)
        info, self.last_order, self.last_factors = {}, order, {}
        for a in order:
            self.last_factors[a] = factor.clone()
            own = torch.where(buf.acted_rows(a), adv, torch.zeros_like(adv))   # 0 where another policy acted for a
            info.update(self.agent_step(a, buf, own, factor))
            with torch.no_grad():
                obs, act = buf.flat(buf.obs[a]), buf.flat(buf.actions[a])
                new_logp = self.actors[a].log_prob(obs, act)
                ratio = torch.exp(new_logp - buf.flat(buf.logp[a]))
                # where another policy acted for agent a (a scripted partner), its update changed nothing
                factor = factor * torch.where(buf.acted_rows(a), ratio, torch.ones_like(ratio))
        info["happo/factor_mean"] = float(factor.mean())
        return info


def train(cfg: TrainConfig, env_fns, out_dir=None, resume=None, progress=True):
    """Train HAPPO on the sub-envs ``env_fns`` (see ``common.trainer.run_training``)."""
    return run_training(HAPPO, NAME, cfg, env_fns, out_dir, resume, progress)


@with_shipped_checkpoints(NAME)
def load(checkpoint: str | None = None, **kwargs) -> PolicyAgent:
    """Agent factory (entry point ``hrc_bench.agents: happo``)."""
    return PolicyAgent.from_checkpoint(NAME, checkpoint, **kwargs)
