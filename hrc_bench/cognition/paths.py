"""Small path utilities shared by the providers: spacing anchors along a pose path, resampling by arc
length, headings from tangents. Paths are (n, 3) arrays of planar poses ``(x [m], y [m], yaw [rad])``."""
from __future__ import annotations

import math

import numpy as np

from hrc_bench.cognition.footprint import wrap

ANCHOR_SPACING = 0.75  #: default anchor spacing along a path [m]
YAW_WEIGHT = 0.5       #: metres a radian of turning counts as when spacing anchors [m/rad]


def seg_lengths(path: np.ndarray, yaw_weight: float = 0.0) -> np.ndarray:
    """(n-1,) lengths of a path's segments: planar distance + ``yaw_weight``·|Δyaw|."""
    d = np.diff(path[:, :2], axis=0)
    out = np.hypot(d[:, 0], d[:, 1])
    if yaw_weight:
        out = out + yaw_weight * np.abs(wrap(np.diff(path[:, 2])))
    return out


def arc_length(path: np.ndarray) -> float:
    """Planar length [m] of a path."""
    return float(seg_lengths(np.asarray(path, float)).sum()) if len(path) > 1 else 0.0


def densify(vertices: np.ndarray, spacing: float = ANCHOR_SPACING, yaw_weight: float = YAW_WEIGHT) -> np.ndarray:
    """Anchors along a polyline of poses: every vertex after the first is kept, and each segment longer
    than ``spacing`` (planar length + ``yaw_weight``·|Δyaw|) is split evenly. The first vertex (the
    current pose) is dropped, so the result starts ~``spacing`` ahead and ends at the last vertex.
    Interpolating consecutive anchors linearly reproduces the polyline exactly."""
    v = np.asarray(vertices, float)
    if len(v) == 1:
        return v.copy()
    out = []
    for a, b, L in zip(v[:-1], v[1:], seg_lengths(v, yaw_weight)):
        n = max(1, int(math.ceil(L / spacing - 1e-9)))
        dyaw = float(wrap(b[2] - a[2]))
        for k in range(1, n + 1):
            t = k / n
            out.append([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), float(wrap(a[2] + t * dyaw))])
    return np.array(out)


def resample(path: np.ndarray, n: int) -> np.ndarray:
    """``n`` poses evenly spaced by planar arc length along ``path`` (both ends included)."""
    p = np.asarray(path, float)
    if len(p) == 1:
        return np.repeat(p, n, axis=0)
    s = np.concatenate([[0.0], np.cumsum(seg_lengths(p))])
    if s[-1] <= 1e-12:
        return np.repeat(p[-1:], n, axis=0)
    q = np.linspace(0.0, s[-1], n)
    yaw = np.unwrap(p[:, 2])
    out = np.column_stack([np.interp(q, s, p[:, 0]), np.interp(q, s, p[:, 1]), np.interp(q, s, yaw)])
    out[:, 2] = wrap(out[:, 2])
    return out


def tangent_yaws(points: np.ndarray, start_yaw: float) -> np.ndarray:
    """Headings for a sequence of (n, 2) points: the direction of travel into each point, taken modulo π
    so the object keeps the end it started with in front (a long object is carried along its axis,
    either way round); each choice is the one nearer the previous heading."""
    yaws, prev, pts = [], float(start_yaw), np.asarray(points, float)
    for i in range(len(pts)):
        d = pts[i] - pts[i - 1] if i > 0 else (pts[1] - pts[0] if len(pts) > 1 else None)
        if d is None or math.hypot(*d) < 1e-6:
            yaws.append(prev)
            continue
        t = math.atan2(d[1], d[0])
        cand = t if abs(wrap(t - prev)) <= abs(wrap(t + math.pi - prev)) else float(wrap(t + math.pi))
        yaws.append(cand)
        prev = cand
    return np.array(yaws)
