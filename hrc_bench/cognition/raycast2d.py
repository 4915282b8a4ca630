"""A planar ray caster, and the :class:`AgentView` builder that uses it.

The env senses with PyBullet's ``rayTestBatch``; this module does the same thing in 2-D against the
scenario's walls (and, optionally, the carried object and the partner), with no PyBullet, so the cognition
layer can be tested, rendered and demonstrated on its own. Rays start at the agent's base centre.
"""
from __future__ import annotations

import math

import numpy as np

from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.footprint import G1_RADIUS, HUMAN_RADIUS, wall_corners
from hrc_bench.scenario import Pose2D, ScenarioSpec

N_RAYS = 36        #: rays per agent, evenly spaced over 360°, ray 0 straight ahead
RAY_MAX = 4.0      #: default ray range [m]
RAY_ANGLES = np.arange(N_RAYS) * (2 * math.pi / N_RAYS)  #: (36,) [rad] relative to the agent's heading


def _rect_segments(corners: np.ndarray) -> np.ndarray:
    return np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)  # (4, 2, 2)


def cast(origin, directions: np.ndarray, segments: np.ndarray, circles: np.ndarray, ray_max: float) -> np.ndarray:
    """Distances [m] from ``origin`` (2,) along unit ``directions`` (n, 2) to the first of ``segments``
    (m, 2, 2) or ``circles`` (k, 3: x, y, r); ``ray_max`` where nothing is hit within range."""
    o = np.asarray(origin, float)
    d = np.asarray(directions, float)
    out = np.full(len(d), float(ray_max))
    if len(segments):
        p, e = segments[:, 0], segments[:, 1] - segments[:, 0]           # (m, 2)
        den = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]  # (n, m)
        w = p[None] - o[None, None]                                    # (1, m, 2)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[..., 0] * e[None, :, 1] - w[..., 1] * e[None, :, 0]) / den
            u = (w[..., 0] * d[:, None, 1] - w[..., 1] * d[:, None, 0]) / den
        ok = (np.abs(den) > 1e-12) & (t >= 0) & (u >= 0) & (u <= 1)
        t = np.where(ok, t, np.inf)
        out = np.minimum(out, t.min(axis=1))
    for cx, cy, r in np.asarray(circles, float).reshape(-1, 3):
        f = o - (cx, cy)
        b = d @ f
        disc = b * b - (f @ f - r * r)
        with np.errstate(invalid="ignore"):
            t = -b - np.sqrt(disc)
        hit = (disc >= 0) & (t >= 0)
        out = np.where(hit, np.minimum(out, t), out)
    return out


def agent_pose(spec: ScenarioSpec, agent: str, object_pose) -> Pose2D:
    """World pose of ``agent`` ("g1" | "human") standing at its placement round the object at ``object_pose``."""
    pl = spec.g1 if agent == "g1" else spec.human
    ox, oy, oyaw = _xyz(object_pose)
    c, s = math.cos(oyaw), math.sin(oyaw)
    bx, by = pl.base
    return Pose2D(ox + c * bx - s * by, oy + s * bx + c * by, oyaw + pl.yaw)


def make_view(spec: ScenarioSpec, agent: str, object_pose, ray_max: float = RAY_MAX,
              include_formation: bool = True, pose: Pose2D | None = None) -> AgentView:
    """An :class:`AgentView` for ``agent`` at its placement (or at ``pose``), 36 rays cast in 2-D.

    include_formation: the rays also hit the carried object and the partner's body disc, as the env's
    rays do (the providers must recognise those hits as their own formation).
    """
    op = Pose2D(*_xyz(object_pose))
    me = pose or agent_pose(spec, agent, op)
    segs = [_rect_segments(wall_corners(w)) for w in spec.walls]
    circles = []
    if include_formation:
        lx, ly = spec.object.size[0] / 2, spec.object.size[1] / 2
        c, s = math.cos(op.yaw), math.sin(op.yaw)
        corners = np.array([[lx, ly], [-lx, ly], [-lx, -ly], [lx, -ly]]) @ np.array([[c, s], [-s, c]]) + (op.x, op.y)
        segs.append(_rect_segments(corners))
        other = "human" if agent == "g1" else "g1"
        p = agent_pose(spec, other, op)
        circles.append((p.x, p.y, HUMAN_RADIUS if other == "human" else G1_RADIUS))
    ang = me.yaw + RAY_ANGLES
    dirs = np.column_stack([np.cos(ang), np.sin(ang)])
    dist = cast((me.x, me.y), dirs, np.concatenate(segs) if segs else np.zeros((0, 2, 2)), np.array(circles), ray_max)
    walls = cast((me.x, me.y), dirs, np.concatenate(segs[:len(spec.walls)]) if spec.walls else np.zeros((0, 2, 2)),
                 np.zeros((0, 3)), ray_max)
    return AgentView(agent=agent, pose=me, object_pose=op, ray_angles=RAY_ANGLES.copy(), ray_dist=dist,
                     ray_max=float(ray_max), goal=spec.goal, scenario=spec, ray_own=dist < walls - 1e-9)


def make_views(spec: ScenarioSpec, object_pose=None, **kwargs) -> dict[str, AgentView]:
    """Both agents' views at ``object_pose`` (default: the start), each carrying the other as ``partner``."""
    op = spec.start if object_pose is None else object_pose
    g1, hu = make_view(spec, "g1", op, **kwargs), make_view(spec, "human", op, **kwargs)
    return {"g1": g1.with_partner(hu), "human": hu.with_partner(g1)}


def _xyz(p):
    return (p.x, p.y, p.yaw) if hasattr(p, "x") else tuple(float(v) for v in p)
