"""The built-in partner zoo. Each model returns the human's residual action a = (u_wanted − u_base) / M.

All models start from the nominal transport command u_base (the anchors' plan, SPEC.md §3) and change it
in their own way. Parameters are dataclass fields with units; ``params`` is what a result records.

| id            | behaviour                                                                                   |
|---------------|---------------------------------------------------------------------------------------------|
| leader-v0     | follows the plan at ``speed_scale`` × the nominal speed, ramped by a minimum-jerk profile over ``ramp_s`` |
| follower-v0   | admittance: m·v̇ + b·v = F (heading frame), τ-damped turning; moves only with the force it feels |
| role-switch-v0| leader ↔ follower at exponentially distributed times (mean ``mean_switch_s``), Fig. 1b; it follows as follower-v0 with its ``mass`` and ``damping``, and lets go (``tolerance_n``) only while it follows |
| hesitant-v0   | a leader that stops for ``stop_s`` after every ``go_s`` (both drawn uniformly per pause)      |
| noisy-v0      | a leader with Gaussian velocity noise and random wrist tremor                               |
| drifter-v0    | a leader preferring a line ``offset_m`` to the side and turning ``yaw_lead`` early           |
| fatigued-v0   | a leader whose speed and hand height decay with time constant ``tau_s``                     |

Every model but drifter also takes ``tolerance_n`` [N] and ``patience_s`` [s]: pushed or pulled harder than
that for that long, it lets go (humans/base.py ``ForceTolerance``; default None: never, the v1 behaviour).
Protocol v2 draws it for every model but noisy, whose squeeze no reference was shown to avoid (docs/PARTNERS.md).
"""
from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass, field

import numpy as np

from hrc_bench.control import command as C
from hrc_bench.humans.base import ForceTolerance
from hrc_bench.humans.base import ParamRange as R
from hrc_bench.humans.base import PartnerContext
from hrc_bench.scenario import ScenarioSpec


def _to_action(u_wanted: np.ndarray, ctx: PartnerContext) -> np.ndarray:
    return np.clip((u_wanted - ctx.u_base) / ctx.scale, -1.0, 1.0)


def min_jerk(tau: float) -> float:
    """Minimum-jerk position profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ for τ in [0, 1]; its slope is the speed shape."""
    tau = min(1.0, max(0.0, tau))
    return 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5


def lead_factor(t: float, speed_scale: float = 1.0, ramp_s: float = 2.0) -> float:
    """The share of the nominal velocity a leader wants at time ``t`` [s]: ``speed_scale`` × s(t / ramp_s)."""
    return speed_scale * min_jerk(t / ramp_s if ramp_s > 0 else 1.0)


def lead(ctx: PartnerContext, speed_scale: float = 1.0, ramp_s: float = 2.0) -> np.ndarray:
    """The leader's wanted command: u_base with its velocity scaled by ``speed_scale`` and ramped up over
    ``ramp_s`` [s] by the minimum-jerk profile s(τ) (a smooth 0→1 gain with zero slope at both ends)."""
    u = ctx.u_base.copy()
    u[:3] *= lead_factor(ctx.t, speed_scale, ramp_s)
    return u


class _Model:
    """Shared plumbing: a params dataclass, an id, reset with an rng. At most one level of inheritance."""

    name = "model"
    id = "model-v0"
    yield_gain = 1.0   #: share of the body's yield to the hand forces this step (humans/base.py)
    grip = None        #: None holds on as is; False lets go (humans/base.py)

    def __init__(self, **params):
        self.p = self.Params(**params)
        self.params = asdict(self.p)
        self.rng = np.random.default_rng(0)

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        self.scenario, self.rng = scenario, rng
        self.yield_gain, self.grip = 1.0, None
        self.tolerance = ForceTolerance(getattr(self.p, "tolerance_n", None), getattr(self.p, "patience_s", 1.0))

    def feel(self, ctx: PartnerContext) -> None:
        """Models with a ``tolerance_n`` let go when pushed or pulled harder for longer (humans/base.py)."""
        self.grip = self.tolerance.feel(ctx)

    def intent(self, t: float) -> float | None:
        """The share of the nominal velocity it means to walk at over the policy period from ``t`` [s], or
        None if that depends on what it feels (humans/base.py ``PartnerModel.intent``; privileged)."""
        return None

    def velocity_ahead(self) -> np.ndarray | None:
        """The (3,) [v_x, v_y, ω] its next act() adds to the plan's beyond :meth:`intent`, its own heading
        frame [m/s, rad/s], or None: nothing (humans/base.py; privileged)."""
        return None


