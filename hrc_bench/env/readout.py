"""What an env reports beside its observations and ``info``: the ParallelEnv's methods of the same names.

Each function reads the episode driver's public pieces (env/core.py ``HRCCore``: ``world``, ``task``,
``cognition``, ``partner``, ``human``, ``snapshot``, ``readings``, ``obs``, ``applied``) and changes
nothing; each raises the life cycle's typed errors (env/lifecycle.py) when called with no episode reset or
after ``close()``.
"""
from __future__ import annotations

import numpy as np

from hrc_bench.env import inputs
from hrc_bench.geometry import path_left, path_offset
from hrc_bench.task import observation as O
from hrc_bench.task.team import grasp_axis
from hrc_bench.world.camera import third_person


def privileged_state(core) -> dict | None:
    """What a reference row may read before its next action and no contestant gets (never part of an
    observation), or None after a physics failure.

    ``t`` [s]; ``g1_nominal`` (11,): the G1's u_base the next step applies (physical units,
    control/command.py); ``partner_intent``: the partner model's ``intent(t)`` (humans/base.py; it drives
    the human unless a learner does) or None; ``path_error`` (2,) [m]: from the object's CoM to its closest
    point on the anchor path, and ``path_tangent`` (2,): the path's unit direction there, both in the G1's
    heading frame (x along its heading, y to its left); ``object_kind``: the scenario object's kind
    ("cart" is pushed on its wheels, the others are carried); ``internal_force`` [N]: how hard the two
    pushed (> 0) or pulled (< 0) against each other through the object over the last policy period
    (task/team.py ``internal_force``, what a partner's ``tolerance_n`` is judged on; 0 after reset) and
    ``grasp_axis`` (2,): the unit line from the G1's grasp to the human's it lies along, G1 heading frame;
    ``path_left_m``: the anchor path's length from the object's closest point on it to its end [m], and
    ``time_left_s``: the scenario's time limit minus ``t`` [s]; ``partner_velocity_ahead`` (2,) [m/s]:
    the planar velocity the partner model's next act adds to its plan's (humans/base.py
    ``velocity_ahead``: a noisy partner's noise), in the G1's heading frame, or None."""
    core.life.require_reset("privileged_state()")
    obj = core.world.obj.state()
    if not core.world.finite(obj):
        return None
    intent, t, states = getattr(core.partner, "intent", None), core.task.t, core.snapshot.states
    error, tangent = path_offset(core.cognition.path, obj.pos[:2])
    R = O.heading_rotation(states["g1"].yaw)
    axis = grasp_axis(core.task.spec, obj.yaw)
    ahead = getattr(core.partner, "velocity_ahead", None)
    ahead = ahead() if ahead else None
    if ahead is not None:      # the partner's heading frame → world → the G1's heading frame
        ahead = R @ O.heading_rotation(states["human"].yaw).T @ np.asarray(ahead, float)[:2]
    return {"t": t, "g1_nominal": inputs.nominal(core, "g1", obj), "partner_intent": intent(t) if intent else None,
            "path_error": R @ error, "path_tangent": R @ tangent, "object_kind": core.task.spec.object.kind,
            "internal_force": inputs.squeeze(core, axis), "grasp_axis": R @ axis,
            "path_left_m": path_left(core.cognition.path, obj.pos[:2]),
            "time_left_s": core.spec.time_limit - t, "partner_velocity_ahead": ahead}


def applied_actions(core) -> dict | None:
    """What the last step applied: ``{"g1": (11,), "human": (11,)}`` float64 actions (the partner model's
    output for a human left to it, a = 0 for a G1 left to the nominal controller), ``"human_yield"`` (the
    human body's yield gain that step) and ``"human_grip"`` (None, or the let-go / grip asked that step);
    fed back through ``step(actions, human_yield, human_grip)``, they play the step again (a replay,
    evaluation/replay.py). None before the first step of an episode."""
    core.life.require_reset("applied_actions()")
    if core.applied is None:
        return None
    return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in core.applied.items()}


def poses(core) -> dict[str, tuple[float, ...]]:
    """Base poses now: ``{"object" | "g1" | "human": (x, y, z [m], qx, qy, qz, qw)}``, world frame, PyBullet's
    floats unrounded (a replay compares them bit for bit)."""
    core.life.require_reset("poses()")
    return core.world.poses()


def state(core) -> np.ndarray:
    """Global state (420,) float32 for centralised critics: the G1's then the human's last observation."""
    core.life.require_reset("state()")
    return np.concatenate([core.obs["g1"], core.obs["human"]])


def render_rgb(core) -> np.ndarray:
    """(H, W, 3) uint8 third-person frame (world/camera.py), ``cfg.render_size``."""
    core.life.require_open("render()")
    return third_person(core.world, core.cfg.render_size)


def describe(core) -> dict:
    """What this env is: scenario, partner, anchor provider, resolved config, package versions."""
    from hrc_bench.versions import ENV_DISTRIBUTIONS, installed
    core.life.require_open("describe()")
    return {"scenario_id": core.scenario_id, "scenario": core.spec.to_dict(),
            "partner": {"id": core.partner_id, "model": core.partner_name, "version": core.partner.id,
                        "params": core.partner.params},
            "anchors": core.anchor_provider, "config": core.cfg.to_dict(),
            "versions": installed(ENV_DISTRIBUTIONS)}
