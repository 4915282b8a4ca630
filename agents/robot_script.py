"""robot-script: the scripted baseline — a = 0, the nominal transport controller alone (SPEC.md §3).

It controls the G1 only; the human is driven by the partner model. The residual action is zero, so the
G1 follows u = u_base: anchor-tracking base motion and the default wrist pose.
"""
from __future__ import annotations

import numpy as np

ACTION_DIM = 11


class RobotScript:
    """Agent factory and agent in one: ``RobotScript(checkpoint=None)``; needs no weights."""

    id = "robot-script-v0"
    controls = ("g1",)
    learned = False

    def __init__(self, checkpoint: str | None = None, **kwargs):
        self.config: dict = {}

    def reset(self, seed: int) -> None:
        """Nothing is random in the script."""

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        return {a: np.zeros(ACTION_DIM, dtype=np.float32) for a in self.controls if a in observations}
