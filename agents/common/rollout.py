"""A vector of PettingZoo ParallelEnvs in worker processes, and the rollout collector.

Sub-envs reset themselves in the same step their episode ends (SAME_STEP autoreset, as rsl-rl expects):
the step returns the first observation of the next episode and keeps the last one in ``final_obs``.
"""
from __future__ import annotations

import multiprocessing as mp
from dataclasses import dataclass
from typing import Callable

import numpy as np

from hrc_bench.errors import HRCError


class EnvWorkerError(HRCError, RuntimeError):
    """A sub-environment raised inside its worker process; the message carries the worker's traceback."""


class _AutoResetEnv:
    """One ParallelEnv that resets itself on done; seeds episodes with ``seed``, ``seed + 1``, …"""

    def __init__(self, fn: Callable, seed: int):
        self.env = fn()
        self.seed = seed
        self.agents = tuple(self.env.possible_agents)

    def reset(self, seed: int | None = None):
        if seed is not None:
            self.seed = seed
        obs, _ = self.env.reset(seed=self.seed)
        self.seed += 1
        return obs

    def step(self, actions: dict):
        obs, rew, term, trunc, infos = self.env.step(actions)
        a0 = self.agents[0]
        terminated = any(bool(term.get(a, False)) for a in self.agents)
        truncated = (not terminated) and any(bool(trunc.get(a, False)) for a in self.agents)
        info = dict(infos.get(a0, {}))
        if terminated or truncated:
            info["final_obs"] = obs
            obs = self.reset()
        return obs, float(rew[a0]), terminated, truncated, info

    def close(self):
        self.env.close()


class _EnvChunk:
    """The sub-envs one worker holds (a process's or a Ray actor's): ``reset(seeds)``, ``step(actions)`` and
    ``close()`` take and return one item per sub-env, in order."""

    def __init__(self, fns: list[Callable], seeds: list[int]):
        self.envs = [_AutoResetEnv(fn, s) for fn, s in zip(fns, seeds)]

    def agents(self) -> tuple[str, ...]:
        return self.envs[0].agents

    def reset(self, seeds: list) -> list:
        return [e.reset(s) for e, s in zip(self.envs, seeds)]

    def step(self, actions: list) -> list:
        return [e.step(a) for e, a in zip(self.envs, actions)]

    def close(self, _=None) -> None:
        for e in self.envs:
            e.close()


def _worker(conn, fns, seeds):
    try:
        chunk = _EnvChunk(fns, seeds)
        conn.send(("ok", chunk.agents()))
        while True:
            cmd, data = conn.recv()
            conn.send(("ok", getattr(chunk, cmd)(data)))
            if cmd == "close":
                return
    except Exception:  # report, do not hang the trainer
        import traceback
        conn.send(("error", traceback.format_exc()))


@dataclass
class VecStep:
    obs: dict[str, np.ndarray]        #: {agent: (N, obs_dim)} after auto-reset
    rewards: np.ndarray               #: (N,) shared team reward
    terminated: np.ndarray            #: (N,) bool
    truncated: np.ndarray             #: (N,) bool
    infos: list[dict]                 #: per sub-env info of the first learner; "final_obs" where done


def chunks(num_envs: int, workers: int) -> list[list[int]]:
    """The sub-env indices each of ``workers`` workers holds: consecutive, sizes differing by at most one."""
    return [c.tolist() for c in np.array_split(np.arange(num_envs), workers)]


