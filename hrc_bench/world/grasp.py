"""A hand's grasp on the object: a spring-damper with a bounded grip torque, its force known every step.

Rigid point-to-point constraints were tried first: any mismatch in the two agents' motion then turned into
hundreds of newtons through the object. The grasp breaks (a drop) when its force stays above
``break_force`` [N] for ``break_time`` [s].
"""
from __future__ import annotations

import math

import numpy as np
import pybullet as p

from hrc_bench.geometry import norm_beyond


class ObjectKinematics:
    """The object's pose and velocity read once per physics step and shared by all grasps on it.

    ``update()`` must be called after each ``stepSimulation`` and before the grasps' ``apply`` (the env's
    physics tick does it first thing); between the two nothing moves the object, so every grasp sees what
    it would have read itself, at one read instead of one per grasp.
    """

    def __init__(self, client: int, obj: int):
        self.client, self.obj = client, obj
        self.update()

    def update(self) -> None:
        c = self.client
        pos, orn = p.getBasePositionAndOrientation(self.obj, physicsClientId=c)
        self.lin, self.ang = p.getBaseVelocity(self.obj, physicsClientId=c)
        self.pos_t = pos
        self.pos = np.asarray(pos)
        self.lin_a = np.asarray(self.lin)
        m = p.getMatrixFromQuaternion(orn)
        self.rot = np.array(m).reshape(3, 3)
        self.z_xy = (m[2], m[5])  # the object's z axis, x and y (rot[:, 2][:2])


