"""The anchor-provider interface (entry-point group ``hrc_bench.anchor_providers``), SPEC.md §1 F_COG.

Each agent's provider proposes a sequence of planar waypoints for the object's CoM from that agent's
egocentric view; :func:`hrc_bench.cognition.consensus.reconcile` merges the two proposals into the one
sequence T that feeds the observation's guidance block and the nominal controller.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import numpy as np

from hrc_bench.scenario import Pose2D, ScenarioSpec


@dataclass(frozen=True)
class AgentView:
    """What one agent senses when it plans, all in the world frame.

    agent: "g1" or "human". pose: the agent's base pose. object_pose: the object's planar CoM pose.
    ray_angles: (36,) ray directions [rad] relative to the agent's heading.
    ray_dist: (36,) distance to the first hit [m], ``ray_max`` where nothing was hit.
    ray_max: the rays' range [m]. goal: the task goal for the object's CoM.
    scenario: the full spec — privileged; only the ``oracle`` provider may read its walls. The others may
    read the task (goal, tolerances, object size, placements), never ``walls`` or ``arena``.
    partner: the partner agent's view as exchanged between the agents (added for the cognition layer's
    multi-view fusion; ``None`` when nothing was exchanged). A partner's own ``partner`` is ``None``.
    ray_own: (36,) bool, the ray's hit is on the agent's own formation (its partner's body, or the object),
    which the agent tells from a wall because it knows where its partner is and what it holds; ``None``
    where that is not given (the maps then take every hit near the formation as its own).
    """

    agent: str
    pose: Pose2D
    object_pose: Pose2D
    ray_angles: np.ndarray
    ray_dist: np.ndarray
    ray_max: float
    goal: Pose2D
    scenario: ScenarioSpec
    partner: "AgentView | None" = None
    ray_own: np.ndarray | None = None

    def with_partner(self, other: "AgentView | None") -> "AgentView":
        """This view with ``other`` (stripped of its own partner) attached as ``partner``."""
        return replace(self, partner=None if other is None else replace(other, partner=None))


class AnchorProvider(Protocol):
    """Proposes anchors. ``propose`` returns (K, 3) world-frame waypoints (x [m], y [m], yaw [rad]) for the
    object's CoM, ending at the goal; K ≥ 1. The yaw column is the heading the object should have there."""

    id: str  #: versioned id, e.g. "oracle-v0"

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None: ...

    def propose(self, view: AgentView) -> np.ndarray: ...
