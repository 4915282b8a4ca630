"""Egocentric overhead maps: each agent's local 2-D picture of the scene, built from its own 36 rays only.

Frame of the image (``EgoMap``): the agent sits at the image centre and faces *up*; image right is the
agent's right. Pixel ``(u, v)`` (column, row) ↔ agent frame ``(x_a forward, y_a left)``:
``u = N/2 − y_a/res``, ``v = N/2 − x_a/res``, with ``N = size_m/res`` pixels a side.

What is drawn, from the rays alone (never the privileged map):
  * free: the fan swept by the rays — each pair of neighbouring rays contributes the triangle out to the
    shorter of the two (conservative), plus the formation's own footprint grown by ``self_free_m`` (the
    agent knows where it and the object it holds are, and that nothing touches them);
  * obstacle: the ray hit points, joined into a segment where neighbouring hits are closer than
    ``join_m``; a hit that lands on the agent's own formation (object or partner) is not an obstacle;
  * unknown: everything else.

The M×M grid (``grid``, default 8) splits the image into cells labelled column letter + row number:
``"A1"`` is top-left, ``"H8"`` bottom-right (columns left→right, rows top→bottom). :meth:`EgoMap.cell_center`
and :meth:`EgoMap.cell_of` map labels to and from world coordinates; the ``vlm`` provider prompts with them.
"""
from __future__ import annotations

import math
import string
from dataclasses import dataclass

import cv2
import numpy as np

from hrc_bench.cognition.base import AgentView
from hrc_bench.cognition.footprint import Formation
from hrc_bench.scenario import Wall

UNKNOWN, FREE, OCCUPIED = 0, 1, 2


@dataclass(frozen=True)
class EgoMapConfig:
    """Egocentric map settings."""

    size_m: float = 8.0     #: side of the square map [m] (the 4 m rays reach its edge)
    res: float = 0.05       #: metres per pixel (160 px a side by default)
    grid: int = 8           #: M, cells per side of the grid overlay (1 m cells by default)
    scale: int = 4          #: upscaling of the rendered image (640 px by default)
    join_m: float = 0.6     #: neighbouring hits closer than this are joined into a wall segment [m]
    self_margin: float = 0.15  #: hits this close to the own formation are the formation's [m]
    self_free_m: float = 0.30  #: the own formation grown by this much is assumed free (the agents stand
                               #: there and feel no contact); a ray hit inside it still marks an obstacle
    hit_px: float = 1.5        #: radius of the obstacle disc drawn at a ray hit [pixels]
    own_hits: str = "formation"  #: which hits are the formation's own: "formation" (any hit within
                               #: ``self_margin`` of the object or the agents; vision-v0) or "sensed" (those
                               #: the view marks, ``AgentView.ray_own``: a wall beside the formation stays a
                               #: wall; "formation" where a view has no marks)
    jump_m: float | None = None  #: neighbouring rays whose lengths differ by more than this [m] leave the
                               #: wedge between them unknown (only the rays themselves are free): an
                               #: obstacle's edge lies there, and its corner may reach into the wedge
                               #: nearer than either ray's length. None: every wedge filled (vision-v0)

    @property
    def n(self) -> int:
        return int(round(self.size_m / self.res))


