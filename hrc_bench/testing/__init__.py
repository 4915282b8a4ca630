"""Public conformance checks: run them on your own scenario, partner or agent plugins.

    from hrc_bench.testing import check_scenario
    check_scenario("MYPKG-S01-v0")          # raises AssertionError-free ConformanceError on failure

Also available as pytest fixtures through the ``pytest11`` plugin (``hrc_check_scenario``).
"""
from __future__ import annotations

import math

import numpy as np
import pybullet as p

from hrc_bench.errors import HRCError
from hrc_bench.evaluation.check_agent import check_agent  # noqa: F401  (same check as `hrc-bench check-agent`)


class ConformanceError(HRCError):
    """A plugin failed a conformance check; the message says which and why."""


def start_contacts(core) -> list[str]:
    """Names of bodies (object, g1, human) touching or penetrating a wall right after reset.
    core: an env's ``HRCCore`` (``env.unwrapped.core`` / ``penv.core``)."""
    world = core.world
    c = world.client
    bad = []
    for name, body in world.bodies().items():
        for w in world.scene.walls:
            if p.getClosestPoints(body, w, 0.0, physicsClientId=c):
                bad.append(name)
                break
    return bad


def goal_clear(core, margin: float = 0.0) -> bool:
    """True when the object placed at the goal pose is inside the arena and clear of every wall."""
    spec = core.spec
    g = spec.goal
    x0, x1, y0, y1 = spec.arena
    if not (x0 <= g.x <= x1 and y0 <= g.y <= y1):
        return False
    world = core.world
    c, obj = world.client, world.bodies()["object"]
    pos, orn = p.getBasePositionAndOrientation(obj, physicsClientId=c)
    p.resetBasePositionAndOrientation(obj, [g.x, g.y, spec.object.carry_height],
                                      p.getQuaternionFromEuler([0, 0, g.yaw]), physicsClientId=c)
    clear = not any(p.getClosestPoints(obj, w, margin, physicsClientId=c) for w in world.scene.walls)
    p.resetBasePositionAndOrientation(obj, pos, orn, physicsClientId=c)
    return clear


def check_scenario(scenario_id: str, steps: int = 3, seed: int = 0) -> dict:
    """Run the conformance checks on a registered scenario; returns a report, raises ConformanceError.

    Checks: the spec loads and validates; gymnasium's ``check_env`` passes; the start is collision-free;
    the goal pose is inside the arena and collision-free; a few steps of a = 0 give finite observations of
    shape (210,) and a finite reward; PettingZoo's ``parallel_api_test`` passes.
    """
    import gymnasium
    from gymnasium.utils.env_checker import check_env
    from pettingzoo.test import parallel_api_test

    import hrc_bench
    report = {"scenario": scenario_id}
    env = gymnasium.make(scenario_id)
    try:
        check_env(env.unwrapped, skip_render_check=True)
        core = env.unwrapped.core
        env.reset(seed=seed)
        bad = start_contacts(core)
        if bad:
            raise ConformanceError(f"{scenario_id}: at the start {', '.join(bad)} touch a wall")
        if not goal_clear(core):
            raise ConformanceError(f"{scenario_id}: the goal pose is outside the arena or inside a wall")
        for _ in range(steps):
            obs, rew, term, trunc, info = env.step(np.zeros(11, np.float32))
            if obs.shape != (210,) or not np.all(np.isfinite(obs)) or not math.isfinite(rew):
                raise ConformanceError(f"{scenario_id}: non-finite or mis-shaped output after a step")
            if term or trunc:
                break
        report["gym"] = "ok"
    finally:
        env.close()
    penv = hrc_bench.parallel_env(scenario_id)
    try:
        parallel_api_test(penv, num_cycles=3)
        report["pettingzoo"] = "ok"
    finally:
        penv.close()
    return report


__all__ = ["ConformanceError", "check_agent", "check_scenario", "goal_clear", "start_contacts"]
