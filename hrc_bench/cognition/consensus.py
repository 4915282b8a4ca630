"""Consensus: reconcile the agents' anchor proposals into the one sequence T.

``reconcile`` is deterministic and symmetric — the result does not depend on the order of the proposals:

1. Proposals are put in a canonical order (by their values rounded to 1 mm / 1 mrad).
2. If they all coincide (within 1e-9), the first is returned unchanged.
3. Each is resampled by planar arc length to the same number of points (one per ``step`` of the
   longest). If every pair of corresponding points is within ``agree_m``, the merge is the point-wise mean
   (positions averaged, headings by circular mean), re-spaced by ``spacing``, ending at the proposals'
   (mean) last anchor.
4. Otherwise — or when a ``checker`` is given and the mean's formation sweep collides — one proposal is
   chosen: the first in (collides?, planar length, canonical order) — collision-free beats colliding,
   shorter beats longer, and the canonical order breaks exact ties.

The optional ``checker`` is a :class:`~hrc_bench.cognition.footprint.FormationChecker`; the cognition
layer passes one built from the agents' perceived walls, so no privileged map enters the consensus.
"""
from __future__ import annotations

import numpy as np

from hrc_bench.cognition.footprint import wrap
from hrc_bench.cognition.paths import ANCHOR_SPACING, arc_length, densify, resample

AGREE_M = 0.5  #: proposals closer than this everywhere are averaged [m]


def _key(p: np.ndarray) -> tuple:
    return (len(p),) + tuple(np.round(np.asarray(p, float), 3).ravel().tolist())


def _resampled(full, step: float) -> np.ndarray:
    """(m, n, 3): each path resampled by planar arc length to one point per ``step`` of the longest."""
    n = max(2, int(np.ceil(max(arc_length(f) for f in full) / step)) + 1)
    return np.stack([resample(f, n) for f in full])


def _gap(rs: np.ndarray) -> float:
    """The largest planar distance between corresponding points of any two resampled paths [m]."""
    return max(np.linalg.norm(rs[i, :, :2] - rs[j, :, :2], axis=1).max()
               for i in range(len(rs)) for j in range(i + 1, len(rs)))


def disagreement(proposals, start, step: float = 0.25) -> float:
    """How far apart the (K_i, 3) proposals are before consensus [m]: the gap :func:`reconcile` compares
    with ``agree_m``, each path taken from ``start`` (3,); 0.0 when they are the same."""
    props = [np.asarray(p, float).reshape(-1, 3) for p in proposals]
    if all(p.shape == props[0].shape and np.allclose(p, props[0], atol=1e-9, rtol=0) for p in props[1:]):
        return 0.0
    s = np.asarray(start, float).reshape(1, 3)
    return float(_gap(_resampled([np.vstack([s, p]) for p in props], step)))


def reconcile(proposals, start=None, checker=None, agree_m: float = AGREE_M, step: float = 0.25,
              spacing: float = ANCHOR_SPACING) -> np.ndarray:
    """Merge (K_i, 3) proposals into one (K, 3) anchor sequence (see the module docstring).

    start: the object's current pose (3,), prepended for resampling and collision checks (not returned).
    """
    props = [np.asarray(p, float).reshape(-1, 3) for p in proposals if p is not None and len(p)]
    if not props:
        raise ValueError("reconcile needs at least one non-empty proposal")
    props.sort(key=_key)
    if len(props) == 1 or all(p.shape == props[0].shape and np.allclose(p, props[0], atol=1e-9, rtol=0)
                              for p in props[1:]):
        return props[0].copy()
    s = None if start is None else np.asarray(start, float).reshape(1, 3)
    full = [p if s is None else np.vstack([s, p]) for p in props]
    rs = _resampled(full, step)                                        # (m, n, 3)
    gap = _gap(rs)
    if gap <= agree_m:
        xy = rs[:, :, :2].mean(axis=0)
        yaw = np.arctan2(np.sin(rs[:, :, 2]).mean(axis=0), np.cos(rs[:, :, 2]).mean(axis=0))
        mean = np.column_stack([xy, wrap(yaw)])
        if s is not None:
            mean[0] = s[0]
        out = densify(mean, spacing, yaw_weight=0.0) if s is not None else densify(
            np.vstack([mean[:1], mean]), spacing, yaw_weight=0.0)
        if checker is None or checker.path_free(mean):
            return out
    def score(i):
        bad = checker is not None and not checker.path_free(full[i])
        return (bad, round(arc_length(full[i]), 6), i)
    return props[min(range(len(props)), key=score)].copy()
