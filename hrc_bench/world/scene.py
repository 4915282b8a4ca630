"""The PyBullet world of one episode: client, floor, static walls, and the collision groups.

Every PyBullet call passes ``physicsClientId`` so several worlds coexist in one process.

Collision groups (bit masks, ``setCollisionFilterGroupMask``): the G1 does not collide with the object it
holds (its hands sit on the grasp points), nor does the human; the human's simplified body does not touch
the floor (its base is carried by a constraint). The rays of each agent see walls and the partner.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from hrc_bench.scenario import ScenarioSpec
from hrc_bench.world.quiet import quiet_stdout

GROUND, WALLS, G1, HUMAN, OBJECT = 1, 2, 4, 8, 16
MASKS = {
    GROUND: GROUND | WALLS | G1 | OBJECT,
    WALLS: GROUND | G1 | HUMAN | OBJECT,
    G1: GROUND | WALLS | HUMAN,
    HUMAN: WALLS | G1,
    OBJECT: GROUND | WALLS,
}


@dataclass
class PhysicsConfig:
    """Physics settings, recorded in every result.

    physics_hz: simulation rate [Hz]. solver_iterations: PyBullet's constraint-solver iterations (the
    articulated solver dominates the cost; 10 is ~1.8× faster than the default 50, FIELD-NOTES.md).
    gravity: [m/s²].
    """

    physics_hz: float = 240.0
    solver_iterations: int = 10
    gravity: float = 9.81


def display_available() -> bool:
    """Whether a GUI window can open: on Linux an X display in ``$DISPLAY`` (or Wayland); elsewhere yes."""
    import os
    import sys
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def connect_gui() -> int:
    """A PyBullet GUI client, or :class:`~hrc_bench.errors.DisplayError` when there is no display (PyBullet
    itself would print "cannot connect to X server" and end the process)."""
    if not display_available():
        from hrc_bench.errors import DisplayError
        raise DisplayError("a PyBullet window needs a display and there is none ($DISPLAY is not set): use "
                           "render_mode='rgb_array' for headless frames, or run on a virtual screen "
                           "(`xvfb-run -a python ...`, `xvfb-run -a hrc-bench play ...`)")
    return p.connect(p.GUI)


def set_group(client: int, body: int, group: int, links=None) -> None:
    """Put ``body`` (all its links, or ``links``) into a collision group with that group's mask."""
    n = p.getNumJoints(body, physicsClientId=client)
    for link in (range(-1, n) if links is None else links):
        p.setCollisionFilterGroupMask(body, link, group, MASKS[group], physicsClientId=client)


class Scene:
    """Connects a PyBullet client and builds the floor and the scenario's walls.

    gui: open the PyBullet GUI (needs a display) instead of DIRECT.
    """

    def __init__(self, spec: ScenarioSpec, cfg: PhysicsConfig, gui: bool = False, client: int | None = None):
        """client: rebuild inside this existing client (``resetSimulation`` first) instead of connecting."""
        self.spec, self.cfg = spec, cfg
        if client is None:
            self.client = connect_gui() if gui else p.connect(p.DIRECT)
        else:
            self.client = client
            p.resetSimulation(physicsClientId=client)
        c = self.client
        p.setPhysicsEngineParameter(fixedTimeStep=1.0 / cfg.physics_hz, numSolverIterations=cfg.solver_iterations,
                                    deterministicOverlappingPairs=1, physicsClientId=c)
        p.setGravity(0, 0, -cfg.gravity, physicsClientId=c)
        with quiet_stdout():  # "No default visual for URDF_GEOM_PLANE"
            floor = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
            floor_vis = p.createVisualShape(p.GEOM_PLANE, rgbaColor=[0.85, 0.85, 0.82, 1], physicsClientId=c)
            self.floor = p.createMultiBody(0, floor, floor_vis, physicsClientId=c)
        p.changeDynamics(self.floor, -1, lateralFriction=1.0, physicsClientId=c)
        set_group(c, self.floor, GROUND)
        self.walls = [self._wall(w) for w in spec.walls]
        self.wall_set = frozenset(self.walls)

    def _wall(self, w) -> int:
        c = self.client
        half = [w.size[0] / 2, w.size[1] / 2, w.height / 2]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half, physicsClientId=c)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half, rgbaColor=[0.55, 0.58, 0.65, 1], physicsClientId=c)
        body = p.createMultiBody(0, col, vis, basePosition=[w.center[0], w.center[1], w.height / 2],
                                 baseOrientation=p.getQuaternionFromEuler([0, 0, w.yaw]), physicsClientId=c)
        set_group(c, body, WALLS)
        return body

    @property
    def dt(self) -> float:
        return 1.0 / self.cfg.physics_hz

    def step(self) -> None:
        p.stepSimulation(physicsClientId=self.client)

    def wall_contact_force(self, body: int) -> float:
        """Sum of normal forces [N] between ``body`` and all walls at the last step."""
        total = 0.0
        for cp in p.getContactPoints(bodyA=body, physicsClientId=self.client):
            if cp[2] in self.wall_set:
                total += cp[9]
        return total

    def rays(self, origin: np.ndarray, yaw: float, angles: np.ndarray, max_dist: float, mask: int) -> np.ndarray:
        """Distances [m] along planar rays from ``origin`` (3,) at ``yaw + angles``; ``max_dist`` where no hit."""
        return self.ray_hits(origin, yaw, angles, max_dist, mask)[0]

    def ray_hits(self, origin: np.ndarray, yaw: float, angles: np.ndarray, max_dist: float,
                 mask: int) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`rays`, and (n,) bool: the ray's first hit is not a wall (another body of ``mask``)."""
        dirs = np.stack([np.cos(yaw + angles), np.sin(yaw + angles), np.zeros_like(angles)], axis=1)
        ends = origin[None, :] + max_dist * dirs
        starts = np.repeat(origin[None, :], len(angles), axis=0)
        hits = p.rayTestBatch(starts.tolist(), ends.tolist(), collisionFilterMask=mask, physicsClientId=self.client)
        frac = np.array([h[2] if h[0] >= 0 else 1.0 for h in hits])
        other = np.array([h[0] >= 0 and h[0] not in self.wall_set for h in hits], bool)
        return frac * max_dist, other

    def close(self) -> None:
        try:
            p.disconnect(physicsClientId=self.client)
        except p.error:
            pass


def quat_yaw(q) -> float:
    """Yaw [rad] of a PyBullet quaternion (x, y, z, w)."""
    x, y, z, w = q
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
