"""The carrying formation's footprint and its collision check (python-fcl).

What must fit through the scene is not the object alone but the whole formation: the object's rectangle
plus the two agents standing at their placements, each a disc (G1 ≈ 0.25 m, human ≈ 0.25 m radius). The
formation is rigid in the object frame, so a planar object pose ``(x, y, yaw)`` fixes it.

:class:`FormationChecker` is the one feasibility check of the cognition layer: the ``oracle`` uses it against
the scenario's walls, the ``vision``/``vlm`` providers and the consensus step use it against *perceived*
walls (built from the agents' rays, :func:`hrc_bench.cognition.egomap.perceived_walls`).

All poses are planar ``(x [m], y [m], yaw [rad])`` arrays or tuples, world frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import fcl
import numpy as np

from hrc_bench.geometry import wrap  # noqa: F401  (re-exported for the planners)
from hrc_bench.scenario import ScenarioSpec, Wall

G1_RADIUS = 0.25     #: the G1's body disc [m]
HUMAN_RADIUS = 0.25  #: the human's body disc [m]
_H = 1.0             # every shape is a 1 m tall prism at z = 0: the check is planar


@dataclass(frozen=True)
class Formation:
    """The rigid formation in the object frame: a box ``(lx, ly)`` [m] centred on the CoM and discs
    ``(x, y, r)`` [m] (the agents). ``margin`` [m] inflates every shape (box grows by 2·margin)."""

    box: tuple[float, float]
    discs: tuple[tuple[float, float, float], ...]
    margin: float = 0.0

    @classmethod
    def from_scenario(cls, spec: ScenarioSpec, margin: float = 0.0) -> "Formation":
        lx, ly, _ = spec.object.size
        discs = ((*spec.g1.base, G1_RADIUS), (*spec.human.base, HUMAN_RADIUS))
        return cls(box=(float(lx), float(ly)), discs=tuple((float(x), float(y), r) for x, y, r in discs),
                   margin=float(margin))

    def inflated(self, margin: float) -> "Formation":
        return Formation(self.box, self.discs, margin)

    @property
    def radius(self) -> float:
        """Radius [m] of the smallest CoM-centred circle holding the (inflated) formation."""
        lx, ly = self.box
        r = math.hypot(lx / 2, ly / 2)
        for x, y, rd in self.discs:
            r = max(r, math.hypot(x, y) + rd)
        return r + self.margin

    @property
    def half_width(self) -> float:
        """Largest lateral extent |y| [m] of the (inflated) formation in the object frame."""
        w = self.box[1] / 2
        for _, y, rd in self.discs:
            w = max(w, abs(y) + rd)
        return w + self.margin

    @property
    def length(self) -> float:
        """Extent [m] along the object's x axis (inflated)."""
        lo, hi = -self.box[0] / 2, self.box[0] / 2
        for x, _, rd in self.discs:
            lo, hi = min(lo, x - rd), max(hi, x + rd)
        return hi - lo + 2 * self.margin

    def box_corners(self, pose) -> np.ndarray:
        """(4, 2) world corners of the inflated box at ``pose``."""
        hx, hy = self.box[0] / 2 + self.margin, self.box[1] / 2 + self.margin
        local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        return _transform(local, pose)

    def disc_centres(self, pose) -> np.ndarray:
        """(n, 3) world ``(x, y, r)`` of the inflated discs at ``pose``."""
        d = np.array(self.discs, float).reshape(-1, 3)
        xy = _transform(d[:, :2], pose)
        return np.column_stack([xy, d[:, 2] + self.margin])

    def contains(self, pose, pts: np.ndarray) -> np.ndarray:
        """(n,) bool: which world points ``pts`` (n, 2) lie inside the inflated formation at ``pose``."""
        pts = np.atleast_2d(np.asarray(pts, float))
        c, s = math.cos(pose[2]), math.sin(pose[2])
        d = pts - np.array([pose[0], pose[1]])
        lx, ly = d[:, 0] * c + d[:, 1] * s, -d[:, 0] * s + d[:, 1] * c
        inside = (np.abs(lx) <= self.box[0] / 2 + self.margin) & (np.abs(ly) <= self.box[1] / 2 + self.margin)
        for x, y, r in self.discs:
            inside |= np.hypot(lx - x, ly - y) <= r + self.margin
        return inside


def _transform(local: np.ndarray, pose) -> np.ndarray:
    c, s = math.cos(pose[2]), math.sin(pose[2])
    R = np.array([[c, -s], [s, c]])
    return local @ R.T + np.array([pose[0], pose[1]])


def wall_corners(wall: Wall) -> np.ndarray:
    """(4, 2) world corners of a wall's footprint rectangle."""
    hx, hy = wall.size[0] / 2, wall.size[1] / 2
    return _transform(np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]), (*wall.center, wall.yaw))


def arena_walls(arena, thickness: float = 1.0) -> tuple[Wall, ...]:
    """Four walls just outside ``arena = (xmin, xmax, ymin, ymax)``: the formation must stay on the floor."""
    x0, x1, y0, y1 = arena
    t, w, h = thickness, x1 - x0 + 2 * thickness, y1 - y0 + 2 * thickness
    return (Wall(((x0 + x1) / 2, y0 - t / 2), (w, t)), Wall(((x0 + x1) / 2, y1 + t / 2), (w, t)),
            Wall((x0 - t / 2, (y0 + y1) / 2), (t, h)), Wall((x1 + t / 2, (y0 + y1) / 2), (t, h)))