class SpringGrasp:
    """A compliant hand: a spring-damper between the hand's commanded point and the grasp point.

    Each physics step ``apply(hand_world, hand_vel)`` computes F = k (hand − grasp) + d (v_hand − v_grasp),
    applies F to the object at the grasp point and −F to the holder at the hand; ``force()`` returns −F, the
    force the object exerts on the hand (world, N). Human-arm impedance defaults (HumanConfig): k = 300 N/m, d = 40 N·s/m (a
    relaxed human arm is of the order of 10² – 10³ N/m). The G1's grasps use the same model with its own,
    stiffer values (EnvConfig.g1_grasp_stiffness), which stands for the compliance of its rubber hands and
    wrist servos. Each hand also grips: a torque of at most ``grip_max_torque`` [N·m] (stiffness
    ``grip_stiffness`` [N·m/rad], damping ``grip_damping``) that keeps the object level about the horizontal
    axes. The grasp breaks when its force stays above ``break_force`` for ``break_time`` (:meth:`check_break`).

    kinematics: an :class:`ObjectKinematics` of ``obj`` that its owner refreshes every physics step (the env
    shares one among its four grasps); None reads the object's state from PyBullet at each ``apply``.
    """

    def __init__(self, client: int, obj: int, object_local, body: int, stiffness: float = 800.0,
                 damping: float = 60.0, max_force: float = 400.0, break_force: float = 250.0,
                 break_time: float = 0.25, link: int = -1, grip_stiffness: float = 30.0,
                 grip_damping: float = 3.0, grip_max_torque: float = 5.0,
                 kinematics: ObjectKinematics | None = None):
        self.client, self.obj, self.body, self.link = client, obj, body, link
        self.grip = (grip_stiffness, grip_damping, grip_max_torque)
        self.kin = kinematics
        self.local = np.asarray(object_local, float)
        self.k, self.d, self.max_force = stiffness, damping, max_force
        self.break_force, self.break_time = break_force, break_time
        self.held = True
        self._over = 0.0
        self._f = np.zeros(3)

    def grasp_point(self) -> tuple[np.ndarray, np.ndarray]:
        """World position and velocity of the grasp point on the object."""
        kin = self.kin or ObjectKinematics(self.client, self.obj)
        r = kin.rot @ self.local
        (a0, a1, a2), (r0, r1, r2) = kin.ang, r.tolist()
        # ω × r written out (the same products and differences as np.cross, without its overhead)
        return kin.pos + r, kin.lin_a + np.array([a1 * r2 - a2 * r1, a2 * r0 - a0 * r2, a0 * r1 - a1 * r0])

    def apply(self, hand_world, hand_vel) -> None:
        """hand_world, hand_vel: (3,) the hand's point [m] and velocity [m/s], world (arrays or tuples)."""
        if not self.held:
            return
        kin = self.kin or ObjectKinematics(self.client, self.obj)
        # written out in floats, operation for operation as the array expressions they replace (the grasp
        # point r = R·local and its velocity v + ω × r; F = k (hand − grasp) + d (v_hand − v_grasp)), so the
        # results are the same to the last bit, without numpy's per-call overhead (4 grasps × 240 Hz)
        r0, r1, r2 = (kin.rot @ self.local).tolist()
        (p0, p1, p2), (l0, l1, l2), (a0, a1, a2) = kin.pos_t, kin.lin, kin.ang
        g0, g1, g2 = p0 + r0, p1 + r1, p2 + r2
        h0, h1, h2 = hand_world.tolist() if isinstance(hand_world, np.ndarray) else hand_world
        v0, v1, v2 = hand_vel.tolist() if isinstance(hand_vel, np.ndarray) else hand_vel
        k, d = self.k, self.d
        f0 = k * (h0 - g0) + d * (v0 - (l0 + (a1 * r2 - a2 * r1)))
        f1 = k * (h1 - g1) + d * (v1 - (l1 + (a2 * r0 - a0 * r2)))
        f2 = k * (h2 - g2) + d * (v2 - (l2 + (a0 * r1 - a1 * r0)))
        n = norm_beyond(self.max_force, f0, f1, f2)
        if n is not None:
            s = self.max_force / n
            f0, f1, f2 = f0 * s, f1 * s, f2 * s
        c = self.client
        p.applyExternalForce(self.obj, -1, (f0, f1, f2), (g0, g1, g2), p.WORLD_FRAME, physicsClientId=c)
        p.applyExternalForce(self.body, self.link, (-f0, -f1, -f2), (h0, h1, h2), p.WORLD_FRAME,
                             physicsClientId=c)
        self._f = np.array((-f0, -f1, -f2))
        # grip: a bounded torque that keeps the object level about the horizontal axes (a hand closed on an
        # edge resists roll; without it four collinear grasp points would let a board roll freely):
        # tau = kr (z_y, −z_x, 0) − dr (ω_x, ω_y, 0), at most tmax
        kr, dr, tmax = self.grip
        if kr > 0:
            z0, z1 = kin.z_xy
            t0, t1, t2 = kr * z1 - dr * a0, kr * -z0 - dr * a1, kr * 0.0 - dr * 0.0
            n = math.hypot(t0, t1)
            if n > tmax:
                s = tmax / n
                t0, t1, t2 = t0 * s, t1 * s, t2 * s
            p.applyExternalTorque(self.obj, -1, (t0, t1, t2), p.WORLD_FRAME, physicsClientId=c)
            p.applyExternalTorque(self.body, self.link, (-t0, -t1, -t2), p.WORLD_FRAME, physicsClientId=c)

    def force(self) -> np.ndarray:
        return self._f.copy() if self.held else np.zeros(3)

    def check_break(self, f: np.ndarray, dt: float) -> bool:
        """Accumulate time over the break force; release and return True when the grasp breaks."""
        if not self.held:
            return False
        # |f| as np.linalg.norm computes it for a vector (sqrt of f·f), without its per-call overhead
        self._over = self._over + dt if math.sqrt(f.dot(f)) > self.break_force else 0.0
        if self._over >= self.break_time:
            self.release()
            return True
        return False

    def release(self) -> None:
        self.held = False
        self._f = np.zeros(3)

    def regrip(self) -> None:
        """Hold again after a release (the spring restarts from the hand's present offset)."""
        self.held, self._over = True, 0.0
