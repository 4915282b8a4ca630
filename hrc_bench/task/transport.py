"""The transport task of one episode: reward, success and failure judged once per step, metrics, ``info``.

The task reads what the world reported (world/world.py ``StepReadings``) and what sensing read
(env/sensing.py ``Snapshot``); it steps nothing and knows neither API. Each policy step:

1. :meth:`TransportTask.record` takes the physics readings (hand forces and tilt per tick/sample for the
   metrics; a grasp that broke is a drop) and advances the episode's clock (``t`` [s], ``steps``);
2. :meth:`TransportTask.judge` gives the reward and its terms (task/reward.py), the path deviation, and
   the outcome: the first failure that holds among drop (a grasp broke, or the object's CoM fell
   ``drop_height`` below its carry height), tilt (above the scenario's limit), collision (mean wall force
   of the object or an agent above ``collision_force_n``), balance (the G1's monitor says lost) and
   release (the partner has held the object with neither hand for ``release_s``); else
   success when the goal is reached within its tolerances; else timeout (truncated) at the time limit.
   A physics blow-up is :meth:`fail_physics`.
3. :meth:`TransportTask.info` builds the step's ``info`` — the only place it is built, with the keys
   ``INFO_KEYS`` on every step: the reset, a running step, the terminal step and a physics failure.

| key             | value                                                                                   |
|-----------------|-----------------------------------------------------------------------------------------|
| t               | simulated time since the reset [s]                                                      |
| success         | the goal was reached (only ever True on the terminal step)                              |
| failure         | None, or the cause, one of ``task.metrics.FAILURES``                                    |
| anchors         | (K, 3) list: the consensus anchors, world frame (x [m], y [m], yaw [rad])               |
| anchor_provider | ``{agent: provider id}``                                                                |
| cognition       | the cognition layer's summary (``CognitionLayer.info()``)                               |
| replanned       | the cognition layer replanned at this step                                              |
| hand_force      | (2, 3) list: mean force on the human's left/right hand over the step [N], world frame   |
| reward_terms    | ``{term: value}``, summing to the step's reward (all 0.0 at the reset / a physics failure) |
| tilt_deg        | the object's tilt at the end of the step [°] (None on a physics failure)                |
| balance_margin  | the G1's ZMP distance inside its support polygon [m] (None on a physics failure)        |
| episode         | ``EpisodeMetrics.to_dict()`` on the step the episode ends, else None                    |
"""
from __future__ import annotations

import math

import numpy as np

from hrc_bench.geometry import closest_on_path, wrap
from hrc_bench.task.anchors import AnchorAudit
from hrc_bench.task.metrics import MetricTracker
from hrc_bench.task.team import TeamMetrics
from hrc_bench.task.reward import RewardTracker

INFO_KEYS = ("t", "success", "failure", "anchors", "anchor_provider", "cognition", "replanned", "hand_force",
             "reward_terms", "tilt_deg", "balance_margin", "episode")


