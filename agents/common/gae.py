"""Generalised advantage estimation, truncation-aware (Schulman et al. 2016)."""
from __future__ import annotations

import torch


def gae(rewards: torch.Tensor, values: torch.Tensor, next_values: torch.Tensor, terminated: torch.Tensor,
        truncated: torch.Tensor, gamma: float, lam: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Advantages and returns of one rollout.

    Args:
        rewards: (T, N, ...) reward r_t received after acting at step t.
        values: (T, N, ...) V(s_t).
        next_values: (T, N, ...) V(s_{t+1}) of the *true* next state: on truncation the value of the final
            observation (bootstrap), at the rollout's last step the value of the current observation.
            Ignored where ``terminated`` (a terminal state has value 0).
        terminated: (T, N) bool, the episode ended in a terminal state at step t (no bootstrap).
        truncated: (T, N) bool, the episode was cut at step t (time limit: bootstrap from next_values).
    Returns:
        advantages, returns (= advantages + values), both shaped like ``values``.

    δ_t = r_t + γ (1 − term_t) V(s_{t+1}) − V(s_t);  A_t = δ_t + γ λ (1 − done_t) A_{t+1}, done = term ∨ trunc.
    """
    extra = values.dim() - terminated.dim()
    shape = terminated.shape + (1,) * extra
    not_term = (~terminated.bool()).to(values.dtype).reshape(shape)
    not_done = (~(terminated.bool() | truncated.bool())).to(values.dtype).reshape(shape)
    adv = torch.zeros_like(values)
    last = torch.zeros_like(values[0])
    for t in reversed(range(values.shape[0])):
        delta = rewards[t] + gamma * not_term[t] * next_values[t] - values[t]
        last = delta + gamma * lam * not_done[t] * last
        adv[t] = last
    return adv, adv + values
