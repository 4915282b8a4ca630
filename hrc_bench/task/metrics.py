"""Episode outcome and metrics: computed once, in the task, carried in ``info["episode"]`` at the end.

Evaluation and the leaderboard only aggregate these; nothing downstream recomputes success.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

FAILURES = ("drop", "tilt", "collision", "balance", "timeout", "physics")
"""Failure causes: the object was dropped (a grasp broke or it fell below the drop height); its tilt
exceeded the scenario's limit; the object or an agent hit a wall; the G1 lost balance (ZMP outside the
support polygon for too long); time ran out; a physics blow-up (non-finite state)."""


@dataclass
class EpisodeMetrics:
    """Per-episode record (units in the field names' docs).

    success: the geometric goal was met. failure: one of FAILURES, or None on success.
    duration_s: Γ, simulated time to the end of the episode [s].
    tilt_rate_deg_s: α̇, mean |dα/dt| of the object's tilt [°/s]; None for pushed objects (OSP).
    max_tilt_deg: largest tilt [°] (None for OSP). drop: the object was dropped.
    mean_hand_force_n / peak_hand_force_n: human-hand interaction force magnitude, per hand, mean and peak [N].
    path_deviation_m: mean distance of the object's CoM from the anchor path [m].
    final_pos_error_m / final_yaw_error_deg: distance to the goal at the end.
    """

    success: bool
    failure: str | None
    duration_s: float
    tilt_rate_deg_s: float | None
    max_tilt_deg: float | None
    drop: bool
    mean_hand_force_n: float
    peak_hand_force_n: float
    path_deviation_m: float
    final_pos_error_m: float
    final_yaw_error_deg: float | None
    steps: int

    def to_dict(self) -> dict:
        return asdict(self)
