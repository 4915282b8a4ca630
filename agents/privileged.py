"""privileged: a scripted reference that may read what a contestant may not — the headroom on the board.

It is not a contestant (``reference = True``; the board shows it as a reference row): it shows that the
protocol's episodes are solvable, and how far robot-script (a = 0) is from that. On top of the nominal
controller it adds two residuals to the G1's command (u = u_base + M·a, ``ActionConfig.scale``):

- **Lateral PI** on the object's offset from the plan: y₀ = the first anchor's lateral coordinate relative to
  the object, in the G1's heading frame [m] (observation slice ``anchors``); I ← clip(I + y₀·dt, ±I_max);
  a_vy = clip((k_p·y₀ + k_i·I) / 0.2 m, −1, 1). The integral removes the steady offset a constant
  sideways pull (a drifter) leaves on the proportional nominal controller.
- **Waiting for a stopped partner** (privileged, off by default: ``hold = 0``): evaluation tells it the
  episode's partner model and parameters (``observe_partner``, called after ``reset`` for agents with
  ``privileged = True``). With a partner that pauses or tires (hesitant, fatigued) and the partner's base
  speed below ``stop_speed`` [m/s] (``ptn_vel``), it holds its own forward speed back: a_vx = −``hold``.
  Measured with ``hold = 1`` on 189 protocol-v2 test-id episodes (docs/experiments/
  v2probe-privileged-wait-test-id-21.json): the braking cost 4 balance failures in hesitant episodes the
  script wins, so it is off.

Everything it reads is in the G1's observation except the partner's identity, which no contestant gets.
"""
from __future__ import annotations

import numpy as np

from hrc_bench.task.observation import SLICES

WAITS_FOR = ("hesitant", "fatigued")
"""Partner models whose stops the reference waits out instead of pulling through."""


class PrivilegedReference:
    """Agent factory and agent in one (no weights): ``PrivilegedReference(checkpoint=None, **gains)``."""

    id = "privileged-v0"
    controls = ("g1",)
    learned = False
    privileged = True          #: evaluation calls observe_partner(partner) after reset
    reference = True           #: the board shows it as a reference row, not a contestant

    def __init__(self, checkpoint: str | None = None, kp: float = 1.0, ki: float = 0.5, i_max: float = 0.4,
                 dt: float = 0.5, stop_speed: float = 0.05, hold: float = 0.0):
        self.kp, self.ki, self.i_max, self.dt = float(kp), float(ki), float(i_max), float(dt)
        self.stop_speed, self.hold = float(stop_speed), float(hold)
        self.config = {"kp": self.kp, "ki": self.ki, "i_max_m_s": self.i_max, "dt_s": self.dt,
                       "stop_speed_m_s": self.stop_speed, "hold": self.hold, "waits_for": list(WAITS_FOR)}
        self.partner: dict = {}
        self.integral = 0.0

    def reset(self, seed: int) -> None:
        self.integral, self.partner = 0.0, {}

    def observe_partner(self, partner: dict) -> None:
        """The episode's partner ``{"id", "model", "params", ...}`` (privileged information)."""
        self.partner = dict(partner)

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        o = observations["g1"]
        a = np.zeros(11, dtype=np.float32)
        y0 = float(o[SLICES["anchors"]][1])
        self.integral = float(np.clip(self.integral + y0 * self.dt, -self.i_max, self.i_max))
        a[1] = np.clip((self.kp * y0 + self.ki * self.integral) / 0.2, -1.0, 1.0)
        if self.partner.get("model") in WAITS_FOR:
            if float(np.hypot(*o[SLICES["ptn_vel"]])) < self.stop_speed:
                a[0] = -self.hold
        return {"g1": a}
