"""``vision-v0``: classical image processing on the egocentric maps only — no privileged map.

Per plan (agent i, with the partner's view as exchanged, ``AgentView.partner``):

1. Multi-view fusion: both agents' egocentric maps (:mod:`hrc_bench.cognition.egomap`) are warped
   (``cv2.warpAffine``, nearest) into one world-aligned grid centred on the object's CoM (``fuse_m`` a side,
   ``res`` per pixel). A pixel is free when either agent saw it free and neither saw an obstacle there
   (obstacles dilated by one pixel) — the union of the views.
2. Free space for the formation: the distance transform of the fused free space; the formation's lateral
   centre (the CoM when the formation is symmetric; offset by the current yaw otherwise, e.g. S32) may go
   where the clearance is at least the formation's lateral half-extent plus ``margin`` (the formation is
   carried along its path, so its width is what must fit across a corridor).
3. Path: Dijkstra (8-connected, cost 1 + ``w_clear``·(1 − clearance/``clear_d0``)⁺ per metre) from the CoM to
   the goal when the goal is in the known free space, else to the reachable pixel nearest to the goal (the
   frontier towards it); simplified (Douglas–Peucker, ``simplify_m``) and spaced ≤ ``spacing``.
4. Headings: the direction of travel (mod π, the end that leads stays in front); the goal's yaw on the
   last anchor when ``goal_yaw_tol`` is set. When the goal is off the known map, the goal itself is appended
   after the frontier point (a straight continuation that later replans, with more seen, replace).
"""
from __future__ import annotations

import collections
import hashlib
import math
import time
from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.egomap import FREE, OCCUPIED, EgoMapConfig, build, formation_of
from hrc_bench.cognition.footprint import Formation, wrap
from hrc_bench.cognition.lattice import LatticeConfig, LatticeSpace, lattice_step
from hrc_bench.cognition.oracle import goal_nodes
from hrc_bench.cognition.paths import ANCHOR_SPACING, YAW_WEIGHT, densify, tangent_yaws
from hrc_bench.scenario import ScenarioSpec


@dataclass
class VisionConfig:
    """Settings of :class:`VisionProvider`."""

    egomap: EgoMapConfig = field(default_factory=EgoMapConfig)
    fuse_m: float = 14.0        #: side of the fused world-aligned grid [m]
    res: float = 0.1            #: planning resolution [m]
    margin: float = 0.05        #: clearance beyond the formation's half-width [m]
    w_clear: float = 2.0        #: clearance penalty weight
    clear_d0: float = 0.9       #: the penalty fades out at this clearance [m]
    simplify_m: float = 0.15    #: Douglas–Peucker tolerance [m]
    frontier_m: float = 0.3     #: frontier: within need + this of unknown space, and as far from obstacles
    spacing: float = ANCHOR_SPACING
    dilate_px: int = 1          #: seen obstacles grown by this many fine pixels before fusing


@dataclass
class Fused:
    """The fused free-space grid: ``free`` (n, n) bool, world ``origin`` of pixel (0, 0), ``res`` [m/px];
    pixel (col, row) ↔ world (origin_x + col·res, origin_y + row·res)."""

    free: np.ndarray
    occ: np.ndarray
    origin: tuple[float, float]
    res: float

    def to_px(self, xy) -> np.ndarray:
        xy = np.atleast_2d(np.asarray(xy, float))
        return np.column_stack([(xy[:, 0] - self.origin[0]) / self.res, (xy[:, 1] - self.origin[1]) / self.res])

    def to_world(self, px) -> np.ndarray:
        px = np.atleast_2d(np.asarray(px, float))
        return np.column_stack([self.origin[0] + px[:, 0] * self.res, self.origin[1] + px[:, 1] * self.res])