class VecMultiAgentEnv:
    """N ParallelEnvs, all exposing the same learners; in ``workers`` processes (0: in this process).
    :class:`~.ray_rollout.RayVecMultiAgentEnv` is the same in Ray actors; :func:`make_vec_env` picks one.

    Args:
        env_fns: one zero-argument factory per sub-env (with ``workers > 0`` they must survive the
            process start method: closures are fine under "fork", use module-level callables for "spawn").
        seed: sub-env i seeds its episodes from ``seed + 100_000 · i`` upward.
    """

    def __init__(self, env_fns: list[Callable], workers: int = 0, seed: int = 0, start_method: str | None = None):
        self.num_envs = len(env_fns)
        self._seeds = [seed + 100_000 * i for i in range(self.num_envs)]
        self.workers = min(max(workers, 0), self.num_envs)
        if self.workers == 0:
            self._envs = [_AutoResetEnv(fn, s) for fn, s in zip(env_fns, self._seeds)]
            self.agents = self._envs[0].agents
            return
        ctx = mp.get_context(start_method or ("fork" if "fork" in mp.get_all_start_methods() else "spawn"))
        self._chunks = chunks(self.num_envs, self.workers)
        self._conns, self._procs = [], []
        for c in self._chunks:
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_worker, args=(child, [env_fns[i] for i in c], [self._seeds[i] for i in c]),
                            daemon=True)
            p.start()
            child.close()
            self._conns.append(parent)
            self._procs.append(p)
        self.agents = [self._recv(conn) for conn in self._conns][0]

    @staticmethod
    def _recv(conn):
        status, data = conn.recv()
        if status == "error":
            raise EnvWorkerError(f"sub-environment failed in its worker:\n{data}")
        return data

    def _call(self, cmd: str, per_env: list) -> list:
        if self.workers == 0:
            return [getattr(e, cmd)(x) for e, x in zip(self._envs, per_env)]
        for conn, c in zip(self._conns, self._chunks):
            conn.send((cmd, [per_env[i] for i in c]))
        out = [None] * self.num_envs
        for conn, c in zip(self._conns, self._chunks):
            for i, r in zip(c, self._recv(conn)):
                out[i] = r
        return out

    def _stack(self, obs_list: list[dict]) -> dict[str, np.ndarray]:
        return {a: np.stack([np.asarray(o[a], dtype=np.float32) for o in obs_list]) for a in self.agents}

    def reset(self) -> dict[str, np.ndarray]:
        """Reset every sub-env with its own seed; returns {agent: (N, obs_dim)}."""
        return self._stack(self._call("reset", self._seeds))

    def step(self, actions: dict[str, np.ndarray]) -> VecStep:
        """``actions``: {agent: (N, act_dim)} in [-1, 1]."""
        per_env = [{a: np.asarray(actions[a][i], dtype=np.float32) for a in self.agents}
                   for i in range(self.num_envs)]
        res = self._call("step", per_env)
        return VecStep(self._stack([r[0] for r in res]), np.array([r[1] for r in res], dtype=np.float32),
                       np.array([r[2] for r in res]), np.array([r[3] for r in res]), [r[4] for r in res])

    def close(self) -> None:
        if self.workers == 0:
            for e in self._envs:
                e.close()
            return
        for conn in self._conns:
            try:
                conn.send(("close", None))
                conn.recv()
            except (BrokenPipeError, EOFError):
                pass
        for p in self._procs:
            p.join(timeout=5)


def make_vec_env(env_fns: list[Callable], cfg, seed: int) -> VecMultiAgentEnv:
    """The vector env of ``cfg.backend`` (a :class:`~.config.TrainConfig`): ``cfg.workers`` local processes
    ("local") or Ray actors ("ray", joining Ray at ``cfg.ray_address``)."""
    if cfg.backend == "ray":
        from .ray_rollout import RayVecMultiAgentEnv
        return RayVecMultiAgentEnv(env_fns, workers=cfg.workers, seed=seed, address=cfg.ray_address)
    return VecMultiAgentEnv(env_fns, workers=cfg.workers, seed=seed)


def reward_terms(info: dict, names: tuple[str, ...], reward: float) -> np.ndarray:
    """(len(names) + 1,) the named terms of ``info["reward_terms"]`` and a residual = reward − their sum.

    A missing ``reward_terms`` puts the whole reward into the residual.
    """
    terms = info.get("reward_terms") or {}
    vals = [float(terms.get(n, 0.0)) for n in names]
    return np.array(vals + [reward - sum(vals)], dtype=np.float32)


