"""Small builders shared by the scenario files: corridors from a centre line, gates, agent placements."""
from __future__ import annotations

import math

import numpy as np

from hrc_bench.scenario import Placement, Wall

WALL_T = 0.10  # wall thickness [m]
WALL_H = 1.20  # wall height [m]


def _offset_polyline(pts: np.ndarray, d: float) -> np.ndarray:
    """Offset a polyline by d [m] to its left (mitred joins)."""
    n = len(pts)
    dirs = np.diff(pts, axis=0)
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    normals = np.stack([-dirs[:, 1], dirs[:, 0]], axis=1)
    out = [pts[0] + d * normals[0]]
    for i in range(1, n - 1):
        n1, n2 = normals[i - 1], normals[i]
        m = n1 + n2
        m /= np.linalg.norm(m)
        out.append(pts[i] + m * d / float(np.dot(m, n1)))
    out.append(pts[-1] + d * normals[-1])
    return np.array(out)


def segment_wall(a, b, thickness: float = WALL_T, height: float = WALL_H) -> Wall:
    """A straight wall from point a to point b (its centre line), extended by half a thickness each end."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    length = float(np.linalg.norm(b - a)) + thickness
    c = (a + b) / 2
    yaw = math.atan2(b[1] - a[1], b[0] - a[0])
    return Wall(center=(round(float(c[0]), 4), round(float(c[1]), 4)), size=(round(length, 4), thickness),
                height=height, yaw=round(yaw, 6))


def corridor(centerline, width: float, closed_start: bool = False) -> tuple[Wall, ...]:
    """Walls along both sides of a corridor of clear ``width`` [m] following ``centerline`` [(x, y), ...]."""
    pts = np.asarray(centerline, float)
    half = width / 2 + WALL_T / 2
    walls = []
    for side in (+1, -1):
        off = _offset_polyline(pts, side * half)
        walls += [segment_wall(off[i], off[i + 1]) for i in range(len(off) - 1)]
    if closed_start:
        l0, r0 = _offset_polyline(pts, half)[0], _offset_polyline(pts, -half)[0]
        walls.append(segment_wall(l0, r0))
    return tuple(walls)


def place(base, yaw: float, reach: float, half_width: float, z: float) -> Placement:
    """An agent standing at ``base`` (object frame) with heading ``yaw`` (relative to the object).

    Its hands sit ``reach`` [m] ahead of the base (negative: behind it, hands on the object at its back)
    and ``±half_width`` [m] to its sides, at height ``z`` [m] relative to the object's CoM.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    bx, by = base

    def hand(lat):
        return (round(bx + c * reach - s * lat, 4), round(by + s * reach + c * lat, 4), z)

    return Placement(base=(bx, by), yaw=yaw, grasp_left=hand(+half_width), grasp_right=hand(-half_width))


# Agents' standard stance distances (pelvis/base to the hand line) [m]
G1_REACH = 0.33      # the G1 holds the object 0.33 m ahead of its pelvis, hands 0.20 m to each side
G1_HALF_WIDTH = 0.20
HUMAN_REACH = 0.30   # a human facing the object holds it 0.30 m ahead of the pelvis
HUMAN_BEHIND = -0.15  # a human leading forward holds it behind the back
HUMAN_HALF_WIDTH = 0.22
