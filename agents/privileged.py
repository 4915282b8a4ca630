"""privileged: a scripted reference that may read what a contestant may not — the headroom on the board.

It is not a contestant (``reference = True``; the board shows it as a reference row): it shows that the
protocol's episodes are solvable, and how far robot-script (a = 0) is from that. On top of the nominal
controller it adds two residuals to the G1's command (u = u_base + M·a, ``ActionConfig.scale``):

- **Lateral PI** on the object's offset from the plan: y₀ = the first anchor's lateral coordinate relative to
  the object, in the G1's heading frame [m] (observation slice ``anchors``); I ← clip(I + y₀·dt, ±I_max);
  a_vy = clip((k_p·y₀ + k_i·I) / 0.2 m, −1, 1). The integral removes the steady offset a constant
  sideways pull (a drifter) leaves on the proportional nominal controller.
- **Walking at the partner's pace** (privileged): before every action evaluation hands it the env's
  ``privileged_state()`` (env/core.py): the G1's nominal command u_base and the partner model's intent f,
  the share of the nominal velocity the partner means to walk at over the coming policy period
  (humans/base.py ``PartnerModel.intent``: a leader's ramp and speed scale, a hesitant partner's pauses, a
  fatigued one's slowing). It walks at the same share: a_{vx,vy,ω} += ``match`` · (f − 1) · u_base / M, so
  the two do not pull against each other and a partner that lets go when pulled too hard
  (``tolerance_n``) is not pulled. A partner whose pace depends on what it feels (a follower) has no intent
  (None): then the nominal command stands.

Everything it reads is in the G1's observation except the partner's identity and intent, which no
contestant gets. ``privileged-v0`` had a "wait for a stopped partner" rule on the measured partner velocity
instead (off, it cost balance: docs/experiments/v2probe-privileged-wait-test-id-21.json).
"""
from __future__ import annotations

import numpy as np

from hrc_bench.task.action import ActionConfig
from hrc_bench.task.observation import SLICES

M = np.asarray(ActionConfig().scale, dtype=np.float64)
"""The action scale M (11,): u = u_base + M·a."""


class PrivilegedReference:
    """Agent factory and agent in one (no weights): ``PrivilegedReference(checkpoint=None, **gains)``."""

    id = "privileged-v1"
    controls = ("g1",)
    learned = False
    privileged = True          #: evaluation calls observe_partner / observe_privileged (hrc_bench/agent.py)
    reference = True           #: the board shows it as a reference row, not a contestant

    def __init__(self, checkpoint: str | None = None, kp: float = 1.0, ki: float = 0.5, i_max: float = 0.4,
                 dt: float = 0.5, match: float = 1.0):
        self.kp, self.ki, self.i_max, self.dt, self.match = float(kp), float(ki), float(i_max), float(dt), float(match)
        self.config = {"kp": self.kp, "ki": self.ki, "i_max_m_s": self.i_max, "dt_s": self.dt, "match": self.match}
        self.partner: dict = {}
        self.state: dict | None = None
        self.integral = 0.0

    def reset(self, seed: int) -> None:
        self.integral, self.partner, self.state = 0.0, {}, None

    def observe_partner(self, partner: dict) -> None:
        """The episode's partner ``{"id", "model", "params", ...}`` (privileged information)."""
        self.partner = dict(partner)

    def observe_privileged(self, state: dict | None) -> None:
        """The env's ``privileged_state()`` before the coming action: ``g1_nominal`` (11,), ``partner_intent``."""
        self.state = state

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        o = observations["g1"]
        a = np.zeros(11, dtype=np.float64)
        y0 = float(o[SLICES["anchors"]][1])
        self.integral = float(np.clip(self.integral + y0 * self.dt, -self.i_max, self.i_max))
        a[1] = (self.kp * y0 + self.ki * self.integral) / 0.2
        f = None if self.state is None else self.state.get("partner_intent")
        if f is not None and self.match:
            a[:3] += self.match * (float(f) - 1.0) * np.asarray(self.state["g1_nominal"], float)[:3] / M[:3]
        return {"g1": np.clip(a, -1.0, 1.0).astype(np.float32)}
