"""The (x, y, yaw) lattice search for the whole carrying formation over an obstacle raster.

Shared by the planners: ``oracle`` rasters the scenario's true walls (privileged), ``vision`` the space the
two agents have *not* seen free in their egocentric maps (no privileged map). Given the raster,

1. For each of ``2·n_yaw`` heading slices, the obstacles are convolved (``cv2.filter2D``) with the
   formation's footprint swept over the slice (±1/4 bin), inflated by ``clearance`` plus the lattice's
   discretisation error: one configuration-space slice per heading. Slice ``2b`` holds the states of
   heading bin ``b``; slice ``2b+1`` (between bins ``b`` and ``b+1``) is checked at the midpoint of a turn.
2. The lattice is every ``step``-th raster pixel of the even slices; moves go to the 26 neighbours in
   (x, y, yaw) (turns of one bin, in place or while moving), checked at both ends and at their raster
   midpoint. Edge cost: distance × (1 + ``w_lateral``·|sin(direction − heading)|) (moving the formation
   sideways is dearer than along its axis) + ``w_turn``·|Δyaw|, × (1 + the clearance penalty of its ends).
3. :meth:`LatticeSpace.search` runs one Dijkstra from a set of source states (the goal states for a
   cost-to-go tree, or the start state), :meth:`LatticeSpace.walk` follows the predecessors.

Units: metres, radians; the raster's pixel (col, row) is world (``ox`` + col·``res``, ``oy`` + row·``res``).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from hrc_bench.cognition.footprint import Formation, interpolate, wrap
from hrc_bench.cognition.paths import YAW_WEIGHT


@dataclass
class LatticeConfig:
    """The search's resolution and costs (the oracle's :class:`~hrc_bench.cognition.oracle.OracleConfig`
    and the vision provider's config carry these fields)."""

    lattice_res: float = 0.10          #: lattice spacing in x and y [m]
    n_yaw: int = 48                    #: heading bins (7.5°)
    raster_res: float = 0.05           #: C-space raster resolution [m]; lattice_res = an even multiple
    clearance: float = 0.03            #: extra free space kept round the formation [m]
    w_lateral: float = 1.0             #: extra cost factor for moving across the object's axis
    w_turn: float = 0.6                #: cost of turning [m/rad]
    w_clear: float = 1.0               #: clearance penalty weight
    clear_d0: float = 0.30             #: penalty fades out this far from C-obstacles [m]


@functools.lru_cache(maxsize=16)
def _kernels(form: Formation, res: float, n_yaw: int, clearance: float) -> tuple[int, tuple[np.ndarray, ...]]:
    half_px = res / math.sqrt(2)  # a pixel centre is this close to any point of its pixel
    # Inflation of the footprint kernel: pixel sampling (half_px), the lattice motion between checked
    # pixels (edges are checked at both ends and at their raster midpoint: ≤ half_px away), the
    # sampling of headings within a slice, and the requested clearance.
    n_sl = 2 * n_yaw
    dsl = 2 * math.pi / n_sl
    n_sub = 5
    infl = clearance + 2 * half_px + form.radius * (dsl / (n_sub - 1)) / 2
    kf = form.inflated(infl)
    kr = int(math.ceil(kf.radius / res)) + 2
    off = np.arange(-kr, kr + 1) * res
    KX, KY = np.meshgrid(off, off)
    kpts = np.column_stack([KX.ravel(), KY.ravel()])
    out = []
    for th in np.arange(n_sl) * dsl:
        k = np.zeros(len(kpts), bool)
        for t in th + np.linspace(-dsl / 2, dsl / 2, n_sub):
            k |= kf.contains((0.0, 0.0, t), kpts)
        k = k.reshape(KX.shape).astype(np.float32)
        k.setflags(write=False)
        out.append(k)
    return kr, tuple(out)


def footprint_kernels(form: Formation, cfg) -> tuple[int, tuple[np.ndarray, ...]]:
    """``(kr, kernels)``: per heading slice (2·``cfg.n_yaw``, slice s at s·π/n_yaw) the (2kr+1)² float32 mask
    of the formation swept over the slice (±1/4 bin, 5 samples) and inflated by ``cfg.clearance`` plus the
    lattice's discretisation error, at ``cfg.raster_res`` [m/px]; cached (a pure function of its inputs)."""
    return _kernels(form, float(cfg.raster_res), int(cfg.n_yaw), float(cfg.clearance))


