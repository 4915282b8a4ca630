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

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.footprint import Formation, FormationChecker, interpolate, wall_corners, wrap
from hrc_bench.cognition.paths import ANCHOR_SPACING, YAW_WEIGHT, densify
from hrc_bench.errors import HRCError
from hrc_bench.scenario import ScenarioSpec, Wall


class NoPathFound(HRCError, RuntimeError):
    """The oracle found no collision-free path for the formation from the object's pose to the goal."""


@dataclass
class OracleConfig:
    """Settings of :class:`OracleProvider`; the defaults are the benchmark's."""

    lattice_res: float = 0.10          #: lattice spacing in x and y [m]
    n_yaw: int = 48                    #: heading bins (7.5°)
    raster_res: float = 0.05           #: C-space raster resolution [m]; lattice_res = an even multiple
    clearance: float = 0.03            #: extra free space kept round the formation [m]
    w_lateral: float = 1.0             #: extra cost factor for moving across the object's axis
    w_turn: float = 0.6                #: cost of turning [m/rad]
    w_clear: float = 1.0               #: clearance penalty weight
    clear_d0: float = 0.30             #: penalty fades out this far from C-obstacles [m]
    comfort: float = 0.25              #: shortcuts keep min(comfort, the lattice path's) clearance [m]
    spacing: float = ANCHOR_SPACING    #: anchor spacing [m]


