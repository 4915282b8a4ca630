"""What every multi-agent learner here shares: actors (one per learner, nothing shared), critics with
value normalisation, optimisers, GAE, the PPO clipped-surrogate epoch and the critic regression.

An algorithm file subclasses :class:`MultiAgentAlgorithm` once and writes ``update_actors``; IPPO also
switches the critic to local. Nothing here knows about environments: see ``rollout.collect``.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn

from .buffer import RolloutBuffer
from .config import TrainConfig
from .gae import gae
from .networks import Critic, GaussianActor
from .valuenorm import ValueNorm

OBS_DIM, ACT_DIM = 210, 11


class MultiAgentAlgorithm:
    """Base of IPPO / MAPPO / HAPPO / HATRPO / PCGrad.

    Critics: ``centralized = True`` gives one critic on the global state s (``cfg.critic == "V(s)"``) or on
    s and the joint action (``"V(s,a)"``), its advantage shared by every learner; ``centralized = False``
    gives each learner its own V(o_i) (IPPO). ``heads`` > 1 makes the critic predict one value per reward
    term (PCGrad).
    """

    name = "base"
    centralized = True

    def __init__(self, cfg: TrainConfig, obs_dim: int = OBS_DIM, act_dim: int = ACT_DIM):
        self.cfg = cfg
        self.agents = tuple(cfg.learners)
        self.obs_dim, self.act_dim = obs_dim, act_dim
        self.heads = self.value_heads()
        self.actors = nn.ModuleDict({a: GaussianActor(obs_dim, act_dim, cfg.hidden, cfg.init_log_std)
                                     for a in self.agents})
        n = len(self.agents)
        if self.centralized:
            in_dim = n * obs_dim + (n * act_dim if cfg.critic == "V(s,a)" else 0)
            keys = ["central"]
        else:
            in_dim, keys = obs_dim, list(self.agents)
        self.critics = nn.ModuleDict({k: Critic(in_dim, self.heads, cfg.hidden) for k in keys})
        self.value_norms = nn.ModuleDict({k: ValueNorm(self.heads, enabled=cfg.value_norm) for k in keys})
        self.actor_opts = {a: self.make_actor_optimizer(self.actors[a]) for a in self.agents}
        self.critic_opts = {k: torch.optim.Adam(self.critics[k].parameters(), lr=cfg.lr,
                                                weight_decay=cfg.weight_decay) for k in keys}
        self.generator = torch.Generator().manual_seed(cfg.seed)
        self.rng = np.random.default_rng(cfg.seed)

    # -- hooks ----------------------------------------------------------------------------------------
    def value_heads(self) -> int:
        return 1

    def make_actor_optimizer(self, actor: nn.Module):
        return torch.optim.Adam(actor.parameters(), lr=self.cfg.lr, weight_decay=self.cfg.weight_decay)

    def update_actors(self, buf: RolloutBuffer) -> dict[str, float]:
        """Default: every actor takes its PPO epochs at once, independently, on its own advantage (IPPO,
        MAPPO). HAPPO, HATRPO and PCGrad override this."""
        info = {}
        for a in self.agents:
            info.update(self.ppo_epochs(a, buf, self.policy_advantage(buf, a)))
        return info

    # -- acting ---------------------------------------------------------------------------------------
    def critic_key(self, agent: str) -> str:
        return "central" if self.centralized else agent

    def critic_inputs(self, obs: dict[str, torch.Tensor], actions: dict[str, torch.Tensor] | None):
        """{critic key: input (…, in_dim)} from per-agent observations (and actions for V(s, a))."""
        if not self.centralized:
            return {a: obs[a] for a in self.agents}
        x = [obs[a] for a in self.agents]
        if self.cfg.critic == "V(s,a)":
            x += [actions[a] for a in self.agents]
        return {"central": torch.cat(x, dim=-1)}

    def _values(self, obs, actions) -> dict[str, torch.Tensor]:
        inputs = self.critic_inputs(obs, actions)
        out = {k: self.value_norms[k].denormalize(self.critics[k](x)) for k, x in inputs.items()}
        return {a: out[self.critic_key(a)] for a in self.agents}

    @torch.no_grad()
    def act(self, obs: dict[str, torch.Tensor]):
        """Sample each learner's action from its own observation; returns (actions, logp, values)."""
        actions, logp = {}, {}
        for a in self.agents:
            d = self.actors[a].dist(obs[a])
            actions[a] = d.sample()
            logp[a] = d.log_prob(actions[a]).sum(-1)
        return actions, logp, self._values(obs, actions)

    @torch.no_grad()
    def value(self, obs: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
        """V of ``obs`` (denormalised); for V(s, a) the joint action is sampled from the current policies."""
        actions = {a: self.actors[a](obs[a]) for a in self.agents} if self.cfg.critic == "V(s,a)" else None
        return self._values(obs, actions)

    # -- learning -------------------------------------------------------------------------------------
    def set_lr(self, lr: float) -> None:
        for opt in list(self.actor_opts.values()) + list(self.critic_opts.values()):
            for g in ([] if opt is None else opt.param_groups):
                g["lr"] = lr

    def compute_advantages(self, buf: RolloutBuffer) -> None:
        rewards = buf.terms if self.heads > 1 else buf.rewards[..., None]
        for a in self.agents:
            buf.advantages[a], buf.returns[a] = gae(rewards, buf.values[a], buf.next_values[a], buf.terminated,
                                                    buf.truncated, self.cfg.gamma, self.cfg.gae_lambda)

    def policy_advantage(self, buf: RolloutBuffer, agent: str) -> torch.Tensor:
        """(T × N,) the advantage an actor maximises: summed over heads, standardised over the rows where the
        agent acted (:meth:`RolloutBuffer.acted_rows`) and 0 on the others, which so give its actor no
        gradient from the surrogate (with one learner, or no scripted-partner sub-env, every row)."""
        adv = buf.flat(buf.advantages[agent]).sum(-1)
        rows = buf.acted_rows(agent)
        if self.cfg.normalize_advantage:
            own = adv[rows]
            adv = (adv - own.mean()) / (own.std() + 1e-8)
        return torch.where(rows, adv, torch.zeros_like(adv))

    def update(self, buf: RolloutBuffer) -> dict[str, float]:
        """One iteration's learning from a full buffer: GAE, actors (subclass), then critics."""
        self.compute_advantages(buf)
        info = self.update_actors(buf)
        info.update(self.update_critics(buf))
        return info

    def ppo_loss(self, agent: str, obs, actions, old_logp, adv, weight=None):
        """Clipped surrogate − entropy bonus of one minibatch; ``weight`` multiplies the advantage (HAPPO)."""
        d = self.actors[agent].dist(obs)
        logp = d.log_prob(actions).sum(-1)
        ratio = torch.exp(logp - old_logp)
        a = adv if weight is None else adv * weight
        surr = torch.min(ratio * a, ratio.clamp(1 - self.cfg.clip, 1 + self.cfg.clip) * a).mean()
        entropy = d.entropy().sum(-1).mean()
        with torch.no_grad():
            kl = ((ratio - 1) - (logp - old_logp)).mean()
        return -surr - self.cfg.entropy_coef * entropy, {"surrogate": -surr.item(), "entropy": entropy.item(),
                                                         "approx_kl": kl.item()}

    def ppo_epochs(self, agent: str, buf: RolloutBuffer, adv: torch.Tensor, weight=None) -> dict[str, float]:
        """``cfg.epochs`` × ``cfg.num_minibatches`` clipped-surrogate steps on one learner's actor."""
        obs, act, old = buf.flat(buf.obs[agent]), buf.flat(buf.actions[agent]), buf.flat(buf.logp[agent])
        actor, opt, sums, n = self.actors[agent], self.actor_opts[agent], {}, 0
        for _ in range(self.cfg.epochs):
            for idx in buf.minibatches(self.cfg.num_minibatches, self.generator):
                loss, info = self.ppo_loss(agent, obs[idx], act[idx], old[idx], adv[idx],
                                           None if weight is None else weight[idx])
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(actor.parameters(), self.cfg.max_grad_norm)
                opt.step()
                info["policy_loss"] = loss.item()
                for k, v in info.items():
                    sums[k] = sums.get(k, 0.0) + v
                n += 1
        return {f"{agent}/{k}": v / max(n, 1) for k, v in sums.items()}

    def update_critics(self, buf: RolloutBuffer) -> dict[str, float]:
        """Regress each critic on its (normalised) GAE returns, ``epochs`` × ``num_minibatches`` steps."""
        obs = {a: buf.flat(buf.obs[a]) for a in self.agents}
        actions = {a: buf.flat(buf.actions[a]) for a in self.agents}
        inputs = self.critic_inputs(obs, actions)
        out = {}
        for key, x in inputs.items():
            agent = self.agents[0] if key == "central" else key
            ret = buf.flat(buf.returns[agent])
            # a local critic V(o_i) learns from its agent's own rows; the central one from every row
            rows = torch.ones_like(ret[..., 0], dtype=torch.bool) if key == "central" else buf.acted_rows(agent)
            vn, critic, opt = self.value_norms[key], self.critics[key], self.critic_opts[key]
            vn.update(ret[rows])
            target = vn.normalize(ret)
            total, n = 0.0, 0
            for _ in range(self.cfg.epochs):
                for idx in buf.minibatches(self.cfg.num_minibatches, self.generator):
                    idx = idx[rows[idx]]
                    if idx.numel() == 0:
                        continue
                    loss = self.cfg.value_coef * (critic(x[idx]) - target[idx]).pow(2).mean()
                    opt.zero_grad()
                    loss.backward()
                    nn.utils.clip_grad_norm_(critic.parameters(), self.cfg.max_grad_norm)
                    opt.step()
                    total, n = total + loss.item(), n + 1
            out[f"critic/{key}/value_loss"] = total / max(n, 1)
        return out

    # -- state ----------------------------------------------------------------------------------------
    def state_dict(self) -> dict:
        return {"actors": {a: m.state_dict() for a, m in self.actors.items()},
                "critics": {k: m.state_dict() for k, m in self.critics.items()},
                "value_norms": {k: m.state_dict() for k, m in self.value_norms.items()},
                "actor_opts": {a: (o.state_dict() if o is not None else None) for a, o in self.actor_opts.items()},
                "critic_opts": {k: o.state_dict() for k, o in self.critic_opts.items()},
                "generator": self.generator.get_state(), "rng": self.rng.bit_generator.state}

    def load_state_dict(self, sd: dict) -> None:
        for a, m in self.actors.items():
            m.load_state_dict(sd["actors"][a])
        for k, m in self.critics.items():
            m.load_state_dict(sd["critics"][k])
            self.value_norms[k].load_state_dict(sd["value_norms"][k])
            self.critic_opts[k].load_state_dict(sd["critic_opts"][k])
        for a, o in self.actor_opts.items():
            if o is not None and sd["actor_opts"].get(a) is not None:
                o.load_state_dict(sd["actor_opts"][a])
        self.generator.set_state(sd["generator"])
        self.rng.bit_generator.state = sd["rng"]