class Leader(_Model):
    name = "leader"
    id = "leader-v0"
    DIFFICULTY = "tolerance_n"
    RANGES = {"speed_scale": R(id=(0.8, 1.5), ood=(1.5, 1.8),   # SLH: docs/PARTNERS.md (the G1 side-steps 0.3 m/s)
                               by_category={"SLH": (0.8, 1.0)}), "ramp_s": R(id=(1.0, 3.0), ood=(0.3, 1.0), harder="low"),
              "tolerance_n": R(id=(6.0, 16.0), ood=(16.0, 24.0), harder="low")}

    @dataclass
    class Params:
        speed_scale: float = 1.0  #: × nominal speed
        ramp_s: float = 2.0       #: minimum-jerk ramp-up time [s]
        tolerance_n: float | None = None  #: lets go above this horizontal force at its hands [N] (None: never)
        patience_s: float = 1.0   #: ... held for this long [s]

    def wanted(self, ctx: PartnerContext) -> np.ndarray:
        return lead(ctx, self.p.speed_scale, self.p.ramp_s)

    def intent(self, t: float) -> float:
        return lead_factor(t, self.p.speed_scale, self.p.ramp_s)

    def act(self, obs, ctx):
        self.feel(ctx)
        return _to_action(self.wanted(ctx), ctx)


class Follower(_Model):
    name = "follower"
    id = "follower-v0"
    DIFFICULTY = "tolerance_n"
    RANGES = {"damping": R(id=(30.0, 120.0), ood=(120.0, 180.0)), "mass": R(id=(15.0, 45.0), ood=(45.0, 70.0)),
              "tolerance_n": R(id=(8.0, 30.0), ood=(30.0, 40.0), harder="low",    # calibrated: docs/PARTNERS.md
                               by_category={"OSP": (12.0, 30.0), "SCT": (12.0, 24.0), "SLH": (8.0, 16.0)})}

    @dataclass
    class Params:
        mass: float = 25.0        #: virtual mass [kg]
        damping: float = 45.0     #: virtual damping [N·s/m]
        yaw_damping: float = 12.0  #: rotational damping [N·m·s/rad]
        deadband: float = 3.0     #: force deadband [N]
        tolerance_n: float | None = None  #: lets go above this horizontal force at its hands [N] (None: never)
        patience_s: float = 1.0   #: ... held for this long [s]

    def reset(self, scenario, rng):
        super().reset(scenario, rng)
        self.v = np.zeros(3)

    def admittance(self, ctx: PartnerContext) -> np.ndarray:
        """Integrate m·v̇ + b·v = F over one policy period (exact for constant F). Returns (v_x, v_y, ω)."""
        c, s = math.cos(ctx.heading), math.sin(ctx.heading)
        f = ctx.hand_force.sum(axis=0)
        fx, fy = c * f[0] + s * f[1], -s * f[0] + c * f[1]
        fn = math.hypot(fx, fy)
        scale = max(0.0, fn - self.p.deadband) / fn if fn > 1e-9 else 0.0
        lat = ctx.hand_force[0] - ctx.hand_force[1]  # left minus right: a torque about the body
        torque = 0.22 * (c * lat[0] + s * lat[1]) * -1.0
        target = np.array([fx * scale / self.p.damping, fy * scale / self.p.damping, torque / self.p.yaw_damping])
        decay = math.exp(-ctx.dt * self.p.damping / self.p.mass)
        self.v = target + (self.v - target) * decay
        return self.v

    def act(self, obs, ctx):
        self.feel(ctx)
        u = ctx.u_base.copy()
        u[:3] = self.admittance(ctx)
        return _to_action(u, ctx)