class _Map:
    """The per-scenario search data: C-space slices, their clearance, and the cost-to-go tree."""

    def __init__(self, spec: ScenarioSpec, cfg: OracleConfig):
        self.cfg = cfg
        form = Formation.from_scenario(spec)
        step = int(round(cfg.lattice_res / cfg.raster_res))
        if step < 2 or step % 2 or abs(step * cfg.raster_res - cfg.lattice_res) > 1e-9:
            raise ValueError(f"lattice_res ({cfg.lattice_res}) must be an even multiple of raster_res "
                             f"({cfg.raster_res})")
        res = cfg.raster_res
        x0, x1, y0, y1 = spec.arena
        pad = math.ceil((form.radius + 0.3) / cfg.lattice_res) * cfg.lattice_res
        self.ox, self.oy, self.res, self.step = x0 - pad, y0 - pad, res, step
        W = int(round((x1 - x0 + 2 * pad) / res)) + 1
        H = int(round((y1 - y0 + 2 * pad) / res)) + 1
        obst = np.ones((H, W), np.uint8)
        p0, p1 = self.to_px(np.array([[x0, y0], [x1, y1]]))
        obst[int(math.ceil(p0[1])):int(math.floor(p1[1])) + 1, int(math.ceil(p0[0])):int(math.floor(p1[0])) + 1] = 0
        half_px = res / math.sqrt(2)  # a pixel centre is this close to any point of its pixel
        # Exact rasterisation: a pixel is an obstacle when its centre lies in a wall grown by half_px, so
        # every pixel a wall touches is marked.
        cx = self.ox + np.arange(W) * res
        cy = self.oy + np.arange(H) * res
        X, Y = np.meshgrid(cx, cy)
        for w in spec.walls:
            c, s_ = math.cos(w.yaw), math.sin(w.yaw)
            dx, dy = X - w.center[0], Y - w.center[1]
            lx, ly = dx * c + dy * s_, -dx * s_ + dy * c
            obst[(np.abs(lx) <= w.size[0] / 2 + half_px) & (np.abs(ly) <= w.size[1] / 2 + half_px)] = 1
        # Inflation of the footprint kernel: pixel sampling (half_px), the lattice motion between checked
        # pixels (edges are checked at both ends and at their raster midpoint: ≤ half_px away), the
        # sampling of headings within a slice, and the requested clearance.
        # Headings: 2·n_yaw slices, each the footprint swept over ±1/4 bin. Slice 2b holds the states of
        # bin b; slice 2b+1 (between bins b and b+1) is checked at the midpoint of a turning move.
        n_sl = 2 * cfg.n_yaw
        dsl = 2 * math.pi / n_sl
        n_sub = 5
        infl = cfg.clearance + 2 * half_px + form.radius * (dsl / (n_sub - 1)) / 2
        kf = form.inflated(infl)
        kr = int(math.ceil(kf.radius / res)) + 2
        self.yaws = np.arange(cfg.n_yaw) * (2 * dsl)
        self.slice_yaws = np.arange(n_sl) * dsl
        self.free, self.clear = [], []
        obst_f = obst.astype(np.float32)
        off = np.arange(-kr, kr + 1) * res
        KX, KY = np.meshgrid(off, off)
        kpts = np.column_stack([KX.ravel(), KY.ravel()])
        for th in self.slice_yaws:
            k = np.zeros(len(kpts), bool)
            for t in th + np.linspace(-dsl / 2, dsl / 2, n_sub):
                k |= kf.contains((0.0, 0.0, t), kpts)
            k = k.reshape(KX.shape).astype(np.float32)
            c = cv2.filter2D(obst_f, -1, k, anchor=(kr, kr), borderType=cv2.BORDER_CONSTANT)
            free = (c < 0.5).astype(np.uint8)
            self.free.append(free)
            self.clear.append(cv2.distanceTransform(free, cv2.DIST_L2, 3) * res)
        self.free = np.stack(self.free).astype(bool)  # (2·n_yaw, H, W) raster C-space
        self.clear = np.stack(self.clear)             # (2·n_yaw, H, W) distance to the nearest C-obstacle [m]
        # lattice = every `step`-th pixel of the even slices
        self.lat_free = self.free[0::2, ::step, ::step]
        self.lat_clear = self.clear[0::2, ::step, ::step]
        self.shape = self.lat_free.shape
        self.goal_nodes = self._goal_nodes(spec)
        self.dist, self.pred = self._search()

    # --- coordinates -------------------------------------------------------------------------------
    def to_px(self, xy: np.ndarray) -> np.ndarray:
        """World (n, 2) → raster pixel (col, row) floats."""
        return np.column_stack([(xy[:, 0] - self.ox) / self.res, (xy[:, 1] - self.oy) / self.res])

    def node_pose(self, node: int) -> np.ndarray:
        b, j, i = np.unravel_index(node, self.shape)
        lr = self.cfg.lattice_res
        return np.array([self.ox + i * lr, self.oy + j * lr, wrap(self.yaws[b])])

    def _goal_nodes(self, spec: ScenarioSpec) -> np.ndarray:
        g, cfg = spec.goal, self.cfg
        nb, nj, ni = self.shape
        jj, ii = np.mgrid[0:nj, 0:ni]
        d = np.hypot(self.ox + ii * cfg.lattice_res - g.x, self.oy + jj * cfg.lattice_res - g.y)
        if spec.goal_yaw_tol is None:
            bins = np.arange(nb)
        else:
            err = np.abs(wrap(self.yaws - g.yaw))
            bins = np.flatnonzero(err <= max(min(spec.goal_yaw_tol / 2, math.pi), err.min() + 1e-9))
        for r in (0.15, 0.25, spec.goal_pos_tol * 0.8):
            mask = np.zeros(self.shape, bool)
            mask[bins] = d[None] <= max(r, d.min() + 1e-9)
            nodes = np.flatnonzero(mask & self.lat_free)
            if len(nodes):
                return nodes
        raise NoPathFound(f"{spec.id}: every lattice state near the goal collides")

    def _search(self):
        cfg = self.cfg
        nb, nj, ni = self.shape
        ids = np.arange(nb * nj * ni, dtype=np.int32).reshape(self.shape)  # int32: halves the peak memory of the edge lists
        pen = cfg.w_clear * np.clip(1 - self.lat_clear / cfg.clear_d0, 0, 1)
        dyaw = 2 * math.pi / nb
        rows, cols, costs = [], [], []
        moves = [(di, dj, db) for db in (-1, 0, 1) for dj in (-1, 0, 1) for di in (-1, 0, 1)
                 if (db, dj, di) > (0, 0, 0)]  # half of the 26 neighbours (undirected graph)
        h = self.step // 2
        for di, dj, db in moves:
            si = slice(max(0, -di), ni - max(0, di))
            sj = slice(max(0, -dj), nj - max(0, dj))
            a_free = self.lat_free[:, sj, si]
            b_free = np.roll(self.lat_free, -db, axis=0)[:, _shift(sj, dj), _shift(si, di)]
            # the raster midpoint of the move, in the slice between the two bins (db = 0: the bin's own)
            mid = np.roll(self.free, (-db, -dj * h, -di * h), axis=(0, 1, 2))[0::2, ::self.step, ::self.step]
            ok = a_free & b_free & mid[:, sj, si]
            if not ok.any():
                continue
            a = ids[:, sj, si][ok]
            b = np.roll(ids, -db, axis=0)[:, _shift(sj, dj), _shift(si, di)][ok]
            pa = pen[:, sj, si][ok]
            pb = np.roll(pen, -db, axis=0)[:, _shift(sj, dj), _shift(si, di)][ok]
            heading = self.yaws[np.unravel_index(a, self.shape)[0]] + db * dyaw / 2
            dist = math.hypot(di, dj) * cfg.lattice_res
            c = np.full(a.shape, cfg.w_turn * abs(db) * dyaw)
            if dist:
                c = c + dist * (1 + cfg.w_lateral * np.abs(np.sin(math.atan2(dj, di) - heading)))
            rows.append(a)
            cols.append(b)
            costs.append(c * (1 + (pa + pb) / 2))
        n = nb * nj * ni
        graph = coo_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(n, n)).tocsr()
        dist, pred, _ = dijkstra(graph, directed=False, indices=self.goal_nodes, min_only=True,
                                 return_predecessors=True)
        return dist, pred

    # --- queries -----------------------------------------------------------------------------------
    def nearest_reachable(self, pose) -> int | None:
        cfg = self.cfg
        nb, nj, ni = self.shape
        fi, fj = (pose[0] - self.ox) / cfg.lattice_res, (pose[1] - self.oy) / cfg.lattice_res
        fb = float(wrap(pose[2])) % (2 * math.pi) / (2 * math.pi / nb)
        best, best_d = None, math.inf
        for rad in (1, 3, 6):
            i0, j0 = int(round(fi)), int(round(fj))
            ii = np.arange(max(0, i0 - rad), min(ni, i0 + rad + 1))
            jj = np.arange(max(0, j0 - rad), min(nj, j0 + rad + 1))
            bb = np.arange(nb)
            B, J, I = np.meshgrid(bb, jj, ii, indexing="ij")
            node = np.ravel_multi_index((B, J, I), self.shape)
            reach = np.isfinite(self.dist[node])
            if not reach.any():
                continue
            db = np.abs((B - fb + nb / 2) % nb - nb / 2) * (2 * math.pi / nb)
            score = np.hypot(I - fi, J - fj) * cfg.lattice_res + YAW_WEIGHT * db
            score[~reach] = np.inf
            k = np.argmin(score)
            if score.flat[k] < best_d:
                best, best_d = int(node.flat[k]), float(score.flat[k])
            break
        return best

    def walk(self, node: int) -> list[int]:
        out = [node]
        while self.pred[out[-1]] >= 0:
            out.append(int(self.pred[out[-1]]))
        return out

    def raster_clearance(self, a, b) -> float:
        """Smallest C-space clearance [m] on the raster along the motion a → b (−1 where it collides)."""
        p = interpolate(a, b, self.res, math.radians(3.0))
        px = np.round(self.to_px(p[:, :2])).astype(int)
        nb = self.free.shape[0]
        bins = np.round((p[:, 2] % (2 * math.pi)) / (2 * math.pi / nb)).astype(int) % nb
        H, W = self.free.shape[1:]
        if (px[:, 0] < 0).any() or (px[:, 1] < 0).any() or (px[:, 0] >= W).any() or (px[:, 1] >= H).any():
            return -1.0
        free = self.free[bins, px[:, 1], px[:, 0]]
        if not free.all():
            return -1.0
        return float(self.clear[bins, px[:, 1], px[:, 0]].min())


def _shift(s: slice, d: int) -> slice:
    return slice(s.start + d, s.stop + d)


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
        path = [start] + [m.node_pose(n) for n in nodes]
        last = path[-1]
        goal = np.array([g.x, g.y, g.yaw if spec.goal_yaw_tol is not None else last[2]])
        path.append(goal)
        path = np.array(path)
        return densify(self._shortcut(m, self.checker(spec), path), self.config.spacing, YAW_WEIGHT)

    def _shortcut(self, m: _Map, chk: FormationChecker, path: np.ndarray) -> np.ndarray:
        n = len(path)
        seg_clear = np.array([max(m.raster_clearance(path[k], path[k + 1]), 0.0) for k in range(n - 1)])
        out, i = [path[0]], 0
        while i < n - 1:
            j_ok = i + 1
            for j in range(n - 1, i + 1, -1):
                need = min(self.config.comfort, float(seg_clear[i:j].min()))
                c = m.raster_clearance(path[i], path[j])
                if c >= need - 1e-9 and c >= 0 and chk.segment_free(path[i], path[j]):
                    j_ok = j
                    break
            out.append(path[j_ok])
            i = j_ok
        return np.array(out)