def fuse(views, cfg: VisionConfig = VisionConfig()) -> Fused:
    """Union of the views' egocentric maps in a world-aligned grid round the first view's object CoM."""
    views = [v for v in views if v is not None]
    o = views[0].object_pose
    fine = cfg.egomap.res
    n = int(round(cfg.fuse_m / fine))
    x0, y0 = o.x - cfg.fuse_m / 2, o.y - cfg.fuse_m / 2
    free = np.zeros((n, n), np.uint8)
    occ = np.zeros((n, n), np.uint8)
    for v in views:
        em = build(v, cfg.egomap)
        # world grid pixel (c, r) -> world (x0 + c·fine, y0 + r·fine) -> ego pixel (u, v); affine in (c, r)
        src = em.world_to_px(np.array([[x0, y0], [x0 + fine, y0], [x0, y0 + fine]]))
        M = np.column_stack([src[1] - src[0], src[2] - src[0], src[0]])
        lab = cv2.warpAffine(em.label, M, (n, n), flags=cv2.INTER_NEAREST | cv2.WARP_INVERSE_MAP,
                             borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        free |= (lab == FREE).astype(np.uint8)
        occ |= (lab == OCCUPIED).astype(np.uint8)
    if cfg.dilate_px:
        occ = cv2.dilate(occ, np.ones((2 * cfg.dilate_px + 1,) * 2, np.uint8))
    ok = free.astype(bool) & ~occ.astype(bool)
    k = int(round(cfg.res / fine))
    m = n // k
    ok = ok[: m * k, : m * k].reshape(m, k, m, k).all(axis=(1, 3))  # a coarse pixel is free if all of it is
    occ = occ[: m * k, : m * k].reshape(m, k, m, k).any(axis=(1, 3)) & ~ok
    return Fused(ok, occ, (x0 + (k - 1) * fine / 2, y0 + (k - 1) * fine / 2), cfg.res)


def grid_dijkstra(cost: np.ndarray, passable: np.ndarray, source: int):
    """Dijkstra on an 8-connected grid. ``cost`` (h, w) per-metre cost of each pixel (edge = length in
    pixels × mean of its ends); only ``passable`` pixels are nodes. Returns (dist (h·w,), pred (h·w,))."""
    h, w = cost.shape
    ids = np.arange(h * w).reshape(h, w)
    rows, cols, vals = [], [], []
    for di, dj in ((1, 0), (0, 1), (1, 1), (-1, 1)):  # di: column, dj: row step
        a = (slice(0, h - dj), slice(max(0, -di), w - max(0, di)))
        b = (slice(dj, h), slice(max(0, -di) + di, w - max(0, di) + di))
        ok = passable[a] & passable[b]
        rows.append(ids[a][ok])
        cols.append(ids[b][ok])
        vals.append(math.hypot(di, dj) * (cost[a][ok] + cost[b][ok]) / 2)
    g = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w))
    dist, pred = dijkstra(g.tocsr(), directed=False, indices=source, return_predecessors=True)
    return dist, pred


