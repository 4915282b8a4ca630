"""Whole-body IK tasks (mink/Pink style): each task has an error e(q) and its Jacobian J(q) = ∂e/∂q · (in the
tangent space, so that ė = J v for the Pinocchio velocity v, nv = 35), and contributes a weighted
least-squares objective

    ½‖W^½ (J v + k e / dt − v_ff)‖²   →   H = Jᵀ W J,   c = Jᵀ W (k e / dt − v_ff)

to the QP over v (k ∈ (0, 1] is the fraction of the error removed per tick, v_ff a feed-forward error rate).

All tasks read a shared `Kinematics` snapshot so that one forward-kinematics pass serves every task.
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class Kinematics:
    """Forward kinematics, frame Jacobians (LOCAL_WORLD_ALIGNED) and CoM of one configuration q (nq,)."""

    def __init__(self, model: pin.Model, data: pin.Data | None = None):
        self.model = model
        self.data = data if data is not None else model.createData()
        self.q = pin.neutral(model)
        self._jac: dict[int, np.ndarray] = {}

    def update(self, q: np.ndarray) -> "Kinematics":
        self.q = q
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        self.Jcom = pin.jacobianCenterOfMass(self.model, self.data, False)
        self.com = self.data.com[0]
        self._jac.clear()
        return self

    def placement(self, fid: int) -> pin.SE3:
        return self.data.oMf[fid]

    def frame_jacobian(self, fid: int) -> np.ndarray:
        """(6, nv) [linear; angular] Jacobian of frame fid, world-aligned at the frame origin; cached per update."""
        J = self._jac.get(fid)
        if J is None:
            J = pin.getFrameJacobian(self.model, self.data, fid, LWA)
            self._jac[fid] = J
        return J


class Task:
    """Base class: subclasses set `dim` and implement `compute` (error and Jacobian in one pass)."""

    dim: int = 0
    diagonal = False  #: True when J = [0 | I] on the joints (build_qp's fast path)

    def __init__(self, weight, gain: float = 1.0):
        self.weight = np.broadcast_to(np.asarray(weight, float), (self.dim,)).copy()  # (dim,) [1/unit²]
        self.gain = float(gain)  # k: share of the error corrected per tick, (0, 1]
        self.feedforward = np.zeros(self.dim)  # v_ff: desired ė besides the correction [unit/s]

    def compute(self, kin: Kinematics) -> tuple[np.ndarray, np.ndarray]:
        """(e (dim,), J (dim, nv)) at the configuration of kin (one pass, shared intermediates)."""
        raise NotImplementedError

    def compute_into(self, kin: Kinematics, e_out: np.ndarray, J_out: np.ndarray) -> None:
        """Write e into e_out (dim,) and J into J_out (dim, nv) — what build_qp calls (no temporaries)."""
        e, J = self.compute(kin)
        e_out[:] = e
        J_out[:] = J

    def error(self, kin: Kinematics) -> np.ndarray:
        """(dim,) task error e(q)."""
        return self.compute(kin)[0]

    def jacobian(self, kin: Kinematics) -> np.ndarray:
        """(dim, nv) ∂e/∂q in the tangent space: ė = J v."""
        return self.compute(kin)[1]

    def residual(self, e: np.ndarray, dt: float) -> np.ndarray:
        """(dim,) r = k e / dt − v_ff, so that the objective is ½‖W^½(J v + r)‖²."""
        return self.gain * e / dt - self.feedforward

    def objective(self, kin: Kinematics, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(H (nv, nv), c (nv,)) of ½‖W^½(J v + k e/dt − v_ff)‖², dt: [s] the tick period."""
        e, J = self.compute(kin)
        r = self.residual(e, dt)
        WJ = J * self.weight[:, None]
        return J.T @ WJ, WJ.T @ r


