"""The network builders every algorithm uses: MLP, Gaussian actor, critics V(·) with one or more heads."""
from __future__ import annotations

import math

import torch
from torch import nn
from torch.distributions import Normal


def mlp(in_dim: int, out_dim: int, hidden=(256, 256, 128), out_gain: float = 1.0) -> nn.Sequential:
    """Linear/ReLU stack, orthogonal init: gain √2 on hidden layers, ``out_gain`` on the last, zero biases.

    Layer indices match rsl-rl's ``MLP`` (Linear at 0, 2, 4, …), so its state dict maps onto this one.
    """
    layers, d = [], in_dim
    for h in hidden:
        layers += [nn.Linear(d, h), nn.ReLU()]
        d = h
    layers.append(nn.Linear(d, out_dim))
    net = nn.Sequential(*layers)
    linears = [m for m in net if isinstance(m, nn.Linear)]
    for i, lin in enumerate(linears):
        nn.init.orthogonal_(lin.weight, gain=out_gain if i == len(linears) - 1 else math.sqrt(2))
        nn.init.zeros_(lin.bias)
    return net


class GaussianActor(nn.Module):
    """π(a | o) = N(μ(o), diag σ²), σ state-independent (a learned log-std). Policy head gain 0.01."""

    def __init__(self, obs_dim: int, act_dim: int, hidden=(256, 256, 128), init_log_std: float = -0.5):
        super().__init__()
        self.mlp = mlp(obs_dim, act_dim, hidden, out_gain=0.01)
        self.log_std = nn.Parameter(torch.full((act_dim,), float(init_log_std)))

    def dist(self, obs: torch.Tensor) -> Normal:
        return Normal(self.mlp(obs), self.log_std.exp().expand(obs.shape[0], -1))

    def log_prob(self, obs: torch.Tensor, act: torch.Tensor) -> torch.Tensor:
        """(B,) log π(a | o), summed over action dimensions."""
        return self.dist(obs).log_prob(act).sum(-1)

    def forward(self, obs: torch.Tensor, deterministic: bool = False) -> torch.Tensor:
        if deterministic:
            return self.mlp(obs)
        return self.dist(obs).sample()


class Critic(nn.Module):
    """V(x) with ``heads`` outputs (one per reward term for PCGrad, else 1). Value head gain 1.

    x is an agent's own observation (IPPO), the global state s (V(s)) or s with the joint action (V(s, a)).
    """

    def __init__(self, in_dim: int, heads: int = 1, hidden=(256, 256, 128)):
        super().__init__()
        self.mlp = mlp(in_dim, heads, hidden, out_gain=1.0)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.mlp(x)


def gaussian_kl(old: Normal, new: Normal) -> torch.Tensor:
    """(B,) KL(old ‖ new), summed over action dimensions."""
    return torch.distributions.kl_divergence(old, new).sum(-1)
