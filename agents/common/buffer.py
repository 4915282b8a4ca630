"""One multi-agent rollout buffer, used by every algorithm.

Shapes: T = rollout steps, N = sub-envs, H = value heads (1, or one per reward term for PCGrad).
"""
from __future__ import annotations

import torch


class RolloutBuffer:
    """Per agent: obs (T, N, obs_dim), actions (T, N, act_dim), logp (T, N), values/next_values (T, N, H).

    Shared: rewards (T, N) (the team reward), terms (T, N, H) (per reward term; equals rewards[..., None]
    when H = 1), terminated / truncated (T, N) bool. ``state`` is the centralized critic's input, the
    concatenation of the learners' observations in ``agents`` order.

    ``acted`` {agent: (N,) bool}: whether the agent's actions are applied in each sub-env (all True unless
    ``inactive`` names sub-envs where another policy acts for it, ``TrainConfig.scripted_partner_envs``); its
    rows there are kept for the centralized critic's state but carry no advantage for its own actor.
    """

    def __init__(self, steps: int, num_envs: int, agents: tuple[str, ...], obs_dim: int, act_dim: int,
                 heads: int = 1, inactive: dict[str, list[int]] | None = None):
        T, N = steps, num_envs
        self.acted = {a: torch.ones(N, dtype=torch.bool) for a in agents}
        for a, envs in (inactive or {}).items():
            self.acted[a][list(envs)] = False
        self.steps, self.num_envs, self.agents, self.heads = T, N, tuple(agents), heads
        self.obs = {a: torch.zeros(T, N, obs_dim) for a in agents}
        self.actions = {a: torch.zeros(T, N, act_dim) for a in agents}
        self.logp = {a: torch.zeros(T, N) for a in agents}
        self.values = {a: torch.zeros(T, N, heads) for a in agents}
        self.next_values = {a: torch.zeros(T, N, heads) for a in agents}
        self.rewards = torch.zeros(T, N)
        self.terms = torch.zeros(T, N, heads)
        self.terminated = torch.zeros(T, N, dtype=torch.bool)
        self.truncated = torch.zeros(T, N, dtype=torch.bool)
        self._bootstrap: list[tuple[int, torch.Tensor, dict[str, torch.Tensor]]] = []
        self.advantages: dict[str, torch.Tensor] = {}
        self.returns: dict[str, torch.Tensor] = {}

    def add(self, t: int, obs, actions, logp, values, rewards, terms, terminated, truncated) -> None:
        for a in self.agents:
            self.obs[a][t] = obs[a]
            self.actions[a][t] = actions[a]
            self.logp[a][t] = logp[a]
            self.values[a][t] = values[a]
        self.rewards[t] = torch.as_tensor(rewards)
        self.terms[t] = torch.as_tensor(terms).reshape(self.num_envs, self.heads)
        self.terminated[t] = torch.as_tensor(terminated)
        self.truncated[t] = torch.as_tensor(truncated)

    def set_bootstrap(self, t: int, env_idx: torch.Tensor, values: dict[str, torch.Tensor]) -> None:
        """V(final observation) of the sub-envs ``env_idx`` truncated at step ``t``."""
        self._bootstrap.append((t, env_idx, values))

    def finish(self, last_values: dict[str, torch.Tensor]) -> None:
        """Fill next_values: V(s_{t+1}) from the next step, ``last_values`` at T−1, bootstraps on truncation."""
        for a in self.agents:
            self.next_values[a][:-1] = self.values[a][1:]
            self.next_values[a][-1] = last_values[a]
        for t, idx, vals in self._bootstrap:
            for a in self.agents:
                self.next_values[a][t, idx] = vals[a]
        self._bootstrap = []

    def acted_rows(self, agent: str) -> torch.Tensor:
        """(T × N,) bool, in :meth:`flat` order: the rows where ``agent``'s own action was applied."""
        return self.acted[agent].expand(self.steps, self.num_envs).reshape(-1)

    def state(self) -> torch.Tensor:
        """(T, N, n_agents × obs_dim), the global state s."""
        return torch.cat([self.obs[a] for a in self.agents], dim=-1)

    def joint_actions(self) -> torch.Tensor:
        return torch.cat([self.actions[a] for a in self.agents], dim=-1)

    def flat(self, x: torch.Tensor) -> torch.Tensor:
        """(T, N, ...) → (T × N, ...)."""
        return x.reshape(self.steps * self.num_envs, *x.shape[2:])

    def minibatches(self, num_minibatches: int, generator: torch.Generator):
        """Index tensors of one epoch: a random permutation of T × N cut into ``num_minibatches`` parts."""
        n = self.steps * self.num_envs
        perm = torch.randperm(n, generator=generator)
        size = max(n // num_minibatches, 1)
        for i in range(0, size * min(num_minibatches, n), size):
            yield perm[i:i + size]
