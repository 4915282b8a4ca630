"""The partner-model interface (entry-point group ``hrc_bench.humans``).

A partner model drives the human from what the human can sense: its own 210-value observation and the
force it feels at its hands. It returns the human's action a ∈ [-1, 1]^11 (the same residual semantics as
the G1, SPEC.md §3: u = u_base + M·a), so a scripted partner and a learned MARL policy are interchangeable.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from hrc_bench.scenario import ScenarioSpec


@dataclass(frozen=True)
class PartnerContext:
    """What a partner model may use besides its observation, at one policy step.

    t: time since reset [s]. dt: policy period [s].
    u_base: (11,) the nominal command the human would follow with a = 0 (physical units, control/command.py).
    scale: (11,) the diagonal of M, so a = (u_wanted − u_base) / scale.
    hand_force: (2, 3) force the object exerts on the left/right hand [N], world frame, averaged over the
        last policy period.
    heading: the human's yaw [rad] (to rotate hand_force into its own frame).
    internal_force: how hard the G1 and the human push (> 0) or pull (< 0) against each other through the
        object [N], averaged over the last policy period (task/team.py ``internal_force``: the part of the
        two agents' forces that moves nothing; the effort of moving the object is not in it).
    """

    t: float
    dt: float
    u_base: np.ndarray
    scale: np.ndarray
    hand_force: np.ndarray
    heading: float
    internal_force: float = 0.0


@dataclass(frozen=True)
class ParamRange:
    """Where protocol v2 draws one partner parameter from, per split (units: the parameter's own).

    id: ``(lo, hi)`` for the ``train`` and ``test-id`` splits (in distribution; they differ in seeds only).
    ood: ``(lo, hi)`` for ``test-ood``, disjoint from ``id`` (it may touch it at one end).
    harder: ``"high"`` or ``"low"``: which end of the range makes the partner harder to work with; the
        difficulty parameter of a model (its ``DIFFICULTY``) is drawn stratified in that order.
    width: for a tuple-valued parameter (a duration range), a draw x becomes ``(x, x + width)``.
    by_category: ``{category: (lo, hi)}``, the ``id`` range on scenarios of that category (OSP, SCT, SLH),
        a part of ``id``: where the parameter's difficulty lies for that kind of object (a follower is
        easier to lead when the load is carried than when it is pushed). ``ood`` is the same everywhere.
    """

    id: tuple[float, float]
    ood: tuple[float, float]
    harder: str = "high"
    width: float | None = None
    by_category: dict = field(default_factory=dict)

    def __post_init__(self):
        for name, (lo, hi) in (("id", self.id), ("ood", self.ood)):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError(f"ParamRange.{name} must be finite with lo < hi, got {(lo, hi)}")
        if self.ood[0] < self.id[1] and self.id[0] < self.ood[1]:
            raise ValueError(f"ParamRange: ood {self.ood} overlaps id {self.id}")
        if self.harder not in ("high", "low"):
            raise ValueError(f"ParamRange.harder must be 'high' or 'low', got {self.harder!r}")
        for cat, (lo, hi) in self.by_category.items():
            if not (self.id[0] <= lo < hi <= self.id[1]):
                raise ValueError(f"ParamRange.by_category[{cat!r}] = {(lo, hi)} must be a part of id {self.id}")

    def interval(self, ood: bool = False, stratum: int | None = None, strata: int = 1,
                 shift: float = 0.0, category: str | None = None) -> tuple[float, float]:
        """The interval a draw comes from: the id range (``by_category``'s for ``category`` where it has one)
        or the ood range, or its ``stratum``-th of ``strata`` equal parts counted from the easy end (stratum
        0 = easiest).

        shift: in (-1, 1), moves the draws within the range before it is cut into strata: ``shift`` > 0
            keeps its hardest ``1 - shift`` (0.4: the hardest 60 %), ``shift`` < 0 its easiest ``1 + shift``;
            the draw never leaves the declared range (protocol v2's calibration per scenario and category,
            :func:`hrc_bench.humans.splits.difficulty_shift`)."""
        lo, hi = self.ood if ood else self.by_category.get(category, self.id)
        if not -1.0 < shift < 1.0:
            raise ValueError(f"ParamRange shift must lie in (-1, 1), got {shift}")
        cut = abs(shift) * (hi - lo)
        if (shift > 0) == (self.harder == "high"):    # keep the upper part
            lo = lo + cut
        else:                                          # keep the lower part
            hi = hi - cut
        if stratum is None:
            return lo, hi
        if not 0 <= stratum < strata:
            raise ValueError(f"stratum {stratum} not in [0, {strata})")
        k = stratum if self.harder == "high" else strata - 1 - stratum
        w = (hi - lo) / strata
        return lo + k * w, lo + (k + 1) * w

    def draw(self, rng: np.random.Generator, ood: bool = False, stratum: int | None = None, strata: int = 1,
             shift: float = 0.0, category: str | None = None):
        """One value (rounded to 4 decimals), or ``(x, x + width)`` for a tuple-valued parameter."""
        x = round(float(rng.uniform(*self.interval(ood, stratum, strata, shift, category))), 4)
        return (x, round(x + self.width, 4)) if self.width is not None else x


class ForceTolerance:
    """How hard a person lets itself be pushed or pulled through the object by its partner before it lets go.

    The felt force is the internal force of the two agents' grip (``PartnerContext.internal_force``, the
    mean over the last policy period, either sign): the part of the forces that moves nothing, so the
    effort of pushing a cart or turning a load is not counted, only the G1 pushing or pulling against the
    person. Held above ``limit_n`` [N] for ``patience_s`` [s] in a row, the person lets go for good:
    :meth:`feel` returns False, the model's ``grip``, and the episode fails (a carried object drops; a
    pushed cart ends in "release", task/transport.py). ``limit_n = None`` never lets go (the v1 partners).
    """

    def __init__(self, limit_n: float | None, patience_s: float):
        self.limit_n, self.patience_s = limit_n, float(patience_s)
        self.reset()

    def reset(self) -> None:
        self.over_s, self.let_go = 0.0, False

    def restart(self) -> None:
        """Start counting the time over the limit again (a person that stopped resisting for a while)."""
        self.over_s = 0.0

    def feel(self, ctx: PartnerContext) -> bool | None:
        """Count this policy period; None while it holds on (the grip stays as it is), False once it lets go."""
        if self.limit_n is None or self.let_go:
            return False if self.let_go else None
        self.over_s = self.over_s + ctx.dt if abs(ctx.internal_force) > self.limit_n else 0.0
        self.let_go = self.over_s >= self.patience_s - 1e-9
        return False if self.let_go else None


class PartnerModel(Protocol):
    """A scripted (or learned) human partner. Deterministic given the rng passed to ``reset``."""

    id: str                      #: versioned id, e.g. "follower-v0"
    params: dict                 #: its parameters, JSON-serialisable, recorded in every result
    # Optional: ``yield_gain`` (float in [0, 1], read after each act): how much the body yields to the force
    # at its hands this step (world/human.py's admittance): 1 as usual, 0 plants its feet. Default 1.
    # Optional: ``grip`` (None, False or True, read after each act): False lets go of the object, True grips
    # it again with each hand near its handle (HumanBody.set_grip); None or absent changes nothing.
    # Optional: ``INTERACTIVE = True`` (class attribute): driven from outside (a person, humans/person.py), so
    # left out of the behaviour digest's canonical rollouts and of every split.
    # Optional, for protocol v2 (hrc_bench.humans.splits): class attributes
    #   RANGES: dict[str, ParamRange]   where each parameter is drawn from, per split
    #   DIFFICULTY: str                 the key of RANGES that sets how hard the partner is
    # A model that declares RANGES takes part in the train / test-id / test-ood splits with no engine edit.
    # Optional: ``intent(t: float) -> float | None``: the share of the nominal velocity (u_base's v_x, v_y, ω)
    # it means to walk at over the policy period starting at ``t`` [s] (its next act()), or None when that
    # depends on what it will feel (a follower). Privileged: only a reference row reads it
    # (env/readout.py ``privileged_state``), never a contestant's observation.
    # Optional: ``velocity_ahead() -> np.ndarray | None``: the (3,) [v_x, v_y, ω] [m/s, rad/s] its next act()
    # adds to the plan's command beyond ``intent``, in its own heading frame (a noisy partner's velocity noise,
    # drawn from a copy of its rng), or None. Privileged, like ``intent``; reading it changes nothing.

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        """Start an episode of ``scenario``; draw any randomness from ``rng`` only."""

    def act(self, obs: np.ndarray, ctx: PartnerContext) -> np.ndarray:
        """Return the human's action a, shape (11,), values in [-1, 1]."""


def make_partner(name: str, params: dict | None = None) -> PartnerModel:
    """The registered partner model ``name`` (group ``hrc_bench.humans``) built with ``params``. Raises
    UnknownNameError listing the registered names, or, for a parameter it does not take, its valid ones."""
    import dataclasses

    from hrc_bench import plugins
    from hrc_bench.errors import UnknownNameError
    factory = plugins.load("humans", name)
    try:
        return factory(**(params or {}))
    except TypeError as exc:
        valid = [f.name for f in dataclasses.fields(factory.Params)] if hasattr(factory, "Params") else []
        raise UnknownNameError(f"parameter of partner {name!r}", str(exc), valid) from exc


def is_interactive(name: str | None) -> bool:
    """Whether the registered partner model ``name`` is driven from outside (``INTERACTIVE = True``, e.g. a
    person at the keyboard): left out of the canonical rollouts, the splits and the board. False for None or a
    name that does not load (an unknown or broken plugin is reported elsewhere)."""
    if not name:
        return False
    from hrc_bench import plugins
    try:
        return bool(getattr(plugins.load("humans", name), "INTERACTIVE", False))
    except Exception:
        return False
