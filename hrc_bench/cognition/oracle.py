"""``oracle-v0``: the privileged planner. It reads the scenario's walls (the full map), searches an
(x, y, yaw) lattice for the whole carrying formation, checks the result with python-fcl and spaces anchors
along it.

How it plans, per scenario (cached per provider instance, keyed by scenario id and goal):

1. Raster the walls (and everything outside the arena) at ``raster_res`` and, for each of ``n_yaw`` heading
   bins, convolve with the formation's footprint swept over the bin (±half a bin), inflated by
   ``clearance`` plus the lattice's discretisation error. That gives one configuration-space slice per
   heading: a lattice state is free when every heading of its bin is free there.
2. Build the lattice graph (``lattice_res`` in x-y; moves to the 8 neighbours, turns of one bin in place
   and while moving). Edge cost: distance × (1 + ``w_lateral``·|sin(direction − heading)|) (moving the
   formation sideways is dearer than along its axis) + ``w_turn``·|Δyaw|, times a clearance penalty near
   obstacles. One Dijkstra from the goal states (goal yaw bins only when ``goal_yaw_tol`` is set) gives
   the cost-to-go of every state, so a replan from anywhere is a walk down the predecessor tree.
3. Per plan: snap the current pose to the nearest reachable state, walk to the goal, shortcut the path —
   a shortcut is taken only if it stays free in the raster with no less clearance than the lattice path
   had, *and* the python-fcl sweep of the formation (:class:`FormationChecker`) finds no contact —, end at
   the exact goal pose, and space anchors at most ``spacing`` apart (turns count ``YAW_WEIGHT`` m/rad).
   Consecutive anchors are joined by the same straight/shortest-arc interpolation the check used, so the
   anchor sequence itself is the collision-free path.
"""
from __future__ import annotations

import collections
import math
from dataclasses import dataclass

import numpy as np

from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.footprint import Formation, FormationChecker, wrap
from hrc_bench.cognition.lattice import LatticeConfig, LatticeSpace, lattice_step
from hrc_bench.cognition.paths import ANCHOR_SPACING, YAW_WEIGHT, densify
from hrc_bench.errors import HRCError
from hrc_bench.scenario import ScenarioSpec


class NoPathFound(HRCError, RuntimeError):
    """The oracle found no collision-free path for the formation from the object's pose to the goal."""


@dataclass
class OracleConfig(LatticeConfig):
    """Settings of :class:`OracleProvider`: the lattice search's (:class:`LatticeConfig`, whose defaults are
    the oracle's) and these; the defaults are the benchmark's."""

    comfort: float = 0.25              #: shortcuts keep min(comfort, the lattice path's) clearance [m]
    spacing: float = ANCHOR_SPACING    #: anchor spacing [m]


class _Map:
    """The per-scenario search data: the scenario's walls and arena rastered, their lattice C-space
    (:class:`~hrc_bench.cognition.lattice.LatticeSpace`) and the cost-to-go tree from the goal states."""

    def __init__(self, spec: ScenarioSpec, cfg: OracleConfig):
        self.cfg = cfg
        form = Formation.from_scenario(spec)
        lattice_step(cfg)
        res = cfg.raster_res
        x0, x1, y0, y1 = spec.arena
        pad = math.ceil((form.radius + 0.3) / cfg.lattice_res) * cfg.lattice_res
        ox, oy = x0 - pad, y0 - pad
        W = int(round((x1 - x0 + 2 * pad) / res)) + 1
        H = int(round((y1 - y0 + 2 * pad) / res)) + 1
        obst = np.ones((H, W), np.uint8)
        p0, p1 = np.column_stack([(np.array([x0, x1]) - ox) / res, (np.array([y0, y1]) - oy) / res])
        obst[int(math.ceil(p0[1])):int(math.floor(p1[1])) + 1, int(math.ceil(p0[0])):int(math.floor(p1[0])) + 1] = 0
        half_px = res / math.sqrt(2)  # a pixel centre is this close to any point of its pixel
        # Exact rasterisation: a pixel is an obstacle when its centre lies in a wall grown by half_px, so
        # every pixel a wall touches is marked.
        cx = ox + np.arange(W) * res
        cy = oy + np.arange(H) * res
        X, Y = np.meshgrid(cx, cy)
        for w in spec.walls:
            c, s_ = math.cos(w.yaw), math.sin(w.yaw)
            dx, dy = X - w.center[0], Y - w.center[1]
            lx, ly = dx * c + dy * s_, -dx * s_ + dy * c
            obst[(np.abs(lx) <= w.size[0] / 2 + half_px) & (np.abs(ly) <= w.size[1] / 2 + half_px)] = 1
        self.space = LatticeSpace(obst, (ox, oy), form, cfg)
        self.goal_nodes = goal_nodes(self.space, spec)
        self.dist, self.pred = self.space.search(self.goal_nodes)

    def nearest_reachable(self, pose) -> int | None:
        return self.space.nearest(pose, np.isfinite(self.dist))

    def walk(self, node: int) -> list[int]:
        return self.space.walk(self.pred, node)


