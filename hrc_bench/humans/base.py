"""The partner-model interface (entry-point group ``hrc_bench.humans``).

A partner model drives the human from what the human can sense: its own 210-value observation and the
force it feels at its hands. It returns the human's action a ∈ [-1, 1]^11 (the same residual semantics as
the G1, SPEC.md §3: u = u_base + M·a), so a scripted partner and a learned MARL policy are interchangeable.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from hrc_bench.scenario import ScenarioSpec


@dataclass(frozen=True)
class PartnerContext:
    """What a partner model may use besides its observation, at one policy step.

    t: time since reset [s]. dt: policy period [s].
    u_base: (11,) the nominal command the human would follow with a = 0 (physical units, control/command.py).
    scale: (11,) the diagonal of M, so a = (u_wanted − u_base) / scale.
    hand_force: (2, 3) force the object exerts on the left/right hand [N], world frame, averaged over the
        last policy period.
    heading: the human's yaw [rad] (to rotate hand_force into its own frame).
    """

    t: float
    dt: float
    u_base: np.ndarray
    scale: np.ndarray
    hand_force: np.ndarray
    heading: float


class PartnerModel(Protocol):
    """A scripted (or learned) human partner. Deterministic given the rng passed to ``reset``."""

    id: str                      #: versioned id, e.g. "follower-v0"
    params: dict                 #: its parameters, JSON-serialisable, recorded in every result

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        """Start an episode of ``scenario``; draw any randomness from ``rng`` only."""

    def act(self, obs: np.ndarray, ctx: PartnerContext) -> np.ndarray:
        """Return the human's action a, shape (11,), values in [-1, 1]."""
