"""A tiny fake ParallelEnv following ENV_CONTRACT.md, and agents that misbehave, for the evaluation tests.

The env: ``learners`` as agents, (210,) float32 observations, (11,) actions in [-1, 1] (ValueError on a
wrong shape or NaN), ``EPISODE_STEPS`` steps per episode, and an ``info["episode"]`` derived
deterministically from the reset seed and the actions.
"""
from __future__ import annotations

import json
import os
import signal
import time

import numpy as np

EPISODE_STEPS = 3
PARTNERS = [{"model": "follower", "params": {"gain": 1.0}, "id": "follower-test-0"},
            {"model": "hesitant", "params": {"pause": 0.5}, "id": "hesitant-test-0"},
            {"model": "noisy", "params": {"sigma": 0.1}, "id": "noisy-test-0"}]


class FakeEnv:
    metadata = {"name": "fake", "render_modes": ["rgb_array"]}

    def __init__(self, scenario_id, partner, learners, anchors, render_mode=None, step_sleep=0.0, reset_log=None):
        self.reset_log = reset_log
        self.scenario_id, self.partner, self.anchors = scenario_id, partner, anchors
        self.possible_agents = list(learners)
        self.agents: list[str] = []
        self.render_mode, self.step_sleep = render_mode, step_sleep
        self.carried = not scenario_id.startswith("HRC-S1")

    def _obs(self):
        rng = np.random.default_rng([self.seed, self.t])
        return {a: rng.uniform(-1, 1, 210).astype(np.float32) for a in self.agents}

    def reset(self, seed=None, options=None):
        self.seed, self.t, self.acc = int(seed or 0), 0, 0.0
        self.pert = list((options or {}).get("start_perturbation", [0, 0, 0]))
        self.agents = list(self.possible_agents)
        if self.reset_log:
            with open(self.reset_log, "a") as f:
                f.write(json.dumps([self.scenario_id, self.partner["id"], self.seed, self.pert]) + "\n")
        return self._obs(), {a: {"t": 0.0} for a in self.agents}

    def step(self, actions):
        for a in self.agents:
            v = np.asarray(actions[a])
            if v.shape != (11,) or not np.all(np.isfinite(v)):
                raise ValueError(f"bad action for {a}: shape {v.shape}")
            self.acc += float(np.clip(v, -1, 1).sum())
        if self.step_sleep:
            time.sleep(self.step_sleep)
        self.t += 1
        done = self.t >= EPISODE_STEPS
        obs = self._obs()
        info = {"t": 0.5 * self.t, "success": False, "failure": None, "anchors": [], "anchor_provider": self.anchors,
                "hand_force": [[0, 0, 0], [0, 0, 0]]}
        if done:
            r = (self.seed + int(round(10 * self.acc))) % 5
            success = r != 0
            info["episode"] = {
                "success": success, "failure": None if success else "drop",
                "duration_s": 10.0 + (self.seed % 7), "tilt_rate_deg_s": (1.0 + (self.seed % 3)) if self.carried else None,
                "max_tilt_deg": 5.0 if self.carried else None, "drop": not success,
                "mean_hand_force_n": 12.0, "peak_hand_force_n": 30.0, "path_deviation_m": 0.1,
                "final_pos_error_m": 0.05, "final_yaw_error_deg": 2.0, "steps": self.t}
        infos = {a: dict(info) for a in self.agents}
        terms = {a: done for a in self.agents}
        truncs = {a: False for a in self.agents}
        rewards = {a: 0.0 for a in self.agents}
        if done:
            self.agents = []
        return obs, rewards, terms, truncs, infos

    def render(self):
        return np.full((48, 64, 3), (self.t * 40) % 255, dtype=np.uint8)

    def privileged_state(self):
        return {"t": 0.5 * self.t, "g1_nominal": np.zeros(11), "partner_intent": 0.1 * self.t}

    def describe(self):
        return {"scenario_id": self.scenario_id, "scenario": {"id": self.scenario_id,
                "category": {"1": "OSP", "2": "SCT", "3": "SLH"}[self.scenario_id[5]],
                "object": {"kind": "box" if self.carried else "cart"}},
                "partner": self.partner, "anchors": self.anchors, "config": {}, "versions": {"hrc_bench": "0.1.0", "fake": "1"}}

    def close(self):
        pass


