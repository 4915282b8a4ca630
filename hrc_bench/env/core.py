"""The episode driver shared by both APIs: one scenario, both agents, one policy step at a time.

One step, as data (ARCHITECTURE.md): the actions (already read by the action rule) → u = u_base + M·a
(env/inputs.py over task/nominal.py and task/action.py; the partner model acts for a human left to it) → ``world`` ticks the
physics (world/world.py) → ``sensing`` reads both agents (env/sensing.py) → ``task`` judges reward, success
and failure once (task/transport.py) → ``cognition`` updates the anchors → observations and ``info``, built
in one place (``TransportTask.info``) with the same keys on every step. The driver holds no physics,
sensing or judging of its own: it composes those pieces and runs the loop.
"""
from __future__ import annotations

import numpy as np

from hrc_bench.cognition.replan import CognitionLayer
from hrc_bench.control import command as C
from hrc_bench.env.config import EnvConfig
from hrc_bench.env import inputs
from hrc_bench.env.lifecycle import Lifecycle
from hrc_bench.env.sensing import Sensing
from hrc_bench.env.timing import timed
from hrc_bench.humans.base import make_partner
from hrc_bench.humans.side import HumanSide
from hrc_bench.scenario import load_scenario
from hrc_bench.task import observation as O
from hrc_bench.task.team import grasp_axis
from hrc_bench.task.transport import TransportTask
from hrc_bench.world.world import AGENTS, StepReadings, World


