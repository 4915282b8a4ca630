"""The Unitree G1 (29 DoF) model: where its URDF lives and a Pinocchio model built from it.

The URDF ships with ``example-robot-data`` (a cmeel distribution with no Python module), so it is found
through the distribution's file list and never copied.
"""
from __future__ import annotations

import functools
import importlib.metadata

import numpy as np
import pinocchio as pin

from ..errors import HRCError

URDF_SUFFIX = "g1_description/urdf/g1_29dof_rev_1_0.urdf"

#: Frame names used by the controller (Pinocchio and PyBullet link names agree).
PELVIS = "pelvis"
TORSO = "torso_link"
FEET = ("left_ankle_roll_link", "right_ankle_roll_link")
#: Wrist task points: the fixed ``*_rubber_hand`` frames (the palm plate, 4.15 cm past the wrist yaw axis).
HANDS = ("left_rubber_hand", "right_rubber_hand")
#: Sole of each foot in its ankle_roll_link frame: the four contact spheres of the URDF (radius 5 mm)
#: give the rectangle x ∈ [-0.05, 0.12], y ∈ [-0.025, 0.025] (±0.03 at the toe), bottom at z = -0.035.
SOLE_CORNERS = np.array([[-0.05, -0.025], [0.12, -0.03], [0.12, 0.03], [-0.05, 0.025]])
SOLE_HEIGHT = 0.035
#: Links without <inertial>; PyBullet would give each 1 kg.
MASSLESS_LINKS = ("imu_in_torso", "imu_in_pelvis", "d435_link", "mid360_link")


class ModelNotFound(HRCError, FileNotFoundError):
    """example-robot-data is not installed or lacks the G1 URDF."""


@functools.lru_cache(maxsize=1)
def urdf_path() -> str:
    """Absolute path of ``g1_29dof_rev_1_0.urdf`` inside the installed example-robot-data."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise ModelNotFound("example-robot-data is not installed; `pip install example-robot-data`") from exc
    for f in dist.files or ():
        if str(f).replace("\\", "/").endswith(URDF_SUFFIX):
            return str(dist.locate_file(f))
    raise ModelNotFound(f"example-robot-data has no file ending in {URDF_SUFFIX}")


@functools.lru_cache(maxsize=1)
def _model() -> pin.Model:
    return pin.buildModelFromUrdf(urdf_path(), pin.JointModelFreeFlyer())


def build_model() -> tuple[pin.Model, pin.Data]:
    """A fresh (model, data) pair; the model is built once per process and copied."""
    model = pin.Model(_model())
    return model, model.createData()


def joint_names(model: pin.Model) -> list[str]:
    """The 29 actuated joint names in Pinocchio's q order (q[7:], v[6:])."""
    return [model.names[i] for i in range(2, model.njoints)]


def nominal_joints(model: pin.Model) -> np.ndarray:
    """(29,) a relaxed standing posture with the knees bent (hip pitch -0.25, knee 0.55, ankle pitch -0.3:
    deeper than unitree_rl_gym's G1 default -0.1/0.3/-0.2 so that lifting a foot stays far from the
    straight-knee singularity), arms hanging forward with elbows bent, feet flat."""
    q = np.zeros(model.nq - 7)
    names = joint_names(model)
    vals = {
        "hip_pitch_joint": -0.25, "knee_joint": 0.55, "ankle_pitch_joint": -0.3,
        "shoulder_pitch_joint": 0.2, "elbow_joint": 0.9,
    }
    for i, n in enumerate(names):
        for k, v in vals.items():
            if n.endswith(k):
                q[i] = v
        if n == "left_shoulder_roll_joint":
            q[i] = 0.2
        if n == "right_shoulder_roll_joint":
            q[i] = -0.2
    return q
