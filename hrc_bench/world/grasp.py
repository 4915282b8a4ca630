"""A hand's grasp on the object: a point-to-point constraint whose force is read every physics step.

The grasp breaks (a drop) when the force through it stays above ``break_force`` [N] for ``break_time`` [s].
"""
from __future__ import annotations

import numpy as np
import pybullet as p


class Grasp:
    """Hold the object at ``object_local`` (3,) [m, object frame] with (body, link).

    The child pivot is the hand point in the holder's link frame; it is taken from the current poses when
    the grasp is made, so making a grasp does not jerk anything. ``max_force`` [N] bounds the constraint.
    """

    def __init__(self, client: int, obj: int, object_local, body: int, link: int, hand_world,
                 max_force: float, break_force: float, break_time: float):
        self.client, self.body, self.link = client, body, link
        self.break_force, self.break_time = break_force, break_time
        if link < 0:
            pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=client)
        else:
            ls = p.getLinkState(body, link, physicsClientId=client)
            pos, orn = ls[0], ls[1]
        inv_p, inv_o = p.invertTransform(pos, orn)
        child_local, _ = p.multiplyTransforms(inv_p, inv_o, list(hand_world), [0, 0, 0, 1])
        self.cid = p.createConstraint(obj, -1, body, link, p.JOINT_POINT2POINT, [0, 0, 0], list(object_local),
                                      list(child_local), physicsClientId=client)
        p.changeConstraint(self.cid, maxForce=max_force, physicsClientId=client)
        self.child_local = np.array(child_local)
        self.held = True
        self._over = 0.0

    def force(self) -> np.ndarray:
        """(3,) force through the grasp [N] at the last physics step; zeros once released."""
        if not self.held:
            return np.zeros(3)
        return np.array(p.getConstraintState(self.cid, physicsClientId=self.client)[:3])

    def check_break(self, f: np.ndarray, dt: float) -> bool:
        """Accumulate time over the break force; release and return True when the grasp breaks."""
        if not self.held:
            return False
        self._over = self._over + dt if float(np.linalg.norm(f)) > self.break_force else 0.0
        if self._over >= self.break_time:
            self.release()
            return True
        return False

    def move_pivot(self, child_local) -> None:
        """Move the hand point in the holder's frame (how a kinematic hand reaches)."""
        if self.held:
            p.changeConstraint(self.cid, jointChildPivot=list(child_local), physicsClientId=self.client)

    def release(self) -> None:
        if self.held:
            p.removeConstraint(self.cid, physicsClientId=self.client)
            self.held = False
