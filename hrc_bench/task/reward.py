"""The shared team reward of SPEC.md §4.

    R_t = α·Δd_traj − β·Σ_j |z_j − z̄| − γ·I_drop

Δd_traj [m]: the decrease, over the policy step, of the object's distance to the current anchor w_k, counted
only while the object's CoM is within the scenario's corridor half-width δ of the anchor path; the current
anchor advances once the object is within ``reach_radius`` of it. The tilt term sums the four top-face
corners' height deviations from their mean [m]; it is zero for pushed objects (OSP). I_drop is 1 on the
step an end-effector lets go or the object falls. Every agent gets R_t.

Defaults: α = 10 per metre of progress (a step at 0.35 m/s earns ≈ 1.75), β = 2 per metre of corner
deviation (a 3 m board tilted 5° costs ≈ 0.52 per step), γ = 50 (one drop outweighs ~30 steps of progress).

Versions (``RewardConfig.version``, recorded with the env config in every result and checkpoint):

- ``"v1"`` (default, the paper's): the three terms above; ``terms`` = {progress, tilt, drop}.
- ``"v2"`` points at success, which v1 does not (closing the last 6 cm was worth 0.5–2 % of a return):
  v1's terms plus
    heading = κ·(|e_ψ,t−1| − |e_ψ,t|), the decrease of the object's heading error to the goal heading
              [rad], only where the goal has a heading tolerance (else 0);
    success = +S on the step the task succeeds;
    failure = −P[cause] on the step it fails (drop: 0, as γ already charged it).
  κ = 10 per rad (turning 20° toward the goal earns ≈ 3.5, as 0.35 m of progress does), S = 50 (about the
  progress of a whole 5 m transport), P = 25 for tilt, collision, balance, release and timeout. Every step's
  ``terms`` has all six keys.
- ``"v3"`` points at what makes a partner let go, which v1 charges only once it has (drops and releases are
  most of protocol v2's losses; docs/TRAINING.md, item 5): v1's three terms plus a dense cost of the internal
  force, the quantity a partner's ``tolerance_n`` is judged on (humans/base.py ``ForceTolerance``),
    force = −η·max(|F| − F₀, 0),
  F [N] the internal force of the two agents' grip over the policy step (> 0 they push, < 0 they pull against
  each other through the object; task/team.py ``internal_force``). η = 0.05 per N, F₀ = 5 N (below every
  train partner's tolerance, 5–30 N): −0.5 a step at 15 N, −1 at 25 N, against ≈ 1.75 for a step of
  progress at the plan's pace and 50 for a drop. ``terms`` = {progress, tilt, drop, force}.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hrc_bench.task.nominal import closest_on_path


EXTRA_TERMS = {"v1": (), "v2": ("heading", "success", "failure"), "v3": ("force",)}  #: each version's terms beyond v1's three
VERSIONS = tuple(EXTRA_TERMS)
FAILURE_PENALTY = {"drop": 0.0, "tilt": 25.0, "collision": 25.0, "balance": 25.0, "release": 25.0, "timeout": 25.0, "physics": 0.0}


@dataclass
class RewardConfig:
    """version: one of VERSIONS (module docstring). alpha [1/m], beta [1/m], gamma, reach_radius [m]: v1's.
    kappa [1/rad], success_bonus, failure_penalty {cause: penalty}: v2's. eta [1/N], force_deadband_n [N]: v3's."""

    alpha: float = 10.0
    beta: float = 2.0
    gamma: float = 50.0
    reach_radius: float = 0.35  # [m]
    version: str = "v1"
    kappa: float = 10.0
    success_bonus: float = 50.0
    failure_penalty: dict = field(default_factory=lambda: dict(FAILURE_PENALTY))
    eta: float = 0.05
    force_deadband_n: float = 5.0

    def __post_init__(self):
        if self.version not in VERSIONS:
            from hrc_bench.errors import UnknownNameError
            raise UnknownNameError("reward version", self.version, VERSIONS)


def wrap(angle: float) -> float:
    """Angle wrapped to (−π, π] [rad]."""
    return float(math.atan2(math.sin(angle), math.cos(angle)))


class RewardTracker:
    """The reward of one episode. goal_yaw: the goal heading [rad] when success needs it, else None."""

    def __init__(self, cfg: RewardConfig, corridor: float, carried: bool, goal_yaw: float | None = None):
        self.cfg, self.corridor, self.carried, self.goal_yaw = cfg, corridor, carried, goal_yaw
        self.prev_yaw_err: float | None = None

    def reset(self, path: np.ndarray, obj_xy: np.ndarray, yaw: float | None = None) -> None:
        """path (N, 2): the anchor path starting at the object's position when the anchors were made.
        yaw: the object's heading [rad] at the start of an episode (a replan passes none: it keeps the
        heading term's reference)."""
        self.path = np.asarray(path, float)
        self.k = 1 if len(self.path) > 1 else 0
        self.prev = np.asarray(obj_xy, float).copy()
        if yaw is not None and self.goal_yaw is not None:
            self.prev_yaw_err = abs(wrap(yaw - self.goal_yaw))

    def zero_terms(self) -> dict:
        """Every term of this version at 0.0 (a step that earned nothing, e.g. a physics failure)."""
        return dict.fromkeys(("progress", "tilt", "drop") + EXTRA_TERMS[self.cfg.version], 0.0)

    def terminal(self, success: bool, failure: str | None) -> dict:
        """The outcome terms for the step an episode ends on, for a version that has them (v2; v1, v3: none)."""
        if "success" not in EXTRA_TERMS[self.cfg.version]:
            return {}
        return {"success": self.cfg.success_bonus if success else 0.0,
                "failure": -float(self.cfg.failure_penalty.get(failure, 0.0)) if failure else 0.0}

    def step(self, obj_xy: np.ndarray, corners_z: np.ndarray, dropped: bool,
             yaw: float | None = None, internal_force_n: float = 0.0) -> tuple[float, dict]:
        """The step's reward and its terms. obj_xy (2,) [m]; corners_z (4,) top-face corner heights [m];
        dropped: the drop event; yaw: the object's heading [rad] (v2's heading term); internal_force_n: the
        internal force over the step [N] (v3's force term)."""
        w = self.path[self.k]
        _, _, dev = closest_on_path(self.path, obj_xy)
        progress = float(np.linalg.norm(w - self.prev) - np.linalg.norm(w - obj_xy)) if dev <= self.corridor else 0.0
        while self.k < len(self.path) - 1 and np.linalg.norm(self.path[self.k] - obj_xy) < self.cfg.reach_radius:
            self.k += 1
        self.prev = np.asarray(obj_xy, float).copy()
        tilt = float(np.abs(corners_z - corners_z.mean()).sum()) if self.carried else 0.0
        terms = {"progress": self.cfg.alpha * progress, "tilt": -self.cfg.beta * tilt,
                 "drop": -self.cfg.gamma * float(dropped)}
        if self.cfg.version == "v2":
            heading = 0.0
            if self.goal_yaw is not None and yaw is not None:
                err = abs(wrap(yaw - self.goal_yaw))
                if self.prev_yaw_err is not None:
                    heading = self.cfg.kappa * (self.prev_yaw_err - err)
                self.prev_yaw_err = err
            terms.update(heading=heading, success=0.0, failure=0.0)
        elif self.cfg.version == "v3":
            terms["force"] = -self.cfg.eta * max(abs(float(internal_force_n)) - self.cfg.force_deadband_n, 0.0)
        return float(sum(terms.values())), terms
