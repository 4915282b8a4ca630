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

import math
from dataclasses import dataclass, field

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.egomap import FREE, OCCUPIED, EgoMapConfig, build, formation_of
from hrc_bench.cognition.paths import ANCHOR_SPACING, densify, tangent_yaws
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
    occ = cv2.dilate(occ, np.ones((3, 3), np.uint8))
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