class RoleSwitch(_Model):
    name = "role-switch"
    id = "role-switch-v0"
    DIFFICULTY = "tolerance_n"
    RANGES = {"mean_switch_s": R(id=(2.0, 10.0), ood=(0.8, 2.0), harder="low"),
              "damping": Follower.RANGES["damping"], "mass": Follower.RANGES["mass"],
              "tolerance_n": R(id=(8.0, 22.0), ood=(22.0, 30.0), harder="low",
                               by_category={"OSP": (10.0, 22.0), "SCT": (10.0, 22.0), "SLH": (8.0, 14.0)})}

    @dataclass
    class Params:
        mean_switch_s: float = 8.0  #: mean time between switches [s]
        start_as: str = "leader"
        mass: float = 25.0        #: while it follows: virtual mass [kg] (follower-v0's)
        damping: float = 45.0     #: while it follows: virtual damping [N·s/m] (follower-v0's)
        tolerance_n: float | None = None  #: while it follows, lets go above this horizontal force [N] (None: never)
        patience_s: float = 1.0   #: ... held for this long [s]

    def reset(self, scenario, rng):
        super().reset(scenario, rng)
        self.leader, self.follower = Leader(), Follower(mass=self.p.mass, damping=self.p.damping)
        self.leader.reset(scenario, rng)
        self.follower.reset(scenario, rng)
        self.role = self.p.start_as
        self.next_switch = float(rng.exponential(self.p.mean_switch_s))
        self.switches: list[tuple[float, str]] = []

    def act(self, obs, ctx):
        while ctx.t >= self.next_switch:
            self.role = "follower" if self.role == "leader" else "leader"
            self.switches.append((self.next_switch, self.role))
            self.next_switch += float(self.rng.exponential(self.p.mean_switch_s))
        if self.role == "follower":
            self.feel(ctx)            # pushed too hard while it follows, it lets go (as follower-v0 does)
        else:
            self.tolerance.restart()
        return (self.leader if self.role == "leader" else self.follower).act(obs, ctx)

    def intent(self, t: float) -> float | None:
        role, switch = self.role, self.next_switch
        if t >= switch:                       # the switches its next act() makes, drawn from a copy of its rng
            rng = copy.deepcopy(self.rng)
            while t >= switch:
                role = "follower" if role == "leader" else "leader"
                switch += float(rng.exponential(self.p.mean_switch_s))
        return self.leader.intent(t) if role == "leader" else None


class Hesitant(_Model):
    name = "hesitant"
    id = "hesitant-v0"
    DIFFICULTY = "tolerance_n"
    RANGES = {"stop_s": R(id=(1.0, 4.0), ood=(4.0, 6.0), width=0.5),
              "tolerance_n": R(id=(12.0, 30.0), ood=(30.0, 40.0), harder="low"),
              "plant": R(id=(0.0, 0.9), ood=(0.9, 1.0)),
              "go_s": R(id=(1.5, 4.0), ood=(4.0, 6.0), harder="low", width=0.6)}

    @dataclass
    class Params:
        go_s: tuple = (2.0, 5.0)    #: walking phase duration range [s]
        stop_s: tuple = (1.0, 2.5)  #: pause duration range [s]
        plant: float = 0.0          #: while paused, how firmly it holds its ground: 0 yields to the pull, 1 not at all
        tolerance_n: float | None = None  #: lets go above this horizontal force at its hands [N] (None: never)
        patience_s: float = 1.0   #: ... held for this long [s]

    def reset(self, scenario, rng):
        super().reset(scenario, rng)
        self.leader = Leader()
        self.leader.reset(scenario, rng)
        self.moving, self.until = True, float(rng.uniform(*self.p.go_s))

    def act(self, obs, ctx):
        self.feel(ctx)
        while ctx.t >= self.until:
            self.moving = not self.moving
            self.until += float(self.rng.uniform(*(self.p.go_s if self.moving else self.p.stop_s)))
        u = self.leader.wanted(ctx)
        if not self.moving:
            u[:3] = 0.0
        self.yield_gain = 1.0 if self.moving else 1.0 - self.p.plant
        return _to_action(u, ctx)

    def intent(self, t: float) -> float:
        moving = self.moving if t < self.until else not self.moving   # the toggle its next act() makes
        return self.leader.intent(t) if moving else 0.0


