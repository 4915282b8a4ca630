"""The shared team reward of SPEC.md §4.

    R_t = α·Δd_traj − β·Σ_j |z_j − z̄| − γ·I_drop

Δd_traj [m]: the decrease, over the policy step, of the object's distance to the current anchor w_k, counted
only while the object's CoM is within the scenario's corridor half-width δ of the anchor path; the current
anchor advances once the object is within ``reach_radius`` of it. The tilt term sums the four top-face
corners' height deviations from their mean [m]; it is zero for pushed objects (OSP). I_drop is 1 on the
step an end-effector lets go or the object falls. Every agent gets R_t.

Defaults: α = 10 per metre of progress (a step at 0.35 m/s earns ≈ 1.75), β = 2 per metre of corner
deviation (a 3 m board tilted 5° costs ≈ 0.52 per step), γ = 50 (one drop outweighs ~30 steps of progress).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_bench.task.nominal import closest_on_path


@dataclass
class RewardConfig:
    alpha: float = 10.0
    beta: float = 2.0
    gamma: float = 50.0
    reach_radius: float = 0.35  # [m]



class RewardTracker:
    def __init__(self, cfg: RewardConfig, corridor: float, carried: bool):
        self.cfg, self.corridor, self.carried = cfg, corridor, carried

    def reset(self, path: np.ndarray, obj_xy: np.ndarray) -> None:
        """path (N, 2): the anchor path starting at the object's position when the anchors were made."""
        self.path = np.asarray(path, float)
        self.k = 1 if len(self.path) > 1 else 0
        self.prev = np.asarray(obj_xy, float).copy()

    def step(self, obj_xy: np.ndarray, corners_z: np.ndarray, dropped: bool) -> tuple[float, dict]:
        w = self.path[self.k]
        _, _, dev = closest_on_path(self.path, obj_xy)
        progress = float(np.linalg.norm(w - self.prev) - np.linalg.norm(w - obj_xy)) if dev <= self.corridor else 0.0
        while self.k < len(self.path) - 1 and np.linalg.norm(self.path[self.k] - obj_xy) < self.cfg.reach_radius:
            self.k += 1
        self.prev = np.asarray(obj_xy, float).copy()
        tilt = float(np.abs(corners_z - corners_z.mean()).sum()) if self.carried else 0.0
        terms = {"progress": self.cfg.alpha * progress, "tilt": -self.cfg.beta * tilt,
                 "drop": -self.cfg.gamma * float(dropped)}
        return float(sum(terms.values())), terms
