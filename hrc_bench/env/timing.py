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

import numpy as np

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


class HostProbe:
    """A fixed physics workload, timed on demand: how fast this host steps PyBullet at the moment.

    A private DIRECT client holds a ground plane and ``boxes`` unit-mass 0.2 m cubes stacked in two layers,
    never put to sleep; :meth:`measure` restores that scene to the state saved after it settled, steps it
    ``steps`` times and returns the median step [µs]. The workload is the same at every call, so a change from
    one call to the next is the host's (its clock, whatever else runs on its cores), not the work's: a training
    run logs it once per iteration between update and collection, while its workers are idle
    (``perf/host_probe_us``, beside ``perf/collect_s``), so that rates measured hours apart can be compared.
    It draws no random numbers and touches no other client. ~40 ms a call here (200 steps of ~200 µs, idle host).
    """

    def __init__(self, boxes: int = 16, steps: int = 200):
        import pybullet as p

        if boxes < 1 or steps < 1:
            raise ValueError(f"HostProbe needs boxes >= 1 and steps >= 1, got boxes={boxes}, steps={steps}")
        self._p, self.steps = p, int(steps)
        self._client = p.connect(p.DIRECT)
        c = self._client
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        p.createMultiBody(0.0, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c), physicsClientId=c)
        cube = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.1, 0.1, 0.1], physicsClientId=c)
        per_layer = (boxes + 1) // 2
        side = int(np.ceil(np.sqrt(per_layer)))
        for i in range(boxes):
            layer, k = divmod(i, per_layer)
            body = p.createMultiBody(1.0, cube, basePosition=[0.25 * (k % side), 0.25 * (k // side),
                                                              0.1 + 0.2 * layer], physicsClientId=c)
            p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_DISABLE_SLEEPING, physicsClientId=c)
        for _ in range(240):                           # settle once; every measurement starts from here
            p.stepSimulation(physicsClientId=c)
        self._state = p.saveState(physicsClientId=c)

    def measure(self) -> float:
        """Median wall time [µs] of one ``stepSimulation`` of the fixed scene over ``steps`` steps."""
        if self._client is None:
            raise RuntimeError("HostProbe.measure() after close()")
        p, c = self._p, self._client
        p.restoreState(stateId=self._state, physicsClientId=c)
        times = np.empty(self.steps)
        for i in range(self.steps):
            t0 = clock()
            p.stepSimulation(physicsClientId=c)
            times[i] = clock() - t0
        return float(np.median(times)) * 1e6

    def state(self) -> np.ndarray:
        """Positions [m] of the boxes, (boxes, 3), world frame: what the last measurement left."""
        if self._client is None:
            raise RuntimeError("HostProbe.state() after close()")
        p, c = self._p, self._client
        return np.array([p.getBasePositionAndOrientation(b, physicsClientId=c)[0]
                         for b in range(1, p.getNumBodies(physicsClientId=c))])

    def close(self) -> None:
        """Disconnect the private client; idempotent."""
        if self._client is not None:
            self._p.disconnect(physicsClientId=self._client)
            self._client = None