class Noisy(_Model):
    name = "noisy"
    id = "noisy-v0"
    DIFFICULTY = "vel_std"
    RANGES = {"vel_std": R(id=(0.05, 0.30), ood=(0.30, 0.40),     # SLH: docs/PARTNERS.md (session 13)
                           by_category={"SLH": (0.15, 0.30)}),
              "tremor_m": R(id=(0.005, 0.02), ood=(0.02, 0.03), by_category={"SLH": (0.015, 0.02)})}

    @dataclass
    class Params:
        vel_std: float = 0.08     #: velocity noise std [m/s] (and rad/s for yaw)
        tremor_m: float = 0.015   #: wrist tremor std [m]
        tolerance_n: float | None = None  #: lets go above this horizontal force at its hands [N] (None: never)
        patience_s: float = 1.0   #: ... held for this long [s]

    def act(self, obs, ctx):
        self.feel(ctx)
        u = lead(ctx)
        u[:3] += self._velocity_noise(self.rng)
        u[5:11] += self.rng.normal(0.0, self.p.tremor_m, 6)
        return _to_action(u, ctx)

    def intent(self, t: float) -> float:
        return lead_factor(t)      # its noise is drawn when it acts; :meth:`velocity_ahead` peeks at it

    def _velocity_noise(self, rng: np.random.Generator) -> np.ndarray:
        """The (3,) velocity noise of one act, its first draw there: the one rule act() and
        :meth:`velocity_ahead` share."""
        return rng.normal(0.0, self.p.vel_std, 3)

    def velocity_ahead(self) -> np.ndarray:
        """The velocity noise its next act() draws, read from a copy of its rng, so reading it changes nothing."""
        return self._velocity_noise(copy.deepcopy(self.rng))


class Drifter(_Model):
    name = "drifter"
    id = "drifter-v0"
    DIFFICULTY = "offset_m"
    RANGES = {"offset_m": R(id=(0.05, 0.30), ood=(0.30, 0.40)), "yaw_lead": R(id=(0.10, 0.30), ood=(0.30, 0.40))}

    @dataclass
    class Params:
        offset_m: float = 0.25    #: preferred lateral offset of its own line [m] (left positive)
        yaw_lead: float = 0.25    #: turns this much earlier than the plan [rad]
        gain: float = 0.8         #: pull toward its line [1/s]

    def act(self, obs, ctx):
        u = lead(ctx)
        u[C.VY] += self.p.gain * self.p.offset_m
        u[C.WZ] += math.copysign(min(abs(u[C.WZ]), self.p.yaw_lead), u[C.WZ]) if abs(u[C.WZ]) > 0.02 else 0.0
        return _to_action(u, ctx)

    def intent(self, t: float) -> float:
        return lead_factor(t)


class Fatigued(_Model):
    name = "fatigued"
    id = "fatigued-v0"
    DIFFICULTY = "tolerance_n"
    RANGES = {"min_speed": R(id=(0.15, 0.6), ood=(0.6, 0.8), harder="low"),
              "tolerance_n": R(id=(5.0, 18.0), ood=(18.0, 26.0), harder="low",
                               by_category={"OSP": (5.0, 14.0), "SLH": (5.0, 16.0)}),
              "tau_s": R(id=(8.0, 45.0), ood=(4.0, 8.0), harder="low"),
              "drag": R(id=(0.0, 0.9), ood=(0.9, 1.0))}

    @dataclass
    class Params:
        tau_s: float = 40.0        #: fatigue time constant [s]
        min_speed: float = 0.5     #: speed fraction it decays to
        hand_drop_m: float = 0.08  #: how far its hands sink when fully tired [m]
        drag: float = 0.0          #: how much less it yields to the pull when fully tired (0: as fresh; 1: not at all)
        tolerance_n: float | None = None  #: lets go above this horizontal force at its hands [N] (None: never)
        patience_s: float = 1.0   #: ... held for this long [s]

    def act(self, obs, ctx):
        self.feel(ctx)
        u = lead(ctx)
        tired = self.tired(ctx.t)
        self.yield_gain = 1.0 - self.p.drag * tired
        u[:3] *= self.speed(ctx.t)
        u[C.LEFT.start + 2] -= self.p.hand_drop_m * tired
        u[C.RIGHT.start + 2] -= self.p.hand_drop_m * tired
        return _to_action(u, ctx)

    def tired(self, t: float) -> float:
        """How tired at ``t`` [s]: 1 − exp(−t / τ), in [0, 1)."""
        return 1.0 - math.exp(-t / self.p.tau_s)

    def speed(self, t: float) -> float:
        """Its speed's share of the nominal one, without the ramp: 1 − (1 − min_speed)·tired(t)."""
        return 1.0 - (1.0 - self.p.min_speed) * self.tired(t)

    def intent(self, t: float) -> float:
        return lead_factor(t) * self.speed(t)