def lattice_step(cfg) -> int:
    """Raster pixels per lattice step; raises ValueError unless ``lattice_res`` is an even multiple of
    ``raster_res``."""
    step = int(round(cfg.lattice_res / cfg.raster_res))
    if step < 2 or step % 2 or abs(step * cfg.raster_res - cfg.lattice_res) > 1e-9:
        raise ValueError(f"lattice_res ({cfg.lattice_res}) must be an even multiple of raster_res "
                         f"({cfg.raster_res})")
    return step


class LatticeSpace:
    """Configuration space and lattice graph of ``form`` over ``obst`` (H, W) uint8 (1 = obstacle), whose
    pixel (0, 0) is at world ``origin`` = (ox, oy), ``cfg.raster_res`` metres a pixel (module docstring).

    ``free`` / ``clear`` (2·n_yaw, H, W): the raster C-space and the distance to its nearest obstacle [m];
    ``lat_free`` / ``lat_clear`` (n_yaw, nj, ni): the same on the lattice (``shape``); ``yaws`` (n_yaw,).
    ``clear_obst`` (H, W) uint8, optional: the obstacles the clearance (the edge penalty, the shortcuts'
    comfort) is measured from, where they are not those that bound the free space (a map whose unknown
    space is blocked but should not push the path away as a seen wall does); default ``obst``."""

    def __init__(self, obst: np.ndarray, origin: tuple[float, float], form: Formation, cfg,
                 clear_obst: np.ndarray | None = None):
        self.cfg = cfg
        self.step = lattice_step(cfg)
        res = cfg.raster_res
        self.ox, self.oy, self.res = float(origin[0]), float(origin[1]), res
        dsl = math.pi / cfg.n_yaw
        self.yaws = np.arange(cfg.n_yaw) * (2 * dsl)
        self.free, self.clear = [], []
        obst_f = obst.astype(np.float32)
        clear_f = None if clear_obst is None else clear_obst.astype(np.float32)
        kr, kernels = footprint_kernels(form, cfg)
        for k in kernels:
            c = cv2.filter2D(obst_f, -1, k, anchor=(kr, kr), borderType=cv2.BORDER_CONSTANT)
            free = (c < 0.5).astype(np.uint8)
            self.free.append(free)
            if clear_f is not None:
                c = cv2.filter2D(clear_f, -1, k, anchor=(kr, kr), borderType=cv2.BORDER_CONSTANT)
                self.clear.append(np.where(free, cv2.distanceTransform((c < 0.5).astype(np.uint8), cv2.DIST_L2, 3)
                                           * res, 0.0).astype(np.float32))
            else:
                self.clear.append(cv2.distanceTransform(free, cv2.DIST_L2, 3) * res)
        self.free = np.stack(self.free).astype(bool)  # (2·n_yaw, H, W) raster C-space
        self.clear = np.stack(self.clear)             # (2·n_yaw, H, W) distance to the nearest C-obstacle [m]
        step = self.step
        self.lat_free = self.free[0::2, ::step, ::step]
        self.lat_clear = self.clear[0::2, ::step, ::step]
        self.shape = self.lat_free.shape

    # --- coordinates -------------------------------------------------------------------------------
    def to_px(self, xy: np.ndarray) -> np.ndarray:
        """World (n, 2) → raster pixel (col, row) floats."""
        return np.column_stack([(xy[:, 0] - self.ox) / self.res, (xy[:, 1] - self.oy) / self.res])

    def node_pose(self, node: int) -> np.ndarray:
        """The (3,) world pose (x, y, yaw) of lattice state ``node``."""
        b, j, i = np.unravel_index(node, self.shape)
        lr = self.cfg.lattice_res
        return np.array([self.ox + i * lr, self.oy + j * lr, wrap(self.yaws[b])])

    def node_xy(self) -> tuple[np.ndarray, np.ndarray]:
        """World x and y (nj, ni) of the lattice's positions."""
        nb, nj, ni = self.shape
        jj, ii = np.mgrid[0:nj, 0:ni]
        return self.ox + ii * self.cfg.lattice_res, self.oy + jj * self.cfg.lattice_res

    # --- search ------------------------------------------------------------------------------------
    def search(self, sources) -> tuple[np.ndarray, np.ndarray]:
        """One Dijkstra from the lattice states ``sources`` over the free lattice (undirected edges):
        (dist (n,) [cost], pred (n,) int, −9999 at a source and where unreached)."""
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
        if not rows:
            dist = np.full(n, np.inf)
            dist[np.asarray(sources, int)] = 0.0
            return dist, np.full(n, -9999, np.int32)
        graph = coo_matrix((np.concatenate(costs), (np.concatenate(rows), np.concatenate(cols))),
                           shape=(n, n)).tocsr()
        dist, pred, _ = dijkstra(graph, directed=False, indices=sources, min_only=True,
                                 return_predecessors=True)
        return dist, pred

    # --- queries -----------------------------------------------------------------------------------
    def nearest(self, pose, ok: np.ndarray, radii=(1, 3, 6)) -> int | None:
        """The lattice state nearest to ``pose`` (x, y, yaw) — by planar distance + ``YAW_WEIGHT``·|Δyaw| —
        among those where ``ok`` (n,) bool holds, looking ``radii`` lattice steps round it in turn; None
        when there is none within the last radius."""
        cfg = self.cfg
        nb, nj, ni = self.shape
        fi, fj = (pose[0] - self.ox) / cfg.lattice_res, (pose[1] - self.oy) / cfg.lattice_res
        fb = float(wrap(pose[2])) % (2 * math.pi) / (2 * math.pi / nb)
        best, best_d = None, math.inf
        for rad in radii:
            i0, j0 = int(round(fi)), int(round(fj))
            ii = np.arange(max(0, i0 - rad), min(ni, i0 + rad + 1))
            jj = np.arange(max(0, j0 - rad), min(nj, j0 + rad + 1))
            bb = np.arange(nb)
            B, J, I = np.meshgrid(bb, jj, ii, indexing="ij")
            node = np.ravel_multi_index((B, J, I), self.shape)
            reach = ok[node]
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

    @staticmethod
    def walk(pred: np.ndarray, node: int) -> list[int]:
        """``node`` and its predecessors up to the search's source."""
        out = [node]
        while pred[out[-1]] >= 0:
            out.append(int(pred[out[-1]]))
        return out

    def _motion_cells(self, a, b):
        """(bins, rows, cols) of the raster cells of the poses along the motion a → b; None if one is off it."""
        p = interpolate(a, b, self.res, math.radians(3.0))
        px = np.round(self.to_px(p[:, :2])).astype(int)
        nb = self.free.shape[0]
        bins = np.round((p[:, 2] % (2 * math.pi)) / (2 * math.pi / nb)).astype(int) % nb
        H, W = self.free.shape[1:]
        if (px[:, 0] < 0).any() or (px[:, 1] < 0).any() or (px[:, 0] >= W).any() or (px[:, 1] >= H).any():
            return None
        return bins, px[:, 1], px[:, 0]

    def free_along(self, a, b) -> np.ndarray | None:
        """(n,) bool: whether each pose along the motion a → b (``interpolate`` at the raster's resolution and
        3°) is free on the raster; None where one is off it."""
        cells = self._motion_cells(a, b)
        return None if cells is None else self.free[cells].astype(bool)

    def raster_clearance(self, a, b) -> float:
        """Smallest C-space clearance [m] on the raster along the motion a → b (−1 where it collides)."""
        cells = self._motion_cells(a, b)
        if cells is None or not self.free[cells].all():
            return -1.0
        return float(self.clear[cells].min())

    def shortcut(self, path: np.ndarray, comfort: float, segment_free=None) -> np.ndarray:
        """Greedy shortcut of ``path`` (n, 3): from each kept pose jump to the farthest later one whose straight
        motion stays free on the raster with at least min(``comfort``, the clearance the path had between
        them) and, if given, passes ``segment_free(a, b)`` (an exact check)."""
        n = len(path)
        seg_clear = np.array([max(self.raster_clearance(path[k], path[k + 1]), 0.0) for k in range(n - 1)])
        out, i = [path[0]], 0
        while i < n - 1:
            j_ok = i + 1
            for j in range(n - 1, i + 1, -1):
                need = min(comfort, float(seg_clear[i:j].min()))
                c = self.raster_clearance(path[i], path[j])
                if c >= need - 1e-9 and c >= 0 and (segment_free is None or segment_free(path[i], path[j])):
                    j_ok = j
                    break
            out.append(path[j_ok])
            i = j_ok
        return np.array(out)


def _shift(s: slice, d: int) -> slice:
    return slice(s.start + d, s.stop + d)
