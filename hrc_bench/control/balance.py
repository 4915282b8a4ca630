"""Balance monitor: quasi-static ZMP (gravity + the hand forces) against the support polygon.

Quasi-static ZMP on the floor z = 0 for a robot of mass m with CoM c and hand forces f_i at p_i (world):

    p_x = (m g c_x − Σ (p_ix f_iz − p_iz f_ix)) / (m g − Σ f_iz)
    p_y = (m g c_y − Σ (p_iy f_iz − p_iz f_iy)) / (m g − Σ f_iz)

(horizontal moment balance about the ZMP; CoM acceleration neglected). With no hand force it is the CoM's
ground projection. The margin is the signed distance from the ZMP to the polygon's boundary [m],
positive inside.
"""
from __future__ import annotations

import math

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
    c, s = math.cos(foot_yaw), math.sin(foot_yaw)
    return np.asarray(foot_xy) + SOLE_CORNERS @ np.array([[c, s], [-s, c]])


def convex_hull(points) -> np.ndarray:
    """(k, 2) counter-clockwise convex hull (Andrew's monotone chain) of (n, 2) points."""
    return np.array(_hull([tuple(map(float, p)) for p in points]))


def _hull(pts: list) -> list:
    pts = sorted(pts)
    if len(pts) <= 2:
        return pts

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
    return lower[:-1] + upper[:-1]


def margin(point, polygon) -> float:
    """Signed distance [m] of point (2,) to the boundary of a CCW convex polygon (k, 2); > 0 inside."""
    px, py = float(point[0]), float(point[1])
    poly = [(float(a), float(b)) for a, b in polygon]
    if not (math.isfinite(px) and math.isfinite(py)) or len(poly) < 3:
        return -math.inf
    inside = math.inf
    outside = math.inf
    for i, (ax, ay) in enumerate(poly):
        bx, by = poly[(i + 1) % len(poly)]
        ex, ey = bx - ax, by - ay
        L2 = ex * ex + ey * ey
        d = (ex * (py - ay) - ey * (px - ax)) / math.sqrt(L2)  # > 0 on the inner (left) side
        inside = min(inside, d)
        t = min(max(((px - ax) * ex + (py - ay) * ey) / L2, 0.0), 1.0)
        outside = min(outside, math.hypot(px - ax - t * ex, py - ay - t * ey))
    return inside if inside >= 0 else -outside


def support_polygon(feet_xy, feet_yaw) -> list:
    """CCW hull (list of (x, y)) of the soles of the given feet: feet_xy (k, 2) [m], feet_yaw (k,) [rad]."""
    pts = []
    for (fx, fy), yaw in zip(feet_xy, feet_yaw):
        c, s = math.cos(yaw), math.sin(yaw)
        for cx, cy in _CORNERS:
            pts.append((fx + c * cx - s * cy, fy + s * cx + c * cy))
    return _hull(pts)


def zmp_xy(com, mass: float, hand_pos, hand_forces) -> tuple[float, float]:
    """`zmp` on plain floats (no numpy temporaries): com (3,), hand_pos (k, 3), hand_forces (k, 3)."""
    mg = mass * G
    den, mx, my = mg, 0.0, 0.0
    for (px, py, pz), (fx, fy, fz) in zip(hand_pos.tolist(), hand_forces.tolist()):
        den -= fz
        mx += px * fz - pz * fx
        my += py * fz - pz * fy
    if den <= 1e-6:
        return math.inf, math.inf
    cx, cy, _ = com.tolist()
    return (mg * cx - mx) / den, (mg * cy - my) / den


def support_margin(com, mass, hand_pos, hand_forces, feet_xy, feet_yaw) -> float:
    """Margin [m] of the quasi-static ZMP inside the hull of the given feet's soles (k feet: (k, 2), (k,))."""
    return margin(zmp_xy(com, mass, hand_pos, hand_forces), support_polygon(feet_xy, feet_yaw))


_CORNERS = [tuple(map(float, c)) for c in SOLE_CORNERS]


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