class FrameTask(Task):
    """6-D pose of a frame in the world: e = [p − p*, log3(R R*ᵀ)] (world axes)."""

    dim = 6

    def __init__(self, model: pin.Model, frame: str, weight, gain: float = 1.0):
        super().__init__(weight, gain)
        self.fid = model.getFrameId(frame)
        self._Rt_T = np.eye(3)  # R*ᵀ
        self._pt = np.zeros(3)

    @property
    def target(self) -> pin.SE3:
        """Target pose (world)."""
        return pin.SE3(self._Rt_T.T.copy(), self._pt.copy())

    @target.setter
    def target(self, M: pin.SE3) -> None:
        self.set_target(M.rotation, M.translation)

    def set_target(self, R: np.ndarray, p: np.ndarray) -> None:
        """R (3, 3) world orientation, p (3,) world position [m] of the target (no SE3 needed)."""
        self._Rt_T[:] = np.asarray(R).T
        self._pt[:] = p

    def compute(self, kin):
        e = np.empty(6)
        out = np.empty((6, kin.model.nv))
        self.compute_into(kin, e, out)
        return e, out

    def compute_into(self, kin, e, out):
        M = kin.placement(self.fid)
        E = M.rotation @ self._Rt_T
        J = kin.frame_jacobian(self.fid)
        np.subtract(M.translation, self._pt, out=e[:3])
        e[3:] = pin.log3(E)
        out[:3] = J[:3]
        np.matmul(pin.Jlog3(E) @ E.T, J[3:], out=out[3:])


class PositionTask(Task):
    """3-D position of a frame origin in the world: e = p − p*."""

    dim = 3

    def __init__(self, model: pin.Model, frame: str, weight, gain: float = 1.0):
        super().__init__(weight, gain)
        self.fid = model.getFrameId(frame)
        self.target = np.zeros(3)

    def compute(self, kin):
        return kin.placement(self.fid).translation - self.target, kin.frame_jacobian(self.fid)[:3]


class PlanarBaseTask(Task):
    """Planar pose of a frame: e = [x − x*, y − y*, wrap(yaw − yaw*)], yaw = atan2(R₁₀, R₀₀).

    level=True appends the two rows of `UprightTask` (R₂₀, R₂₁ → 0) on the same frame: one task, one
    placement and Jacobian lookup, for the pelvis.
    """

    def __init__(self, model: pin.Model, frame: str, weight, gain: float = 1.0, level: bool = False):
        self.level = level
        self.dim = 5 if level else 3
        super().__init__(weight, gain)
        self.fid = model.getFrameId(frame)
        self.target = np.zeros(3)  # (x [m], y [m], yaw [rad]) world

    def compute(self, kin):
        e, out = np.empty(self.dim), np.empty((self.dim, kin.model.nv))
        self.compute_into(kin, e, out)
        return e, out

    def compute_into(self, kin, e, out):
        M = kin.placement(self.fid)
        (r00, r01, _), (r10, r11, _), (r20, r21, _) = M.rotation.tolist()
        px, py, _ = M.translation.tolist()
        tx, ty, tyaw = self.target.tolist()
        e[0] = px - tx
        e[1] = py - ty
        e[2] = (math.atan2(r10, r00) - tyaw + math.pi) % (2 * math.pi) - math.pi
        J = kin.frame_jacobian(self.fid)
        n = r00 * r00 + r10 * r10
        out[:2] = J[:2]
        # d yaw = ω_z − (R00 R20 ω_x + R10 R20 ω_y) / n   (from Ṙ = [ω]× R)
        out[2] = J[5] - (r00 * r20 / n) * J[3] - (r10 * r20 / n) * J[4]
        if self.level:  # d R2j = ω_x R1j − ω_y R0j
            e[3] = r20
            e[4] = r21
            out[3] = r10 * J[3] - r00 * J[4]
            out[4] = r11 * J[3] - r01 * J[4]


