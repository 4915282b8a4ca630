"""``EnvConfig``: one dataclass holding every setting of an episode, written into every result."""
from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, is_dataclass

from hrc_bench.cognition.replan import ReplanRule
from hrc_bench.errors import UnknownNameError
from hrc_bench.task.action import ActionConfig
from hrc_bench.task.nominal import NominalConfig
from hrc_bench.task.reward import RewardConfig
from hrc_bench.world.human import HumanConfig
from hrc_bench.world.scene import PhysicsConfig


_LOWER_QP_RATE = {
    "wbc.wbc_rate": 40.0,                 # the whole-body QP at a third of its eval rate (a divisor of 120 Hz)
    "human.figure": False,                # the partner's visual figure is not posed (it changes no physics)
}
PROFILES: dict[str, dict] = {
    "eval": {},
    "train": {"physics.physics_hz": 120.0, **_LOWER_QP_RATE},   # and half the physics steps (the G1 dominates them)
    "train-v2": dict(_LOWER_QP_RATE),                           # physics stays at eval's 240 Hz
}
"""Fidelity profiles: dotted EnvConfig paths a profile sets (``wbc`` is the dict of WBCConfig overrides).
``eval`` is the leaderboard's; ``train`` and ``train-v2`` trade fidelity for speed (docs/BENCHMARKS.md gives
their speed and measured fidelity gaps: ``train``'s physics at 120 Hz costs protocol v2 most, so ``train-v2``
keeps the eval physics and lowers only the QP's rate). A record or checkpoint names its profile (``config.profile``)."""


@dataclass
class EnvConfig:
    """policy_hz: agents act at this rate [Hz] (SPEC.md: 2 Hz). g1_grasp_force / g1_break_force [N] and
    g1_break_time [s]: the G1's grasp constraint bound and break rule. collision_force_n: mean wall-contact
    normal force over a policy step [N] above which the episode fails with "collision". drop_height: the
    object counts as dropped when its CoM falls this far below its carry height [m]. release_s: the episode
    fails with "release" when the human has held the object with neither hand this long [s] (a person may
    let go and grip again within it). tilt_sample_hz: rate at
    which tilt is sampled for α̇ [Hz]. render_size: (width, height) of ``rgb_array`` frames [px].
    settle_s: physics time run after reset with zero commands so contacts settle [s]. replan: the
    cognition layer's rule; by default it replans on events only (the object strays from the path), since an
    oracle plan costs up to ~1 s of wall time."""

    policy_hz: float = 2.0
    physics: PhysicsConfig = field(default_factory=PhysicsConfig)
    wbc: dict = field(default_factory=dict)  # overrides of hrc_bench.control.wbc.WBCConfig fields
    human: HumanConfig = field(default_factory=HumanConfig)
    action: ActionConfig = field(default_factory=ActionConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    nominal: NominalConfig = field(default_factory=NominalConfig)
    replan: ReplanRule = field(default_factory=lambda: ReplanRule(period_s=None))
    g1_grasp_force: float = 300.0
    g1_grasp_stiffness: float = 2000.0
    g1_grasp_damping: float = 80.0
    g1_break_force: float = 200.0
    g1_break_time: float = 0.25
    collision_force_n: float = 40.0
    drop_height: float = 0.30
    release_s: float = 1.0
    tilt_sample_hz: float = 10.0
    render_size: tuple = (480, 360)
    settle_s: float = 0.25
    profile: str = "eval"   #: fidelity profile (PROFILES): "eval" (the leaderboard's) or "train" (faster)

    def __post_init__(self):
        if self.profile not in PROFILES:
            raise UnknownNameError("fidelity profile", self.profile, PROFILES)
        for path, value in PROFILES[self.profile].items():     # the profile sets its fields, whatever was given
            *parents, leaf = path.split(".")
            target = self
            for name in parents:
                target = getattr(target, name)
            if isinstance(target, dict):
                target[leaf] = value
            else:
                setattr(target, leaf, value)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_any(cls, cfg) -> "EnvConfig":
        """Accept an EnvConfig, None, or a (nested) dict of overrides; unknown keys raise with the valid ones."""
        if cfg is None:
            return cls()
        if isinstance(cfg, cls):
            return cfg
        return _from_dict(cls, dict(cfg))


def _from_dict(klass, d: dict):
    valid = {f.name: f for f in fields(klass)}
    kwargs = {}
    for k, v in d.items():
        if k not in valid:
            raise UnknownNameError(f"{klass.__name__} field", k, valid)
        default = klass().__getattribute__(k)
        if is_dataclass(default) and isinstance(v, dict):
            v = _from_dict(type(default), v)
        elif isinstance(default, tuple) and isinstance(v, list):
            v = tuple(v)
        kwargs[k] = v
    return klass(**kwargs)