class FakeEnvFactory:
    """The ``env_factory`` seam: picklable, so it crosses into spawned workers."""

    def __init__(self, step_sleep: float = 0.0, reset_log: str | None = None):
        self.step_sleep, self.reset_log = step_sleep, reset_log

    def __call__(self, spec, *, learners, anchors, render_mode=None):
        return FakeEnv(spec.scenario_id, spec.partner, learners, anchors, render_mode, self.step_sleep, self.reset_log)


class ZeroAgent:
    id, controls, config = "fake-zero-v0", ("g1",), {}

    def __init__(self, checkpoint=None):
        pass

    def reset(self, seed):
        self.seed = seed

    def act(self, obs):
        return {a: np.zeros(11, np.float32) for a in obs}


class PeekingAgent(ZeroAgent):
    """A privileged agent that remembers the partners evaluation tells it about, and acts with a = 0; its
    id encodes nothing. SEEN is per process (the tests run it with workers=0)."""
    id, privileged = "fake-peeking-v0", True
    SEEN: list = []

    def observe_partner(self, partner):
        PeekingAgent.SEEN.append(dict(partner))


class StateReadingAgent(PeekingAgent):
    """A privileged agent that also reads the env's privileged state before each action (per process)."""
    id = "fake-state-reading-v0"
    STATES: list = []

    def observe_privileged(self, state):
        StateReadingAgent.STATES.append(("state", state["t"], state["partner_intent"]))

    def act(self, obs):
        StateReadingAgent.STATES.append(("act",))
        return super().act(obs)


class BothAgent(ZeroAgent):
    """Controls both agents; each action is a function of that agent's own observation only."""
    id, controls, config = "fake-both-v1", ("g1", "human"), {"gain": 0.3}

    def act(self, obs):
        return {a: np.tanh(0.3 * o[:11] + 1e-3 * (self.seed % 11)).astype(np.float32) for a, o in obs.items()}


class CrashingAgent(ZeroAgent):
    id = "fake-crash-v0"

    def act(self, obs):
        if self.seed % 2 == 0:
            raise RuntimeError("boom")
        return super().act(obs)


class HangingAgent(ZeroAgent):
    id = "fake-hang-v0"

    def act(self, obs):
        if self.seed % 2 == 0:
            time.sleep(60)
        return super().act(obs)


class StubbornAgent(ZeroAgent):
    """Hangs and blocks the SIGALRM watchdog, so only the parent's hard deadline stops it."""
    id = "fake-stubborn-v0"

    def act(self, obs):
        if self.seed % 2 == 0:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})
            time.sleep(60)
        return super().act(obs)


class DyingAgent(ZeroAgent):
    id = "fake-dying-v0"

    def act(self, obs):
        if self.seed % 2 == 0:
            os._exit(3)
        return super().act(obs)


class NaNAgent(ZeroAgent):
    id = "fake-nan-v0"

    def act(self, obs):
        if self.seed % 2 == 0:
            return {a: np.full(11, np.nan, np.float32) for a in obs}
        return {a: np.full(11, 5.0, np.float32) for a in obs}  # out of range: the env clips, not an error


class CouplingAgent(BothAgent):
    """Not decentralized: the G1's action reads the human's observation."""
    id = "fake-coupled-v0"

    def act(self, obs):
        s = float(sum(o[0] for o in obs.values()))
        return {a: np.full(11, np.tanh(s), np.float32) for a in obs}


class RandomAgent(ZeroAgent):
    """Not deterministic under a seed."""
    id = "fake-random-v0"

    def act(self, obs):
        return {a: np.random.uniform(-1, 1, 11).astype(np.float32) for a in obs}


class ShippedAgent(ZeroAgent):
    """A factory that ships a checkpoint per training seed (``default_checkpoint``), like the learned
    reference agents; its config says which checkpoint it was built with."""
    id = "fake-shipped-v0"
    shipped_dir = None  # set by the test: a folder holding s<seed>.ckpt files

    def __init__(self, checkpoint=None):
        self.config = {"checkpoint": checkpoint, "untrained": checkpoint is None}

    @classmethod
    def default_checkpoint(cls, train_seed=0):
        path = os.path.join(str(cls.shipped_dir), f"s{train_seed}.ckpt")
        return path if os.path.exists(path) else None
