"""HATRPO: heterogeneous-agent TRPO (Kuba et al. 2022), HAPPO's sequence with a trust-region step.

Same random order and ratio product M as HAPPO. Agent i_m's step maximises the surrogate
L(θ) = E[M · π_θ(a|o) / π_old(a|o) · A] subject to mean KL(π_old ‖ π_θ) ≤ δ (``kl_threshold``):

1. g = ∇L at θ_old; F = Fisher of the mean KL (Hessian-vector products, damping ``cg_damping``);
2. x ≈ F⁻¹ g by ``cg_iters`` conjugate-gradient iterations; full step β x with β = √(2δ / xᵀFx);
3. backtracking line search: try θ_old + c^k β x for k = 0 … ``line_search_steps``−1 (c =
   ``backtrack_coef``), accept the first with KL ≤ δ and improvement ≥ ``accept_ratio`` × expected;
   if none is accepted, keep θ_old.

One full-batch step per agent per iteration (no epochs, no entropy bonus). The critic is trained with Adam
as in HAPPO.
"""
from __future__ import annotations

import torch
from torch.nn.utils import parameters_to_vector, vector_to_parameters

from hrc_bench_agents.common.config import TrainConfig
from hrc_bench_agents.common.networks import gaussian_kl
from hrc_bench_agents.common.policy_agent import PolicyAgent, with_shipped_checkpoints
from hrc_bench_agents.common.trainer import run_training
from hrc_bench_agents.happo import HAPPO

NAME = "hatrpo"


def conjugate_gradient(Avp, b: torch.Tensor, iters: int = 10, tol: float = 1e-10) -> torch.Tensor:
    """Solve A x = b for symmetric positive-definite A given as ``Avp(v) = A v``."""
    x = torch.zeros_like(b)
    r, p = b.clone(), b.clone()
    rr = r @ r
    for _ in range(iters):
        Ap = Avp(p)
        alpha = rr / (p @ Ap + 1e-12)
        x += alpha * p
        r -= alpha * Ap
        rr_new = r @ r
        if rr_new < tol:
            break
        p = r + (rr_new / rr) * p
        rr = rr_new
    return x


class HATRPO(HAPPO):
    name = NAME

    def __init__(self, cfg, *args, **kw):
        super().__init__(cfg, *args, **kw)
        self.last_kl: dict[str, float] = {}       #: mean KL(old ‖ new) of each agent's accepted step
        self.last_accepted: dict[str, bool] = {}

    def make_actor_optimizer(self, actor):
        return None   # the actor moves by the trust-region step, not by Adam

    def set_lr(self, lr):
        for opt in self.critic_opts.values():
            for g in opt.param_groups:
                g["lr"] = lr

    def agent_step(self, agent, buf, adv, factor):
        cfg, actor = self.cfg, self.actors[agent]
        params = [p for p in actor.parameters() if p.requires_grad]
        obs, act = buf.flat(buf.obs[agent]), buf.flat(buf.actions[agent])
        old_logp = buf.flat(buf.logp[agent])
        w_adv = factor * adv
        with torch.no_grad():
            old_dist = actor.dist(obs)
            old_dist = torch.distributions.Normal(old_dist.loc.clone(), old_dist.scale.clone())

        def surrogate():
            return (torch.exp(actor.log_prob(obs, act) - old_logp) * w_adv).mean()

        def mean_kl():
            return gaussian_kl(old_dist, actor.dist(obs)).mean()

        loss = surrogate()
        g = parameters_to_vector(torch.autograd.grad(loss, params))
        grads_kl = parameters_to_vector(torch.autograd.grad(mean_kl(), params, create_graph=True))

        def Fvp(v):
            hv = torch.autograd.grad(grads_kl @ v, params, retain_graph=True)
            return parameters_to_vector(hv).detach() + cfg.cg_damping * v

        x = conjugate_gradient(Fvp, g, cfg.cg_iters)
        xFx = (x @ Fvp(x)).clamp(min=1e-12)
        beta = torch.sqrt(2 * cfg.kl_threshold / xFx)
        expected = float(g @ x * beta)
        theta0 = parameters_to_vector(params).detach().clone()
        accepted, kl_val, improve = False, 0.0, 0.0
        with torch.no_grad():
            base = float(loss)
            for k in range(cfg.line_search_steps):
                frac = cfg.backtrack_coef ** k
                vector_to_parameters(theta0 + frac * beta * x, params)
                kl_val, improve = float(mean_kl()), float(surrogate()) - base
                if kl_val <= cfg.kl_threshold and improve > 0 and improve >= cfg.accept_ratio * expected * frac:
                    accepted = True
                    break
            if not accepted:
                vector_to_parameters(theta0, params)
                kl_val, improve = 0.0, 0.0
        self.last_kl[agent], self.last_accepted[agent] = kl_val, accepted
        return {f"{agent}/surrogate": -(base + improve), f"{agent}/kl": kl_val,
                f"{agent}/step_accepted": float(accepted), f"{agent}/policy_loss": -(base + improve),
                f"{agent}/entropy": float(actor.dist(obs[:1]).entropy().sum().detach())}


def train(cfg: TrainConfig, env_fns, out_dir=None, resume=None, progress=True):
    """Train HATRPO on the sub-envs ``env_fns`` (see ``common.trainer.run_training``)."""
    return run_training(HATRPO, NAME, cfg, env_fns, out_dir, resume, progress)


@with_shipped_checkpoints(NAME)
def load(checkpoint: str | None = None, **kwargs) -> PolicyAgent:
    """Agent factory (entry point ``hrc_bench.agents: hatrpo``)."""
    return PolicyAgent.from_checkpoint(NAME, checkpoint, **kwargs)
