"""``info`` is built in one place (``TransportTask.info``) and has the same keys on every step: the reset, a
running step, the terminal step and a physics-failure step (at the start of a step, or in its ticks)."""
import dataclasses
import itertools

import numpy as np
import pybullet as p

import hrc_bench
from hrc_bench.task.transport import INFO_KEYS

A0 = {"g1": np.zeros(11, np.float32)}


def _env(time_limit=None):
    env = hrc_bench.parallel_env("HRC-S11-v0", anchors="straight", learners=("g1",))
    if time_limit is not None:  # a replaced spec takes effect at the next reset
        env.core.spec = dataclasses.replace(env.core.spec, time_limit=time_limit)
    return env


def test_reset_running_and_terminal_steps_have_the_same_keys():
    env = _env(time_limit=1.0)  # two policy steps at 2 Hz: the second ends the episode (timeout)
    try:
        _, infos = env.reset(seed=0)
        reset = infos["g1"]
        _, _, term, trunc, infos = env.step(A0)
        running = infos["g1"]
        assert not (term["g1"] or trunc["g1"])
        _, _, term, trunc, infos = env.step(A0)
        terminal = infos["g1"]
        assert trunc["g1"] and terminal["failure"] == "timeout"
    finally:
        env.close()
    for info in (reset, running, terminal):
        assert tuple(info) == INFO_KEYS
    assert reset["t"] == 0.0 and reset["episode"] is None and reset["replanned"] is False
    assert reset["hand_force"] == [[0.0] * 3] * 2 and set(reset["reward_terms"]) == set(running["reward_terms"])
    assert all(v == 0.0 for v in reset["reward_terms"].values())
    assert running["episode"] is None and terminal["episode"]["steps"] == 2
    assert isinstance(running["tilt_deg"], float) and isinstance(terminal["balance_margin"], float)


def test_physics_failure_steps_have_the_same_keys():
    env = _env()
    try:
        env.reset(seed=0)
        core = env.core
        # a blow-up seen at the start of a step
        p.resetBaseVelocity(core.world.bodies()["object"], [np.nan, 0, 0], [0, 0, 0],
                            physicsClientId=core.world.client)
        _, rew, term, _, infos = env.step(A0)
        at_start = infos["g1"]
        # a blow-up seen inside the step's ticks: the world reports a non-finite state at the first sample
        env.reset(seed=0)
        answers = itertools.chain([True], itertools.repeat(False))
        core.world.finite = lambda obj: next(answers)
        _, rew2, term2, _, infos = env.step(A0)
        in_ticks = infos["g1"]
    finally:
        env.close()
    for info, r, t in ((at_start, rew, term), (in_ticks, rew2, term2)):
        assert tuple(info) == INFO_KEYS
        assert t["g1"] and r["g1"] == 0.0 and info["failure"] == "physics" and info["success"] is False
        assert info["tilt_deg"] is None and info["balance_margin"] is None
        assert all(v == 0.0 for v in info["reward_terms"].values())
        assert info["episode"]["failure"] == "physics"
    assert at_start["episode"]["steps"] == 0 and in_ticks["episode"]["steps"] == 1
