"""The transported object as a PyBullet rigid body, and its planar/tilt state.

Dimensions and masses come from the scenario's :class:`~hrc_bench.scenario.ObjectSpec`
(documented in ``envs/``). A cart rests on the floor on casters, modelled as a box with low floor friction
(isotropic, as swivel casters are); carried objects start at their carry height and are held by the grasps.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from hrc_bench.scenario import ObjectSpec, Pose2D
from hrc_bench.world.scene import OBJECT, quat_yaw, set_group

COLORS = {"cart": [0.20, 0.45, 0.80, 1], "box": [0.80, 0.55, 0.25, 1], "long": [0.70, 0.35, 0.20, 1]}


@dataclass
class ObjectState:
    """pos (3,) CoM [m] world; vel (3,) [m/s]; yaw [rad]; tilt [rad] (angle of the body z axis from
    vertical); corners (4, 3) the top face's corners [m] world; rot (3, 3) body-to-world rotation."""

    pos: np.ndarray
    vel: np.ndarray
    yaw: float
    tilt: float
    corners: np.ndarray
    rot: np.ndarray

    @property
    def pose2d(self) -> Pose2D:
        return Pose2D(float(self.pos[0]), float(self.pos[1]), self.yaw)


class TransportObject:
    def __init__(self, client: int, spec: ObjectSpec):
        self.client, self.spec = client, spec
        half = np.array(spec.size) / 2
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half.tolist(), physicsClientId=client)
        vis = p.createVisualShape(p.GEOM_BOX, halfExtents=half.tolist(), rgbaColor=COLORS[spec.kind],
                                  physicsClientId=client)
        self.body = p.createMultiBody(spec.mass, col, vis, basePosition=[0, 0, spec.carry_height],
                                      physicsClientId=client)
        p.changeDynamics(self.body, -1, lateralFriction=spec.floor_friction, rollingFriction=0.0,
                         spinningFriction=0.0, linearDamping=0.0, angularDamping=0.05, physicsClientId=client)
        set_group(client, self.body, OBJECT)
        sx, sy, sz = half
        self._corners_local = np.array([[sx, sy, sz], [-sx, sy, sz], [-sx, -sy, sz], [sx, -sy, sz]])

    def reset(self, pose: Pose2D) -> None:
        p.resetBasePositionAndOrientation(self.body, [pose.x, pose.y, self.spec.carry_height],
                                          p.getQuaternionFromEuler([0, 0, pose.yaw]), physicsClientId=self.client)
        p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)

    def state(self) -> ObjectState:
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        vel, _ = p.getBaseVelocity(self.body, physicsClientId=self.client)
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        pos = np.array(pos)
        tilt = math.acos(max(-1.0, min(1.0, rot[2, 2])))
        corners = pos + self._corners_local @ rot.T
        return ObjectState(pos, np.array(vel), quat_yaw(orn), tilt, corners, rot)

    def world_point(self, local, state: ObjectState | None = None) -> np.ndarray:
        s = state or self.state()
        return s.pos + s.rot @ np.asarray(local, float)
