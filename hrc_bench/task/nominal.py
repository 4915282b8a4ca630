"""The nominal transport controller: u_base for each agent from the anchors (SPEC.md §3).

1. The object's desired planar twist, by pure pursuit along the anchor path: aim at the point ``lookahead``
   metres ahead of the object's closest point on the path, at ``speed`` [m/s] (slowing linearly within
   ``slow_radius`` of the goal), and turn toward the heading interpolated from the anchors' yaw column.
2. Each agent's base velocity is the velocity of its standing point in the rigid carrying formation
   (v_obj + ω × r), plus a proportional pull back to its formation point (``k_form`` [1/s]), expressed in
   its heading frame. Posture is the agent's nominal stance and the wrist offsets are zero.

With a = 0 this is the robot-script baseline.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hrc_bench.control import command as C
from hrc_bench.geometry import closest_on_path, wrap  # noqa: F401  (closest_on_path re-exported)


@dataclass
class NominalConfig:
    """speed: cruise speed of the object [m/s]. lookahead: pursuit distance [m]. slow_radius: [m].
    min_speed: [m/s]. k_yaw: heading gain [1/s]. max_yaw_rate: [rad/s]. k_form / k_form_yaw: formation
    gains [1/s]."""

    speed: float = 0.35
    lookahead: float = 0.8
    slow_radius: float = 1.0
    min_speed: float = 0.06
    k_yaw: float = 1.0
    max_yaw_rate: float = 0.35
    k_form: float = 1.0
    k_form_yaw: float = 1.0



def _advance(path: np.ndarray, yaws: np.ndarray, i: int, t: float, dist: float):
    """Walk ``dist`` metres along the path from (i, t); return the point, its yaw and the remaining length."""
    pos = path[i] + t * (path[i + 1] - path[i])
    while True:
        seg_end = path[i + 1]
        left = float(np.linalg.norm(seg_end - pos))
        if dist <= left or i == len(path) - 2:
            step = min(dist, left)
            d = (seg_end - pos) / left if left > 1e-9 else np.zeros(2)
            point = pos + d * step
            seg_len = float(np.linalg.norm(path[i + 1] - path[i]))
            frac = 1.0 if seg_len < 1e-9 else float(np.linalg.norm(point - path[i])) / seg_len
            yaw = yaws[i] + frac * wrap(yaws[i + 1] - yaws[i])
            return point, yaw
        dist -= left
        pos = seg_end
        i += 1


def remaining_length(path: np.ndarray, i: int, t: float) -> float:
    pos = path[i] + t * (path[i + 1] - path[i])
    rest = float(np.linalg.norm(path[i + 1] - pos))
    return rest + float(np.sum(np.linalg.norm(np.diff(path[i + 1:], axis=0), axis=1)))


def object_twist(obj_xy: np.ndarray, obj_yaw: float, path: np.ndarray, yaws: np.ndarray,
                 cfg: NominalConfig) -> tuple[np.ndarray, float]:
    """Desired object velocity (2,) world [m/s] and yaw rate [rad/s]. path (N, 2), yaws (N,) along it."""
    i, t, _ = closest_on_path(path, obj_xy)
    target, yaw_t = _advance(path, yaws, i, t, cfg.lookahead)
    rest = remaining_length(path, i, t)
    d = target - obj_xy
    n = float(np.linalg.norm(d))
    speed = max(cfg.min_speed, cfg.speed * min(1.0, rest / cfg.slow_radius))
    if rest < 0.05 and n < 0.05:
        speed = 0.0
    v = d / n * min(speed, n / 0.5) if n > 1e-6 else np.zeros(2)
    w = float(np.clip(cfg.k_yaw * wrap(yaw_t - obj_yaw), -cfg.max_yaw_rate, cfg.max_yaw_rate))
    return v, w


def agent_command(base_xy: np.ndarray, yaw: float, obj_xy: np.ndarray, obj_yaw: float, placement,
                  v_obj: np.ndarray, w_obj: float, posture: tuple[float, float], cfg: NominalConfig) -> np.ndarray:
    """u_base (11,) for one agent holding the object at ``placement`` (object frame)."""
    c, s = math.cos(obj_yaw), math.sin(obj_yaw)
    r_des = np.array([c * placement.base[0] - s * placement.base[1], s * placement.base[0] + c * placement.base[1]])
    p_des = obj_xy + r_des
    r = base_xy - obj_xy
    v = v_obj + w_obj * np.array([-r[1], r[0]]) + cfg.k_form * (p_des - base_xy)
    w = w_obj + cfg.k_form_yaw * wrap(obj_yaw + placement.yaw - yaw)
    ch, sh = math.cos(yaw), math.sin(yaw)
    u = C.zeros()
    u[C.VX] = ch * v[0] + sh * v[1]
    u[C.VY] = -sh * v[0] + ch * v[1]
    u[C.WZ] = w
    u[C.HCOM], u[C.PITCH] = posture
    return u


def nominal_command(state, obj, placement, posture: tuple[float, float], path: np.ndarray, path_yaw: np.ndarray,
                    cfg: NominalConfig) -> np.ndarray:
    """u_base (11,) of one agent: :func:`object_twist` along ``path`` (N, 2) / ``path_yaw`` (N,), then
    :func:`agent_command` for the agent's measured ``state`` (base_xy (2,), yaw), the object's state ``obj``
    (pos (3,), yaw), its ``placement`` (object frame) and nominal ``posture`` (H_com [m], pitch [rad])."""
    v, w = object_twist(obj.pos[:2], obj.yaw, path, path_yaw, cfg)
    return agent_command(state.base_xy, state.yaw, obj.pos[:2], obj.yaw, placement, v, w, posture, cfg)
