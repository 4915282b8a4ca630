"""Balance monitor: quasi-static ZMP (gravity + the hand forces) against the support polygon.

Quasi-static ZMP on the floor z = 0 for a robot of mass m with CoM c and hand forces f_i at p_i (world):

    p_x = (m g c_x − Σ (p_ix f_iz − p_iz f_ix)) / (m g − Σ f_iz)
    p_y = (m g c_y − Σ (p_iy f_iz − p_iz f_iy)) / (m g − Σ f_iz)

(horizontal moment balance about the ZMP; CoM acceleration neglected). With no hand force it is the CoM's
ground projection. The margin is the signed distance from the ZMP to the polygon's boundary [m],
positive inside.
"""
from __future__ import annotations

import numpy as np

from .g1_model import SOLE_CORNERS

G = 9.81


def zmp(com: np.ndarray, mass: float, hand_pos: np.ndarray, hand_forces: np.ndarray) -> np.ndarray:
    """(2,) quasi-static ZMP [m]. com (3,), mass [kg], hand_pos (k, 3), hand_forces (k, 3) [N] world."""
    mg = mass * G
    fz = hand_forces[:, 2]
    den = mg - fz.sum()
    if den <= 1e-6:  # hands lift the whole robot: no ground contact to speak of
        return np.array([np.inf, np.inf])
    mx = (hand_pos[:, 0] * fz - hand_pos[:, 2] * hand_forces[:, 0]).sum()
    my = (hand_pos[:, 1] * fz - hand_pos[:, 2] * hand_forces[:, 1]).sum()
    return np.array([(mg * com[0] - mx) / den, (mg * com[1] - my) / den])


def sole_polygon(foot_xy: np.ndarray, foot_yaw: float) -> np.ndarray:
    """(4, 2) sole corners of one foot on the floor, from its ankle_roll_link position (2,) and yaw."""
    c, s = np.cos(foot_yaw), np.sin(foot_yaw)
    R = np.array([[c, -s], [s, c]])
    return foot_xy + SOLE_CORNERS @ R.T


def convex_hull(points: np.ndarray) -> np.ndarray:
    """(k, 2) counter-clockwise convex hull (Andrew's monotone chain) of (n, 2) points."""
    pts = sorted(map(tuple, points))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def margin(point: np.ndarray, polygon: np.ndarray) -> float:
    """Signed distance [m] of point (2,) to the boundary of a CCW convex polygon (k, 2); > 0 inside."""
    if not np.all(np.isfinite(point)) or len(polygon) < 3:
        return -np.inf
    a = polygon
    b = np.roll(polygon, -1, axis=0)
    e = b - a
    L = np.linalg.norm(e, axis=1)
    # signed distance to each edge line, positive on the inner (left) side
    d = (e[:, 0] * (point[1] - a[:, 1]) - e[:, 1] * (point[0] - a[:, 0])) / L
    if np.all(d >= 0):
        return float(d.min())
    # outside: Euclidean distance to the nearest edge segment
    t = np.clip(((point - a) * e).sum(1) / L**2, 0.0, 1.0)
    nearest = a + t[:, None] * e
    return -float(np.min(np.linalg.norm(point - nearest, axis=1)))


class BalanceMonitor:
    """Tracks the margin over time; `lost` while it has been negative for longer than `grace` [s]."""

    def __init__(self, grace: float = 0.2):
        self.grace = grace
        self.t_outside = 0.0
        self.margin = 0.0
        self.lost = False

    def reset(self) -> None:
        self.t_outside, self.margin, self.lost = 0.0, 0.0, False

    def update(self, m: float, dt: float) -> bool:
        self.margin = m
        self.t_outside = self.t_outside + dt if m < 0 else 0.0
        self.lost = self.t_outside > self.grace
        return self.lost
