"""PCGrad: MAPPO with gradient surgery (Yu et al. 2020) between the reward terms.

**Which gradients conflict, and why.** The team reward is a sum R = progress + tilt + drop (SPEC §4,
``infos[agent]["reward_terms"]``), plus a residual for whatever else the env adds. Each term pulls one
actor's *shared* parameters its own way: progress wants the object moved fast along the path, the tilt
penalty wants slow, level hands, the drop penalty wants conservative grip and posture. Summed into one
advantage, a large term silently overrides the others. So the critic predicts one value per term (a
``heads``-output centralized V(s)), GAE runs per term (by linearity the term advantages sum to the total
one), and for each actor we take one policy gradient per term — the clipped surrogate of that term's
advantage — and project out the conflicting components before summing. We do **not** project across
agents (the G1 and the human share no parameters, so their gradients cannot conflict) and, by default,
not across scenarios: the nine scenarios share the same three objectives, and the terms are what compete
inside every one of them.

Projection: Yu et al.'s pass — for each g_i, over the other terms j in random order, if g_i·g_j < 0
subtract (g_i·g_j / ‖g_j‖²) g_j. With more than two terms that pass can leave g_i in conflict with a term
it was projected against earlier; then g_i is replaced by its exact Euclidean projection onto the cone
{g : g·g_j ≥ 0 for every other j} (small active-set search in the K×K Gram matrix), so every projected
term is non-conflicting with every other term. The entropy bonus is added after surgery; advantages are
scaled by the std of the *total* advantage, keeping the terms' relative sizes.
"""
from __future__ import annotations

import itertools

import numpy as np
import torch
from torch import nn

from hrc_bench_agents.common.algorithm import MultiAgentAlgorithm
from hrc_bench_agents.common.config import TrainConfig
from hrc_bench_agents.common.policy_agent import PolicyAgent, with_shipped_checkpoints
from hrc_bench_agents.common.trainer import run_training

NAME = "pcgrad"


def _cone_projection(G: np.ndarray, i: int, others: list[int]) -> np.ndarray:
    """Coefficients c with g' = Σ c_k g_k the projection of g_i onto {g: g·g_j ≥ 0, j ∈ others}."""
    K = G.shape[0]
    best, best_d = None, np.inf
    for r in range(len(others) + 1):
        for S in itertools.combinations(others, r):
            c = np.zeros(K)
            c[i] = 1.0
            if S:
                S = list(S)
                lam = np.linalg.lstsq(G[np.ix_(S, S)], G[S, i], rcond=None)[0]
                if np.any(lam < -1e-12):
                    continue
                c[S] -= lam
            dots = c @ G[:, others] if others else np.zeros(0)
            if np.all(dots >= -1e-9 * max(1.0, np.abs(G).max())):
                d = (c - np.eye(K)[i]) @ G @ (c - np.eye(K)[i])
                if d < best_d:
                    best, best_d = c, d
    return best if best is not None else np.zeros(K)   # 0 is always in the cone