class HRCCore:
    """One scenario's episodes. ``step`` takes actions for both agents (a ∈ [-1, 1]^11 each).

    Pieces (public, each documented in its module): ``world``, ``sensing``, ``task`` (which also keeps the
    episode's ``t`` [s] and ``steps``), ``cognition``, ``partner`` (the partner model) and ``human``
    (humans/side.py: the partner model or a learner acting through the human body), ``life`` (env/lifecycle.py: ``reset()``
    starts an episode; ``step()`` before it raises ``ResetNeededError``, after it ended ``EpisodeOverError``;
    after ``close()`` every call but ``close()`` raises ``EnvClosedError``); ``spec`` (the ScenarioSpec; a
    replacement takes effect at the next ``reset()``), ``cfg`` (EnvConfig) and ``timers`` (None, or a
    ``Timers`` that ``step()`` reports its sections' wall time to, env/timing.py). What the last reset/step
    left, for env/inputs.py and env/readout.py (the privileged state, applied actions, poses, global state, frame, description):
    ``obs`` ({agent: (210,) float32}), ``snapshot`` (env/sensing.py), ``readings`` (world/world.py
    ``StepReadings``) and ``applied`` (the step's actions, inputs.keep; None after a reset).
    """

    def __init__(self, scenario_id: str, human: str = "follower", human_params: dict | None = None,
                 anchors: str = "oracle", config=None, gui: bool = False, partner_id: str | None = None,
                 timers=None):
        self.cfg, self.anchor_provider = EnvConfig.from_any(config), anchors
        self.task, self.timers, self.applied = TransportTask(self.cfg), timers, None
        self.life = Lifecycle(scenario_id, self.task)
        self.set_task(scenario_id, human, human_params, partner_id)
        self.cognition = CognitionLayer.make(anchors, self.cfg.replan)
        self.world = World(self.spec, self.cfg, gui=gui)
        self.sensing, self._fresh = Sensing(self.world), True   # the first reset plays the world just built
        self.obs = self.snapshot = self.readings = None

    def reset(self, seed: int | None = None, options: dict | None = None) -> tuple[dict[str, np.ndarray], dict]:
        """Start an episode; returns ``({agent: (210,) float32}, info)``. options: ``start_perturbation``
        (dx [m], dy [m], dyaw [rad]) replaces the seeded start jitter; other keys are ignored."""
        self.life.require_open("reset()")
        self.rng, spec = np.random.default_rng(seed), self.spec
        start = spec.start_pose(self.rng, dict(options or {}).get("start_perturbation"))
        with timed(self.timers, "reset_build"):
            if not self._fresh:
                self.world.build(spec)
        self._fresh = False
        with timed(self.timers, "reset_place"):
            self.world.place(spec, start)
        with timed(self.timers, "reset_settle"):
            self.world.settle(self.cfg.settle_s)  # the nominal posture at zero velocity, so contacts settle
        self.readings, self.applied = StepReadings.none(), None
        self.sensing.reset()
        self.partner.reset(spec, np.random.default_rng(self.rng.integers(2 ** 63)))
        obj = self.world.obj.state()
        snap = self.snapshot = self.sensing.read(spec, obj)
        self.cognition.reset(spec, np.random.default_rng(self.rng.integers(2 ** 63)), snap.views)
        self.task.reset(spec, self.cognition.path, obj)
        self.task.follow_anchors(self.cognition)
        self.obs = self._observe(snap)
        self.life.start()
        return self.obs, self.task.info(self.cognition, obj, snap.states["g1"])

    def step(self, actions: dict[str, np.ndarray], human_yield: float | None = None,
             human_grip: bool | None = None):
        """Advance one policy period. ``actions`` maps agent → a (11,) float64 already read by the action rule
        (``task.action.validate_actions``, which the APIs apply; the core does not validate again); a missing
        agent uses its scripted model (the human: the partner model; the G1: a = 0). ``human_yield``: with a
        human action given here, how much the human's body yields to its hand forces this step (in [0, 1],
        what a partner model's ``yield_gain`` sets, humans/base.py; a replay feeds it back); None leaves the
        body's value (1 after reset). ``human_grip``: likewise, the human lets go (False) or grips again
        (True) before this step, what a partner model's ``grip`` asks; None: as is. Returns obs, reward,
        terminated, truncated, info."""
        self.life.require_running("step()")
        assert all(a in AGENTS and v.shape == (C.DIM,) for a, v in actions.items()), \
            "HRCCore.step takes actions validated by hrc_bench.task.action.validate_actions"
        world, task, acts = self.world, self.task, dict(actions)
        self.human.override(acts, world.body("human"), human_yield, human_grip)
        obj = world.obj.state()
        if not world.finite(obj):
            inputs.keep(self, acts)
            return self._physics_failure()
        world.command(inputs.commands(self, acts, obj))
        r = self.readings = world.advance(self.timers)
        task.record(r, world.dt_policy)
        obj = world.obj.state()
        if r.blew_up or not world.finite(obj):
            return self._physics_failure()
        with timed(self.timers, "sensing"):
            snap = self.snapshot = self.sensing.read(task.spec, obj)
        task.sample_team(snap.states["g1"], snap.states["human"], obj, r.hand_force["human"])
        rew, terms, terminated, truncated = task.judge(obj, snap.states["g1"], r.wall_force, self.cognition.path,
                                                        world.body("human").holds,
                                                        inputs.squeeze(self, grasp_axis(task.spec, obj.yaw)))
        with timed(self.timers, "cognition"):
            replanned = self.cognition.update(task.t, snap.views, obj.pose2d)
        if replanned:
            task.replanned(self.cognition.path, obj.pos[:2])
        task.follow_anchors(self.cognition)
        with timed(self.timers, "sensing"):
            self.obs = self._observe(snap)
        return self.obs, rew, terminated, truncated, task.info(self.cognition, obj, snap.states["g1"],
                                                                r.hand_force["human"], terms, replanned)

    def set_task(self, scenario_id: str, human: str, human_params: dict | None = None,
                 partner_id: str | None = None) -> None:
        """Play scenario ``scenario_id`` with partner model ``human`` from the next ``reset()`` on, in this env's
        physics client and controller: that reset rebuilds the world for the new scenario, so its episodes are
        bit for bit those of a new env made with these arguments (tested), at no cost of a new client,
        controller or env (~0.35–0.9 s). Config, anchors and agents stay. Until that reset no episode runs:
        ``step()`` raises ``ResetNeededError``."""
        self.life.require_open("set_task()")
        spec, partner = load_scenario(scenario_id), make_partner(human, human_params)   # both may raise: before any change
        self.spec, self.scenario_id, self.partner, self.human = spec, scenario_id, partner, HumanSide(partner)
        self.partner_name, self.partner_id = human, partner_id or f"{human}-default"
        self.life.name, self.life.started = scenario_id, False
        self._fresh = False   # the next reset rebuilds the world, now of the new scenario

    def _observe(self, snap) -> dict[str, np.ndarray]:
        anchors = self.cognition.next_anchors(snap.obj.pose2d, O.N_ANCHORS)[:, :2]
        return self.sensing.observe(self.task.spec, snap, anchors, self.readings.wall_force["object"])

    def _physics_failure(self):
        self.task.fail_physics()
        self.obs = {a: np.zeros(O.DIM, np.float32) for a in AGENTS}
        return self.obs, 0.0, True, False, self.task.info(self.cognition, None, None)

    def close(self) -> None:
        if self.life.close():
            self.world.close()