@dataclass
class EgoMap:
    """One agent's map: ``label`` (N, N) uint8 of UNKNOWN / FREE / OCCUPIED, in the agent's frame."""

    label: np.ndarray
    pose: tuple[float, float, float]  #: the agent's world pose (x, y, yaw)
    cfg: EgoMapConfig
    agent: str = ""

    # --- coordinates -------------------------------------------------------------------------------
    def world_to_px(self, xy) -> np.ndarray:
        """World points (n, 2) → pixel (u, v) floats (n, 2)."""
        xy = np.atleast_2d(np.asarray(xy, float))
        px, py, yaw = self.pose
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = xy[:, 0] - px, xy[:, 1] - py
        xa, ya = c * dx + s * dy, -s * dx + c * dy
        n2 = self.cfg.n / 2
        return np.column_stack([n2 - ya / self.cfg.res, n2 - xa / self.cfg.res])

    def px_to_world(self, uv) -> np.ndarray:
        """Pixel (u, v) (n, 2) → world points (n, 2)."""
        uv = np.atleast_2d(np.asarray(uv, float))
        n2 = self.cfg.n / 2
        xa, ya = (n2 - uv[:, 1]) * self.cfg.res, (n2 - uv[:, 0]) * self.cfg.res
        px, py, yaw = self.pose
        c, s = math.cos(yaw), math.sin(yaw)
        return np.column_stack([px + c * xa - s * ya, py + s * xa + c * ya])

    def inside(self, xy) -> np.ndarray:
        uv = self.world_to_px(xy)
        return (uv >= 0).all(axis=1) & (uv < self.cfg.n).all(axis=1)

    @property
    def cell_px(self) -> float:
        return self.cfg.n / self.cfg.grid

    def labels(self) -> list[str]:
        """All cell labels, row by row."""
        return [cell_label(r, c) for r in range(self.cfg.grid) for c in range(self.cfg.grid)]

    def cell_center(self, label: str) -> np.ndarray:
        """World (x, y) of the centre of cell ``label`` (e.g. ``"C4"``). Raises ValueError if not on the grid."""
        r, c = parse_cell(label, self.cfg.grid)
        return self.px_to_world([((c + 0.5) * self.cell_px, (r + 0.5) * self.cell_px)])[0]

    def cell_of(self, xy) -> str | None:
        """The label of the cell holding world point ``xy`` (2,), None when it is off the map."""
        u, v = self.world_to_px(xy)[0]
        if not (0 <= u < self.cfg.n and 0 <= v < self.cfg.n):
            return None
        return cell_label(int(v // self.cell_px), int(u // self.cell_px))


def cell_label(row: int, col: int) -> str:
    """``(row, col)`` (0-based) → label, e.g. (3, 2) → ``"C4"``."""
    return f"{string.ascii_uppercase[col]}{row + 1}"


def parse_cell(label: str, grid: int) -> tuple[int, int]:
    """Label → ``(row, col)`` 0-based; ValueError when it is not a cell of an M = ``grid`` grid."""
    label = label.strip().upper()
    if len(label) < 2 or not label[0].isalpha() or not label[1:].isdigit():
        raise ValueError(f"{label!r} is not a cell label like 'C4'")
    col, row = string.ascii_uppercase.index(label[0]), int(label[1:]) - 1
    if not (0 <= col < grid and 0 <= row < grid):
        raise ValueError(f"cell {label!r} is off the {grid}×{grid} grid (A1..{cell_label(grid - 1, grid - 1)})")
    return row, col


def formation_of(view: AgentView, margin: float = 0.0) -> Formation:
    """The agent's own carrying formation (task knowledge, not the map)."""
    return Formation.from_scenario(view.scenario, margin)


def ray_hits(view: AgentView, self_margin: float = EgoMapConfig.self_margin, own_hits: str = "formation"):
    """World ray end points (36, 2), and masks ``hit`` (something within range) and ``own`` (the hit is on
    the agent's own formation: ``own_hits`` as in :class:`EgoMapConfig`)."""
    p = view.pose
    ang = p.yaw + np.asarray(view.ray_angles, float)
    d = np.asarray(view.ray_dist, float)
    ends = np.column_stack([p.x + d * np.cos(ang), p.y + d * np.sin(ang)])
    hit = d < view.ray_max - 1e-6
    o = view.object_pose
    if own_hits not in ("formation", "sensed"):
        raise ValueError(f"unknown own_hits {own_hits!r}; valid: 'formation', 'sensed'")
    if own_hits == "sensed" and view.ray_own is not None:
        own = np.asarray(view.ray_own, bool)
    else:
        own = formation_of(view, self_margin).contains((o.x, o.y, o.yaw), ends)
    return ends, hit, own & hit


def build(view: AgentView, cfg: EgoMapConfig = EgoMapConfig()) -> EgoMap:
    """The agent's egocentric map from its rays (see the module docstring)."""
    em = EgoMap(np.zeros((cfg.n, cfg.n), np.uint8), (view.pose.x, view.pose.y, view.pose.yaw), cfg, view.agent)
    ends, hit, own = ray_hits(view, cfg.self_margin, cfg.own_hits)
    d = np.asarray(view.ray_dist, float)
    p = view.pose
    sh = 4  # sub-pixel bits
    free = np.zeros((cfg.n, cfg.n), np.uint8)
    ang = p.yaw + np.asarray(view.ray_angles, float)
    o_px = em.world_to_px([(p.x, p.y)])[0]
    n = len(d)
    for i in range(n):
        j = (i + 1) % n
        m = min(d[i], d[j])
        if cfg.jump_m is None or abs(d[i] - d[j]) <= cfg.jump_m:
            a = np.array([[p.x + m * math.cos(ang[i]), p.y + m * math.sin(ang[i])],
                          [p.x + m * math.cos(ang[j]), p.y + m * math.sin(ang[j])]])
            tri = np.vstack([o_px, em.world_to_px(a)])
            cv2.fillConvexPoly(free, np.round(tri * (1 << sh)).astype(np.int32), 1, cv2.LINE_8, sh)
        e = em.world_to_px(ends[i:i + 1])[0]
        cv2.line(free, _pt(o_px, sh), _pt(e, sh), 1, 2, cv2.LINE_8, sh)
    o = view.object_pose
    f = formation_of(view, cfg.self_free_m)
    cv2.fillConvexPoly(free, np.round(em.world_to_px(f.box_corners((o.x, o.y, o.yaw))) * (1 << sh)).astype(np.int32),
                       1, cv2.LINE_8, sh)
    for x, y, r in f.disc_centres((o.x, o.y, o.yaw)):
        cv2.circle(free, _pt(em.world_to_px([(x, y)])[0], sh), int(r / cfg.res * (1 << sh)), 1, -1, cv2.LINE_8, sh)
    occ = np.zeros_like(free)
    wall = hit & ~own
    for i in np.flatnonzero(wall):
        e = em.world_to_px(ends[i:i + 1])[0]
        cv2.circle(occ, _pt(e, sh), int(cfg.hit_px * (1 << sh)), 1, -1, cv2.LINE_8, sh)
        j = (i + 1) % n
        if wall[j] and np.hypot(*(ends[j] - ends[i])) < cfg.join_m:
            cv2.line(occ, _pt(e, sh), _pt(em.world_to_px(ends[j:j + 1])[0], sh), 1, 2, cv2.LINE_8, sh)
    em.label[free > 0] = FREE
    em.label[occ > 0] = OCCUPIED
    return em


def _pt(uv, sh):
    return int(round(uv[0] * (1 << sh))), int(round(uv[1] * (1 << sh)))


def perceived_walls(views, cfg: EgoMapConfig = EgoMapConfig(), thickness: float = 0.05) -> tuple[Wall, ...]:
    """Obstacles as :class:`Wall` boxes built from the agents' ray hits only (own-formation hits dropped):
    a thin wall along each pair of neighbouring hits closer than ``join_m``, a small square at any other
    hit. This is what the non-privileged providers and the consensus step collision-check against."""
    out = []
    for v in views:
        if v is None:
            continue
        ends, hit, own = ray_hits(v, cfg.self_margin, cfg.own_hits)
        wall = hit & ~own
        n = len(ends)
        for i in np.flatnonzero(wall):
            out.append(Wall((float(ends[i, 0]), float(ends[i, 1])), (thickness * 2, thickness * 2)))
            j = (i + 1) % n
            if wall[j]:
                seg = ends[j] - ends[i]
                L = float(np.hypot(*seg))
                if L < cfg.join_m:
                    c = (ends[i] + ends[j]) / 2
                    out.append(Wall((float(c[0]), float(c[1])), (L, thickness), yaw=math.atan2(seg[1], seg[0])))
    return tuple(out)


# --- rendering -------------------------------------------------------------------------------------
_COL = {UNKNOWN: (150, 150, 150), FREE: (255, 255, 255), OCCUPIED: (20, 20, 20)}


def render(em: EgoMap, view: AgentView | None = None, anchors: np.ndarray | None = None,
           grid: bool = True, title: str | None = None) -> np.ndarray:
    """A BGR image (N·scale, N·scale, 3) of the map with the grid and its labels, the agent (red), its
    formation (blue outline), the goal (green; an arrow at the border when it is off the map) and the
    ``anchors`` (K, 3) as numbered orange dots joined by a line."""
    cfg, s = em.cfg, em.cfg.scale
    img = np.zeros((cfg.n, cfg.n, 3), np.uint8)
    for k, c in _COL.items():
        img[em.label == k] = c
    img = cv2.resize(img, (cfg.n * s, cfg.n * s), interpolation=cv2.INTER_NEAREST)
    sh = 4

    def P(xy):
        return [_pt(uv * s, sh) for uv in em.world_to_px(xy)]

    if view is not None:
        o = view.object_pose
        f = formation_of(view)
        box = np.array(P(f.box_corners((o.x, o.y, o.yaw))), np.int32)
        cv2.polylines(img, [box], True, (200, 90, 0), 2, cv2.LINE_AA, sh)
        for x, y, r in f.disc_centres((o.x, o.y, o.yaw)):
            cv2.circle(img, P([(x, y)])[0], int(r / cfg.res * s * (1 << sh)), (200, 90, 0), 2, cv2.LINE_AA, sh)
        g = view.goal
        if em.inside([(g.x, g.y)])[0]:
            cv2.circle(img, P([(g.x, g.y)])[0], int(0.2 / cfg.res * s * (1 << sh)), (0, 170, 0), 3, cv2.LINE_AA, sh)
        else:
            uv = em.world_to_px([(g.x, g.y)])[0] - cfg.n / 2
            tip = cfg.n / 2 + uv / np.abs(uv).max() * (cfg.n / 2 - 2)
            base = cfg.n / 2 + uv / np.abs(uv).max() * (cfg.n / 2 - 14)
            cv2.arrowedLine(img, _pt(base * s, sh), _pt(tip * s, sh), (0, 170, 0), 4, cv2.LINE_AA, sh, 0.4)
    if anchors is not None and len(anchors):
        pts = P(np.asarray(anchors)[:, :2])
        cv2.polylines(img, [np.array(pts, np.int32)], False, (0, 140, 255), 2, cv2.LINE_AA, sh)
        for k, q in enumerate(pts):
            cv2.circle(img, q, 6 << sh, (0, 140, 255), -1, cv2.LINE_AA, sh)
            cv2.putText(img, str(k + 1), (q[0] // 16 + 7, q[1] // 16 - 7), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                        (0, 90, 200), 1, cv2.LINE_AA)
    c = cfg.n * s / 2
    tri = np.array([[c, c - 12], [c - 8, c + 8], [c + 8, c + 8]]) * (1 << sh)
    cv2.fillConvexPoly(img, tri.astype(np.int32), (0, 0, 220), cv2.LINE_AA, sh)
    if grid:
        step = cfg.n * s / cfg.grid
        for k in range(1, cfg.grid):
            q = int(round(k * step))
            cv2.line(img, (q, 0), (q, cfg.n * s), (90, 60, 160), 1)
            cv2.line(img, (0, q), (cfg.n * s, q), (90, 60, 160), 1)
        for r in range(cfg.grid):
            for col in range(cfg.grid):
                x, y = int(col * step) + 3, int(r * step) + 15
                cv2.putText(img, cell_label(r, col), (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (255, 255, 255), 3,
                            cv2.LINE_AA)
                cv2.putText(img, cell_label(r, col), (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (90, 60, 160), 1,
                            cv2.LINE_AA)
    if title:
        cv2.putText(img, title, (6, cfg.n * s - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(img, title, (6, cfg.n * s - 8), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return img


def png_bytes(img: np.ndarray) -> bytes:
    ok, buf = cv2.imencode(".png", img)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()