def pcgrad_coefficients(G: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """(K, K) C with projected g'_i = Σ_k C[i, k] g_k, from the Gram matrix G[i, j] = g_i·g_j."""
    K = G.shape[0]
    C = np.eye(K)
    live = [j for j in range(K) if G[j, j] > 1e-12 * max(1.0, float(np.max(np.diag(G))))]
    for i in live:
        others = [j for j in live if j != i]
        c = np.eye(K)[i]
        for j in rng.permutation(others):
            dot = c @ G[:, j]
            if dot < 0:
                c = c - dot / G[j, j] * np.eye(K)[j]
        if others and np.any(c @ G[:, others] < -1e-9 * max(1.0, np.abs(G).max())):
            c = _cone_projection(G, i, others)
        C[i] = c
    return C


def pcgrad(grads: list[torch.Tensor], rng: np.random.Generator) -> tuple[list[torch.Tensor], torch.Tensor]:
    """Project a list of flat gradients; returns (projected gradients, their sum)."""
    Gm = torch.stack(grads)
    G = (Gm @ Gm.T).double().numpy()
    C = torch.as_tensor(pcgrad_coefficients(G, rng), dtype=Gm.dtype)
    projected = C @ Gm
    return list(projected), projected.sum(0)


class PCGrad(MultiAgentAlgorithm):
    name = NAME
    centralized = True

    def value_heads(self) -> int:
        return len(self.cfg.reward_terms) + 1     # named terms + residual

    def term_advantages(self, buf, agent) -> torch.Tensor:
        """(T·N, K) per-term advantages divided by the std of their sum (mean of the sum removed)."""
        adv = buf.flat(buf.advantages[agent])
        rows = buf.acted_rows(agent)
        total = adv[rows].sum(-1)
        if self.cfg.normalize_advantage:
            adv = (adv - total.mean() / adv.shape[1]) / (total.std() + 1e-8)
        return torch.where(rows[:, None], adv, torch.zeros_like(adv))   # 0 where another policy acted

    def update_actors(self, buf):
        cfg, info = self.cfg, {}
        for a in self.agents:
            actor, opt = self.actors[a], self.actor_opts[a]
            params = [p for p in actor.parameters() if p.requires_grad]
            obs, act, old = buf.flat(buf.obs[a]), buf.flat(buf.actions[a]), buf.flat(buf.logp[a])
            adv = self.term_advantages(buf, a)
            sums, n = {}, 0
            for _ in range(cfg.epochs):
                for idx in buf.minibatches(cfg.num_minibatches, self.generator):
                    d = actor.dist(obs[idx])
                    ratio = torch.exp(d.log_prob(act[idx]).sum(-1) - old[idx])
                    clipped = ratio.clamp(1 - cfg.clip, 1 + cfg.clip)
                    grads, losses = [], []
                    for k in range(self.heads):
                        ak = adv[idx, k]
                        lk = -torch.min(ratio * ak, clipped * ak).mean()
                        gk = torch.autograd.grad(lk, params, retain_graph=True, allow_unused=True)
                        grads.append(torch.cat([(torch.zeros_like(p) if g is None else g).reshape(-1)
                                                for p, g in zip(params, gk)]))
                        losses.append(lk.item())
                    _, g_sum = pcgrad(grads, self.rng)
                    entropy = d.entropy().sum(-1).mean()
                    g_ent = torch.autograd.grad(-cfg.entropy_coef * entropy, params, allow_unused=True)
                    opt.zero_grad()
                    off = 0
                    for p, ge in zip(params, g_ent):
                        p.grad = g_sum[off:off + p.numel()].view_as(p).clone()
                        if ge is not None:
                            p.grad += ge
                        off += p.numel()
                    nn.utils.clip_grad_norm_(params, cfg.max_grad_norm)
                    opt.step()
                    G = torch.stack(grads)
                    conflicts = int(((G @ G.T) < 0).sum().item()) // 2
                    step = {"policy_loss": sum(losses) - cfg.entropy_coef * entropy.item(),
                            "entropy": entropy.item(), "conflicting_pairs": conflicts}
                    for k, lk in enumerate(losses):
                        step[f"term_loss/{(*cfg.reward_terms, 'residual')[k]}"] = lk
                    for k, v in step.items():
                        sums[k] = sums.get(k, 0.0) + v
                    n += 1
            info.update({f"{a}/{k}": v / max(n, 1) for k, v in sums.items()})
        return info


def train(cfg: TrainConfig, env_fns, out_dir=None, resume=None, progress=True):
    """Train PCGrad on the sub-envs ``env_fns`` (see ``common.trainer.run_training``)."""
    return run_training(PCGrad, NAME, cfg, env_fns, out_dir, resume, progress)


@with_shipped_checkpoints(NAME)
def load(checkpoint: str | None = None, **kwargs) -> PolicyAgent:
    """Agent factory (entry point ``hrc_bench.agents: pcgrad``)."""
    return PolicyAgent.from_checkpoint(NAME, checkpoint, **kwargs)
