"""``straight-v0``: a straight line from the object to the goal — the paper's "no cognition" ablation."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.paths import ANCHOR_SPACING, densify
from hrc_bench.scenario import ScenarioSpec


@dataclass
class StraightProvider:
    """Anchors every ``spacing`` [m] (at most) on the segment from the object's CoM to the goal, the yaw
    interpolated from the object's yaw to the goal's along the shorter arc; the last anchor is the goal.
    Ignores every obstacle."""

    spacing: float = ANCHOR_SPACING
    id: str = "straight-v0"

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        pass

    def propose(self, view: AgentView) -> np.ndarray:
        o, g = view.object_pose, view.goal
        return densify(np.array([[o.x, o.y, o.yaw], [g.x, g.y, g.yaw]]), self.spacing, yaw_weight=0.0)
