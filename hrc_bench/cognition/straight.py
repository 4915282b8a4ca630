"""``straight``: anchors on the straight line from the object to the goal — the paper's "no cognition" ablation."""
from __future__ import annotations

import math

import numpy as np

from hrc_bench.cognition.base import AgentView
from hrc_bench.task.observation import wrap


class StraightProvider:
    """Anchors every ``spacing`` metres from the object to the goal; yaw interpolated to the goal's."""

    id = "straight-v0"

    def __init__(self, spacing: float = 0.75):
        self.spacing = spacing

    def reset(self, scenario, rng) -> None:
        self.scenario = scenario

    def propose(self, view: AgentView) -> np.ndarray:
        o, g = view.object_pose, view.goal
        start, end = np.array([o.x, o.y]), np.array([g.x, g.y])
        n = max(1, int(math.ceil(np.linalg.norm(end - start) / self.spacing)))
        f = np.arange(1, n + 1) / n
        xy = start + f[:, None] * (end - start)
        dyaw = wrap(g.yaw - o.yaw) if view.scenario.goal_yaw_tol is not None else 0.0
        return np.column_stack([xy, o.yaw + f * dyaw])
