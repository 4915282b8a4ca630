"""The step's inputs: what each agent's command is made of before the world gets it (ARCHITECTURE.md).

u = u_base + M·a per agent (task/action.py ``to_command``), where u_base (11,) is the nominal controller at
the current state (task/nominal.py) and a ∈ [-1, 1]^11 the agent's action: the policy's, the partner
model's for a human left to it (humans/side.py, given a :class:`~hrc_bench.humans.base.PartnerContext`), or
a = 0 for a G1 left to the nominal controller. Each function reads the episode driver's public pieces
(env/core.py ``HRCCore``: ``world``, ``task``, ``cognition``, ``human``, ``snapshot``, ``readings``,
``obs``, ``cfg``, ``timers``); :func:`commands` also asks the partner model for its action and leaves what
was applied in ``core.applied`` (read back by env/readout.py ``applied_actions``).

"""
from __future__ import annotations

import numpy as np

from hrc_bench.control import command as C
from hrc_bench.env.timing import timed
from hrc_bench.humans.base import PartnerContext
from hrc_bench.task import action as A
from hrc_bench.task.nominal import nominal_command
from hrc_bench.task.team import grasp_axis, internal_force
from hrc_bench.world.world import AGENTS


def nominal(core, agent: str, obj=None) -> np.ndarray:
    """u_base (11,) of ``agent`` (physical units, control/command.py): the nominal controller at the object's
    state ``obj`` (default: now) and the agent's state of the last reset/step."""
    return nominal_command(core.snapshot.states[agent], obj or core.world.obj.state(),
                           getattr(core.task.spec, agent), core.world.body(agent).nominal_posture(),
                           core.cognition.path, core.cognition.path_yaw, core.cfg.nominal)


def squeeze(core, axis: np.ndarray) -> float:
    """The internal force [N] of the last policy period's hand forces along grasp ``axis`` (task/team.py)."""
    f = core.readings.hand_force
    return internal_force(f["g1"], f["human"], axis)


def partner_context(core, u_base: np.ndarray) -> PartnerContext:
    """What the partner model decides the human's next action from (humans/base.py): the time, the policy
    period, the human's u_base, the action scale, its hands' last forces, its heading and the squeeze."""
    snap = core.snapshot
    return PartnerContext(core.task.t, core.world.dt_policy, u_base, np.asarray(core.cfg.action.scale),
                          core.readings.hand_force["human"].copy(), snap.states["human"].yaw,
                          squeeze(core, grasp_axis(core.task.spec, snap.obj.yaw)))


def keep(core, acts: dict) -> None:
    """Leave the step's inputs in ``core.applied`` for ``readout.applied_actions`` (a missing action as
    zeros), with the human body's yield gain and the grip asked."""
    core.applied = {**{a: np.array(acts.get(a, np.zeros(C.DIM)), dtype=np.float64) for a in AGENTS},
                    "human_yield": float(core.world.body("human").yield_gain), "human_grip": core.human.grip}


def commands(core, acts: dict, obj) -> dict[str, np.ndarray]:
    """{agent: u (11,)} for the step at object state ``obj`` from ``acts`` (agent → a, already read by the
    action rule), filled in place: a missing human acts as its partner model says (timed as ``partner``),
    a missing G1 with a = 0. Keeps the inputs (:func:`keep`)."""
    u_base = {a: nominal(core, a, obj) for a in AGENTS}
    if "human" not in acts:
        with timed(core.timers, "partner"):
            acts["human"] = core.human.act(core.obs["human"], partner_context(core, u_base["human"]),
                                           core.world.body("human"))
    acts.setdefault("g1", np.zeros(C.DIM))
    keep(core, acts)
    return {a: A.to_command(u_base[a], acts[a], core.cfg.action) for a in AGENTS}
