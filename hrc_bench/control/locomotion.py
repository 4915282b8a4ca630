"""Locomotion, level 1: a kinematic floating base with a lag and saturation model, and a gait phase that
steps the feet.

The base reference (x, y, yaw) follows the shaped planar velocity command through

    saturation   v_x ∈ [−0.5, 1.0] m/s,  v_y ∈ [−0.3, 0.3] m/s,  ω ∈ [−1, 1] rad/s   (heading frame)
    lag          v̇ = (sat(v_cmd) − v) / τ,   τ = 0.25 s (first order; 95 % after 0.75 s)

and is integrated in the world. While the robot moves (or a foot is away from its nominal place under the
base), the feet alternate swings of `swing_time` s: the swing foot lifts `step_height` m on a raised-cosine arc (zero vertical speed at lift-off and touch-down) and
lands where a Raibert-style rule puts it — under its hip at the predicted touchdown pose, plus half the
distance the base travels during the next stance — while the other foot holds its world pose.

`LocomotionModel` is the seam: a level-2 LIPM/ZMP pattern generator implements the same protocol and
also produces a CoM reference.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np


def rot2(yaw: float) -> np.ndarray:
    """(2, 2) planar rotation by yaw [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array(((c, -s), (s, c)))


def wrap(a):
    """Angle(s) wrapped to [−π, π)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


@dataclass
class FootRef:
    """One foot's reference: ankle_roll_link position (3,) world [m], yaw [rad], whether it is in stance."""

    pos: np.ndarray
    yaw: float
    stance: bool = True
    vel: np.ndarray = field(default_factory=lambda: np.zeros(3))  # (3,) feed-forward velocity [m/s]


@dataclass
class LocomotionRef:
    """What the whole-body QP tracks: base planar pose and velocity (world) and both feet."""

    base: np.ndarray  # (3,) x [m], y [m], yaw [rad] world
    base_vel: np.ndarray  # (3,) ẋ, ẏ [m/s], ω [rad/s] world
    feet: tuple[FootRef, FootRef]  # left, right
    com_xy: np.ndarray | None = None  # (2,) level 2 only: CoM reference [m]


class LocomotionModel(Protocol):
    """The seam between the command and the whole-body QP (level 1 here; level 2 = LIPM/ZMP)."""

    def reset(self, base: np.ndarray, feet_offsets: np.ndarray, foot_z: float) -> LocomotionRef: ...

    def step(self, v_cmd: np.ndarray, dt: float) -> LocomotionRef: ...

    def shift(self, delta: np.ndarray) -> None: ...


@dataclass
class GaitConfig:
    """Level-1 locomotion parameters (docs/CONTROLLER.md §Locomotion)."""

    v_min: tuple = (-0.5, -0.3, -1.0)  #: saturation lower bounds (v_x [m/s], v_y [m/s], ω [rad/s])
    v_max: tuple = (1.0, 0.3, 1.0)  #: saturation upper bounds
    tau: float = 0.25  #: first-order lag time constant [s]
    swing_time: float = 0.4  #: duration of one swing [s] (G1 gait period 0.8 s, unitree_rl_gym)
    step_height: float = 0.08  #: swing apex above the floor [m] (unitree_rl_gym G1 swing height target)
    moving_eps: float = 0.02  #: |v| [m/s or rad/s] below which the base counts as still
    settle_eps: float = 0.015  #: foot placement error [m] (or 0.03 rad) that still triggers a step
    max_step: float = 0.35  #: longest step from the stance foot [m]


class KinematicGait:
    """Level-1 `LocomotionModel`: lagged, saturated base velocity and an alternating swing schedule."""

    def __init__(self, cfg: GaitConfig | None = None):
        self.cfg = cfg or GaitConfig()
        self.vmin = np.array(self.cfg.v_min, float)
        self.vmax = np.array(self.cfg.v_max, float)

    def reset(self, base, feet_offsets, foot_z):
        """base (3,) world x, y, yaw; feet_offsets (2, 2) nominal foot xy in the heading frame; foot_z [m]."""
        self.base = np.array(base, float)
        self.v_body = np.zeros(3)  # lagged velocity in the heading frame
        self.offsets = np.asarray(feet_offsets, float).copy()
        self.foot_z = float(foot_z)
        R = rot2(self.base[2])
        self.feet = tuple(FootRef(np.array([*(self.base[:2] + R @ o), foot_z]), float(self.base[2]))
                          for o in self.offsets)
        self.swing = -1  # index of the swinging foot, −1 for none
        self.phase = 0.0  # swing progress in [0, 1)
        self.next_swing = 0
        self._lift = np.zeros(3)
        self._lift_yaw = 0.0
        return self.ref()

    def ref(self) -> LocomotionRef:
        R = rot2(self.base[2])
        vw = np.array([*(R @ self.v_body[:2]), self.v_body[2]])
        return LocomotionRef(self.base.copy(), vw, self.feet)

    def nominal_foot(self, i: int, t_ahead: float) -> tuple[np.ndarray, float]:
        """Where foot i lands: base predicted t_ahead [s] ahead, plus half a stance of travel (Raibert)."""
        yaw = self.base[2] + self.v_body[2] * t_ahead
        ym = 0.5 * (self.base[2] + yaw)
        xy = self.base[:2] + rot2(ym) @ self.v_body[:2] * t_ahead
        half = 0.5 * self.cfg.swing_time
        yaw_l = yaw + self.v_body[2] * half
        # rotation about the base while turning: place the foot where its hip will be mid-stance
        xy_l = xy + rot2(yaw_l) @ self.offsets[i] + rot2(yaw) @ self.v_body[:2] * half
        return xy_l, float(yaw_l)

    def _needs_step(self, v_cmd) -> bool:
        if np.any(np.abs(v_cmd) > self.cfg.moving_eps) or np.any(np.abs(self.v_body) > self.cfg.moving_eps):
            return True
        for i, f in enumerate(self.feet):
            xy, yaw = self.nominal_foot(i, 0.0)
            if np.linalg.norm(f.pos[:2] - xy) > self.cfg.settle_eps or abs(wrap(f.yaw - yaw)) > 2 * self.cfg.settle_eps:
                return True
        return False

    def step(self, v_cmd, dt):
        """v_cmd (3,) shaped (v_x, v_y, ω) in the heading frame; dt [s]. Returns the new reference."""
        c = self.cfg
        v_sat = np.clip(v_cmd, self.vmin, self.vmax)
        self.v_body += (v_sat - self.v_body) * (1.0 - np.exp(-dt / c.tau))
        R = rot2(self.base[2] + 0.5 * self.v_body[2] * dt)
        self.base[:2] += R @ self.v_body[:2] * dt
        self.base[2] = wrap(self.base[2] + self.v_body[2] * dt)

        if self.swing < 0 and self._needs_step(v_sat):
            self.swing = self.next_swing
            self.phase = 0.0
            f = self.feet[self.swing]
            f.stance = False
            self._lift = f.pos.copy()
            self._lift_yaw = f.yaw
        if self.swing >= 0:
            i = self.swing
            f = self.feet[i]
            self.phase = min(self.phase + dt / c.swing_time, 1.0)
            s = self.phase
            t_left = (1.0 - s) * c.swing_time
            xy, yaw = self.nominal_foot(i, t_left)
            other = self.feet[1 - i].pos[:2]
            d = xy - other
            n = np.linalg.norm(d)
            if n > c.max_step:
                xy = other + d * (c.max_step / n)
            # smooth horizontal interpolation (C1 smoothstep) and a raised cosine in height
            b = s * s * (3.0 - 2.0 * s)
            db = 6.0 * s * (1.0 - s) / c.swing_time
            new = np.empty(3)
            new[:2] = self._lift[:2] + (xy - self._lift[:2]) * b
            new[2] = self.foot_z + 0.5 * c.step_height * (1.0 - np.cos(2.0 * np.pi * s))
            f.vel = np.array([*((xy - self._lift[:2]) * db),
                              c.step_height * np.pi * np.sin(2.0 * np.pi * s) / c.swing_time])
            f.pos = new
            f.yaw = float(self._lift_yaw + wrap(yaw - self._lift_yaw) * b)
            if s >= 1.0:
                f.pos[2] = self.foot_z
                f.vel = np.zeros(3)
                f.stance = True
                self.swing = -1
                self.next_swing = 1 - i
        return self.ref()

    def shift(self, delta):
        """Translate the whole reference (base and feet) by delta (2,) [m] world — the pull-back rule."""
        self.base[:2] += delta
        for f in self.feet:
            f.pos[:2] += delta
        self._lift[:2] += delta
