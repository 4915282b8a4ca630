"""The G1 in PyBullet, driven by the whole-body controller: this module only moves data between PyBullet and
the controller (control/wbc.py ``G1WholeBodyController.control`` owns the control tick: measure → balance
regulation → admittance → QP → joint targets).

Base: a JOINT_FIXED constraint between the pelvis and the world whose target is moved to q_ref's pelvis
pose every WBC tick with a bounded force (`WBCConfig.base_max_force`), so object and partner forces
still act on the robot. Joints: POSITION_CONTROL motors tracking q_ref (targets, velocities) with their
force capped at the URDF effort limits. Every PyBullet call passes `physicsClientId`.

PyBullet's base frame is the pelvis's centre-of-mass frame, 7.6 cm below the URDF pelvis frame; the
conversion is done here with the inertial offset PyBullet reports.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as p

from ..control.g1_model import FEET, HANDS, MASSLESS_LINKS, joint_names, urdf_path
from ..control.wbc import G1WholeBodyController, WBCConfig
from .quiet import quiet_stdout

#: mass and inertia given to the URDF links without <inertial> (PyBullet would make them 1 kg each)
SENSOR_MASS = 1e-4  # [kg]
SENSOR_INERTIA = (1e-8, 1e-8, 1e-8)  # [kg m²]


@dataclass
class G1State:
    """Measured state of the G1 (world frame unless said otherwise)."""

    base_xy: np.ndarray  # (2,) pelvis position [m]
    base_vel_xy: np.ndarray  # (2,) pelvis velocity [m/s]
    yaw: float  # pelvis yaw [rad]
    com_height: float  # CoM height above the floor [m]
    torso_pitch: float  # torso_link pitch, forward positive [rad]
    wrists: np.ndarray  # (2, 3) left/right hand (rubber_hand frame) positions [m]
    balance_margin: float  # ZMP distance inside the support polygon [m], negative outside
    balance_lost: bool  # margin < 0 for longer than WBCConfig.balance_grace
    qp_failures: int  # QP solves that failed since reset (each fell back to holding q_ref)


class G1Robot:
    """A Unitree G1 in physics client `client_id`, following 11-value commands (control/command.py)."""

    def __init__(self, client_id: int, cfg: WBCConfig | None = None, controller: G1WholeBodyController | None = None,
                 body: int | None = None):
        """controller: reuse an existing controller (its Pinocchio model) when the world is rebuilt. body: reuse
        this already loaded G1 (put back as loaded: base at (0, 0, 1) m, every joint at 0, at rest) instead of
        loading the URDF again (~0.3 s; world/world.py ``World.build``)."""
        self.client = client_id
        self.ctrl = controller if controller is not None else G1WholeBodyController(cfg)
        self.cfg = self.ctrl.cfg
        kw = dict(physicsClientId=client_id)
        self._kw = kw
        if body is None:
            with quiet_stdout():  # PyBullet prints a warning per sensor link without <inertial> (fixed below)
                self.body_id = p.loadURDF(urdf_path(), [0, 0, 1.0], flags=p.URDF_USE_INERTIA_FROM_FILE, **kw)
        else:
            self.body_id = body
            for j in range(p.getNumJoints(body, **kw)):
                p.resetJointState(body, j, 0.0, 0.0, **kw)
            p.resetBasePositionAndOrientation(body, [0, 0, 1.0], [0, 0, 0, 1], **kw)
            p.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], **kw)
        names = joint_names(self.ctrl.model)
        by_name, links = {}, {}
        for j in range(p.getNumJoints(self.body_id, **kw)):
            info = p.getJointInfo(self.body_id, j, **kw)
            by_name[info[1].decode()] = j
            links[info[12].decode()] = j
        self.joint_ids = [by_name[n] for n in names]  # PyBullet index of q[7 + k]
        self.link_ids = links
        for n in MASSLESS_LINKS:
            p.changeDynamics(self.body_id, links[n], mass=SENSOR_MASS, localInertiaDiagonal=SENSOR_INERTIA, **kw)
        self.hand_links = (links[HANDS[0]], links[HANDS[1]])
        self.foot_links = (links[FEET[0]], links[FEET[1]])
        dyn = p.getDynamicsInfo(self.body_id, -1, **kw)
        self._com_local = (np.array(dyn[3]), np.array(dyn[4]))  # pelvis COM frame in the URDF pelvis frame
        self._com_inv = p.invertTransform(*self._com_local)
        m = self.ctrl.model
        self._forces = (self.cfg.motor_force_scale * m.effortLimit[6:]).tolist()
        self._kp = [self.cfg.motor_position_gain] * len(names)
        self._kd = [self.cfg.motor_velocity_gain] * len(names)
        self._cid = p.createConstraint(self.body_id, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [0, 0, 1.0], **kw)
        self._hand_forces = np.zeros((2, 3))
        self._t_acc = 0.0
        self._place(self.ctrl.origin_stance())  # as a new robot stands, until the first reset()

    # ------------------------------------------------------------------ public API
    def reset(self, base: tuple[float, float, float], wrist_targets: np.ndarray) -> None:
        """Stand at base (x [m], y [m], yaw [rad]) with the hands at wrist_targets (2, 3) [m] in the heading
        frame; these become the wrist base pose that the command's Δp offsets are relative to."""
        self._place(self.ctrl.reset(base, wrist_targets))

    def _place(self, q: np.ndarray) -> None:
        """Put the PyBullet body at configuration q (nq,), at rest, its motors and base constraint holding q."""
        pos, orn = self._com_pose(q)
        kw = self._kw
        p.resetBasePositionAndOrientation(self.body_id, pos, orn, **kw)
        p.resetBaseVelocity(self.body_id, [0, 0, 0], [0, 0, 0], **kw)
        for k, j in enumerate(self.joint_ids):
            p.resetJointState(self.body_id, j, q[7 + k], 0.0, **kw)
        self._apply(q, np.zeros(self.ctrl.model.nv))
        self._hand_forces[:] = 0.0
        self._t_acc = 0.0

    def set_command(self, u: np.ndarray) -> None:
        """u (11,) physical command (control/command.py), saturated to `command_limits()`; the controller adds
        its admittance to it every control period (``G1WholeBodyController.control``)."""
        self.ctrl.set_command(u)

    def nominal_posture(self) -> tuple[float, float]:
        """(H_com [m], torso pitch [rad]) of the reset stance."""
        return self.ctrl.nominal

    def command_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(11,), (11,) lower/upper bounds of u after saturation."""
        return self.ctrl.command_limits()

    def set_hand_forces(self, forces: np.ndarray) -> None:
        """forces (2, 3) [N] world: what the object exerts on the left/right hand (used by the ZMP)."""
        self._hand_forces[:] = forces

    def pre_step(self, dt: float) -> bool:
        """Call before every physics step of dt [s]; when one of the WBC's periods has elapsed, reads the
        measured configuration, runs the controller's control period on it and the hand forces
        (``G1WholeBodyController.control``: the whole control tick) and writes its q_ref to the motors and
        the base constraint. Returns whether it did."""
        self._t_acc += dt
        T = self.ctrl.dt
        if self._t_acc + 1e-9 < T:
            return False
        n = int((self._t_acc + 1e-9) // T)  # > 1 only when the WBC runs faster than the physics
        self._t_acc -= n * T
        self._apply(*self.ctrl.control(self.measured_q(), self._hand_forces, n))
        return True

    def state(self) -> G1State:
        """Measured state, from PyBullet's joint states and base pose."""
        q = self.measured_q()
        s = self.ctrl.measure(q)
        lin, ang = p.getBaseVelocity(self.body_id, **self._kw)
        # velocity of the URDF pelvis origin = COM velocity + ω × (p_pelvis − p_com)
        com_pos, _ = p.getBasePositionAndOrientation(self.body_id, **self._kw)
        v = np.array(lin) + np.cross(ang, q[:3] - np.array(com_pos))
        mon = self.ctrl.monitor
        return G1State(q[:2].copy(), v[:2], float(s.base[2]), float(s.com[2]), float(s.torso_pitch),
                       s.wrists, float(mon.margin), bool(mon.lost), int(self.ctrl.qp_failures))

    # ------------------------------------------------------------------ internals
    def measured_q(self) -> np.ndarray:
        """(nq,) Pinocchio configuration of the PyBullet body."""
        kw = self._kw
        pos, orn = p.getBasePositionAndOrientation(self.body_id, **kw)
        ppos, porn = p.multiplyTransforms(pos, orn, *self._com_inv)
        js = p.getJointStates(self.body_id, self.joint_ids, **kw)
        q = np.empty(self.ctrl.model.nq)
        q[:3] = ppos
        q[3:7] = porn
        q[7:] = [j[0] for j in js]
        return q

    def _com_pose(self, q):
        return p.multiplyTransforms(q[:3].tolist(), q[3:7].tolist(), *self._com_local)

    def _apply(self, q, v):
        kw = self._kw
        pos, orn = self._com_pose(q)
        p.changeConstraint(self._cid, jointChildPivot=pos, jointChildFrameOrientation=orn,
                           maxForce=self.cfg.base_max_force, **kw)
        # plain lists: PyBullet converts them several times faster than numpy arrays
        p.setJointMotorControlArray(self.body_id, self.joint_ids, p.POSITION_CONTROL,
                                    targetPositions=q[7:].tolist(), targetVelocities=v[6:].tolist(),
                                    forces=self._forces, positionGains=self._kp, velocityGains=self._kd, **kw)
