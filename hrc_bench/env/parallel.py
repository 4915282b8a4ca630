"""PettingZoo ``ParallelEnv`` over :class:`~hrc_bench.env.core.HRCCore`, agents ``g1`` and ``human``."""
from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from hrc_bench.env import readout
from hrc_bench.env.core import AGENTS, HRCCore
from hrc_bench.errors import UnknownNameError
from hrc_bench.task.action import validate_actions
from hrc_bench.task.observation import DIM

RENDER_MODES = ("human", "rgb_array")


class HRCParallelEnv(ParallelEnv):
    """Both agents act at 2 Hz from their own 210-value observation; they share one team reward.

    learners: the agents exposed to the caller (``possible_agents``); any agent left out is driven inside the
    env — the human by the partner model ``human``, the G1 by a = 0 (the nominal controller).

    Life cycle: ``agents`` is empty before ``reset()`` and once the episode has ended; ``step()`` then raises
    ``ResetNeededError`` / ``EpisodeOverError`` (both say to call ``reset()``), whatever the actions. After
    ``close()``, ``reset``/``step``/``render``/``state``/``describe`` raise ``EnvClosedError``.
    """

    metadata = {"name": "hrc_bench_v0", "render_modes": list(RENDER_MODES), "render_fps": 2}

    def __init__(self, scenario_id: str, human: str = "follower", human_params: dict | None = None,
                 anchors: str = "oracle", learners=AGENTS, render_mode: str | None = None, config=None,
                 partner_id: str | None = None):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise UnknownNameError("render_mode", render_mode, RENDER_MODES)
        learners = tuple(learners)
        for a in learners:
            if a not in AGENTS:
                raise UnknownNameError("agent", a, AGENTS)
        self.render_mode = render_mode
        self.core = HRCCore(scenario_id, human=human, human_params=human_params, anchors=anchors, config=config,
                            gui=render_mode == "human", partner_id=partner_id)
        self.possible_agents = [a for a in AGENTS if a in learners]
        self.agents = []
        self.metadata = dict(self.metadata, render_fps=self.core.cfg.policy_hz)

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent):
        return spaces.Box(-np.inf, np.inf, shape=(DIM,), dtype=np.float32)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent):
        return spaces.Box(-1.0, 1.0, shape=(11,), dtype=np.float32)

    def reset(self, seed=None, options=None):
        """``({agent: (210,) float32}, {agent: info})``; the reset's info has every key a step's has
        (hrc_bench.task.transport.INFO_KEYS), at t = 0 with zero forces and reward terms."""
        obs, info = self.core.reset(seed=seed, options=options)
        self.agents = list(self.possible_agents)
        return {a: obs[a] for a in self.agents}, {a: dict(info) for a in self.agents}

    def step(self, actions, human_yield: float | None = None, human_grip: bool | None = None):
        """``actions``: one action (11,) for each agent in ``agents``, read by the action rule
        (:func:`hrc_bench.task.action.validate_actions`: ``ActionError`` for NaN/inf or a wrong shape,
        ``UnknownNameError`` for an agent that is not acting; values outside [-1, 1] are clipped).
        ``human_yield`` (with ``human`` among the learners): the human body's yield gain this step, in [0, 1]
        (``HRCCore.step``; a replay feeds back what the partner model set); None: unchanged. ``human_grip``
        likewise: let go (False) or grip again (True) this step."""
        self.core.life.require_running("step()")  # before the actions: with no episode, no agent is acting
        obs, rew, term, trunc, info = self.core.step(validate_actions(actions, self.agents), human_yield, human_grip)
        out = ({a: obs[a] for a in self.agents}, {a: float(rew) for a in self.agents},
               {a: bool(term) for a in self.agents}, {a: bool(trunc) for a in self.agents},
               {a: dict(info) for a in self.agents})
        if term or trunc:
            self.agents = []
        return out

    def render(self):
        self.core.life.require_open("render()")
        if self.render_mode == "rgb_array":
            return readout.render_rgb(self.core)
        return None

    def describe(self) -> dict:
        return readout.describe(self.core)

    def close(self):
        self.core.close()

    def applied_actions(self) -> dict | None:
        """Both agents' actions the last step applied, the partner model's included (env/readout.py ``applied_actions``)."""
        return readout.applied_actions(self.core)

    def privileged_state(self) -> dict | None:
        """What a reference row may read before its next action (env/readout.py ``privileged_state``): the G1's
        nominal command and the partner's intent. Never part of an observation."""
        return readout.privileged_state(self.core)

    def poses(self) -> dict:
        """Base poses of the object, the G1 and the human now, exact floats (env/readout.py ``poses``)."""
        return readout.poses(self.core)

    def state(self) -> np.ndarray:
        """Global state for centralised critics: both agents' current observations, g1 then human."""
        return readout.state(self.core)
