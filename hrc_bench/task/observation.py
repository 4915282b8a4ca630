"""The 210-value observation of SPEC.md §2, as named slices, each with its frame.

Frames. "heading frame" = the observing agent's planar frame: origin at its base's floor projection, x along
its heading, y to its left, z up from the floor. "goal frame" = origin at the goal position, x along the
goal heading. All planar vectors are rotated into the stated frame; heights stay heights above the floor.

| slice        | dim | content                                                                    | frame            |
|--------------|----:|----------------------------------------------------------------------------|------------------|
| anchors      | 10  | next L = 5 anchors, each w_k − p_obj (x, y)                                | heading (rotation only) |
| ego_pos      | 2   | own base position relative to the goal                                     | goal frame       |
| ego_vel      | 2   | own base velocity                                                          | goal frame       |
| ego_yaw      | 1   | own heading minus the goal heading, wrapped to [−π, π)                     | —                |
| ego_com      | 1   | own CoM height [m]                                                         | floor            |
| ego_pitch    | 1   | own torso pitch [rad], forward positive                                    | —                |
| ego_wrists   | 6   | own left then right wrist position                                         | heading frame    |
| ptn_pos      | 2   | partner base position relative to own base                                 | heading frame    |
| ptn_vel      | 2   | partner base velocity                                                      | heading frame    |
| ptn_yaw      | 1   | partner heading minus own heading, wrapped                                 | —                |
| ptn_com      | 1   | partner CoM height [m]                                                     | floor            |
| ptn_pitch    | 1   | partner torso pitch [rad]                                                  | —                |
| ptn_wrists   | 6   | partner left then right wrist position                                     | heading frame    |
| obj_corners  | 12  | the object's 4 top-face corners (x, y, z) each                             | heading frame    |
| obj_com      | 3   | object CoM position                                                        | heading frame    |
| obj_vel      | 3   | object CoM velocity                                                        | heading (rotation only) |
| contacts     | 4   | binary: own left hand holds, own right hand holds, partner holds (both hands), object touches a wall | — |
| rays         | 36  | 1 − min(d, d_max)/d_max, rays every 10° from the heading, counter-clockwise | heading frame    |
| prev1        | 58  | frame t−1 without rays (slices anchors … contacts)                         | as at t−1        |
| prev2        | 58  | frame t−2 without rays                                                     | as at t−2        |

At reset the previous frames repeat the first one.
"""
from __future__ import annotations

import math

import numpy as np

from hrc_bench.geometry import wrap  # noqa: F401  (re-exported: the observation's angles use it)

DIM = 210
N_ANCHORS = 5
N_RAYS = 36
RAY_MAX = 4.0  # d_max [m]
RAY_ANGLES = np.arange(N_RAYS) * (2 * np.pi / N_RAYS)

_LAYOUT = [("anchors", 10), ("ego_pos", 2), ("ego_vel", 2), ("ego_yaw", 1), ("ego_com", 1), ("ego_pitch", 1),
           ("ego_wrists", 6), ("ptn_pos", 2), ("ptn_vel", 2), ("ptn_yaw", 1), ("ptn_com", 1), ("ptn_pitch", 1),
           ("ptn_wrists", 6), ("obj_corners", 12), ("obj_com", 3), ("obj_vel", 3), ("contacts", 4),
           ("rays", 36), ("prev1", 58), ("prev2", 58)]
SLICES: dict[str, slice] = {}
_i = 0
for _name, _n in _LAYOUT:
    SLICES[_name] = slice(_i, _i + _n)
    _i += _n
assert _i == DIM  # layout is static; checked once at import
FRAME = slice(0, SLICES["rays"].start)  # the 58 values kept in the temporal buffer


def heading_rotation(yaw: float) -> np.ndarray:
    """World → frame rotation (2, 2) for a frame with heading ``yaw`` [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, s], [-s, c]])


def to_heading(points: np.ndarray, base_xy: np.ndarray, yaw: float) -> np.ndarray:
    """World points (..., 3) → heading frame of an agent at base_xy (2,), yaw; z unchanged."""
    pts = np.array(points, float)
    out = pts.copy()
    out[..., :2] = (pts[..., :2] - base_xy) @ heading_rotation(yaw).T
    return out


def rays_feature(dist: np.ndarray) -> np.ndarray:
    return 1.0 - np.minimum(dist, RAY_MAX) / RAY_MAX


class ObservationBuilder:
    """Builds one agent's 210-vector and keeps its two previous frames."""

    def __init__(self):
        self._prev: list[np.ndarray] = []

    def reset(self) -> None:
        self._prev = []

    def build(self, me, partner, obj, anchors_xy: np.ndarray, contacts: np.ndarray, ray_dist: np.ndarray,
              goal) -> np.ndarray:
        """me / partner: agent states (base_xy, base_vel_xy, yaw, com_height, torso_pitch, wrists (2,3) world).
        obj: ObjectState. anchors_xy: (5, 2) world. contacts: (4,) in {0, 1}. ray_dist: (36,) [m]. goal: Pose2D."""
        o = np.empty(DIM)
        R = heading_rotation(me.yaw)
        b = me.base_xy
        o[SLICES["anchors"]] = ((anchors_xy - obj.pos[:2]) @ R.T).ravel()
        Rg = heading_rotation(goal.yaw)
        o[SLICES["ego_pos"]] = Rg @ (b - np.array([goal.x, goal.y]))
        o[SLICES["ego_vel"]] = Rg @ me.base_vel_xy
        o[SLICES["ego_yaw"]] = wrap(me.yaw - goal.yaw)
        o[SLICES["ego_com"]] = me.com_height
        o[SLICES["ego_pitch"]] = me.torso_pitch
        o[SLICES["ego_wrists"]] = to_heading(me.wrists, b, me.yaw).ravel()
        o[SLICES["ptn_pos"]] = R @ (partner.base_xy - b)
        o[SLICES["ptn_vel"]] = R @ partner.base_vel_xy
        o[SLICES["ptn_yaw"]] = wrap(partner.yaw - me.yaw)
        o[SLICES["ptn_com"]] = partner.com_height
        o[SLICES["ptn_pitch"]] = partner.torso_pitch
        o[SLICES["ptn_wrists"]] = to_heading(partner.wrists, b, me.yaw).ravel()
        o[SLICES["obj_corners"]] = to_heading(obj.corners, b, me.yaw).ravel()
        o[SLICES["obj_com"]] = to_heading(obj.pos, b, me.yaw)
        v = obj.vel.copy()
        v[:2] = R @ obj.vel[:2]
        o[SLICES["obj_vel"]] = v
        o[SLICES["contacts"]] = contacts
        o[SLICES["rays"]] = rays_feature(ray_dist)
        frame = o[FRAME].copy()
        if not self._prev:
            self._prev = [frame, frame]
        o[SLICES["prev1"]] = self._prev[0]
        o[SLICES["prev2"]] = self._prev[1]
        self._prev = [frame, self._prev[0]]
        return o.astype(np.float32)