class EpisodeStats:
    """Returns, lengths and success flags of the episodes finished during training; ``groups`` {name:
    sub-env indices} adds each group's success rate (``episode/success_rate/NAME``), e.g. the sub-envs with a
    scripted partner and those with the learned human."""

    def __init__(self, num_envs: int, groups: dict[str, list[int]] | None = None):
        self._ret = np.zeros(num_envs)
        self._len = np.zeros(num_envs, dtype=int)
        self.returns: list[float] = []
        self.lengths: list[int] = []
        self.successes: list[float] = []
        self.groups = {g: set(envs) for g, envs in (groups or {}).items()}
        self.group_successes: dict[str, list[float]] = {g: [] for g in self.groups}

    def track(self, step: VecStep) -> None:
        self._ret += step.rewards
        self._len += 1
        for i in np.flatnonzero(step.terminated | step.truncated):
            self.returns.append(float(self._ret[i]))
            self.lengths.append(int(self._len[i]))
            ep = step.infos[i].get("episode")
            ok = (ep["success"] if isinstance(ep, dict) and "success" in ep else step.infos[i].get("success"))
            if ok is not None:
                self.successes.append(float(bool(ok)))
                for g, envs in self.groups.items():
                    if i in envs:
                        self.group_successes[g].append(float(bool(ok)))
            self._ret[i], self._len[i] = 0.0, 0

    def pop(self) -> dict[str, float]:
        """Means over the episodes finished since the last call (empty dict if none)."""
        out = {}
        if self.returns:
            out = {"episode/return": float(np.mean(self.returns)), "episode/length": float(np.mean(self.lengths)),
                   "episode/count": float(len(self.returns))}
            if self.successes:
                out["episode/success_rate"] = float(np.mean(self.successes))
            out.update({f"episode/success_rate/{g}": float(np.mean(v)) for g, v in self.group_successes.items() if v})
        self.returns, self.lengths, self.successes = [], [], []
        self.group_successes = {g: [] for g in self.groups}
        return out


def collect(vec: VecMultiAgentEnv, algo, buf, obs: dict[str, np.ndarray], stats: EpisodeStats,
            term_names: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """Fill ``buf`` with ``buf.steps`` vector steps from ``obs``; returns the observation to continue from.

    ``algo`` provides ``act(obs) -> (actions, logp, values)`` and ``value(obs) -> values`` (dicts of tensors
    keyed by learner). With ``buf.heads > 1`` the buffer's terms are ``reward_terms(info, term_names, r)``.
    """
    import torch    # here, not at the top: the env workers (processes, Ray actors) import this module, not torch
    for t in range(buf.steps):
        obs_t = {a: torch.as_tensor(obs[a]) for a in vec.agents}
        with torch.no_grad():
            actions, logp, values = algo.act(obs_t)
        step = vec.step({a: actions[a].clamp(-1.0, 1.0).numpy() for a in vec.agents})
        if buf.heads > 1:
            terms = np.stack([reward_terms(info, term_names, r) for info, r in zip(step.infos, step.rewards)])
        else:
            terms = step.rewards[:, None]
        buf.add(t, obs_t, actions, logp, values, step.rewards, terms, step.terminated, step.truncated)
        idx = np.flatnonzero(step.truncated)
        if idx.size:
            final = {a: torch.as_tensor(np.stack([step.infos[i]["final_obs"][a] for i in idx])) for a in vec.agents}
            with torch.no_grad():
                buf.set_bootstrap(t, torch.as_tensor(idx), algo.value(final))
        stats.track(step)
        obs = step.obs
    with torch.no_grad():
        buf.finish(algo.value({a: torch.as_tensor(obs[a]) for a in vec.agents}))
    return obs
