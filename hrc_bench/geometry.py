"""Planar geometry shared by the engine: angle wrapping, 2-D rotation, closest point on a polyline, a norm
checked against a bound."""
from __future__ import annotations

import math

import numpy as np


def norm_beyond(bound: float, *xs: float) -> float | None:
    """|x| of the vector with components ``xs`` if it exceeds ``bound``, else None.

    The hot paths (the grasp springs, the human's reach and drift limits) run on Python floats but must keep
    the array code's bits: below 0.999·bound, where rounding cannot matter, a plain sum of squares decides;
    near or over it |x| is taken as the array code took it, ``sqrt(np.dot(x, x))`` (BLAS's own summation)."""
    sq = 0.0
    for x in xs:
        sq += x * x
    if sq <= (0.999 * bound) ** 2:
        return None
    v = np.array(xs)
    n = math.sqrt(v.dot(v))
    return n if n > bound else None


def wrap(a):
    """Angle(s) [rad], a float or an array, wrapped to [−π, π)."""
    if not isinstance(a, (float, int, np.floating, np.ndarray)):
        a = np.asarray(a, float)
    return (a + math.pi) % (2 * math.pi) - math.pi


def rot2(yaw: float) -> np.ndarray:
    """(2, 2) planar rotation by yaw [rad] (frame → world)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array(((c, -s), (s, c)))


def closest_on_path(path: np.ndarray, p: np.ndarray) -> tuple[int, float, float]:
    """Closest point of ``p`` (2,) on polyline ``path`` (N ≥ 2, 2): (segment index, fraction, distance [m]).

    Ties go to the earliest segment; a zero-length segment counts as its start point."""
    path = np.asarray(path, float)
    a, ab = path[:-1], np.diff(path, axis=0)
    L2 = (ab * ab).sum(axis=1)
    ok = L2 >= 1e-12
    t = np.zeros(len(ab))
    t[ok] = np.clip(((p - a[ok]) * ab[ok]).sum(axis=1) / L2[ok], 0.0, 1.0)
    e = a + t[:, None] * ab - p
    d = np.sqrt((e * e).sum(axis=1))
    i = int(np.argmin(d))
    return i, float(t[i]), float(d[i])


def path_offset(path: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """From ``p`` (2,) to its closest point on polyline ``path`` (N ≥ 2, 2): (offset (2,) [m], the path's unit
    direction there (2,)), world axes."""
    path = np.asarray(path, dtype=np.float64)
    i, frac, _ = closest_on_path(path, p)
    seg = path[i + 1] - path[i]
    return path[i] + frac * seg - p, seg / max(float(np.linalg.norm(seg)), 1e-9)


def path_left(path: np.ndarray, p: np.ndarray) -> float:
    """Length [m] of polyline ``path`` (N ≥ 2, 2) from the closest point of ``p`` (2,) to its end."""
    path = np.asarray(path, dtype=np.float64)
    i, frac, _ = closest_on_path(path, p)
    seg = np.sqrt((np.diff(path, axis=0) ** 2).sum(axis=1))
    return float((1.0 - frac) * seg[i] + seg[i + 1:].sum())
