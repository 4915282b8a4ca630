"""The physical world of one episode: the PyBullet client, the bodies, the grasps and the physics tick.

Everything lives in one PyBullet client, in the world frame (x, y on the floor, z up from it [m]):

| attribute | what                                                                   |
|-----------|------------------------------------------------------------------------|
| ``scene`` | floor and walls (:class:`~hrc_bench.world.scene.Scene`)                |
| ``obj``   | the transported object (:class:`~hrc_bench.world.objects.TransportObject`) |
| ``g1``    | the G1 and its whole-body controller (:class:`~hrc_bench.world.g1.G1Robot`) |
| ``human`` | the partner's body (:class:`~hrc_bench.world.human.HumanBody`), holding ``human.grasps`` |
| ``g1_grasps`` | the G1's left/right spring grasps (world/grasp.py); all four grasps share one read of the object per tick |

The world decides nothing: it places the bodies, ticks the physics and reports what happened
(:class:`StepReadings`: forces, wall contacts, a grasp that broke, a non-finite state); the task judges.
Rates: ``dt`` = 1 / physics_hz [s] per tick; one policy step is ``n_sub`` = physics_hz / policy_hz ticks
(``dt_policy`` [s]), the object and the wall contacts sampled every ``sample_every`` ticks (tilt_sample_hz).
Optional ``timers`` (env/timing.py) get the wall time of the physics, controller and partner sections.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pybullet as p

from hrc_bench.control import command as C
from hrc_bench.scenario import Pose2D, ScenarioSpec
from hrc_bench.world.grasp import ObjectKinematics, SpringGrasp
from hrc_bench.world.human import HumanBody
from hrc_bench.world.objects import TransportObject
from hrc_bench.world.scene import G1 as G1_GROUP, Scene, set_group

AGENTS = ("g1", "human")


@dataclass
class StepReadings:
    """What the physics of one policy step reported.

    hand_force: ``{agent: (2, 3)}`` force on the agent's left/right hand [N], world frame, summed over the
    ticks run and divided by the ticks planned (``n_sub``). wall_force: ``{"object" | "g1" | "human": [N]}``
    wall-contact normal force, summed over the sample ticks and divided by the samples planned.
    human_hand_force_n: one (2,) array per tick, the magnitudes of the human's hand forces [N].
    tilt: the object's tilt [rad] at each sample tick. broke: a grasp broke (the step stopped at that tick).
    blew_up: a sampled state was non-finite (the step stopped there).
    """

    hand_force: dict
    wall_force: dict
    human_hand_force_n: list
    tilt: list
    broke: bool = False
    blew_up: bool = False

    @classmethod
    def none(cls) -> "StepReadings":
        """The readings before any step: zero forces, no samples."""
        return cls({a: np.zeros((2, 3)) for a in AGENTS}, {"object": 0.0, "g1": 0.0, "human": 0.0}, [], [])


def _world_of(pose: Pose2D, local_xy) -> np.ndarray:
    """(2,) world point of ``local_xy`` (2,) given in the frame of ``pose``."""
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return np.array([pose.x + c * local_xy[0] - s * local_xy[1], pose.y + s * local_xy[0] + c * local_xy[1]])


def stance(start: Pose2D, placement, carry_height: float) -> tuple[tuple[float, float, float], np.ndarray]:
    """Where an agent stands for the object at ``start``: its base (x [m], y [m], yaw [rad]) and its hands
    (2, 3) in its heading frame (z above the floor [m]), from the scenario's ``placement`` (object frame)."""
    base = _world_of(start, placement.base)
    yaw = start.yaw + placement.yaw
    hands = []
    for gp in (placement.grasp_left, placement.grasp_right):
        d = _world_of(start, gp[:2]) - base
        c, s = math.cos(yaw), math.sin(yaw)
        hands.append([c * d[0] + s * d[1], -s * d[0] + c * d[1], carry_height + gp[2]])
    return (float(base[0]), float(base[1]), yaw), np.array(hands)


