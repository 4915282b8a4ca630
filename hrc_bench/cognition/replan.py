"""The cognition layer as the env uses it: two agents' providers, consensus and the replanning rule.

    layer = CognitionLayer.make("oracle")                     # both agents use oracle-v0
    layer = CognitionLayer.make({"g1": "vlm", "human": "vision"})
    layer.reset(scenario, rng, views)                          # plans once
    replanned = layer.update(t, views, obj_pose)               # each policy tick
    obs_block = layer.next_anchors(obj_pose, L=5)              # (5, 3) world-frame anchors
    info["cognition"] = layer.info()

``views`` is ``{"g1": AgentView, "human": AgentView}``; each agent's provider gets its own view with the
partner's attached (``AgentView.partner``) — the exchange of compact observations between the agents.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hrc_bench import plugins
from hrc_bench.cognition.consensus import disagreement, reconcile
from hrc_bench.cognition.egomap import formation_of, perceived_walls
from hrc_bench.cognition.footprint import FormationChecker
from hrc_bench.geometry import closest_on_path
from hrc_bench.scenario import ScenarioSpec

AGENTS = ("g1", "human")


@dataclass
class ReplanRule:
    """When to replan. Any of: ``period_s`` [s] since the last plan (None: never by time); the object strays
    more than ``stray_m`` [m] from the anchor path (None: the scenario's ``corridor_half_width``); an anchor
    is reached (``on_anchor_reached``; reached = within ``reach_m`` [m], or closer to the next anchor than the
    reached one is). Besides the rule, providers that plan only inside the map the agents have seen (both
    declare ``frontier_replan_s`` [s] and report ``last_frontier_index``, e.g. ``vision-v1``) are asked again
    when the object heads for the last anchor inside that map, at most every ``frontier_replan_s``, and at
    once when it heads past it: the anchors beyond it are a straight guess at the goal ("frontier")."""

    period_s: float | None = 4.0
    stray_m: float | None = None
    on_anchor_reached: bool = False
    reach_m: float = 0.35


def _pose3(p) -> np.ndarray:
    return np.array([p.x, p.y, p.yaw] if hasattr(p, "x") else p, float)


class CognitionLayer:
    """Owns one provider per agent, the consensus step and the :class:`ReplanRule`.

    ``anchors`` (K, 3): the current consensus sequence (world frame, x [m], y [m], yaw [rad]).
    ``provider_ids``: ``{"g1": id, "human": id}``. ``sources``: which provider actually produced each
    agent's last proposal (differs from the id when the vlm fell back to vision). ``n_fallbacks``: the
    proposals of this episode that a fallback made (``sources`` not the provider's own ``source``, by default
    its id's name: ``vlm`` answered by ``vision``, ``vision-v1`` by ``vision``).
    """

    def __init__(self, providers: dict, rule: ReplanRule | None = None):
        missing = set(AGENTS) - set(providers)
        if missing:
            raise ValueError(f"CognitionLayer needs a provider for {sorted(missing)}")
        self.providers = dict(providers)
        self.rule = rule or ReplanRule()
        self.anchors = np.zeros((0, 3))
        self.index = 0
        self.n_replans = 0
        self.last_plan_t = 0.0
        self.last_reason = ""
        self.sources: dict[str, str] = {}
        self.n_fallbacks = 0
        self.scenario: ScenarioSpec | None = None
        self._origin = np.zeros(3)
        self._known: int | None = None   # anchors[:_known] lie in the map the agents have seen (frontier providers)
        self.last_disagreement_m = 0.0   #: how far apart the two agents' last proposals were [m] (consensus.disagreement)

    @classmethod
    def make(cls, spec="oracle", rule: ReplanRule | None = None, **provider_kwargs) -> "CognitionLayer":
        """From provider names (entry points of ``hrc_bench.anchor_providers``): one name for both agents
        or ``{"g1": name, "human": name}``. Raises UnknownNameError listing the registered names."""
        names = {a: spec for a in AGENTS} if isinstance(spec, str) else dict(spec)
        return cls({a: plugins.load("anchor_providers", n)(**provider_kwargs) for a, n in names.items()}, rule)

    @property
    def provider_ids(self) -> dict[str, str]:
        return {a: p.id for a, p in self.providers.items()}

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator, views: dict) -> None:
        self.scenario = scenario
        for p in self.providers.values():
            p.reset(scenario, rng)
        self.n_replans = self.n_fallbacks = 0
        self._plan(0.0, views, "reset")

    def _plan(self, t: float, views: dict, reason: str) -> None:
        vs = {a: views[a].with_partner(views[AGENTS[1 - i]]) for i, a in enumerate(AGENTS)}
        props = []
        for a in AGENTS:
            props.append(self.providers[a].propose(vs[a]))
            p = self.providers[a]
            self.sources[a] = getattr(p, "last_source", None) or p.id.split("-")[0]
            self.n_fallbacks += self.sources[a] != (getattr(p, "source", None) or p.id.split("-")[0])
        start = _pose3(vs["g1"].object_pose)
        chk = None
        if props[0].shape != props[1].shape or not np.allclose(props[0], props[1]):
            chk = FormationChecker(perceived_walls(vs.values()), formation_of(vs["g1"]))
        self.anchors = reconcile(props, start=start, checker=chk)
        self.last_disagreement_m = disagreement(props, start)
        known = [getattr(p, "last_frontier_index", None) for p in self.providers.values()
                 if getattr(p, "frontier_replan_s", None) is not None]
        self._known = min(known) if len(known) == len(self.providers) else None
        self._origin = start
        self.index = 0
        self.last_plan_t, self.last_reason = float(t), reason
        self.n_replans += 1

    def _advance(self, obj_xy: np.ndarray) -> bool:
        moved = False
        while self.index < len(self.anchors) - 1:
            a, b = self.anchors[self.index, :2], self.anchors[self.index + 1, :2]
            if np.hypot(*(obj_xy - a)) <= self.rule.reach_m or np.hypot(*(obj_xy - b)) < np.hypot(*(a - b)):
                self.index += 1
                moved = True
            else:
                break
        return moved

    def update(self, t: float, views: dict, obj_pose) -> bool:
        """Advance along the anchors and replan when the rule says so. Returns True when it replanned."""
        p = _pose3(obj_pose)
        reached = self._advance(p[:2])
        r = self.rule
        stray = r.stray_m if r.stray_m is not None else self.scenario.corridor_half_width
        path = np.vstack([self._origin[None, :2], self.anchors[:, :2]])
        reason = None
        seg, _, off = closest_on_path(path, p[:2])
        # how far along the known map the object is: the anchor it heads for, or the one whose segment it is
        # nearest to (it may pass an anchor wide of ``reach_m`` and leave the index behind)
        along = max(self.index, seg)
        if r.period_s is not None and t - self.last_plan_t >= r.period_s - 1e-9:
            reason = "period"
        elif off > stray:
            reason = "stray"
        elif r.on_anchor_reached and reached:
            reason = "anchor reached"
        elif (self._known is not None and self._known < len(self.anchors)
              and (along >= self._known        # heading past the seen map: now
                   or (along >= self._known - 1 and t - self.last_plan_t >= self._frontier_s() - 1e-9))):
            reason = "frontier"
        if reason is None:
            return False
        self._plan(t, views, reason)
        return True

    def _frontier_s(self) -> float:
        return max(float(p.frontier_replan_s) for p in self.providers.values())

    def next_anchors(self, obj_pose=None, L: int = 5) -> np.ndarray:
        """The ``L`` upcoming anchors (L, 3), world frame, padded with the last (the goal)."""
        if obj_pose is not None:
            self._advance(_pose3(obj_pose)[:2])
        a = self.anchors[self.index:self.index + L]
        if len(a) < L:
            a = np.vstack([a, np.repeat(self.anchors[-1:], L - len(a), axis=0)])
        return a.copy()

    @property
    def path(self) -> np.ndarray:
        """(K+1, 2) the anchor path: the object's position when planned, then the anchors."""
        return np.vstack([self._origin[None, :2], self.anchors[:, :2]])

    @property
    def path_yaw(self) -> np.ndarray:
        """(K+1,) the heading along ``path``."""
        return np.r_[self._origin[2], self.anchors[:, 2]]

    def info(self) -> dict:
        """JSON-serialisable summary for the env's ``info``."""
        return {"anchors": np.round(self.anchors, 4).tolist(), "anchor_index": self.index,
                "provider_ids": self.provider_ids, "sources": dict(self.sources),
                "replans": self.n_replans, "fallbacks": self.n_fallbacks, "last_replan_t": self.last_plan_t, "last_replan_reason": self.last_reason,
                "disagreement_m": round(self.last_disagreement_m, 4),
                "rule": asdict(self.rule)}
