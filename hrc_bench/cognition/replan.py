"""The cognition layer as the env uses it: two agents' providers, consensus, and the replanning rule."""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from hrc_bench import plugins
from hrc_bench.cognition.base import AgentView


@dataclass
class ReplanRule:
    """Replan every ``period_s`` [s] (0: never on a timer) and whenever the object strays more than
    ``stray_m`` [m] from the current anchor path."""

    period_s: float = 0.0
    stray_m: float = 0.8

    def to_dict(self):
        return asdict(self)


def reconcile(proposals: list[np.ndarray]) -> np.ndarray:
    """Deterministic consensus: resample each (K_i, 3) proposal to the longest one's count by arc length and
    average position and (circularly) yaw."""
    if len(proposals) == 1:
        return np.asarray(proposals[0], float)
    n = max(len(p) for p in proposals)
    res = []
    for prop in proposals:
        prop = np.asarray(prop, float)
        seg = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(prop[:, :2], axis=0), axis=1))]
        s = np.linspace(0.0, seg[-1], n) if seg[-1] > 0 else np.zeros(n)
        xy = np.column_stack([np.interp(s, seg, prop[:, 0]), np.interp(s, seg, prop[:, 1])])
        yaw = np.unwrap(prop[:, 2])
        res.append(np.column_stack([xy, np.interp(s, seg, yaw)]))
    arr = np.stack(res)
    yaw = np.arctan2(np.sin(arr[:, :, 2]).mean(0), np.cos(arr[:, :, 2]).mean(0))
    return np.column_stack([arr[:, :, :2].mean(0), yaw])


class CognitionLayer:
    def __init__(self, provider: str, rule: ReplanRule | None = None, **provider_kwargs):
        factory = plugins.load("anchor_providers", provider)
        self.providers = {a: factory(**provider_kwargs) for a in ("g1", "human")}
        self.rule = rule or ReplanRule()

    @property
    def provider_ids(self) -> dict[str, str]:
        return {a: getattr(p, "last_source", p.id) for a, p in self.providers.items()}

    def reset(self, scenario, rng: np.random.Generator, views: dict[str, AgentView]) -> None:
        for prov in self.providers.values():
            prov.reset(scenario, rng)
        self._plan(0.0, views)

    def _plan(self, t: float, views: dict[str, AgentView]) -> None:
        props = [self.providers[a].propose(views[a]) for a in ("g1", "human")]
        self.anchors = reconcile(props)
        o = views["g1"].object_pose
        self.path = np.vstack([[o.x, o.y], self.anchors[:, :2]])
        self.path_yaw = np.r_[o.yaw, self.anchors[:, 2]]
        self.t_plan = t

    def update(self, t: float, views: dict[str, AgentView], obj_xy: np.ndarray) -> bool:
        """Replan if the rule says so; True when the anchors changed."""
        from hrc_bench.task.nominal import closest_on_path
        due = self.rule.period_s > 0 and t - self.t_plan >= self.rule.period_s
        stray = closest_on_path(self.path, obj_xy)[2] > self.rule.stray_m
        if due or stray:
            self._plan(t, views)
            return True
        return False

    def next_anchors(self, obj_xy: np.ndarray, L: int = 5) -> np.ndarray:
        """(L, 2) the next L anchors ahead of the object on the path, padded with the last one."""
        from hrc_bench.task.nominal import closest_on_path
        i, _, _ = closest_on_path(self.path, obj_xy)
        ahead = self.path[i + 1:]
        if len(ahead) < L:
            ahead = np.vstack([ahead, np.repeat(self.path[-1:], L - len(ahead), axis=0)])
        return ahead[:L]
