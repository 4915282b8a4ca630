"""Timing hooks: where the engine's policy step spends its wall time (``hrc-bench bench``, your profiling).

An :class:`~hrc_bench.env.core.HRCCore` given ``timers`` (any object with ``add(section, seconds)``, the
:class:`Timers` protocol; :class:`StepTimers` is a ready one) reports the wall time [s] of each section of a
``step()`` as it runs it (``time.perf_counter``):

| section    | what                                                                                    | calls per step |
|------------|-----------------------------------------------------------------------------------------|----------------|
| physics    | PyBullet's ``stepSimulation``                                                           | n_sub (120)    |
| controller | a G1 whole-body-controller tick (``G1Robot.pre_step`` calls that ran the WBC: measure, balance, admittance, QP, joint targets) | n_sub · wbc_rate / physics_hz (60) |
| partner    | the human side: the human body's ``pre_step`` every tick, and the partner model's decision when it drives the human | n_sub (+ 1) |
| sensing    | both agents' states, rays and views, and the observations                               | 2              |
| cognition  | the cognition layer's update (advancing along the anchors, replanning when its rule says) | 1            |

The rest of a step (grasp forces, the task's judging, Python glue) is not timed. ``reset()`` reports three
sections of its own (``RESET_SECTIONS``), once per reset: ``reset_build`` (the world rebuilt, world/world.py
``build``; ~0 for the first reset of a new env, which built it in its constructor), ``reset_place`` (object and
agents placed, the G1's inverse kinematics to its stance, the grasps made) and ``reset_settle`` (the settle's
physics ticks with both controllers running); the rest of a reset (partner, sensing, cognition, task) is not
timed.
With ``timers=None`` (the default) the engine reads the clock a few times per tick and reports nothing.
"""
from __future__ import annotations

import time
from contextlib import contextmanager
from typing import Protocol

SECTIONS = ("physics", "controller", "partner", "sensing", "cognition")
RESET_SECTIONS = ("reset_build", "reset_place", "reset_settle")
clock = time.perf_counter


class Timers(Protocol):
    """What the engine calls: ``add(section, seconds)`` after each timed section (``SECTIONS``)."""

    def add(self, section: str, seconds: float) -> None:
        ...


class StepTimers:
    """Total seconds and calls per section since the last :meth:`take`; ``keep``: sections whose every
    duration [s] is also kept, in ``durations[section]`` (not cleared by ``take``)."""

    def __init__(self, keep=()):
        self.seconds = dict.fromkeys(SECTIONS, 0.0)
        self.calls = dict.fromkeys(SECTIONS, 0)
        self.durations: dict[str, list[float]] = {s: [] for s in keep}

    def add(self, section: str, seconds: float) -> None:
        self.seconds[section] = self.seconds.get(section, 0.0) + seconds
        self.calls[section] = self.calls.get(section, 0) + 1
        if section in self.durations:
            self.durations[section].append(seconds)

    def take(self) -> tuple[dict[str, float], dict[str, int]]:
        """(seconds, calls) per section since the last call; both start again from zero."""
        out = dict(self.seconds), dict(self.calls)
        self.seconds, self.calls = dict.fromkeys(self.seconds, 0.0), dict.fromkeys(self.calls, 0)
        return out


@contextmanager
def timed(timers: Timers | None, section: str):
    """``with timed(timers, "sensing"): ...`` reports the block's wall time to ``timers`` (if not None)."""
    if timers is None:
        yield
        return
    t0 = clock()
    try:
        yield
    finally:
        timers.add(section, clock() - t0)
