"""The scenario spec: everything that defines one benchmark scenario, as plain frozen data.

A scenario is content, not code: the nine built-in ones live in ``envs/`` (importable as
``hrc_bench_envs``) and register through the ``hrc_bench.scenarios`` entry-point group, exactly as a
third-party scenario would. The engine reads a :class:`ScenarioSpec` and builds the world from it.

Frames and units: the world frame is z-up, metres, radians. The object frame has its origin at the
object's centre of mass, x along the object's long axis, z up. Planar poses are ``(x [m], y [m], yaw [rad])``.
"""
from __future__ import annotations

import math
import re
from dataclasses import asdict, dataclass, field

CATEGORIES = {"OSP": "orientation-sensitive pushing", "SCT": "spatially-confined transport",
              "SLH": "super-long object handling"}
OBJECT_KINDS = ("cart", "box", "long")
ID_PATTERN = re.compile(r"^HRC-(S[0-9]{2})-v([0-9]+)$")


@dataclass(frozen=True)
class Pose2D:
    """Planar pose: x [m], y [m], yaw [rad] (counter-clockwise from world +x)."""

    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class Wall:
    """A static box obstacle: centre (x, y) [m], full size (lx, ly) [m] before rotating by yaw [rad]."""

    center: tuple[float, float]
    size: tuple[float, float]
    height: float = 1.2
    yaw: float = 0.0


@dataclass(frozen=True)
class ObjectSpec:
    """The transported object.

    kind: ``cart`` (caster-mounted, pushed on the floor), ``box`` (carried box/table) or ``long`` (~3 m).
    size: full extents (lx, ly, lz) [m] in the object frame; x is the long axis.
    mass: [kg]. carry_height: height of the CoM above the floor at the start [m] (for a cart, where it rolls).
    floor_friction: Coulomb friction against the floor (a cart's casters are modelled as low friction).
    """

    kind: str
    size: tuple[float, float, float]
    mass: float
    carry_height: float
    floor_friction: float = 0.6

    @property
    def carried(self) -> bool:
        """True when the object is lifted off the floor (tilt is defined); False for a pushed cart."""
        return self.kind != "cart"


@dataclass(frozen=True)
class Placement:
    """Where an agent stands relative to the object at the start, in the object frame.

    base: (x, y) of the agent's base [m] in the object frame. yaw: the agent's heading relative to the
    object's yaw [rad]. grasp_left / grasp_right: the hand points on the object, (x, y, z) [m] object frame.
    """

    base: tuple[float, float]
    yaw: float
    grasp_left: tuple[float, float, float]
    grasp_right: tuple[float, float, float]


@dataclass(frozen=True)
class ScenarioSpec:
    """One benchmark scenario (versioned id ``HRC-Sxy-vN``). See SPEC.md §6 and ``envs/README.md``.

    Success is geometric: the object's CoM within ``goal_pos_tol`` [m] of ``goal`` (and its yaw within
    ``goal_yaw_tol`` [rad] when that is not None), the object upright, both agents still holding it.
    """

    id: str
    category: str
    name: str
    description: str
    object: ObjectSpec
    start: Pose2D
    goal: Pose2D
    goal_pos_tol: float
    goal_yaw_tol: float | None
    time_limit: float
    g1: Placement
    human: Placement
    walls: tuple[Wall, ...] = ()
    arena: tuple[float, float, float, float] = (-6.0, 6.0, -6.0, 6.0)  # xmin, xmax, ymin, ymax [m]
    tilt_limit_deg: float = 20.0
    corridor_half_width: float = 0.6  # δ of the reward's progress corridor [m]
    start_jitter: tuple[float, float, float] = (0.05, 0.05, math.radians(3.0))  # ±dx, ±dy [m], ±dyaw [rad]
    yaw_matters: bool = field(default=False)
    partner_shift: float = 0.0
    """Protocol v2's calibration of this scenario, in (-1, 1): every partner model's difficulty draw is moved
    this far toward the hard end of its range here (negative: toward the easy end), within the range the
    model declares for this scenario's category (hrc_bench/humans/splits.py ``difficulty_shift``;
    docs/PARTNERS.md). Protocol v1 does not read it."""

    def __post_init__(self):
        m = ID_PATTERN.match(self.id)
        if not m:
            raise ValueError(f"scenario id {self.id!r} must look like 'HRC-S11-v0'")
        if self.category not in CATEGORIES:
            raise ValueError(f"category {self.category!r} not in {sorted(CATEGORIES)}")
        if self.object.kind not in OBJECT_KINDS:
            raise ValueError(f"object kind {self.object.kind!r} not in {OBJECT_KINDS}")
        if self.time_limit <= 0 or self.goal_pos_tol <= 0:
            raise ValueError("time_limit and goal_pos_tol must be positive")
        if not -1.0 < self.partner_shift < 1.0:
            raise ValueError(f"partner_shift must lie in (-1, 1), got {self.partner_shift}")

    @property
    def code(self) -> str:
        """Short code, e.g. ``"S33"``."""
        return ID_PATTERN.match(self.id).group(1)

    @property
    def version(self) -> int:
        return int(ID_PATTERN.match(self.id).group(2))

    def to_dict(self) -> dict:
        """JSON-serialisable form, written into every result."""
        return asdict(self)

    def start_pose(self, rng, perturbation=None) -> Pose2D:
        """The object's start in one episode: ``start`` moved by ``perturbation`` (dx [m], dy [m], dyaw [rad]),
        or else by offsets drawn uniformly within ±``start_jitter`` from ``rng`` (a numpy Generator; three
        draws, dx first)."""
        if perturbation is not None:
            dx, dy, dyaw = (float(v) for v in perturbation)
        else:
            jx, jy, jyaw = self.start_jitter
            dx, dy, dyaw = rng.uniform(-jx, jx), rng.uniform(-jy, jy), rng.uniform(-jyaw, jyaw)
        return Pose2D(self.start.x + dx, self.start.y + dy, self.start.yaw + dyaw)


def load_scenario(scenario_id: str) -> ScenarioSpec:
    """The registered scenario ``scenario_id`` (entry-point group ``hrc_bench.scenarios``: a spec or a
    callable returning one). Raises UnknownNameError listing the registered ids."""
    from hrc_bench import plugins
    spec = plugins.load("scenarios", scenario_id)
    return spec() if callable(spec) else spec