def interpolate(a, b, step_m: float = 0.05, step_yaw: float = math.radians(3.0)) -> np.ndarray:
    """Poses (n, 3) from ``a`` to ``b`` inclusive, straight in x-y and along the shorter yaw arc, no two
    consecutive ones further apart than ``step_m`` [m] or ``step_yaw`` [rad]. This is the motion that
    every check and every consumer of anchors assumes between two consecutive waypoints."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    dyaw = float(wrap(b[2] - a[2]))
    n = max(1, int(math.ceil(max(math.hypot(*(b[:2] - a[:2])) / step_m, abs(dyaw) / step_yaw))))
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    out = a + t * np.array([b[0] - a[0], b[1] - a[1], dyaw])
    out[:, 2] = wrap(out[:, 2])
    return out


class FormationChecker:
    """Collision check of the formation against a set of walls, with python-fcl.

    walls: the obstacles (scenario walls or perceived ones). formation: see :class:`Formation` (its
    ``margin`` applies). arena: optional ``(xmin, xmax, ymin, ymax)``; leaving it counts as a collision.
    ``sweep_step`` [m] / ``sweep_yaw`` [rad]: the sampling of :meth:`segment_free`; the formation is
    inflated by ``sweep_step / 2`` in swept checks so the samples cover the continuous motion.
    """

    def __init__(self, walls, formation: Formation, arena=None, sweep_step: float = 0.05,
                 sweep_yaw: float = math.radians(2.0)):
        self.formation = formation
        self.walls = tuple(walls) + (arena_walls(arena) if arena is not None else ())
        self.sweep_step, self.sweep_yaw = sweep_step, sweep_yaw
        self._walls = fcl.DynamicAABBTreeCollisionManager()
        objs = []
        for w in self.walls:
            tf = fcl.Transform(_rot_z(w.yaw), np.array([w.center[0], w.center[1], 0.0]))
            objs.append(fcl.CollisionObject(fcl.Box(w.size[0], w.size[1], _H), tf))
        self._empty = not objs
        if objs:
            self._walls.registerObjects(objs)
            self._walls.setup()
        # the radial error of a pose sample is ≤ sweep_step/2 + radius·sweep_yaw/2 between samples
        pad = sweep_step / 2 + formation.radius * sweep_yaw / 2
        self._point, self._point_shapes = self._build(formation)
        self._swept, self._swept_shapes = self._build(formation.inflated(formation.margin + pad))

    @staticmethod
    def _build(f: Formation):
        shapes = [(fcl.CollisionObject(fcl.Box(f.box[0] + 2 * f.margin, f.box[1] + 2 * f.margin, _H)), 0.0, 0.0)]
        for x, y, r in f.discs:
            shapes.append((fcl.CollisionObject(fcl.Cylinder(r + f.margin, _H)), x, y))
        mgr = fcl.DynamicAABBTreeCollisionManager()
        mgr.registerObjects([o for o, _, _ in shapes])
        mgr.setup()
        return mgr, shapes

    def _hit(self, mgr, shapes, pose) -> bool:
        if self._empty:
            return False
        x, y, yaw = float(pose[0]), float(pose[1]), float(pose[2])
        c, s = math.cos(yaw), math.sin(yaw)
        R = _rot_z(yaw)
        for obj, ox, oy in shapes:
            obj.setTransform(fcl.Transform(R, np.array([x + c * ox - s * oy, y + s * ox + c * oy, 0.0])))
        mgr.update()
        data = fcl.CollisionData(request=fcl.CollisionRequest())
        self._walls.collide(mgr, data, fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)

    def collides(self, pose) -> bool:
        """True when the formation at ``pose`` overlaps a wall (or leaves the arena)."""
        return self._hit(self._point, self._point_shapes, pose)

    def segment_free(self, a, b) -> bool:
        """True when the formation sweeps from pose ``a`` to pose ``b`` (see :func:`interpolate`) without
        touching a wall."""
        for p in interpolate(a, b, self.sweep_step, self.sweep_yaw):
            if self._hit(self._swept, self._swept_shapes, p):
                return False
        return True

    def clearance(self, pose) -> float:
        """The smallest distance [m] between the formation at ``pose`` and a wall (or the arena's edge), 0.0
        where they touch or overlap; inf without walls."""
        if self._empty:
            return math.inf
        if self.collides(pose):                      # places the shapes at ``pose``
            return 0.0
        data = fcl.DistanceData()
        self._walls.distance(self._point, data, fcl.defaultDistanceCallback)
        return max(0.0, float(data.result.min_distance))

    def segment_clearance(self, a, b, from_clear: bool = False) -> float:
        """The smallest :meth:`clearance` [m] over the motion from pose ``a`` to pose ``b``, sampled as
        :meth:`segment_free` samples it (0.0: it touches a wall). ``from_clear``: only from the first sample
        clear of every wall on (a motion that starts in contact is judged by whether it touches again once
        clear); inf when no sample is clear."""
        c = [self.clearance(p) for p in interpolate(a, b, self.sweep_step, self.sweep_yaw)]
        if from_clear:
            first = next((i for i, x in enumerate(c) if x > 0.0), None)
            c = [] if first is None else c[first:]
        return min(c, default=math.inf)

    def path_free(self, poses) -> bool:
        """True when every consecutive pair of ``poses`` (n, 3) is :meth:`segment_free`."""
        poses = np.asarray(poses, float)
        if len(poses) == 1:
            return not self.collides(poses[0])
        return all(self.segment_free(poses[i], poses[i + 1]) for i in range(len(poses) - 1))


def _rot_z(yaw: float) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