class World:
    """The bodies of one scenario and their physics. ``cfg``: the :class:`~hrc_bench.env.config.EnvConfig`
    (physics, WBC overrides, human body, grasp constants); gui: open PyBullet's GUI instead of DIRECT."""

    def __init__(self, spec: ScenarioSpec, cfg, gui: bool = False):
        from hrc_bench.control.wbc import WBCConfig
        self.cfg = cfg
        self._wbc_cfg = WBCConfig(**cfg.wbc) if cfg.wbc else None
        self._gui = gui
        #: callables run after every physics tick, in order (``hrc-bench play`` paces the GUI and reads the keyboard)
        self.tick_hooks: list = []
        self.scene, self.g1 = None, None
        self.build(spec)
        self.n_sub = int(round(cfg.physics.physics_hz / cfg.policy_hz))
        self.dt_policy = self.n_sub * self.dt
        self.sample_every = max(1, int(round(cfg.physics.physics_hz / cfg.tilt_sample_hz)))

    def build(self, spec: ScenarioSpec) -> None:
        """(Re)build the world of ``spec``, so that the next episode plays exactly as in a new client.

        PyBullet keeps solver warm-start state (the contact manifolds' cached impulses) that ``restoreState``
        does not clear, so an episode would depend on the ones before it. For the same scenario the world is
        rebuilt in place (:meth:`_rebuild_in_place`, ~0.05 s): the floor, walls, object and G1 stay loaded and
        go back to their as-built state, their contact manifolds are dropped, and the human is made anew; a
        new scenario (or the first build) starts from ``resetSimulation`` (~0.35 s, mostly the G1's meshes).
        Both give bit for bit the episodes of a new env (tests/env/test_determinism.py, every scenario). The
        G1's controller (its Pinocchio model) is kept."""
        from hrc_bench.world.g1 import G1Robot
        if self.scene is not None and self.scene.spec == spec:
            self._rebuild_in_place()
            return
        old = self.scene.client if self.scene is not None else None
        self.scene = Scene(spec, self.cfg.physics, gui=self._gui, client=old)
        c = self.scene.client
        self.obj = TransportObject(c, spec.object)
        self.g1 = G1Robot(c, self._wbc_cfg, controller=self.g1.ctrl if self.g1 is not None else None)
        self._people()

    def _people(self) -> None:
        """The G1's collision group and everything built after the G1: the human, the grasps' bookkeeping."""
        set_group(self.client, self.g1.body_id, G1_GROUP)
        self.human = HumanBody(self.client, self.cfg.human)
        self.g1_grasps: list[SpringGrasp] = []
        self.kinematics = None  # the grasps' shared view of the object, made with them in place()
        self.last_u = {a: C.zeros() for a in AGENTS}

    def _rebuild_in_place(self) -> None:
        """The world of the same scenario again, without reloading the G1: every constraint and every body made
        after the G1 (the human and its figure) removed, in reverse order so their ids come back the same; the
        floor's, walls' and object's collision groups set again, which drops their contact manifolds (the
        warm-start state); the G1 put back as loaded; then the human and the rest built as in :meth:`build`."""
        from hrc_bench.world.g1 import G1Robot
        from hrc_bench.world.scene import GROUND, OBJECT, WALLS
        c, g1 = self.client, self.g1.body_id
        for i in reversed(range(p.getNumConstraints(physicsClientId=c))):
            p.removeConstraint(p.getConstraintUniqueId(i, physicsClientId=c), physicsClientId=c)
        later = sorted(b for b in (p.getBodyUniqueId(i, physicsClientId=c) for i in range(p.getNumBodies(physicsClientId=c)))
                       if b > g1)
        for b in reversed(later):
            p.removeBody(b, physicsClientId=c)
        set_group(c, self.scene.floor, GROUND)
        for w in self.scene.walls:
            set_group(c, w, WALLS)
        set_group(c, self.obj.body, OBJECT)
        self.g1 = G1Robot(c, self._wbc_cfg, controller=self.g1.ctrl, body=g1)
        self._people()

    # ------------------------------------------------------------------ accessors
    @property
    def client(self) -> int:
        """The PyBullet client id (pass it as ``physicsClientId``)."""
        return self.scene.client

    @property
    def dt(self) -> float:
        """Physics time step [s]."""
        return self.scene.dt

    def bodies(self) -> dict[str, int]:
        """PyBullet body ids: ``{"object", "g1", "human"}`` (the walls: ``scene.walls``)."""
        return {"object": self.obj.body, "g1": self.g1.body_id, "human": self.human.body}

    def poses(self) -> dict[str, tuple[float, ...]]:
        """Base poses now: ``{"object" | "g1" | "human": (x, y, z [m], qx, qy, qz, qw)}``, world frame, PyBullet's
        floats unrounded (a replay compares them bit for bit)."""
        c = self.client
        return {name: tuple(float(v) for part in p.getBasePositionAndOrientation(b, physicsClientId=c) for v in part)
                for name, b in self.bodies().items()}

    def body(self, agent: str):
        """The G1Robot (``"g1"``) or the HumanBody (``"human"``)."""
        return self.g1 if agent == "g1" else self.human

    def grasps(self, agent: str) -> list[SpringGrasp]:
        """The agent's left and right grasp."""
        return self.g1_grasps if agent == "g1" else self.human.grasps

    # ------------------------------------------------------------------ episode
    def place(self, spec: ScenarioSpec, start: Pose2D) -> None:
        """Put the object at ``start`` (its carry height), both agents at their stances and their hands on it."""
        self.obj.reset(start)
        ch = spec.object.carry_height
        self.g1.reset(*stance(start, spec.g1, ch))
        self.human.reset(*stance(start, spec.human, ch))
        c, gf, hcfg = self.client, self.cfg, self.cfg.human
        kin = self.kinematics = ObjectKinematics(c, self.obj.body)  # refreshed at the start of every tick
        self.g1_grasps = [SpringGrasp(c, self.obj.body, gp, self.g1.body_id, gf.g1_grasp_stiffness,
                                      gf.g1_grasp_damping, gf.g1_grasp_force, gf.g1_break_force,
                                      gf.g1_break_time, link=link, kinematics=kin)
                          for gp, link in zip((spec.g1.grasp_left, spec.g1.grasp_right), self.g1.hand_links)]
        self.human.grasps = [SpringGrasp(c, self.obj.body, gp, self.human.body, hcfg.arm_stiffness, hcfg.arm_damping,
                                         hcfg.grasp_force, hcfg.break_force, hcfg.break_time, kinematics=kin)
                             for gp in (spec.human.grasp_left, spec.human.grasp_right)]

    def settle(self, seconds: float) -> None:
        """Hold both agents still in their nominal posture for ``seconds`` [s] of physics (no grasp breaks)."""
        self.command({a: self.still_command(a) for a in AGENTS})
        for _ in range(int(round(seconds / self.dt))):
            self.tick(check_breaks=False)

    def still_command(self, agent: str) -> np.ndarray:
        """(11,) zero velocity in the agent's nominal posture."""
        u = C.zeros()
        u[C.HCOM], u[C.PITCH] = self.body(agent).nominal_posture()
        return u

    def command(self, u: dict[str, np.ndarray]) -> None:
        """Give each agent its (11,) physical command (control/command.py); kept in ``last_u``."""
        self.g1.set_command(u["g1"])
        self.human.set_command(u["human"])
        self.last_u = u

    # ------------------------------------------------------------------ physics
    def tick(self, check_breaks: bool = True, timers=None) -> tuple[np.ndarray, np.ndarray, bool]:
        """One physics step: the bodies' controllers, the grasps' forces, ``stepSimulation``. Returns the G1's
        and the human's hand forces (2, 3) [N] world, and whether a grasp broke (if ``check_breaks``)."""
        dt, clock = self.dt, time.perf_counter
        self.kinematics.update()  # one read of the object's state for the four grasps
        t0 = clock()
        wbc = self.g1.pre_step(dt)
        t1 = clock()
        self.human.pre_step(dt)
        t2 = clock()
        states = p.getLinkStates(self.g1.body_id, list(self.g1.hand_links), computeLinkVelocity=1,
                                 physicsClientId=self.client)
        for g, ls in zip(self.g1_grasps, states):
            g.apply(ls[4], ls[6])
        t3 = clock()
        self.scene.step()
        for hook in self.tick_hooks:
            hook()
        if timers is not None:
            timers.add("physics", clock() - t3)
            timers.add("partner", t2 - t1)
            if wbc:
                timers.add("controller", t1 - t0)
        fg = np.array([g.force() for g in self.g1_grasps])
        fh = np.array([g.force() for g in self.human.grasps])
        self.g1.set_hand_forces(fg)
        broke = False
        if check_breaks:
            broke = any(g.check_break(f, dt) for g, f in zip(self.g1_grasps, fg))
            broke |= any(g.check_break(f, dt) for g, f in zip(self.human.grasps, fh))
        return fg, fh, broke

    def advance(self, timers=None) -> StepReadings:
        """One policy step: ``n_sub`` ticks, the object and wall contacts sampled every ``sample_every`` ticks;
        stops early when a grasp breaks or a sampled state is non-finite."""
        n_sub, sample_every = self.n_sub, self.sample_every
        force = {a: np.zeros((2, 3)) for a in AGENTS}
        wall = {"object": 0.0, "g1": 0.0, "human": 0.0}
        mags, tilts, broke, blew_up = [], [], False, False
        for k in range(n_sub):
            fg, fh, broke = self.tick(timers=timers)
            force["g1"] += fg
            force["human"] += fh
            mags.append(np.linalg.norm(fh, axis=1))
            if (k + 1) % sample_every == 0:
                st = self.obj.state()
                if not self.finite(st):
                    blew_up = True
                    break
                tilts.append(st.tilt)
                for name, b in self.bodies().items():
                    wall[name] += self.scene.wall_contact_force(b)
            if broke:
                break
        n_samples = max(1, n_sub // sample_every)
        return StepReadings({a: f / n_sub for a, f in force.items()}, {k: v / n_samples for k, v in wall.items()},
                            mags, tilts, broke, blew_up)

    def finite(self, obj) -> bool:
        """True while the object's state ``obj`` and both bodies' base poses and velocities are finite."""
        c = self.client
        vals = [obj.pos, obj.vel]
        for body in (self.g1.body_id, self.human.body):
            vals.append(p.getBasePositionAndOrientation(body, physicsClientId=c)[0])
            vals.append(p.getBaseVelocity(body, physicsClientId=c)[0])
        return bool(np.all(np.isfinite(np.concatenate([np.ravel(v) for v in vals]))))

    def close(self) -> None:
        self.scene.close()
