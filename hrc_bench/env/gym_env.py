"""Gymnasium single-agent view: the G1 acts, the human is driven by a named partner model."""
from __future__ import annotations

import gymnasium as gym

from hrc_bench.env.parallel import HRCParallelEnv
from hrc_bench.errors import KeywordError

DEFAULT_PARTNER = "follower"


class HRCGymEnv(gym.Env):
    """``gymnasium.make("HRC-S33-v0", human="follower", anchors="oracle")``.

    Observation: the G1's 210 values (SPEC.md §2). Action: its 11 values in [-1, 1] (§3). Reward: the shared
    team reward (§4). ``human`` names a partner model (default ``follower``: the admittance partner, which
    moves with the force it feels), ``human_params`` overrides its parameters.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 2}

    KEYWORDS = ("human", "human_params", "anchors", "render_mode", "config", "partner_id")

    def __init__(self, scenario_id: str, **kwargs):
        for k in kwargs:
            if k not in self.KEYWORDS:
                raise KeywordError(f"gymnasium.make({scenario_id!r})", k, self.KEYWORDS)
        self._init(scenario_id, **kwargs)

    def _init(self, scenario_id: str, human: str = DEFAULT_PARTNER, human_params: dict | None = None,
              anchors: str = "oracle", render_mode: str | None = None, config=None, partner_id=None):
        self._penv = HRCParallelEnv(scenario_id, human=human, human_params=human_params, anchors=anchors,
                                    learners=("g1",), render_mode=render_mode, config=config, partner_id=partner_id)
        self.render_mode = render_mode
        self.observation_space = self._penv.observation_space("g1")
        self.action_space = self._penv.action_space("g1")
        self.metadata = dict(self.metadata, render_fps=self._penv.core.cfg.policy_hz)

    @property
    def core(self):
        return self._penv.core

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        if seed is None:
            seed = int(self.np_random.integers(2 ** 31))
        obs, info = self._penv.reset(seed=seed, options=options)
        return obs["g1"], info["g1"]

    def step(self, action):
        """``action``: 11 values; read by the action rule (``hrc_bench.task.action.validate``) in the
        PettingZoo step: ``ActionError`` (a ``ValueError``) for NaN/inf or a wrong shape, clipped to [-1, 1]."""
        obs, rew, term, trunc, info = self._penv.step({"g1": action})
        return obs["g1"], rew["g1"], term["g1"], trunc["g1"], info["g1"]

    def render(self):
        return self._penv.render()

    def describe(self) -> dict:
        return self._penv.describe()

    def close(self):
        self._penv.close()
