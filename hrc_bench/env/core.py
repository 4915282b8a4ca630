"""The simulation core shared by both APIs: one episode of one scenario, both agents, every tick.

Data flow of one policy step (ARCHITECTURE.md): actions → u = u_base + M·a → G1 whole-body controller and
human body controller → PyBullet steps (grasp forces read every step) → sensors → observation, shared
reward, termination and metrics (computed here, once, and carried in ``info``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hrc_bench import plugins
from hrc_bench.cognition.replan import CognitionLayer
from hrc_bench.control import command as C
from hrc_bench.env.config import EnvConfig
from hrc_bench.env.sensing import Sensing
from hrc_bench.errors import EnvClosedError, EpisodeOverError, ResetNeededError, UnknownNameError
from hrc_bench.humans.base import PartnerContext
from hrc_bench.scenario import Pose2D, ScenarioSpec
from hrc_bench.task import action as A
from hrc_bench.task import observation as O
from hrc_bench.task.metrics import EpisodeMetrics
from hrc_bench.task.nominal import agent_command, closest_on_path, object_twist
from hrc_bench.task.reward import RewardTracker
from hrc_bench.world.world import AGENTS, World



def load_scenario(scenario_id: str) -> ScenarioSpec:
    spec = plugins.load("scenarios", scenario_id)
    return spec() if callable(spec) else spec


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
        self.spec = load_scenario(scenario_id)
        self.scenario_id = scenario_id
        self.cfg = EnvConfig.from_any(config)
        self.partner = make_partner(human, human_params)
        self.partner_name, self.partner_id = human, partner_id or f"{human}-default"
        self.anchor_provider = anchors
        self.cognition = CognitionLayer.make(anchors, self.cfg.replan)
        self.world = World(self.spec, self.cfg, gui=gui)
        self.n_sub = int(round(self.cfg.physics.physics_hz / self.cfg.policy_hz))
        self.dt_policy = self.n_sub * self.world.dt
        self.tilt_every = max(1, int(round(self.cfg.physics.physics_hz / self.cfg.tilt_sample_hz)))
        self.sensing = Sensing(self.world)
        self.reward = RewardTracker(self.cfg.reward, self.spec.corridor_half_width, self.spec.object.carried,
                                    goal_yaw=self.spec.goal.yaw if self.spec.goal_yaw_tol is not None else None)
        self.closed = False
        self._fresh = True
        self.started = False  # an episode was reset; self.done tells whether it has ended
        self.done, self.steps, self.failure = False, 0, None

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
        if not self._fresh:
            self.world.build(spec)
        self._fresh = False
        self.world.place(spec, start)
        self.t = 0.0
        self.steps = 0
        self.tracks = _Tracks()
        self.done = False
        self.failure: str | None = None
        self.success = False
        self.dropped = False
        self._hand_force = {a: np.zeros((2, 3)) for a in AGENTS}
        self._wall_force = {"object": 0.0, "g1": 0.0, "human": 0.0}
        self.sensing.reset()
        self.world.settle(self.cfg.settle_s)  # the nominal posture at zero velocity, so contacts settle
        self.partner.reset(spec, np.random.default_rng(self.rng.integers(2 ** 63)))
        obj = self.world.obj.state()
        snap = self._snap = self.sensing.read(spec, obj)
        self.cognition.reset(spec, np.random.default_rng(self.rng.integers(2 ** 63)), snap.views)
        self.reward.reset(self.cognition.path, obj.pos[:2], yaw=obj.yaw)
        self._obs_cache = self._observe(snap)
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

    # ------------------------------------------------------------------ sensing
    def _observe(self, snap) -> dict[str, np.ndarray]:
        anchors = self.cognition.next_anchors(snap.obj.pose2d, O.N_ANCHORS)[:, :2]
        return self.sensing.observe(self.spec, snap, anchors, self._wall_force["object"])

    # ------------------------------------------------------------------ control
    def nominal(self, agent: str, obj=None) -> np.ndarray:
        """u_base (11,) of ``agent`` at the current state."""
        obj = obj or self.world.obj.state()
        v, w = object_twist(obj.pos[:2], obj.yaw, self.cognition.path, self.cognition.path_yaw, self.cfg.nominal)
        st = self._snap.states[agent]
        body = self.world.body(agent)
        pl = self.spec.g1 if agent == "g1" else self.spec.human
        return agent_command(st.base_xy, st.yaw, obj.pos[:2], obj.yaw, pl, v, w, body.nominal_posture(),
                             self.cfg.nominal)

    def partner_action(self, obs_human: np.ndarray, u_base: np.ndarray) -> np.ndarray:
        st = self._snap.states["human"]
        ctx = PartnerContext(self.t, self.dt_policy, u_base, np.asarray(self.cfg.action.scale),
                             self._hand_force["human"].copy(), st.yaw)
        return A.validate(self.partner.act(obs_human, ctx), "human (partner model)")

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
        world = self.world
        obj = world.obj.state()
        if not world.finite(obj):
            return self._finish_physics_failure()
        u_base = {a: self.nominal(a, obj) for a in AGENTS}
        if "human" not in acts:
            acts["human"] = self.partner_action(self._obs_cache["human"], u_base["human"])
        if "g1" not in acts:
            acts["g1"] = np.zeros(C.DIM)
        world.command({a: A.to_command(u_base[a], acts[a], self.cfg.action) for a in AGENTS})
        r = world.advance(self.n_sub, self.tilt_every)
        tr = self.tracks
        for mags in r.human_hand_force_n:
            tr.hand_force_sum += float(mags.sum())
            tr.hand_force_n += 2
            tr.hand_force_peak = max(tr.hand_force_peak, float(mags.max()))
        for tilt in r.tilt:
            self._sample_tilt(tilt)
        if r.broke:
            self.dropped = True
        self._wall_force, self._hand_force = r.wall_force, r.hand_force
        self.t += self.dt_policy
        self.steps += 1
        obj = world.obj.state()
        if r.blew_up or not world.finite(obj):
            return self._finish_physics_failure()
        snap = self._snap = self.sensing.read(self.spec, obj)
        views = snap.views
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
        self._obs_cache = self._observe(snap)
        info = self._info(obj, terms, replanned)
        return self._obs_cache, rew, terminated, truncated, info

    def _sample_tilt(self, tilt_rad: float) -> None:
        tr = self.tracks
        if not self.spec.object.carried:
            return
        tilt = math.degrees(tilt_rad)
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
        g1s = self._snap.states["g1"]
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
        g1s = self._snap.states["g1"]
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
        return third_person(self.world, self.cfg.render_size)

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
            self.world.close()
            self.closed = True