def goal_nodes(space: LatticeSpace, spec: ScenarioSpec, required: bool = True) -> np.ndarray:
    """The free lattice states of ``space`` that count as the goal: within 0.15 m of its position (else
    0.25 m, else 0.8 × ``goal_pos_tol``), at a heading within half ``goal_yaw_tol`` of its yaw when the
    scenario has one. Raises NoPathFound when there is none (``required``), else returns an empty array."""
    g = spec.goal
    nb = space.shape[0]
    X, Y = space.node_xy()
    d = np.hypot(X - g.x, Y - g.y)
    if spec.goal_yaw_tol is None:
        bins = np.arange(nb)
    else:
        err = np.abs(wrap(space.yaws - g.yaw))
        bins = np.flatnonzero(err <= max(min(spec.goal_yaw_tol / 2, math.pi), err.min() + 1e-9))
    for r in (0.15, 0.25, spec.goal_pos_tol * 0.8):
        mask = np.zeros(space.shape, bool)
        mask[bins] = d[None] <= max(r, d.min() + 1e-9)
        nodes = np.flatnonzero(mask & space.lat_free)
        if len(nodes):
            return nodes
    if required:
        raise NoPathFound(f"{spec.id}: every lattice state near the goal collides")
    return np.zeros(0, int)


_MAP_CACHE: "collections.OrderedDict[tuple, _Map]" = collections.OrderedDict()
_MAP_CACHE_SIZE = 4


def _shared_map(spec: ScenarioSpec, config: "OracleConfig") -> "_Map":
    """One C-space map per (scenario, config) in a process, shared by every provider instance (the two
    agents' providers of an env would otherwise each hold ~50 MB). A bounded cache of a pure function of its
    arguments, so it changes no result; the config is keyed by its repr (it is not hashable)."""
    key = (spec, repr(config))
    if key in _MAP_CACHE:
        _MAP_CACHE.move_to_end(key)
    else:
        _MAP_CACHE[key] = _Map(spec, config)
        while len(_MAP_CACHE) > _MAP_CACHE_SIZE:
            _MAP_CACHE.popitem(last=False)
    return _MAP_CACHE[key]


class OracleProvider:
    """The privileged planner (see the module docstring). ``id = "oracle-v0"``."""

    id = "oracle-v0"

    def __init__(self, config: OracleConfig | None = None, **kwargs):
        self.config = config or OracleConfig(**kwargs)
        self._maps: dict = {}
        self._plans: dict = {}
        self._checkers: dict = {}
        self.scenario: ScenarioSpec | None = None

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        self.scenario = scenario

    def checker(self, spec: ScenarioSpec) -> FormationChecker:
        """The exact (python-fcl) check against the scenario's walls and arena, no margin."""
        if spec.id not in self._checkers:
            self._checkers[spec.id] = FormationChecker(spec.walls, Formation.from_scenario(spec), arena=spec.arena)
        return self._checkers[spec.id]

    def _map(self, spec: ScenarioSpec) -> _Map:
        key = (spec.id, spec.goal)
        if key not in self._maps:
            self._maps[key] = _shared_map(spec, self.config)
        return self._maps[key]

    def propose(self, view: AgentView) -> np.ndarray:
        return self.plan(view.scenario, view.object_pose)

    def plan(self, spec: ScenarioSpec, pose) -> np.ndarray:
        """(K, 3) anchors from the planar object ``pose`` (Pose2D or (x, y, yaw)) to ``spec.goal``.

        Raises:
            NoPathFound: no lattice state near ``pose`` reaches the goal.
        """
        start = np.array([pose.x, pose.y, pose.yaw] if hasattr(pose, "x") else pose, float)
        m = self._map(spec)
        node = m.nearest_reachable(start)
        if node is None:
            raise NoPathFound(f"{spec.id}: no reachable lattice state near the object pose {start.round(2)}")
        # keyed by the exact start pose: a plan must not depend on which episodes ran before (determinism)
        key = (spec.id, spec.goal, node, tuple(np.round(start, 9)))
        if key not in self._plans:
            self._plans[key] = self._plan(spec, m, start, node)
        return self._plans[key].copy()

    def _plan(self, spec, m: _Map, start, node) -> np.ndarray:
        g = spec.goal
        nodes = m.walk(node)
        path = [start] + [m.space.node_pose(n) for n in nodes]
        last = path[-1]
        goal = np.array([g.x, g.y, g.yaw if spec.goal_yaw_tol is not None else last[2]])
        path.append(goal)
        path = np.array(path)
        return densify(self._shortcut(m, self.checker(spec), path), self.config.spacing, YAW_WEIGHT)

    def _shortcut(self, m: _Map, chk: FormationChecker, path: np.ndarray) -> np.ndarray:
        return m.space.shortcut(path, self.config.comfort, chk.segment_free)