class TransportTask:
    """The task over episodes of one env. ``cfg``: the :class:`~hrc_bench.env.config.EnvConfig` (reward,
    drop_height, collision_force_n, release_s, tilt_sample_hz). State of the current episode: ``t``
    (simulated time since the reset [s]), ``steps`` (policy steps), ``done``, ``success``, ``failure``,
    ``dropped``, ``released_s`` (how long the partner has held the object with neither hand [s])."""

    def __init__(self, cfg):
        self.cfg, self.spec, self.t, self.steps, self.released_s = cfg, None, 0.0, 0, 0.0
        self.anchor_audit = AnchorAudit()      # judged against the true walls (task/anchors.py)
        self.done, self.success, self.failure, self.dropped = False, False, None, False

    def reset(self, spec, path: np.ndarray, obj) -> None:
        """A new episode of ``spec``; path (N, 2) [m]: the first anchor path; obj: the object's state."""
        self.spec, cfg = spec, self.cfg
        self.reward = RewardTracker(cfg.reward, spec.corridor_half_width, spec.object.carried,
                                    goal_yaw=spec.goal.yaw if spec.goal_yaw_tol is not None else None)
        self.reward.reset(path, obj.pos[:2], yaw=obj.yaw)
        self.tracker = MetricTracker(spec.object.carried, cfg.tilt_sample_hz)
        self.team = TeamMetrics(1.0 / cfg.policy_hz)
        self.anchor_audit.reset(spec, (obj.pos[0], obj.pos[1], obj.yaw))
        self.t, self.steps, self.released_s = 0.0, 0, 0.0
        self.done, self.success, self.failure, self.dropped = False, False, None, False

    def record(self, readings, dt: float) -> None:
        """The physics of one policy step of ``dt`` [s] (``StepReadings``), before it is judged."""
        for mags in readings.human_hand_force_n:
            self.tracker.hand_forces(mags)
        for tilt in readings.tilt:
            self.tracker.tilt(tilt)
        self.dropped |= readings.broke
        self.t += dt
        self.steps += 1

    def sample_team(self, g1, human, obj, hand_force) -> None:
        """One policy step's sample of the team metrics (task/team.py): both agents' states (their planar
        base velocities [m/s]), the object's state, and the mean force on the human's hands (2, 3) [N]."""
        self.team.add(g1.base_vel_xy, human.base_vel_xy, obj.vel[:2], hand_force)

    def judge(self, obj, g1, wall_force: dict, path: np.ndarray,
              partner_holds: bool = True, internal_force_n: float = 0.0) -> tuple[float, dict, bool, bool]:
        """Reward, its terms, terminated, truncated of the step just recorded. obj: the object's state; g1:
        the G1's state; wall_force: ``{body: mean wall force [N]}``; path (N, 2): the anchor path [m];
        partner_holds: the human holds the object with at least one hand at the end of the step;
        internal_force_n: the step's internal force [N] (task/team.py; reward v3's force term)."""
        spec, cfg = self.spec, self.cfg
        self.released_s = 0.0 if partner_holds else self.released_s + 1.0 / cfg.policy_hz
        if not self.dropped and spec.object.carried and obj.pos[2] < spec.object.carry_height - cfg.drop_height:
            self.dropped = True
        rew, terms = self.reward.step(obj.pos[:2], obj.corners[:, 2], self.dropped, yaw=obj.yaw,
                                      internal_force_n=internal_force_n)
        self.tracker.deviation(closest_on_path(path, obj.pos[:2])[2])
        failure = None
        if self.dropped:
            failure = "drop"
        elif spec.object.carried and math.degrees(obj.tilt) > spec.tilt_limit_deg:
            failure = "tilt"
        elif max(wall_force.values()) > cfg.collision_force_n:
            failure = "collision"
        elif getattr(g1, "balance_lost", False):
            failure = "balance"
        elif self.released_s >= cfg.release_s - 1e-9:
            failure = "release"
        pos_err, yaw_err = self.goal_errors(obj)
        reached = pos_err <= spec.goal_pos_tol and (yaw_err is None or yaw_err <= spec.goal_yaw_tol)
        terminated = truncated = False
        if failure is None and reached:
            self.success = self.done = terminated = True
        elif failure is not None:
            self.failure, self.done, terminated = failure, True, True
        elif self.t >= spec.time_limit - 1e-9:
            self.failure, self.done, truncated = "timeout", True, True
        if self.done:                          # v2's outcome terms (v1: none)
            outcome = self.reward.terminal(self.success, self.failure)
            terms.update(outcome)
            rew += sum(outcome.values())
        return rew, terms, terminated, truncated

    def follow_anchors(self, cognition) -> None:
        """The cognition layer after its reset or a policy step's update: the anchor segment the object now
        heads along is judged against the true walls (task/anchors.py)."""
        self.anchor_audit.follow(cognition)

    def replanned(self, path: np.ndarray, obj_xy: np.ndarray) -> None:
        """The cognition layer replanned: progress is measured along the new path (N, 2) from ``obj_xy`` (2,)."""
        self.reward.reset(path, obj_xy)

    def fail_physics(self) -> None:
        """The state went non-finite: the episode ends with failure ``"physics"``."""
        self.failure, self.done = "physics", True

    def goal_errors(self, obj) -> tuple[float, float | None]:
        """Distance of the object's CoM to the goal [m], and its heading error [rad] (None without a yaw goal)."""
        g = self.spec.goal
        pos = float(math.hypot(obj.pos[0] - g.x, obj.pos[1] - g.y))
        yaw = abs(wrap(obj.yaw - g.yaw)) if self.spec.goal_yaw_tol is not None else None
        return pos, yaw

    def info(self, cognition, obj, g1, hand_force=None, terms: dict | None = None, replanned: bool = False) -> dict:
        """The step's ``info`` (module docstring). obj / g1: the object's / G1's state at the end of the step,
        None after a physics failure; hand_force (2, 3) [N] (zeros if None); terms: the reward terms (zeros
        if None)."""
        episode = None
        if self.done:
            pos_err, yaw_err = self.goal_errors(obj) if obj is not None else (float("nan"), None)
            episode = self.tracker.metrics(success=self.success, failure=self.failure, duration_s=self.t,
                                           drop=self.dropped, pos_error_m=pos_err, yaw_error_rad=yaw_err,
                                           steps=self.steps).to_dict()
            episode.update(self.team.result())     # fluency and human safety, sampled at the policy rate
            episode.update(self.anchor_audit.result(self.success, self.failure))   # the plan, against the walls
        return {"t": self.t, "success": self.success, "failure": self.failure, "anchors": cognition.anchors.tolist(),
                "anchor_provider": cognition.provider_ids, "cognition": cognition.info(), "replanned": replanned,
                "hand_force": (np.zeros((2, 3)) if hand_force is None else hand_force).tolist(),
                "reward_terms": self.reward.zero_terms() if terms is None else terms,
                "tilt_deg": math.degrees(obj.tilt) if obj is not None else None,
                "balance_margin": float(getattr(g1, "balance_margin", 0.0)) if g1 is not None else None,
                "episode": episode}
