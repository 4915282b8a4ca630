"""Episode outcome and metrics: computed once, in the task, carried in ``info["episode"]`` at the end.

Evaluation and the leaderboard only aggregate these; nothing downstream recomputes success.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

FAILURES = ("drop", "tilt", "collision", "balance", "release", "timeout", "physics")
"""Failure causes: the object was dropped (a grasp broke or it fell below the drop height); its tilt
exceeded the scenario's limit; the object or an agent hit a wall; the G1 lost balance (ZMP outside the
support polygon for too long); the partner let go of the object with both hands for ``release_s`` or
longer (a pushed cart does not fall, so this is how a partner who gives up ends an OSP episode; a carried
object usually drops first); time ran out; a physics blow-up (non-finite state)."""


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


def episode_metric_names() -> tuple[str, ...]:
    """Every key of ``info["episode"]``: :class:`EpisodeMetrics`' fields, then the team metrics
    (task/team.py), then the anchor metrics (task/anchors.py). The one list evaluation, records and the schema test read."""
    from dataclasses import fields

    from hrc_bench.task.anchors import AnchorAudit
    from hrc_bench.task.team import TeamMetrics
    return tuple(f.name for f in fields(EpisodeMetrics)) + TeamMetrics.KEYS + AnchorAudit.KEYS


class MetricTracker:
    """The running statistics of one episode, closed into :class:`EpisodeMetrics` by :meth:`metrics`.

    carried: the object is carried (tilt is tracked) rather than pushed (OSP). tilt_sample_hz: the rate
    [Hz] at which :meth:`tilt` is called (α̇ is the mean of |Δα| · rate over consecutive samples).
    """

    def __init__(self, carried: bool, tilt_sample_hz: float):
        self.carried, self.tilt_sample_hz = carried, tilt_sample_hz
        self.hand_force_sum, self.hand_force_n, self.hand_force_peak = 0.0, 0, 0.0
        self.tilt_prev: float | None = None
        self.tilt_rate_sum, self.tilt_rate_n, self.tilt_max = 0.0, 0, 0.0
        self.dev_sum, self.dev_n = 0.0, 0

    def hand_forces(self, mags) -> None:
        """One physics tick's (2,) magnitudes of the human's left/right hand forces [N]."""
        self.hand_force_sum += float(mags.sum())
        self.hand_force_n += 2
        self.hand_force_peak = max(self.hand_force_peak, float(mags.max()))

    def tilt(self, tilt_rad: float) -> None:
        """One tilt sample of the object [rad] (ignored for pushed objects)."""
        if not self.carried:
            return
        tilt = math.degrees(tilt_rad)
        if self.tilt_prev is not None:
            self.tilt_rate_sum += abs(tilt - self.tilt_prev) * self.tilt_sample_hz
            self.tilt_rate_n += 1
        self.tilt_prev = tilt
        self.tilt_max = max(self.tilt_max, tilt)

    def deviation(self, dev_m: float) -> None:
        """One policy step's distance of the object's CoM from the anchor path [m]."""
        self.dev_sum += dev_m
        self.dev_n += 1

    def metrics(self, *, success: bool, failure: str | None, duration_s: float, drop: bool, pos_error_m: float,
                yaw_error_rad: float | None, steps: int) -> EpisodeMetrics:
        """The episode's record; pos_error_m / yaw_error_rad: the final distance to the goal [m] / [rad]."""
        carried = self.carried
        return EpisodeMetrics(
            success=success, failure=failure, duration_s=round(duration_s, 6),
            tilt_rate_deg_s=(self.tilt_rate_sum / self.tilt_rate_n if self.tilt_rate_n else 0.0) if carried else None,
            max_tilt_deg=self.tilt_max if carried else None, drop=drop,
            mean_hand_force_n=self.hand_force_sum / max(1, self.hand_force_n), peak_hand_force_n=self.hand_force_peak,
            path_deviation_m=self.dev_sum / max(1, self.dev_n), final_pos_error_m=pos_error_m,
            final_yaw_error_deg=math.degrees(yaw_error_rad) if yaw_error_rad is not None else None, steps=steps)
