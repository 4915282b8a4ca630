"""The simulation core shared by both APIs: one episode of one scenario, both agents, every tick.

Data flow of one policy step (ARCHITECTURE.md): actions → u = u_base + M·a → G1 whole-body controller and
human body controller → PyBullet steps (grasp forces read every step) → sensors → observation, shared
reward, termination and metrics (computed here, once, and carried in ``info``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pybullet as p

from hrc_bench import plugins
from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.replan import CognitionLayer
from hrc_bench.control import command as C
from hrc_bench.env.config import EnvConfig
from hrc_bench.errors import EnvClosedError, EpisodeOverError, ResetNeededError, UnknownNameError
from hrc_bench.humans.base import PartnerContext
from hrc_bench.scenario import Pose2D, ScenarioSpec
from hrc_bench.task import action as A
from hrc_bench.task import observation as O
from hrc_bench.task.metrics import EpisodeMetrics
from hrc_bench.task.nominal import agent_command, closest_on_path, object_twist
from hrc_bench.task.reward import RewardTracker
from hrc_bench.world.grasp import ObjectKinematics, SpringGrasp
from hrc_bench.world.human import HumanBody
from hrc_bench.world.objects import TransportObject
from hrc_bench.world.scene import G1 as G1_GROUP, HUMAN as HUMAN_GROUP, WALLS, Scene, set_group

AGENTS = ("g1", "human")
RAY_MASK = {"g1": WALLS | HUMAN_GROUP, "human": WALLS | G1_GROUP}
RAY_HEIGHT = {"g1": 0.45, "human": 0.45}  # ray origin height above the floor [m], below carry height


def load_scenario(scenario_id: str) -> ScenarioSpec:
    spec = plugins.load("scenarios", scenario_id)
    return spec() if callable(spec) else spec


def _world_of(pose: Pose2D, local_xy) -> np.ndarray:
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    return np.array([pose.x + c * local_xy[0] - s * local_xy[1], pose.y + s * local_xy[0] + c * local_xy[1]])


def make_partner(name: str, params: dict | None):
    factory = plugins.load("humans", name)
    try:
        return factory(**(params or {}))
    except TypeError as exc:
        import dataclasses
        valid = [f.name for f in dataclasses.fields(factory.Params)] if hasattr(factory, "Params") else []
        raise UnknownNameError(f"parameter of partner {name!r}", str(exc), valid) from exc


@dataclass
class _Tracks:
    """Running episode statistics."""

    hand_force_sum: float = 0.0
    hand_force_n: int = 0
    hand_force_peak: float = 0.0
    tilt_prev: float | None = None
    tilt_rate_sum: float = 0.0
    tilt_rate_n: int = 0
    tilt_max: float = 0.0
    dev_sum: float = 0.0
    dev_n: int = 0


class HRCCore:
    """One scenario world. ``step`` takes actions for both agents (a ∈ [-1, 1]^11 each).

    Life cycle: ``reset()`` starts an episode; ``step()`` before it raises ``ResetNeededError``, after the
    episode ended ``EpisodeOverError``; after ``close()`` every call but ``close()`` raises ``EnvClosedError``.
    """

    def __init__(self, scenario_id: str, human: str = "follower", human_params: dict | None = None,
                 anchors: str = "oracle", config=None, gui: bool = False, partner_id: str | None = None):
        from hrc_bench.control.wbc import WBCConfig

        self.spec = load_scenario(scenario_id)
        self.scenario_id = scenario_id
        self.cfg = EnvConfig.from_any(config)
        self.partner = make_partner(human, human_params)
        self.partner_name, self.partner_id = human, partner_id or f"{human}-default"
        self.anchor_provider = anchors
        self.cognition = CognitionLayer.make(anchors, self.cfg.replan)
        self.scene = None
        self._wbc_cfg = WBCConfig(**self.cfg.wbc) if self.cfg.wbc else None
        self._gui = gui
        self._build_world()
        self.n_sub = int(round(self.cfg.physics.physics_hz / self.cfg.policy_hz))
        self.dt_policy = self.n_sub * self.scene.dt
        self.tilt_every = max(1, int(round(self.cfg.physics.physics_hz / self.cfg.tilt_sample_hz)))
        self.builders = {a: O.ObservationBuilder() for a in AGENTS}
        self.reward = RewardTracker(self.cfg.reward, self.spec.corridor_half_width, self.spec.object.carried,
                                    goal_yaw=self.spec.goal.yaw if self.spec.goal_yaw_tol is not None else None)
        self.g1_grasps: list[SpringGrasp] = []
        self.closed = False
        self._fresh = True
        self.started = False  # an episode was reset; self.done tells whether it has ended
        self.done, self.steps, self.failure = False, 0, None

    def _build_world(self) -> None:
        """(Re)build the PyBullet world. PyBullet keeps solver warm-start state that ``restoreState`` does not
        clear, so an episode would depend on the ones before it; every reset after the first rebuilds the
        world (``resetSimulation``, ~0.3 s, mostly the G1's meshes) so that a seed alone fixes an episode."""
        from hrc_bench.world.g1 import G1Robot
        old = self.scene.client if self.scene is not None else None
        self.scene = Scene(self.spec, self.cfg.physics, gui=self._gui, client=old)
        c = self.scene.client
        self.obj = TransportObject(c, self.spec.object)
        self.g1 = G1Robot(c, self._wbc_cfg, controller=getattr(self, "g1", None) and self.g1.ctrl)
        set_group(c, self.g1.body_id, G1_GROUP)
        self.human = HumanBody(c, self.cfg.human)
        self.g1_grasps = []
        self._obj_kin = None  # the grasps' shared view of the object, made with them in reset()

    # ------------------------------------------------------------------ reset
    def reset(self, seed: int | None = None, options: dict | None = None) -> dict[str, np.ndarray]:
        self.require_open("reset()")
        options = dict(options or {})  # the one option read is "start_perturbation"; others are ignored
        self.rng = np.random.default_rng(seed)
        spec = self.spec
        if "start_perturbation" in options and options["start_perturbation"] is not None:
            dx, dy, dyaw = (float(v) for v in options["start_perturbation"])
        else:
            jx, jy, jyaw = spec.start_jitter
            dx, dy, dyaw = self.rng.uniform(-jx, jx), self.rng.uniform(-jy, jy), self.rng.uniform(-jyaw, jyaw)
        start = Pose2D(spec.start.x + dx, spec.start.y + dy, spec.start.yaw + dyaw)
        self.start_pose = start
        if not self._fresh:
            self._build_world()
        self._fresh = False
        self.obj.reset(start)
        ch = spec.object.carry_height

        def placement(pl):
            base = _world_of(start, pl.base)
            yaw = start.yaw + pl.yaw
            hands = []
            for gp in (pl.grasp_left, pl.grasp_right):
                w = _world_of(start, gp[:2])
                d = w - base
                c, s = math.cos(yaw), math.sin(yaw)
                hands.append([c * d[0] + s * d[1], -s * d[0] + c * d[1], ch + gp[2]])
            return (float(base[0]), float(base[1]), yaw), np.array(hands)

        g1_base, g1_hands = placement(spec.g1)
        h_base, h_hands = placement(spec.human)
        self.g1.reset(g1_base, g1_hands)
        self.human.reset(h_base, h_hands)
        c = self.scene.client
        gf = self.cfg
        self.g1_grasps = []
        kin = self._obj_kin = ObjectKinematics(c, self.obj.body)  # refreshed at the start of every physics tick
        for gp, link in zip((spec.g1.grasp_left, spec.g1.grasp_right), self.g1.hand_links):
            self.g1_grasps.append(SpringGrasp(c, self.obj.body, gp, self.g1.body_id, gf.g1_grasp_stiffness,
                                              gf.g1_grasp_damping, gf.g1_grasp_force, gf.g1_break_force,
                                              gf.g1_break_time, link=link, kinematics=kin))
        hcfg = self.cfg.human
        self.human.grasps = [SpringGrasp(c, self.obj.body, gp, self.human.body, hcfg.arm_stiffness, hcfg.arm_damping,
                                         hcfg.grasp_force, hcfg.break_force, hcfg.break_time, kinematics=kin)
                             for gp in (spec.human.grasp_left, spec.human.grasp_right)]
        self.t = 0.0
        self.steps = 0
        self.tracks = _Tracks()
        self.done = False
        self.failure: str | None = None
        self.success = False
        self.dropped = False
        self._hand_force = {a: np.zeros((2, 3)) for a in AGENTS}
        self._wall_force = {"obj": 0.0, "g1": 0.0, "human": 0.0}
        self.last_u = {a: C.zeros() for a in AGENTS}
        # settle with the nominal posture and zero velocity
        for a in AGENTS:
            self.builders[a].reset()
        self._apply_commands({"g1": self._still_command("g1"), "human": self._still_command("human")})
        for _ in range(int(round(self.cfg.settle_s / self.scene.dt))):
            self._physics_tick(record=False)
        self.partner.reset(spec, np.random.default_rng(self.rng.integers(2 ** 63)))
        views = self._views()
        self.cognition.reset(spec, np.random.default_rng(self.rng.integers(2 ** 63)), views)
        obj = self.obj.state()
        self.reward.reset(self.cognition.path, obj.pos[:2], yaw=obj.yaw)
        self._obs_cache = self._observe(obj, views)
        self.started = True
        return self._obs_cache

    # ------------------------------------------------------------------ life cycle
    def require_open(self, call: str) -> None:
        """Raise :class:`EnvClosedError` if ``close()`` was called; ``call`` names the attempt (``"step()"``)."""
        if self.closed:
            raise EnvClosedError(f"{call} on a closed {self.scenario_id} env: close() released its physics "
                                 "server; make a new env (gymnasium.make / hrc_bench.parallel_env)")

    def require_reset(self, call: str) -> None:
        """:meth:`require_open`, then :class:`ResetNeededError` if no episode was ever reset."""
        self.require_open(call)
        if not self.started:
            raise ResetNeededError(f"{call} before reset(); call reset() to start an episode")

    def require_running(self, call: str = "step()") -> None:
        """:meth:`require_reset`, then :class:`EpisodeOverError` if the episode has ended."""
        self.require_reset(call)
        if self.done:
            end = "truncated" if self.failure == "timeout" else "terminated"
            raise EpisodeOverError(f"{call} after the episode ended ({end}: {self.failure or 'success'}) at step "
                                   f"{self.steps}; call reset() to start a new episode")

    def _still_command(self, agent: str) -> np.ndarray:
        u = C.zeros()
        body = self.g1 if agent == "g1" else self.human
        u[C.HCOM], u[C.PITCH] = body.nominal_posture()
        return u

    # ------------------------------------------------------------------ sensing
    def _agent_state(self, agent: str):
        return self.g1.state() if agent == "g1" else self.human.state()

    def _rays(self, agent: str, st) -> np.ndarray:
        origin = np.array([st.base_xy[0], st.base_xy[1], RAY_HEIGHT[agent]])
        return self.scene.rays(origin, st.yaw, O.RAY_ANGLES, O.RAY_MAX, RAY_MASK[agent])

    def _views(self) -> dict[str, AgentView]:
        obj = self.obj.state()
        out = {}
        self._states = {a: self._agent_state(a) for a in AGENTS}
        self._ray_dist = {}
        for a in AGENTS:
            st = self._states[a]
            self._ray_dist[a] = self._rays(a, st)
            out[a] = AgentView(a, Pose2D(float(st.base_xy[0]), float(st.base_xy[1]), st.yaw), obj.pose2d,
                               O.RAY_ANGLES, self._ray_dist[a], O.RAY_MAX, self.spec.goal, self.spec)
        return out

    def _observe(self, obj, views=None) -> dict[str, np.ndarray]:
        if views is None:
            views = self._views()
        anchors = self.cognition.next_anchors(obj.pose2d, O.N_ANCHORS)[:, :2]
        partner_hold = float(all(g.held for g in self.human.grasps))
        g1_hold = float(all(g.held for g in self.g1_grasps))
        obs = {}
        for a, other in (("g1", "human"), ("human", "g1")):
            grasps = self.g1_grasps if a == "g1" else self.human.grasps
            contacts = np.array([float(grasps[0].held), float(grasps[1].held),
                                 g1_hold if a == "human" else partner_hold,
                                 float(self._wall_force["obj"] > 1e-6)])
            obs[a] = self.builders[a].build(self._states[a], self._states[other], obj, anchors, contacts,
                                            self._ray_dist[a], self.spec.goal)
        return obs

    # ------------------------------------------------------------------ control
    def nominal(self, agent: str, obj=None) -> np.ndarray:
        """u_base (11,) of ``agent`` at the current state."""
        obj = obj or self.obj.state()
        v, w = object_twist(obj.pos[:2], obj.yaw, self.cognition.path, self.cognition.path_yaw, self.cfg.nominal)
        st = self._states[agent]
        body = self.g1 if agent == "g1" else self.human
        pl = self.spec.g1 if agent == "g1" else self.spec.human
        return agent_command(st.base_xy, st.yaw, obj.pos[:2], obj.yaw, pl, v, w, body.nominal_posture(),
                             self.cfg.nominal)

    def partner_action(self, obs_human: np.ndarray, u_base: np.ndarray) -> np.ndarray:
        st = self._states["human"]
        ctx = PartnerContext(self.t, self.dt_policy, u_base, np.asarray(self.cfg.action.scale),
                             self._hand_force["human"].copy(), st.yaw)
        a = A.validate(self.partner.act(obs_human, ctx), "human (partner model)")
        self.human.yield_gain = float(np.clip(getattr(self.partner, "yield_gain", 1.0), 0.0, 1.0))
        return a

    def _apply_commands(self, u: dict[str, np.ndarray]) -> None:
        self.g1.set_command(u["g1"])
        self.human.set_command(u["human"])
        self.last_u = u

    def _physics_tick(self, record: bool = True) -> None:
        dt = self.scene.dt
        if self._obj_kin is not None:
            self._obj_kin.update()  # one read of the object's state for the four grasps
        self.g1.pre_step(dt)
        self.human.pre_step(dt)
        if self.g1_grasps:
            states = p.getLinkStates(self.g1.body_id, list(self.g1.hand_links), computeLinkVelocity=1,
                                     physicsClientId=self.scene.client)
            for g, ls in zip(self.g1_grasps, states):
                g.apply(np.asarray(ls[4]), np.asarray(ls[6]))
        self.scene.step()
        fg = np.array([g.force() for g in self.g1_grasps])
        fh = np.array([g.force() for g in self.human.grasps])
        self.g1.set_hand_forces(fg)
        if record:
            self._force_acc["g1"] += fg
            self._force_acc["human"] += fh
            tr = self.tracks
            mags = np.linalg.norm(fh, axis=1)
            tr.hand_force_sum += float(mags.sum())
            tr.hand_force_n += 2
            tr.hand_force_peak = max(tr.hand_force_peak, float(mags.max()))
            broke = any(g.check_break(f, dt) for g, f in zip(self.g1_grasps, fg))
            broke |= any(g.check_break(f, dt) for g, f in zip(self.human.grasps, fh))
            if broke:
                self.dropped = True

    # ------------------------------------------------------------------ step
    def step(self, actions: dict[str, np.ndarray]):
        """Advance one policy period. ``actions`` maps agent → a (11,) float64 already read by the action rule
        (``task.action.validate_actions``, which the APIs apply; the core does not validate again); a missing
        agent uses its scripted model (the human: the partner model; the G1: a = 0). Returns obs, reward,
        terminated, truncated, info."""
        self.require_running("step()")
        assert all(a in AGENTS and v.shape == (C.DIM,) for a, v in actions.items()), \
            "HRCCore.step takes actions validated by hrc_bench.task.action.validate_actions"
        acts = dict(actions)
        obj = self.obj.state()
        if not self._finite(obj):
            return self._finish_physics_failure()
        u_base = {a: self.nominal(a, obj) for a in AGENTS}
        if "human" not in acts:
            acts["human"] = self.partner_action(self._obs_cache["human"], u_base["human"])
        if "g1" not in acts:
            acts["g1"] = np.zeros(C.DIM)
        u = {a: A.to_command(u_base[a], acts[a], self.cfg.action) for a in AGENTS}
        self._apply_commands(u)
        self._force_acc = {a: np.zeros((2, 3)) for a in AGENTS}
        wall = {"obj": 0.0, "g1": 0.0, "human": 0.0}
        bodies = {"obj": self.obj.body, "g1": self.g1.body_id, "human": self.human.body}
        blew_up = False
        for k in range(self.n_sub):
            self._physics_tick()
            if (k + 1) % self.tilt_every == 0:
                st = self.obj.state()
                if not self._finite(st):
                    blew_up = True
                    break
                self._sample_tilt(st)
                for name, b in bodies.items():
                    wall[name] += self.scene.wall_contact_force(b)
            if self.dropped:
                break
        n_samples = max(1, self.n_sub // self.tilt_every)
        self._wall_force = {k: v / n_samples for k, v in wall.items()}
        self._hand_force = {a: f / self.n_sub for a, f in self._force_acc.items()}
        self.t += self.dt_policy
        self.steps += 1
        obj = self.obj.state()
        if blew_up or not self._finite(obj):
            return self._finish_physics_failure()
        views = self._views()
        if not self.dropped and self.spec.object.carried and obj.pos[2] < self.spec.object.carry_height - self.cfg.drop_height:
            self.dropped = True
        rew, terms = self.reward.step(obj.pos[:2], obj.corners[:, 2], self.dropped, yaw=obj.yaw)
        dev = closest_on_path(self.cognition.path, obj.pos[:2])[2]
        self.tracks.dev_sum += dev
        self.tracks.dev_n += 1
        replanned = self.cognition.update(self.t, views, obj.pose2d)
        if replanned:
            self.reward.reset(self.cognition.path, obj.pos[:2])
        terminated, truncated = self._judge(obj)
        if self.done:                          # v2's outcome terms (v1: none)
            outcome = self.reward.terminal(self.success, self.failure)
            terms.update(outcome)
            rew += sum(outcome.values())
        self._obs_cache = self._observe(obj, views)
        info = self._info(obj, terms, replanned)
        return self._obs_cache, rew, terminated, truncated, info

    def _finite(self, obj) -> bool:
        """True while the object's and both bodies' states are finite (a blow-up ends the episode)."""
        c = self.scene.client
        vals = [obj.pos, obj.vel]
        for body in (self.g1.body_id, self.human.body):
            vals.append(p.getBasePositionAndOrientation(body, physicsClientId=c)[0])
            vals.append(p.getBaseVelocity(body, physicsClientId=c)[0])
        return bool(np.all(np.isfinite(np.concatenate([np.ravel(v) for v in vals]))))

    def _sample_tilt(self, st) -> None:
        tr = self.tracks
        if not self.spec.object.carried:
            return
        tilt = math.degrees(st.tilt)
        if tr.tilt_prev is not None:
            tr.tilt_rate_sum += abs(tilt - tr.tilt_prev) * self.cfg.tilt_sample_hz
            tr.tilt_rate_n += 1
        tr.tilt_prev = tilt
        tr.tilt_max = max(tr.tilt_max, tilt)

    def goal_errors(self, obj) -> tuple[float, float | None]:
        g = self.spec.goal
        pos = float(math.hypot(obj.pos[0] - g.x, obj.pos[1] - g.y))
        yaw = abs(O.wrap(obj.yaw - g.yaw)) if self.spec.goal_yaw_tol is not None else None
        return pos, yaw

    def _judge(self, obj) -> tuple[bool, bool]:
        spec, cfg = self.spec, self.cfg
        g1s = self._states["g1"]
        pos_err, yaw_err = self.goal_errors(obj)
        failure = None
        if self.dropped:
            failure = "drop"
        elif spec.object.carried and math.degrees(obj.tilt) > spec.tilt_limit_deg:
            failure = "tilt"
        elif max(self._wall_force.values()) > cfg.collision_force_n:
            failure = "collision"
        elif getattr(g1s, "balance_lost", False):
            failure = "balance"
        reached = pos_err <= spec.goal_pos_tol and (yaw_err is None or yaw_err <= spec.goal_yaw_tol)
        if failure is None and reached:
            self.success = True
            self.done = True
            return True, False
        if failure is not None:
            self.failure, self.done = failure, True
            return True, False
        if self.t >= spec.time_limit - 1e-9:
            self.failure, self.done = "timeout", True
            return False, True
        return False, False

    def _finish_physics_failure(self):
        self.failure, self.done = "physics", True
        obs = {a: np.zeros(O.DIM, np.float32) for a in AGENTS}
        info = {"t": self.t, "success": False, "failure": "physics", "anchors": self.cognition.anchors.tolist(),
                "anchor_provider": self.cognition.provider_ids, "hand_force": np.zeros((2, 3)).tolist(),
                "reward_terms": self.reward.zero_terms(), "replanned": False,
                "episode": self._metrics(None)}
        self._obs_cache = obs
        return obs, 0.0, True, False, info

    def _metrics(self, obj) -> dict:
        tr = self.tracks
        carried = self.spec.object.carried
        if obj is not None:
            pos_err, yaw_err = self.goal_errors(obj)
        else:
            pos_err, yaw_err = float("nan"), None
        m = EpisodeMetrics(
            success=self.success, failure=self.failure, duration_s=round(self.t, 6),
            tilt_rate_deg_s=(tr.tilt_rate_sum / tr.tilt_rate_n if tr.tilt_rate_n else 0.0) if carried else None,
            max_tilt_deg=tr.tilt_max if carried else None, drop=self.dropped,
            mean_hand_force_n=tr.hand_force_sum / max(1, tr.hand_force_n), peak_hand_force_n=tr.hand_force_peak,
            path_deviation_m=tr.dev_sum / max(1, tr.dev_n), final_pos_error_m=pos_err,
            final_yaw_error_deg=math.degrees(yaw_err) if yaw_err is not None else None, steps=self.steps)
        return m.to_dict()

    def _info(self, obj, terms: dict, replanned: bool) -> dict:
        g1s = self._states["g1"]
        info = {"t": self.t, "success": self.success, "failure": self.failure,
                "anchors": self.cognition.anchors.tolist(), "anchor_provider": self.cognition.provider_ids,
                "hand_force": self._hand_force["human"].tolist(), "reward_terms": terms, "replanned": replanned, "cognition": self.cognition.info(),
                "tilt_deg": math.degrees(obj.tilt), "balance_margin": float(getattr(g1s, "balance_margin", 0.0))}
        if self.done:
            info["episode"] = self._metrics(obj)
        return info

    # ------------------------------------------------------------------ misc
    def render_rgb(self) -> np.ndarray:
        from hrc_bench.world.camera import third_person
        self.require_open("render()")
        return third_person(self)

    def describe(self) -> dict:
        import importlib.metadata as md
        self.require_open("describe()")
        versions = {}
        for dist in ("hrc-bench", "pybullet", "pin", "osqp", "gymnasium", "pettingzoo", "numpy", "example-robot-data"):
            try:
                versions[dist] = md.version(dist)
            except md.PackageNotFoundError:
                versions[dist] = None
        return {"scenario_id": self.scenario_id, "scenario": self.spec.to_dict(),
                "partner": {"id": self.partner_id, "model": self.partner_name, "version": self.partner.id,
                            "params": self.partner.params},
                "anchors": self.anchor_provider, "config": self.cfg.to_dict(), "versions": versions}

    def close(self) -> None:
        if not self.closed:
            self.scene.close()
            self.closed = True
