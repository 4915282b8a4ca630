"""The G1 controller's QP tasks: each a generic objective (control/tasks.py) bound to the part of one tick's
reference it follows.

Every WBC tick the controller builds one :class:`TickReference` (the shaped command, the locomotion reference,
the wrist targets) and calls ``follow(ref)`` on each of its tasks, which sets its own target and feed-forward.
``WBCConfig.tasks`` lists the tasks by name, in the QP's row order; :data:`WBC_TASKS` maps each name to a
factory ``(model, cfg) -> task``. A new task is one class here, registered with :func:`wbc_task`, and its name
in ``WBCConfig.tasks``: nothing in wbc.py changes.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import UnknownNameError
from . import command as C
from .g1_model import FEET, HANDS, PELVIS, TORSO, nominal_joints
from .locomotion import LocomotionRef, rot2
from .tasks import ComHeightTask, ComPlanarTask, FrameTask, PitchTask, PlanarBaseTask, PositionTask, PostureTask


@dataclass
class TickReference:
    """What the tasks follow in one WBC tick (world frame unless said otherwise)."""

    u: np.ndarray               #: (11,) shaped command, physical units (control/command.py)
    du: np.ndarray              #: (11,) its rate [unit/s]
    loco: LocomotionRef         #: base and feet references of the locomotion model
    balance_offset: np.ndarray  #: (2,) pelvis x-y offset of the balance regulation [m]
    wrist_targets: np.ndarray   #: (2, 3) left/right hand targets [m]
    wrist_ff: np.ndarray        #: (2, 3) their feed-forward velocities [m/s]

    @classmethod
    def build(cls, u: np.ndarray, du: np.ndarray, loco: LocomotionRef, wrist_base: np.ndarray,
              balance_offset: np.ndarray) -> "TickReference":
        """The reference of command u (11,) with rate du (11,): the hands at ``wrist_base`` (2, 3) [m, heading
        frame] + Δp, carried with the reference base (its velocity and turn rate as feed-forward)."""
        Rb = rot2(loco.base[2])
        local = wrist_base + u[5:11].reshape(2, 3)
        targets = local.copy()
        r = local[:, :2] @ Rb.T  # hand relative to the base, world axes
        targets[:, :2] = loco.base[:2] + r
        # d/dt of base + R(yaw) local: base velocity + ω × r + R(yaw) d(local)/dt
        dloc = du[5:11].reshape(2, 3)
        ff = dloc.copy()
        ff[:, :2] = loco.base_vel[:2] + loco.base_vel[2] * r[:, ::-1] * (-1.0, 1.0) + dloc[:, :2] @ Rb.T
        return cls(u, du, loco, balance_offset, targets, ff)


#: task name → factory (model, WBCConfig) -> task with ``follow(TickReference)``
WBC_TASKS: dict[str, Callable] = {}


def wbc_task(name: str):
    """Register a task factory under ``name`` (a class taking (model, cfg), or any such callable)."""
    def register(factory):
        WBC_TASKS[name] = factory
        return factory
    return register


def make_tasks(names, model, cfg) -> list:
    """The tasks ``names`` (WBCConfig.tasks) in that order; ``UnknownNameError`` names the registered ones."""
    for n in names:
        if n not in WBC_TASKS:
            raise UnknownNameError("WBC task", n, WBC_TASKS)
    return [WBC_TASKS[n](model, cfg) for n in names]


class Foot(FrameTask):
    """A foot's 6-D pose on the locomotion reference (stance: held; swing: the step's arc); side 0 left, 1 right."""

    def __init__(self, model, cfg, side: int):
        super().__init__(model, FEET[side], cfg.w_foot, cfg.gain)
        self.side = side

    def follow(self, r: TickReference) -> None:
        f = r.loco.feet[self.side]
        cy, sy = math.cos(f.yaw), math.sin(f.yaw)
        self.set_target(np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]]), f.pos)
        self.feedforward[:3] = f.vel


@wbc_task("pelvis")
class Pelvis(PlanarBaseTask):
    """Pelvis x, y, yaw on the locomotion base, shifted by the balance offset, with the two level rows."""

    def __init__(self, model, cfg):
        super().__init__(model, PELVIS, (*cfg.w_base, cfg.w_upright, cfg.w_upright), cfg.gain, level=True)

    def follow(self, r: TickReference) -> None:
        self.target[:] = r.loco.base
        self.target[:2] += r.balance_offset
        self.feedforward[:3] = r.loco.base_vel


@wbc_task("torso")
class Torso(PitchTask):
    """Torso pitch on the command's pitch channel, its roll kept level."""

    def __init__(self, model, cfg):
        super().__init__(model, TORSO, (cfg.w_pitch, cfg.w_torso_roll), cfg.gain, roll=True)

    def follow(self, r: TickReference) -> None:
        self.target = r.u[C.PITCH]
        self.feedforward[0] = r.du[C.PITCH]


@wbc_task("com_height")
class ComHeight(ComHeightTask):
    """CoM height on the command's H_com channel."""

    def __init__(self, model, cfg):
        super().__init__(cfg.w_com, cfg.gain)

    def follow(self, r: TickReference) -> None:
        self.target = r.u[C.HCOM]
        self.feedforward[0] = r.du[C.HCOM]


@wbc_task("com_xy")
class ComXY(ComPlanarTask):
    """CoM ground projection, weighted only while the locomotion model gives one (level 2)."""

    def __init__(self, model, cfg):
        super().__init__(0.0, cfg.gain)
        self.w_on = cfg.w_com_xy

    def follow(self, r: TickReference) -> None:
        if r.loco.com_xy is not None:
            self.target[:] = r.loco.com_xy
            self.weight[:] = self.w_on
        else:
            self.weight[:] = 0.0


class Wrist(PositionTask):
    """A hand's position on the reference's wrist target; side 0 left, 1 right."""

    def __init__(self, model, cfg, side: int):
        super().__init__(model, HANDS[side], cfg.w_wrist, cfg.gain)
        self.side = side

    def follow(self, r: TickReference) -> None:
        self.target[:] = r.wrist_targets[self.side]
        self.feedforward[:] = r.wrist_ff[self.side]


@wbc_task("posture")
class Posture(PostureTask):
    """Joint posture regularisation toward the nominal joints (a fixed target)."""

    def __init__(self, model, cfg):
        super().__init__(model, cfg.w_posture, cfg.gain_posture)
        self.target[:] = nominal_joints(model)

    def follow(self, r: TickReference) -> None:
        pass


for _side, _name in enumerate(("left", "right")):   # one task per side, registered as foot_left, wrist_right, …
    wbc_task(f"foot_{_name}")(functools.partial(Foot, side=_side))
    wbc_task(f"wrist_{_name}")(functools.partial(Wrist, side=_side))
