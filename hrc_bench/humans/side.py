"""The human side of one policy step: the partner model acting through the human body, or a learner's action
with its overrides (ARCHITECTURE.md "partner body + model"). It knows nothing of the G1.

The body (world/human.py ``HumanBody``) is passed in on every call: a rebuilt world makes a new one.
"""
from __future__ import annotations

import numpy as np

from hrc_bench.humans.base import PartnerContext
from hrc_bench.task import action as A


class HumanSide:
    """``partner``: the partner model (humans/base.py) that drives the human when no learner does.

    ``grip``: what this step asked of the body's grip — None (as is), False (let go) or True (grip again) —
    kept for the step's applied actions (a replay feeds it back)."""

    def __init__(self, partner):
        self.partner = partner
        self.grip: bool | None = None

    def act(self, obs: np.ndarray, ctx: PartnerContext, body) -> np.ndarray:
        """The partner model's (11,) action for observation ``obs`` (210,), read by the action rule; its
        ``yield_gain`` (how much the body yields to its hand forces, 1 unless the model says otherwise) and
        ``grip`` (let go / grip again; None: as is) are applied to ``body`` now."""
        a = A.validate(self.partner.act(obs, ctx), "human (partner model)")
        body.yield_gain = float(np.clip(getattr(self.partner, "yield_gain", 1.0), 0.0, 1.0))
        self.set_grip(body, getattr(self.partner, "grip", None))
        return a

    def override(self, acts: dict, body, human_yield=None, human_grip=None) -> None:
        """A learner drives the human (its action in ``acts``): apply its ``human_yield`` / ``human_grip``
        (each None: unchanged), read by ``task.action.validate_human_overrides`` (``ActionError``, nothing
        applied, when either is wrong)."""
        human_yield, human_grip = A.validate_human_overrides(acts, human_yield, human_grip)
        if human_yield is not None:
            body.yield_gain = human_yield
        self.set_grip(body, human_grip)

    def set_grip(self, body, hold: bool | None) -> None:
        """This step's grip request (None: as is) applied to ``body`` and kept in ``grip``."""
        self.grip = None if hold is None else bool(hold)
        if self.grip is not None:
            body.set_grip(self.grip)
