"""Running mean/std normalisation of value targets (as in MAPPO, Yu et al. 2022)."""
from __future__ import annotations

import torch
from torch import nn


class ValueNorm(nn.Module):
    """Critics predict normalised values; ``denormalize`` maps them back to returns.

    Statistics are an exponential moving average (``beta``) with debiasing, per output dimension.
    """

    def __init__(self, dim: int = 1, beta: float = 0.999, eps: float = 1e-5, enabled: bool = True):
        super().__init__()
        self.beta, self.eps, self.enabled = beta, eps, enabled
        self.register_buffer("mean", torch.zeros(dim))
        self.register_buffer("mean_sq", torch.zeros(dim))
        self.register_buffer("debias", torch.zeros(()))

    def _stats(self):
        d = self.debias.clamp(min=self.eps)
        mean, mean_sq = self.mean / d, self.mean_sq / d
        var = (mean_sq - mean ** 2).clamp(min=1e-2)
        return mean, var.sqrt()

    @torch.no_grad()
    def update(self, x: torch.Tensor) -> None:
        """Fold a batch (…, dim) of value targets into the running statistics."""
        if not self.enabled:
            return
        x = x.reshape(-1, self.mean.shape[0])
        self.mean.mul_(self.beta).add_(x.mean(0) * (1 - self.beta))
        self.mean_sq.mul_(self.beta).add_((x ** 2).mean(0) * (1 - self.beta))
        self.debias.mul_(self.beta).add_(1 - self.beta)

    def normalize(self, x: torch.Tensor) -> torch.Tensor:
        if not self.enabled:
            return x
        mean, std = self._stats()
        return (x - mean) / std

    def denormalize(self, x: torch.Tensor) -> torch.Tensor:
        if not self.enabled:
            return x
        mean, std = self._stats()
        return x * std + mean
