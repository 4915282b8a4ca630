"""Team metrics of one episode: how fluently the two agents work together, and how hard the robot pushes
on the person. Computed once, here, from samples the episode driver feeds in; carried in ``info["episode"]``.

Fluency (after Hoffman, "Evaluating Fluency in Human–Robot Collaboration", IEEE THMS 2019: concurrent
activity, human and robot idle time, functional delay), from the two agents' planar base velocities
sampled every ``dt`` seconds:

- ``concurrent_motion``: share of samples in which both agents move (base speed > ``v_move`` [m/s]).
- ``idle_g1`` / ``idle_human``: share of samples in which that agent stands (speed ≤ ``v_move``) while the
  other moves — the time one waits for the other.
- ``lead_lag_s``: the leader–follower delay [s]: the lag τ that maximises the normalised cross-correlation
  of the two agents' speeds (means removed) over |τ| ≤ ``max_lag_s``; τ > 0 when the G1's speed follows
  the human's τ later (the human leads), τ < 0 when the G1 leads. None with fewer than 4 samples or a
  constant speed.
- ``object_jerk_rms``: root mean square of the object's jerk [m/s³], the second finite difference of its
  sampled planar velocity divided by dt²; smooth transport keeps it small.

Human safety, from the force the object exerts on the human's two hands [N] (their vector sum's norm,
sampled with the velocities):

- ``hand_force_peak_n`` and ``hand_force_p95_n`` (95th percentile, numpy's linear interpolation).
- ``time_over_limit_s``: time above ``force_limit_n`` = 140 N [s], the quasi-static contact limit for the
  hand and fingers in ISO/TS 15066:2016 ("Robots and robotic devices — Collaborative robots", Annex A,
  Table A.2). It is a contact-pain threshold for a robot touching a person; here it bounds the force the
  person must hold through the shared object.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FORCE_LIMIT_N = 140.0
"""ISO/TS 15066:2016 Table A.2, hand/fingers, quasi-static contact [N]."""


def grasp_axis(spec, obj_yaw: float) -> np.ndarray:
    """(2,) unit vector, world plane: from the midpoint of the G1's two grasp points to the human's
    (ScenarioSpec placements, object frame), turned by the object's yaw [rad]."""
    g = 0.5 * (np.asarray(spec.g1.grasp_left[:2]) + np.asarray(spec.g1.grasp_right[:2]))
    h = 0.5 * (np.asarray(spec.human.grasp_left[:2]) + np.asarray(spec.human.grasp_right[:2]))
    d = h - g
    c, s = math.cos(obj_yaw), math.sin(obj_yaw)
    e = np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])
    return e / max(float(np.linalg.norm(e)), 1e-9)


def internal_force(force_on_g1: np.ndarray, force_on_human: np.ndarray, axis: np.ndarray) -> float:
    """The internal force of the two agents' grip on the object [N]: how hard they push (> 0) or pull (< 0)
    against each other through it, the part of their forces that moves nothing (the null space of the grasp
    map; for two grasps in the plane it lies along the line between them: Walker, Freeman & Marcus,
    "Analysis of motion and internal loading of objects grasped by multiple cooperating manipulators",
    IJRR 1991). With f_g, f_h the forces the G1 and the human exert on the object (minus the forces the
    object exerts on their hands, ``force_on_*`` (2, 3) [N] world, summed over the hands) and e the unit
    ``axis`` from the G1's grasp to the human's (:func:`grasp_axis`): f_int = (f_g·e − f_h·e) / 2. The part
    both put into moving the object (its friction, its inertia, turning it) is not in it."""
    e = np.asarray(axis, dtype=np.float64)[:2]
    f_g = -np.asarray(force_on_g1, dtype=np.float64).sum(axis=0)[:2]
    f_h = -np.asarray(force_on_human, dtype=np.float64).sum(axis=0)[:2]
    return 0.5 * float(f_g @ e - f_h @ e)


@dataclass(frozen=True)
class TeamConfig:
    """v_move [m/s]: speed above which an agent counts as moving. max_lag_s [s]: cross-correlation window.
    force_limit_n [N]: the human-safety threshold (ISO/TS 15066 hand, quasi-static)."""

    v_move: float = 0.05
    max_lag_s: float = 2.0
    force_limit_n: float = FORCE_LIMIT_N


class TeamMetrics:
    """Accumulates samples of one episode; :meth:`result` gives the metrics (module docstring)."""

    KEYS = ("concurrent_motion", "idle_g1", "idle_human", "lead_lag_s", "object_jerk_rms",
            "hand_force_peak_n", "hand_force_p95_n", "time_over_limit_s")

    def __init__(self, dt: float, cfg: TeamConfig | None = None):
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.dt, self.cfg = float(dt), cfg or TeamConfig()
        self.reset()

    def reset(self) -> None:
        self._g1, self._human, self._obj, self._force = [], [], [], []

    def add(self, v_g1, v_human, v_obj, hand_force) -> None:
        """One sample: the G1's and the human's planar base velocity (2,) [m/s, world], the object's planar
        velocity (2,) [m/s], and the force on the human's hands (2, 3) or (3,) [N, world]."""
        self._g1.append(float(np.hypot(*np.asarray(v_g1, float)[:2])))
        self._human.append(float(np.hypot(*np.asarray(v_human, float)[:2])))
        self._obj.append(np.asarray(v_obj, float)[:2].copy())
        f = np.asarray(hand_force, float)
        self._force.append(float(np.linalg.norm(f.sum(axis=0) if f.ndim == 2 else f)))

    def lead_lag(self) -> float | None:
        g, h = np.asarray(self._g1), np.asarray(self._human)
        n = g.size
        if n < 4:
            return None
        g, h = g - g.mean(), h - h.mean()
        norm = math.sqrt(float(g @ g) * float(h @ h))
        if norm <= 1e-12:
            return None
        max_k = min(n - 2, int(round(self.cfg.max_lag_s / self.dt)))
        best_k, best = 0, -np.inf
        for k in range(-max_k, max_k + 1):      # corr(k) = Σ_t h[t] g[t + k]: the G1 k samples after the human
            c = float(h[max(0, -k):n - max(0, k)] @ g[max(0, k):n - max(0, -k)]) / norm
            if c > best + 1e-12 or (abs(c - best) <= 1e-12 and abs(k) < abs(best_k)):
                best_k, best = k, c
        return best_k * self.dt

    def result(self) -> dict:
        """The metrics; None where there were no samples (or, for the jerk, fewer than 3)."""
        if not self._g1:
            return dict.fromkeys(self.KEYS)
        cfg = self.cfg
        g, h = np.asarray(self._g1) > cfg.v_move, np.asarray(self._human) > cfg.v_move
        v = np.asarray(self._obj)
        jerk = np.diff(v, n=2, axis=0) / self.dt ** 2 if len(v) >= 3 else None
        f = np.asarray(self._force)
        return {"concurrent_motion": float(np.mean(g & h)), "idle_g1": float(np.mean(~g & h)),
                "idle_human": float(np.mean(g & ~h)), "lead_lag_s": self.lead_lag(),
                "object_jerk_rms": float(np.sqrt(np.mean(np.sum(jerk ** 2, axis=1)))) if jerk is not None else None,
                "hand_force_peak_n": float(f.max()), "hand_force_p95_n": float(np.percentile(f, 95)),
                "time_over_limit_s": float(np.sum(f > cfg.force_limit_n) * self.dt)}
