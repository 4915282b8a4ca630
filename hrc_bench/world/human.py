"""The human partner's body and its simple controller.

Anthropometry (an adult of 1.75 m and 75 kg; segment ratios of stature after Drillis & Contini, as
tabulated in D. A. Winter, *Biomechanics and Motor Control of Human Movement*, 4th ed., Fig. 4.1):

| quantity                  | ratio of H | value  |
|---------------------------|-----------:|-------:|
| stature H                 | 1          | 1.75 m |
| mass                      |            | 75 kg  |
| CoM height (standing)     | 0.555      | 0.97 m |
| shoulder height           | 0.818      | 1.43 m |
| shoulder breadth          | 0.259      | 0.45 m |
| arm, shoulder to grip     | 0.36       | 0.63 m |
| trunk radius (collision)  |            | 0.20 m |

The body is one capsule (collision and mass) carried by a bounded-force constraint, like the G1's
level-1 locomotion; the hands are the two grasp constraints, whose pivots move with the command. It takes
the same 11-value command as the G1 (control/command.py) through the same command shaper
(control/shaper.py) and the same first-order velocity lag, so that two agents given the same plan move
alike: base velocity in its heading frame, CoM height (a crouch lowers the shoulders and hands), torso
pitch (leans the shoulders forward), and wrist offsets, clipped to the arm's reach. Like a person carrying
with someone, the body also yields to the horizontal force at its hands (``admittance_damping``); the
``follower`` partner model adds its own, stronger admittance on top. The arms are compliant:
each hand holds the object through a spring-damper (world/grasp.py ``SpringGrasp``, ``arm_stiffness``,
``arm_damping``), so the force at each hand is known exactly and a mismatch of the two agents' motion
shows up as interaction force rather than as a rigid fight. What is seen is an articulated, kinematic figure
(world/human_figure.py: arms by inverse kinematics to the grip points, legs stepping) with no mass and no
collision, posed ``figure_hz`` times a second; it changes no physics.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from hrc_bench.control import command as C
from hrc_bench.control.shaper import CommandShaper
from hrc_bench.geometry import norm_beyond
from hrc_bench.world.scene import HUMAN, quat_yaw, set_group

STATURE, MASS, COM_HEIGHT = 1.75, 75.0, 0.97
SHOULDER_HEIGHT, SHOULDER_HALF, ARM_REACH, TRUNK_RADIUS = 1.43, 0.225, 0.63, 0.20


@dataclass
class HumanConfig:
    """Human body and controller parameters (units in brackets).

    v_min/v_max: command saturation (lower, upper) for [v_x, v_y, ω] [m/s, m/s, rad/s] — comfortable
    walking, side-stepping and turning while carrying. tau: first-order velocity lag [s]. base_force: the
    bounded force of the base constraint [N] (how hard the object can push the person around).
    com_range / pitch_range: [m] / [rad] command bounds. grasp_force: hand constraint bound [N]; a grasp
    breaks above break_force [N] held for break_time [s] (a drop).
    """

    v_min: tuple = (-0.6, -0.4, -1.2)
    v_max: tuple = (1.2, 0.4, 1.2)
    tau: float = 0.25
    base_force: float = 800.0
    com_range: tuple = (0.80, 1.00)
    pitch_range: tuple = (-0.1, 0.5)
    grasp_force: float = 400.0
    break_force: float = 250.0
    break_time: float = 0.25
    drift_limit: float = 0.15  # [m] reference pulled back toward the measured base beyond this
    arm_stiffness: float = 300.0  # [N/m] hand impedance: the hands hold the object through springs
    arm_damping: float = 40.0  # [N·s/m]
    admittance_damping: float = 150.0  # [N·s/m] the body yields to the hands' horizontal force: Δv = F / b
    admittance_max: float = 0.3  # [m/s] bound of that yielding
    regrip_reach: float = 0.10  # [m] a released hand grips again only this close to its handle
    figure: bool = True  # dress the body in the articulated, kinematic figure (world/human_figure.py)
    figure_hz: float = 10.0  # [Hz] how often the figure is posed (it never touches the physics; `play` uses 20)



@dataclass
class HumanState:
    base_xy: np.ndarray
    base_vel_xy: np.ndarray
    yaw: float
    com_height: float
    torso_pitch: float
    wrists: np.ndarray  # (2, 3) world hand points [m]


class HumanBody:
    def __init__(self, client: int, cfg: HumanConfig | None = None):
        self.client, self.cfg = client, cfg or HumanConfig()
        half_len = (STATURE - 2 * TRUNK_RADIUS) / 2
        col = p.createCollisionShape(p.GEOM_CAPSULE, radius=TRUNK_RADIUS, height=2 * half_len, physicsClientId=client)
        # the capsule is the body's physics; with the figure on, the figure is what is seen (a body with no
        # visual shape would be drawn as its collision shape, so it gets a speck hidden inside the figure)
        vis = p.createVisualShape(p.GEOM_SPHERE, radius=0.001, physicsClientId=client) if self.cfg.figure else \
            p.createVisualShape(p.GEOM_CAPSULE, radius=TRUNK_RADIUS * 0.9, length=2 * half_len,
                                rgbaColor=[0.25, 0.55, 0.35, 1], physicsClientId=client)
        self._z0 = STATURE / 2
        self.body = p.createMultiBody(MASS, col, vis, basePosition=[0, 0, self._z0], physicsClientId=client)
        p.changeDynamics(self.body, -1, linearDamping=0, angularDamping=0, physicsClientId=client)
        set_group(client, self.body, HUMAN)
        self.cid = p.createConstraint(self.body, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                                      [0, 0, self._z0], physicsClientId=client)
        p.changeConstraint(self.cid, maxForce=self.cfg.base_force, physicsClientId=client)
        self.grasps = []
        self.hand_base = np.zeros((2, 3))
        self.figure = None
        if self.cfg.figure:
            from hrc_bench.world.human_figure import HumanFigure
            self.figure = HumanFigure(client)
        self._figure_t = 0.0

    # --- episode -------------------------------------------------------------------------------
    #: share of the admittance (the yield to the hands' force) that applies, in [0, 1]: 1 yields fully (the
    #: default), 0 plants its feet; set each policy step from the partner model's ``yield_gain``
    yield_gain: float = 1.0

    def reset(self, base: tuple[float, float, float], hands_heading: np.ndarray) -> None:
        """Stand at base (x, y, yaw) with hands at ``hands_heading`` (2, 3): heading frame, z from the floor."""
        self.yield_gain = 1.0
        x, y, yaw = base
        self.ref = np.array([x, y, yaw], float)
        self.vel = np.zeros(3)
        self.u = C.zeros()
        self.com, self.pitch = COM_HEIGHT, 0.0
        self.u[C.HCOM] = COM_HEIGHT
        lo, hi = self.command_limits()
        self.shaper = CommandShaper(lower=lo, upper=hi)
        self.shaper.reset(self.u)
        self.ref_u = self.shaper.value
        self.hand_base = np.array(hands_heading, float)
        self._apply(reset=True)
        if self.figure is not None:
            self.figure.reset((x, y), yaw)
            self._figure_t = 0.0
            self.pose_figure(0.0)

    def nominal_posture(self) -> tuple[float, float]:
        return COM_HEIGHT, 0.0

    def command_limits(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.r_[self.cfg.v_min, self.cfg.com_range[0], self.cfg.pitch_range[0], [-0.25] * 6]
        hi = np.r_[self.cfg.v_max, self.cfg.com_range[1], self.cfg.pitch_range[1], [0.25] * 6]
        return lo, hi

    def set_command(self, u: np.ndarray) -> None:
        self.shaper.set_target(u)
        self.u = self.shaper.target

    # --- control ---------------------------------------------------------------------------------
    def pre_step(self, dt: float) -> None:
        """Advance the lag and the reference by one physics step and move the constraints."""
        ref = self.ref_u = self.shaper.step(dt)
        cfg = self.cfg
        a = 1.0 - math.exp(-dt / cfg.tau)
        # in floats, operation for operation as the (3,) array arithmetic it replaces (same bits, less overhead)
        t0, t1, t2 = ref[:3].tolist()
        x, y, yaw = self.ref.tolist()
        c, s = math.cos(yaw), math.sin(yaw)
        if self.grasps and cfg.admittance_damping > 0:
            (fa0, fa1, _), (fb0, fb1, _) = (g.force().tolist() for g in self.grasps)
            f0, f1 = fa0 + fb0, fa1 + fb1
            b, m = cfg.admittance_damping, cfg.admittance_max
            d0, d1 = (c * f0 + s * f1) / b, (-s * f0 + c * f1) / b
            if self.yield_gain != 1.0:      # the partner model plants its feet (0) or yields as usual (1)
                d0, d1 = d0 * self.yield_gain, d1 * self.yield_gain
            t0 += min(max(d0, -m), m)
            t1 += min(max(d1, -m), m)
        v0, v1, v2 = self.vel.tolist()
        v0, v1, v2 = v0 + a * (t0 - v0), v1 + a * (t1 - v1), v2 + a * (t2 - v2)
        self.vel = np.array((v0, v1, v2))
        self.com, self.pitch = ref[C.HCOM], ref[C.PITCH]
        self.ref = np.array((x + (c * v0 - s * v1) * dt, y + (s * v0 + c * v1) * dt, yaw + v2 * dt))
        pose = self._apply()
        self.apply_hands(pose)
        if self.figure is not None:
            self._figure_t += dt
            if self._figure_t * self.cfg.figure_hz >= 1.0 - 1e-9:
                self.pose_figure(self._figure_t, pose)
                self._figure_t = 0.0

    def set_grip(self, hold: bool) -> None:
        """Let go of the object (``hold=False``: both hands release) or grip it again (``True``: each released
        hand within ``regrip_reach`` of its handle holds again). A partner model asks for it through ``grip``."""
        if not self.grasps:
            return
        hands = self.hand_world()
        for g, h in zip(self.grasps, hands):
            if not hold:
                g.release()
            elif not g.held and np.linalg.norm(g.grasp_point()[0] - h) <= self.cfg.regrip_reach:
                g.regrip()

    @property
    def holds(self) -> bool:
        """The human holds the object with at least one hand (no object, no grasps: True)."""
        return not self.grasps or any(g.held for g in self.grasps)

    def pose_figure(self, dt: float, pose: tuple | None = None) -> None:
        """Pose the figure (world/human_figure.py) on the body as it is now; dt [s] since its last pose. Its
        hands go to the grasp points on the object while they hold, else to the commanded hand points."""
        pos, orn = pose or p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        hands = self.hand_world()
        for i, g in enumerate(self.grasps):
            if g.held:
                hands[i] = g.grasp_point()[0]
        self.figure.pose(pos[:2], quat_yaw(orn), self.vel, self.com - COM_HEIGHT, self.pitch, hands, dt)

    def _hand_points(self) -> np.ndarray:
        """(2, 3) hand points in the body (CoM) frame, clipped to the arm's reach from each shoulder."""
        drop = self.com - COM_HEIGHT
        lean = math.sin(self.pitch) * (SHOULDER_HEIGHT - COM_HEIGHT)
        z = self._z0 + drop
        rows = []
        # in floats, operation for operation as the (3,) array arithmetic it replaces (same bits, less overhead)
        for (b0, b1, b2), (p0, p1, p2), side in zip(self.hand_base.tolist(),
                                                    (self.ref_u[C.LEFT].tolist(), self.ref_u[C.RIGHT].tolist()),
                                                    (1.0, -1.0)):
            t0, t1, t2 = b0 + p0 + lean, b1 + p1 + 0.0, b2 + p2 + drop   # hand_base + dp + (lean, 0, drop)
            s0, s1, s2 = lean, side * SHOULDER_HALF, SHOULDER_HEIGHT + drop
            d0, d1, d2 = t0 - s0, t1 - s1, t2 - s2
            n = norm_beyond(ARM_REACH, d0, d1, d2)
            if n is not None:
                k = ARM_REACH / n
                t0, t1, t2 = s0 + d0 * k, s1 + d1 * k, s2 + d2 * k
            rows.append((t0, t1, t2 - z))   # minus (0, 0, z): x and y are unchanged, as they were
        return np.array(rows)

    def _apply(self, reset: bool = False) -> tuple:
        """Move the base constraint to the reference; returns the body's measured (pos, orn)."""
        x, y, yaw = self.ref
        drop = self.com - COM_HEIGHT
        pos = [x, y, self._z0 + drop]
        orn = p.getQuaternionFromEuler([0, 0, yaw])
        if reset:
            p.resetBasePositionAndOrientation(self.body, pos, orn, physicsClientId=self.client)
            p.resetBaseVelocity(self.body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        p.changeConstraint(self.cid, pos, orn, maxForce=self.cfg.base_force, physicsClientId=self.client)
        # pull the reference back if the body is held off it (the object or a wall pushes back)
        pose = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        lim = self.cfg.drift_limit
        n = norm_beyond(lim, pose[0][0] - x, pose[0][1] - y)
        if n is not None:
            self.ref[:2] += (np.array(pose[0][:2]) - self.ref[:2]) * (1 - lim / n)
        return pose

    def apply_hands(self, pose: tuple | None = None) -> None:
        """Push the spring grasps toward the commanded hand points (call before every physics step).
        pose: the body's (pos, orn) if already read this physics step (changing constraints moves nothing)."""
        if not self.grasps:
            return
        pos, orn = pose or p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        vel, _ = p.getBaseVelocity(self.body, physicsClientId=self.client)
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        hands = np.asarray(pos) + self._hand_points() @ rot.T
        for g, h in zip(self.grasps, hands):
            g.apply(h, vel)

    def hand_world(self) -> np.ndarray:
        """(2, 3) where the hands are commanded to be, world frame [m]."""
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        rot = np.array(p.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return np.array(pos) + self._hand_points() @ rot.T

    def state(self) -> HumanState:
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        vel, _ = p.getBaseVelocity(self.body, physicsClientId=self.client)
        return HumanState(np.array(pos[:2]), np.array(vel[:2]), quat_yaw(orn), self.com, self.pitch,
                          self.hand_world())