class UprightTask(Task):
    """Roll/pitch of a frame kept level: e = [R₂₀, R₂₁] (z-components of its x and y axes), target 0.

    axes selects the rows: (0, 1) both (pelvis), (1,) only R₂₁ = sin(roll)·cos(pitch) (torso roll, whose
    pitch has its own task).
    """

    def __init__(self, model: pin.Model, frame: str, weight, gain: float = 1.0, axes=(0, 1)):
        self.axes = tuple(axes)
        self.dim = len(self.axes)
        super().__init__(weight, gain)
        self.fid = model.getFrameId(frame)

    def compute(self, kin):
        R = kin.placement(self.fid).rotation
        J = kin.frame_jacobian(self.fid)
        # d R2j = (ω × R[:, j])_z = ω_x R1j − ω_y R0j
        out = np.empty((self.dim, J.shape[1]))
        e = np.empty(self.dim)
        for k, j in enumerate(self.axes):
            out[k] = R[1, j] * J[3] - R[0, j] * J[4]
            e[k] = R[2, j]
        return e, out


class PitchTask(Task):
    """Forward pitch of a frame (torso): α = −asin(R₂₀) (ZYX Euler pitch, forward lean positive); e = α − α*.

    roll=True appends the row R₂₁ → 0 (sin(roll)·cos(pitch): the frame's roll kept level).
    """

    def __init__(self, model: pin.Model, frame: str, weight, gain: float = 1.0, roll: bool = False):
        self.roll = roll
        self.dim = 2 if roll else 1
        super().__init__(weight, gain)
        self.fid = model.getFrameId(frame)
        self.target = 0.0  # [rad]

    @staticmethod
    def pitch_of(R: np.ndarray) -> float:
        return float(-np.arcsin(np.clip(R[2, 0], -1.0, 1.0)))

    def compute(self, kin):
        e, out = np.empty(self.dim), np.empty((self.dim, kin.model.nv))
        self.compute_into(kin, e, out)
        return e, out

    def compute_into(self, kin, e, out):
        (r00, r01, _), (r10, r11, _), (r20, r21, _) = kin.placement(self.fid).rotation.tolist()
        J = kin.frame_jacobian(self.fid)
        r20 = min(max(r20, -1.0), 1.0)
        s = -1.0 / math.sqrt(max(1.0 - r20 * r20, 1e-9))
        e[0] = -math.asin(r20) - self.target
        out[0] = (s * r10) * J[3] - (s * r00) * J[4]
        if self.roll:
            e[1] = r21
            out[1] = r11 * J[3] - r01 * J[4]


class ComHeightTask(Task):
    """Height of the centre of mass above the floor (z = 0): e = c_z − H*."""

    dim = 1

    def __init__(self, weight, gain: float = 1.0):
        super().__init__(weight, gain)
        self.target = 0.0  # [m]

    def compute(self, kin):
        return np.array([kin.com[2] - self.target]), kin.Jcom[2:3]


class ComPlanarTask(Task):
    """Ground projection of the centre of mass: e = c_xy − c*_xy (used by a level-2 walking generator)."""

    dim = 2

    def __init__(self, weight, gain: float = 1.0):
        super().__init__(weight, gain)
        self.target = np.zeros(2)  # [m] world

    def compute(self, kin):
        return kin.com[:2] - self.target, kin.Jcom[:2]


class PostureTask(Task):
    """Joint posture regularisation: e = q[7:] − q*, J = [0 | I] (the floating base is left free)."""

    def __init__(self, model: pin.Model, weight, gain: float = 1.0):
        self.dim = model.nv - 6
        super().__init__(weight, gain)
        self.target = np.zeros(self.dim)
        self._J = np.zeros((self.dim, model.nv))
        self._J[:, 6:] = np.eye(self.dim)

    diagonal = True  #: build_qp adds weight to H's joint diagonal instead of stacking 29 rows

    def compute(self, kin):
        return kin.q[7:] - self.target, self._J

    def objective(self, kin, dt):  # diagonal: skip the dense products
        nv = self._J.shape[1]
        H = np.zeros((nv, nv))
        H[6:, 6:] = np.diag(self.weight)
        c = np.zeros(nv)
        c[6:] = self.weight * (self.gain * self.error(kin) / dt - self.feedforward)
        return H, c