class VisionProvider:
    """Anchors from the two agents' egocentric maps (see the module docstring). ``id = "vision-v0"``."""

    id = "vision-v0"

    def __init__(self, config: VisionConfig | None = None, **kwargs):
        self.config = config or VisionConfig(**kwargs)
        self.last_reached_goal = False  #: whether the last plan reached the goal inside the known map
        self.last_frontier_index = 0    #: anchors[:index] lie in the sensed map (index = K if all)

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        self.last_reached_goal, self.last_frontier_index = False, 0

    def propose(self, view: AgentView) -> np.ndarray:
        cfg = self.config
        spec = view.scenario
        o, g = view.object_pose, view.goal
        fz = fuse([view, view.partner], cfg)
        clear = cv2.distanceTransform(fz.free.astype(np.uint8), cv2.DIST_L2, 3) * fz.res
        f = formation_of(view)
        ys = [f.box[1] / 2, -f.box[1] / 2] + [y + r for _, y, r in f.discs] + [y - r for _, y, r in f.discs]
        cy = (max(ys) + min(ys)) / 2  # the formation's lateral centre, object frame (0 when symmetric)
        need = (max(ys) - min(ys)) / 2 + cfg.margin
        # plan for the point midway across the formation, (0, cy) in the object frame, at the current yaw
        sx, sy = -math.sin(o.yaw) * cy, math.cos(o.yaw) * cy
        passable = clear >= need
        h, w = passable.shape
        cost = 1 + cfg.w_clear * np.clip(1 - clear / cfg.clear_d0, 0, 1)
        s = np.round(fz.to_px([(o.x + sx, o.y + sy)])[0]).astype(int)
        s = _nearest_true(passable, s[1], s[0], int(round(1.0 / fz.res)))
        if s is None:  # nothing passable round the object: head straight for the goal
            self.last_reached_goal, self.last_frontier_index = False, 0
            return _finish(np.array([[o.x, o.y]]), o.yaw, g, spec, cfg.spacing)[0]
        src = s[0] * w + s[1]
        dist, pred = grid_dijkstra(cost, passable, src)
        gpx = np.round(fz.to_px([(g.x + sx, g.y + sy)])[0]).astype(int)
        target, reached = None, False
        if 0 <= gpx[0] < w and 0 <= gpx[1] < h:
            near = _nearest_true(passable & np.isfinite(dist.reshape(h, w)), gpx[1], gpx[0],
                                 int(round(max(spec.goal_pos_tol, 0.1) / fz.res)))
            if near is not None:
                target, reached = near[0] * w + near[1], True
        if target is None:
            reach = np.isfinite(dist.reshape(h, w))
            # frontier: reachable, near unknown space, not hemmed in by a seen obstacle
            unknown = (~fz.free & ~fz.occ).astype(np.uint8)
            d_unk = cv2.distanceTransform(1 - unknown, cv2.DIST_L2, 3) * fz.res
            d_occ = cv2.distanceTransform((1 - fz.occ).astype(np.uint8), cv2.DIST_L2, 3) * fz.res
            yy, xx = np.mgrid[0:h, 0:w]
            far = np.hypot(yy - s[0], xx - s[1]) * fz.res >= 1.0  # not the shadow round the formation
            front = reach & far & (d_unk <= need + cfg.frontier_m) & (d_occ >= need + cfg.frontier_m)
            rr, cc = np.nonzero(front if front.any() else reach)
            pts = fz.to_world(np.column_stack([cc, rr]))
            dg = np.hypot(pts[:, 0] - g.x - sx, pts[:, 1] - g.y - sy)
            k = np.lexsort((dist[rr * w + cc], np.round(dg, 3)))[0]
            target = rr[k] * w + cc[k]
        path = [target]
        while path[-1] != src and pred[path[-1]] >= 0:
            path.append(int(pred[path[-1]]))
        path = path[::-1]
        px = np.column_stack([np.array(path) % w, np.array(path) // w]).astype(np.float32)
        if len(px) > 2:
            px = cv2.approxPolyDP(px.reshape(-1, 1, 2), cfg.simplify_m / fz.res, False).reshape(-1, 2)
        pts = fz.to_world(px) - (sx, sy)  # back to the CoM (the offset kept at the current yaw)
        pts[0] = (o.x, o.y)
        if reached:
            pts[-1] = (g.x, g.y)
        self.last_reached_goal = reached
        anchors, self.last_frontier_index = _finish(pts, o.yaw, g, spec, cfg.spacing, append_goal=not reached)
        return anchors


def _frontier(space: LatticeSpace, spec: ScenarioSpec, dist: np.ndarray, fz: Fused, need: float,
              yaw0: float, w_turn: float, w_clear: float = 0.0, clear_d0: float = 0.3, state: int | None = None):
    """The lattice state to plan to when the goal is not in the known map: among the reachable states
    (finite cost ``dist`` from the object's pose), the one that leaves the least to go, h rounded to 0.1,
    ties to the cheapest to reach. h is an optimistic guess: the CoM's shortest way to the goal through
    everything not *seen* occupied (unknown space counts as free), at least ``need`` [m] from a seen
    obstacle (:func:`grid_dijkstra` on the fused map at 0.1 m; the straight line where it finds none), each
    step dearer by ``w_clear`` × (1 − (clearance − need) / ``clear_d0``) where it passes nearer than
    ``need + clear_d0`` (so it makes for the middle of a gap, not the corner of the wall beside it), plus
    ``w_turn`` [m/rad] × the state's turn from the current heading ``yaw0`` (mod π: either end may lead).
    So a seen wall is not "near" the goal behind it, and the formation does not turn across its way only to
    bring its CoM nearer (a table carried broadside fits the seen space farther ahead, not the gate after).

    ``state``: a state chosen by someone else (the vlm's cell), for which only ``way`` is wanted.

    Returns ``(state, way)``: the lattice state, and ``way`` (n, 2), the CoM's geodesic from that state on to
    the goal [m] (its last point the goal), or None where there is none (the straight line is the guess)."""
    X, Y = space.node_xy()
    k = max(1, int(round(0.1 / fz.res)))
    m = fz.occ.shape[0] // k
    occ = fz.occ[: m * k, : m * k].reshape(m, k, m, k).any(axis=(1, 3))
    res = fz.res * k
    origin = (fz.origin[0] + (k - 1) * fz.res / 2, fz.origin[1] + (k - 1) * fz.res / 2)
    d_occ = cv2.distanceTransform((~occ).astype(np.uint8), cv2.DIST_L2, 3) * res
    passable = d_occ >= need
    step_cost = 1.0 + w_clear * np.clip(1.0 - (d_occ - need) / clear_d0, 0.0, 1.0)
    length = np.hypot(X - spec.goal.x, Y - spec.goal.y)
    g = np.round([(spec.goal.x - origin[0]) / res, (spec.goal.y - origin[1]) / res]).astype(int)
    near = _nearest_true(passable, g[1], g[0], int(round(0.5 / res))) if (0 <= g[0] < m and 0 <= g[1] < m) else None
    pred = None
    c = np.clip(np.round((X - origin[0]) / res).astype(int), 0, m - 1)
    r = np.clip(np.round((Y - origin[1]) / res).astype(int), 0, m - 1)
    if near is not None:
        geo, pred = grid_dijkstra(step_cost, passable, near[0] * m + near[1])
        geo = geo.reshape(m, m) * res
        length = np.where(np.isfinite(geo[r, c]), geo[r, c], length)
    turn = np.abs(wrap(2 * (space.yaws - yaw0))) / 2                                     # (n_yaw,) in [0, π/2]
    h = (length[None] + w_turn * turn[:, None, None]).ravel()
    cand = np.flatnonzero(np.isfinite(dist))
    if state is None:
        state = int(cand[np.lexsort((dist[cand], np.round(h[cand], 1)))[0]])
    way = None
    if pred is not None:
        _, j, i = np.unravel_index(state, space.shape)
        node = int(r[j, i]) * m + int(c[j, i])
        if pred[node] >= 0:
            cells = [node]
            while pred[cells[-1]] >= 0:
                cells.append(int(pred[cells[-1]]))
            cells = np.array(cells[1:])
            way = np.column_stack([origin[0] + (cells % m) * res, origin[1] + (cells // m) * res])
            way = np.vstack([way, [(spec.goal.x, spec.goal.y)]])
    return state, way


def _finish(pts: np.ndarray, yaw0: float, g, spec: ScenarioSpec, spacing: float, append_goal: bool = True):
    """Poses along ``pts`` (the first = the CoM now), headings from the tangents, the goal last.
    Returns (anchors, number of anchors up to the last point of ``pts``)."""
    m = len(pts)
    if append_goal and np.hypot(pts[-1, 0] - g.x, pts[-1, 1] - g.y) > 1e-6:
        pts = np.vstack([pts, [(g.x, g.y)]])
    yaws = tangent_yaws(pts, yaw0)
    yaws[0] = yaw0
    if spec.goal_yaw_tol is not None:
        yaws[-1] = g.yaw
    P = np.column_stack([pts, yaws])
    known = densify(P[:m], spacing, yaw_weight=0.0) if m > 1 else np.zeros((0, 3))
    if len(P) == m:
        return known, len(known)
    rest = densify(P[m - 1:], spacing, yaw_weight=0.0)
    return np.vstack([known, rest]), len(known)


def _nearest_true(mask: np.ndarray, r: int, c: int, radius: int):
    h, w = mask.shape
    if 0 <= r < h and 0 <= c < w and mask[r, c]:
        return (r, c)
    r0, r1, c0, c1 = max(0, r - radius), min(h, r + radius + 1), max(0, c - radius), min(w, c + radius + 1)
    if r0 >= r1 or c0 >= c1:
        return None
    rr, cc = np.nonzero(mask[r0:r1, c0:c1])
    if not len(rr):
        return None
    d = (rr + r0 - r) ** 2 + (cc + c0 - c) ** 2
    k = np.lexsort((cc, rr, d))[0]
    if d[k] > radius * radius:
        return None
    return (int(rr[k] + r0), int(cc[k] + c0))


# --- vision-v1: the formation's footprint planned through the fused map ------------------------------------


@dataclass
class FootprintVisionConfig(LatticeConfig):
    """Settings of :class:`FootprintVisionProvider`: the lattice search of :mod:`hrc_bench.cognition.lattice`
    (its fields) over the fused maps, plus these."""

    egomap: EgoMapConfig = field(default_factory=lambda: EgoMapConfig(jump_m=0.3, hit_px=0.5, self_free_m=0.15,
                                                                                      own_hits="sensed"))  #: (egomap.py)
    fuse_m: float = 14.0        #: side of the fused world-aligned grid [m]
    n_yaw: int = 24             #: heading bins (15°; 48 as the oracle doubled the plan time and won no more on S21, S23)
    clearance: float = 0.0      #: extra free space kept round the formation [m] (the map is pessimistic)
    comfort: float = 0.20       #: shortcuts keep min(comfort, the lattice path's) clearance [m]
    spacing: float = ANCHOR_SPACING
    frontier_w_clear: float = 2.0  #: the frontier's way to the goal: cost of passing near a seen obstacle (:func:`_frontier`)
    geodesic_guess: bool = True   #: beyond the frontier, follow the frontier's geodesic to the goal (else the straight line)
    clear_from: str = "hits"    #: the clearance penalty and comfort are measured from "hits" (ray hits only) or "blocked" (all not seen free)
    start_clear_m: float | None = None  #: the start state: the nearest whose motion from the object's pose keeps this from the ray hits (:func:`_start_state`; None: the nearest, unchecked)
    remember_hits: bool = False  #: the ray hits of the episode's earlier plans stay walls (walls do not move; a thin wall seen end-on can fall between two rays of a later view): :meth:`FootprintVisionProvider.propose`
    escape_radii: tuple = ()    #: where no start state fits, not even with ``near_free_m``: look this many lattice steps round the pose for one of its heading that the formation reaches by backing out of contact (:func:`_escape_state`) before vision-v0's plan is taken (empty: v0's at once)
    near_free_m: float = 0.0    #: where the footprint does not fit the seen space where it stands: unseen space within this of the formation (its footprint grown by it) counts as free, ray hits stay walls, and the plan is searched again before v0's is taken (0: v0's at once)


_PLAN_CACHE: "collections.OrderedDict[tuple, tuple]" = collections.OrderedDict()
_PLAN_CACHE_SIZE = 8


class FootprintVisionProvider:
    """``vision-v1``: the whole formation's path *and heading* planned from the two agents' fused egocentric
    maps, with no access to the true geometry.

    Per plan: the agents' maps are fused as for ``vision-v0`` (:func:`fuse`, at the maps' own 0.05 m); every
    pixel not seen free by either agent (unknown, or a ray hit) is an obstacle — a pessimistic map, so a
    path never enters space nobody has seen. The formation's footprint is swept over that raster per
    heading and searched on an (x, y, yaw) lattice (:class:`~hrc_bench.cognition.lattice.LatticeSpace`, the
    oracle's search on another raster) from the object's pose. The plan ends at the goal when the goal's
    states are in the known free space (with the goal's heading when ``goal_yaw_tol`` is set), else at the
    frontier (:func:`_frontier`: the reachable state that leaves the least to go), followed by the goal
    itself: a straight continuation that the next plan, made with more seen, replaces. Where the footprint
    does not fit the seen space at the object's own pose (it grazes a wall it is passing), that plan is
    ``vision-v0``'s. The maps leave the wedge between two rays of very different length unknown, mark a
    hit with a one-pixel disc and take only 0.15 m round the formation as free without a ray seeing it
    (``EgoMapConfig.jump_m`` 0.3 m, ``hit_px`` 0.5, ``self_free_m`` 0.15; vision-v0: 0.3): a wall's end may
    reach into such a wedge or band, so neither is taken as free. ``frontier_replan_s``: the cognition layer replans
    when the object heads for the last anchor inside the known map (``last_frontier_index``), at most this
    often, so the continuation is not followed blind.

    ``last_reached_goal``, ``last_frontier_index`` as for ``vision-v0``; ``last_source``: ``"vision-v1"``, or
    ``"vision"`` where the plan was vision-v0's (the cognition layer's ``sources``); ``last_plan_ms``: the
    last plan's wall time (a cached plan: the one computed for the partner's identical fused map)."""

    id = "vision-v1"
    source = "vision-v1"      #: ``last_source`` when the plan is this provider's own (else "vision": v0's)
    frontier_replan_s = 1.0   #: the cognition layer replans at the frontier at most this often [s]

    def __init__(self, config: FootprintVisionConfig | None = None, **kwargs):
        self.config = config or FootprintVisionConfig(**kwargs)
        self.last_reached_goal = False
        self.last_frontier_index = 0
        self.last_plan_ms = 0.0
        self.last_source = self.source
        self.last_target: int | None = None
        self._seen_hits = np.zeros((0, 2), np.int64)   # remembered hits: world cells of egomap.res (remember_hits)

    def reset(self, scenario: ScenarioSpec, rng: np.random.Generator) -> None:
        self.last_reached_goal, self.last_frontier_index = False, 0
        self._seen_hits = np.zeros((0, 2), np.int64)   # remembered hits: world cells of egomap.res (remember_hits)

    def propose(self, view: AgentView, targets: np.ndarray | None = None) -> np.ndarray:
        """Anchors (K, 3) for ``view`` (class docstring). ``targets`` (n, 2) world points [m], optional: where
        the goal is not in the seen map, the plan goes to the last of them the formation can reach through
        the seen free space (a state within 0.5 m of it: inside
        the VLM's 1 m cell) instead of the frontier's choice; ``last_target``
        says which one it took (None: the frontier's own choice, or the goal)."""
        t0 = time.perf_counter()
        cfg = self.config
        spec, o = view.scenario, view.object_pose
        fz = fuse([view, view.partner], VisionConfig(egomap=cfg.egomap, fuse_m=cfg.fuse_m, res=cfg.egomap.res,
                                                     dilate_px=0))
        if cfg.remember_hits:
            self._seen_hits = _remember(self._seen_hits, fz)
        start = np.array([o.x, o.y, o.yaw], float)
        key = (hashlib.sha1(np.packbits(fz.free).tobytes() + np.packbits(fz.occ).tobytes()).hexdigest(), fz.origin,
               spec.id, spec.goal,
               tuple(np.round(start, 9)), repr(cfg), self.source,
               None if targets is None else np.round(np.asarray(targets, float), 9).tobytes())
        if key in _PLAN_CACHE:
            _PLAN_CACHE.move_to_end(key)
        else:
            _PLAN_CACHE[key] = self._plan(fz, spec, start, view, targets)
            while len(_PLAN_CACHE) > _PLAN_CACHE_SIZE:
                _PLAN_CACHE.popitem(last=False)
        anchors, self.last_reached_goal, self.last_frontier_index, self.last_source, self.last_target = \
            _PLAN_CACHE[key]
        self.last_plan_ms = (time.perf_counter() - t0) * 1e3
        return anchors.copy()

    def _plan(self, fz: Fused, spec: ScenarioSpec, start: np.ndarray, view: AgentView, targets=None):
        cfg = self.config
        form = Formation.from_scenario(spec)
        step = lattice_step(cfg)
        rows, cols = np.nonzero(fz.free)
        if not len(rows):   # nothing seen free: head for the goal
            return _finish(start[None, :2], start[2], spec.goal, spec, cfg.spacing)[0], False, 0, self.source, None
        # crop to the seen space, padded by the formation's reach, on the lattice's pixel grid
        pad = int(math.ceil((form.radius + 0.3) / cfg.raster_res / step)) * step
        r0, c0 = (rows.min() - pad) // step * step, (cols.min() - pad) // step * step
        r1, c1 = rows.max() + pad + 1, cols.max() + pad + 1
        H, W = fz.free.shape
        win = np.zeros((r1 - r0, c1 - c0), bool)
        rs, cs = slice(max(r0, 0), min(r1, H)), slice(max(c0, 0), min(c1, W))
        win[rs.start - r0:rs.stop - r0, cs.start - c0:cs.stop - c0] = fz.free[rs, cs]
        occ = np.zeros_like(win, np.uint8)
        occ[rs.start - r0:rs.stop - r0, cs.start - c0:cs.stop - c0] = fz.occ[rs, cs]
        if cfg.clear_from not in ("hits", "blocked"):
            raise ValueError(f"unknown clear_from {cfg.clear_from!r}; valid: 'hits', 'blocked'")
        hits = occ if cfg.clear_from == "hits" else None
        origin = (fz.origin[0] + c0 * fz.res, fz.origin[1] + r0 * fz.res)
        space = LatticeSpace((~win).astype(np.uint8), origin, form, cfg, clear_obst=hits)
        # the start state: a free one near the object, headed as it is (within 1.5 bins): a state of another
        # heading is another pose, and the step to it would turn the formation unchecked
        near_yaw = np.abs(wrap(space.yaws - start[2])) <= 1.5 * (2 * math.pi / cfg.n_yaw)
        s = _start_state(space, start, (space.lat_free & near_yaw[:, None, None]).ravel(), cfg.start_clear_m)
        if s is None and cfg.near_free_m > 0:   # the seen band round the formation is too thin for the
            # footprint (a partner pushed it beside a wall): what nobody saw near it counts as free, hits not
            yy, xx = np.mgrid[0:win.shape[0], 0:win.shape[1]]
            pts = np.column_stack([origin[0] + xx.ravel() * fz.res, origin[1] + yy.ravel() * fz.res])
            band = form.inflated(cfg.near_free_m).contains(start, pts).reshape(win.shape)
            win = win | (band & (occ == 0))
            space = LatticeSpace((~win).astype(np.uint8), origin, form, cfg, clear_obst=hits)
            s = _start_state(space, start, (space.lat_free & near_yaw[:, None, None]).ravel(), cfg.start_clear_m)
        if s is None and cfg.escape_radii:   # still none: back out of contact onto the lattice
            s = _escape_state(space, start, (space.lat_free & near_yaw[:, None, None]).ravel(), cfg.escape_radii)
        if s is None:   # the formation's footprint does not fit the seen space where it stands (it grazes a
            v0 = VisionProvider()   # wall it is passing): vision-v0's path for its lateral centre, this once
            anchors = v0.propose(view)
            return anchors, v0.last_reached_goal, v0.last_frontier_index, "vision", None
        dist, pred = space.search([s])
        reach = np.isfinite(dist)
        goals = goal_nodes(space, spec, required=False)
        goals = goals[reach[goals]]
        chosen = None
        if len(goals):
            target, reached = int(goals[np.argmin(dist[goals])]), True
        else:   # the frontier: the reachable state that leaves the least to go, the cheapest of those
            for k in range(len(targets) - 1, -1, -1) if targets is not None else ():
                t = np.asarray(targets[k], float)
                node = space.nearest(np.array([t[0], t[1], math.atan2(t[1] - start[1], t[0] - start[0])]), reach,
                                     radii=(1, 3, 5))
                if node is not None:
                    chosen = (k, node)
                    break
            target, way = _frontier(space, spec, dist, fz, form.box[1] / 2 + 0.05, start[2], cfg.w_turn,
                                    cfg.frontier_w_clear, cfg.clear_d0, state=None if chosen is None else chosen[1])
            reached = False
        nodes = space.walk(pred, target)[::-1]
        path = np.array([start] + [space.node_pose(n) for n in nodes])
        if len(path) > 2 and np.hypot(*(path[1, :2] - start[:2])) < 1e-9 and abs(wrap(path[1, 2] - start[2])) < 1e-9:
            path = np.delete(path, 1, axis=0)
        if reached:
            g = spec.goal
            path = np.vstack([path, [g.x, g.y, g.yaw if spec.goal_yaw_tol is not None else path[-1, 2]]])
        path = space.shortcut(path, cfg.comfort)
        known = densify(path, cfg.spacing, YAW_WEIGHT)
        if reached:
            return known, True, len(known), self.source, None
        g = spec.goal
        if way is None or not cfg.geodesic_guess:
            way = np.array([[g.x, g.y]])
        else:   # the geodesic, thinned to one point per anchor spacing, the goal last
            d = np.r_[0.0, np.cumsum(np.hypot(*np.diff(np.vstack([path[-1, :2], way]), axis=0).T))]
            keep = np.unique(np.searchsorted(d, np.arange(cfg.spacing, d[-1], cfg.spacing)))
            way = np.vstack([way[np.clip(keep - 1, 0, len(way) - 1)], way[-1:]])
        yaws = tangent_yaws(np.vstack([path[-1, :2], way]), path[-1, 2])[1:]
        if spec.goal_yaw_tol is not None:
            yaws[-1] = g.yaw
        rest = densify(np.vstack([path[-1], np.column_stack([way, yaws])]), cfg.spacing, YAW_WEIGHT)
        return np.vstack([known, rest]), False, len(known), self.source, None if chosen is None else chosen[0]


def _nearest_states(space: LatticeSpace, start: np.ndarray, ok: np.ndarray, radii: tuple, tries: int):
    """The ``tries`` lattice states among ``ok`` (n,) bool nearest to ``start`` within ``radii`` lattice
    steps, nearest first (``LatticeSpace.nearest``); fewer where fewer exist."""
    ok = ok.copy()
    for _ in range(tries):
        s = space.nearest(start, ok, radii=radii)
        if s is None:
            return
        yield s
        ok[s] = False


def _start_state(space: LatticeSpace, start: np.ndarray, ok: np.ndarray, need_m: float | None, tries: int = 32):
    """The lattice state a plan starts from, among ``ok`` (n,) bool within 2 lattice steps of ``start``
    (x, y, yaw): the nearest, unchecked, where ``need_m`` is None (vision-v1). Else the nearest of the
    ``tries`` nearest whose straight motion from ``start`` keeps ``need_m`` [m] from every ray hit on the
    raster (the step onto the lattice is otherwise the one motion nothing checks: a turn of up to 1.5 heading
    bins, which swings a 2 m formation's ends by ~0.4 m), else the one of them that keeps the most, else the
    nearest. None where no state is ``ok``."""
    if need_m is None:
        return space.nearest(start, ok, radii=(1, 2))
    best, best_c = None, -1.0
    for s in _nearest_states(space, start, ok, (1, 2), tries):
        c = space.raster_clearance(start, space.node_pose(s))
        if c >= need_m:
            return s
        if best is None or c > best_c:
            best, best_c = s, c
    return best


def _remember(seen: np.ndarray, fz: Fused) -> np.ndarray:
    """``seen`` (m, 2) int world cells (x, y in units of ``fz.res``) of the hits remembered so far, joined with
    ``fz``'s ray hits; ``fz`` gets all of them as hits (occupied, not free), each in the pixel nearest to its
    cell. Returns the joined cells."""
    rows, cols = np.nonzero(fz.occ)
    now = np.round(fz.to_world(np.column_stack([cols, rows])) / fz.res).astype(np.int64)
    seen = np.unique(np.vstack([seen, now]), axis=0) if len(now) else seen
    px = np.round(fz.to_px(seen * fz.res)).astype(int) if len(seen) else np.zeros((0, 2), int)
    H, W = fz.occ.shape
    px = px[(px[:, 0] >= 0) & (px[:, 1] >= 0) & (px[:, 0] < W) & (px[:, 1] < H)]
    fz.occ[px[:, 1], px[:, 0]] = 1
    fz.free[px[:, 1], px[:, 0]] = False
    return seen


def _escape_state(space: LatticeSpace, start: np.ndarray, ok: np.ndarray, radii: tuple, tries: int = 32):
    """Where the formation's footprint at ``start`` (x, y, yaw) is not in the seen free space (a partner
    pushed it against a wall): the nearest state among ``ok`` (n,) bool within ``radii`` lattice steps whose
    straight motion from ``start`` leaves the blocked space once and for all — blocked, then free, never
    blocked again — so the step backs out of the contact instead of sweeping on through the wall. None if
    none of the ``tries`` nearest does."""
    for s in _nearest_states(space, start, ok, radii, tries):
        free = space.free_along(start, space.node_pose(s))
        if free is not None and free[-1] and not (~free[np.argmax(free):]).any():
            return s
    return None


def _versioned(pid: str, settings: dict, config: FootprintVisionConfig | None, kwargs: dict):
    """A :class:`FootprintVisionProvider` named ``pid`` with ``settings`` (``kwargs`` override single ones;
    ``config`` replaces them all)."""
    p = FootprintVisionProvider(config or FootprintVisionConfig(**{**settings, **kwargs}))
    p.id = p.source = p.last_source = pid
    return p


#: vision-v2's settings beside vision-v1's (each measured in docs/COGNITION.md)
V2_SETTINGS = dict(start_clear_m=0.05, near_free_m=0.4)


def vision_v2(config: FootprintVisionConfig | None = None, **kwargs) -> FootprintVisionProvider:
    """``vision-v2``: :class:`FootprintVisionProvider` with :data:`V2_SETTINGS`, two changes where a partner
    has pushed or turned the formation off its plan beside a wall:

    - the step from the object's pose onto the lattice keeps 0.05 m from the ray hits where it can
      (:func:`_start_state`): v1 takes the nearest state within 1.5 heading bins, and nothing checks that
      step, a turn that can swing a 2 m formation's ends by ~0.4 m. (A precaution: the two test-id episodes
      where v1's first segments were labelled crossings, S22 episode 35 and S23 episode 49, were the audit's
      rounding, task/anchors.py, not this step.)
    - where the seen band round the formation is too thin for its footprint, unseen space within 0.4 m of
      the formation (its footprint grown by 0.4 m) counts as free while every ray hit stays a wall, and the
      footprint is planned through that, instead of taking vision-v0's plan, which ignores the footprint (six
      drifter episodes on S22 and S31 of test-id, where v0's plans ran the formation into a wall).

    ``kwargs`` override single settings; ``config`` replaces them all."""
    return _versioned("vision-v2", V2_SETTINGS, config, kwargs)


#: vision-v3's settings beside vision-v2's (docs/COGNITION.md)
V3_SETTINGS = dict(V2_SETTINGS, remember_hits=True, escape_radii=(3, 5))


def vision_v3(config: FootprintVisionConfig | None = None, **kwargs) -> FootprintVisionProvider:
    """``vision-v3``: vision-v2 (:func:`vision_v2`) with :data:`V3_SETTINGS`, two changes found where the
    learned agent (ppo seed 2) let drifters take the formation where vision-v2 planned through walls:

    - the ray hits of the episode's earlier plans stay walls (``remember_hits``). A view's 36 rays are 10°
      apart, ~0.5 m at 3 m: a wall seen end-on can fall between two rays that both pass it, and the wedge
      between them is then taken as seen free. On S21 (test-id episodes 42 and 52) the lower gate wall,
      seen at the start, was free in the maps of the replan 8–11 s in, and the plan cut its end.
    - where the formation stands against a wall and no start state fits, not even with vision-v2's band,
      the plan starts from the nearest state of the object's heading within 3–5 lattice steps that the
      formation reaches by backing out of the contact (``escape_radii``, :func:`_escape_state`) instead of
      taking vision-v0's plan, whose turn in place swept the board through the wall (S22 episode 14, S23
      episode 35).

    ``kwargs`` override single settings; ``config`` replaces them all."""
    return _versioned("vision-v3", V3_SETTINGS, config, kwargs)
