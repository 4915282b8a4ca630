"""The whole-body QP: `build_qp` assembles an inspectable problem from tasks and limits; `QPSolver` solves
it with OSQP on a sparsity pattern fixed at setup (mink's build_ik / solve_ik split, without the rebuild).

    minimise  ½ vᵀ H v + cᵀ v     subject to   G v ≤ h          v ∈ R^nv (nv = 35 for the G1)

OSQP form: P = H (upper triangle, all n(n+1)/2 entries kept so that exact zeros never change the pattern),
A = the distinct rows of G up to sign, l ≤ A v ≤ u (pattern = the non-zeros of G at setup; limits must keep
a constant structure, a later non-zero outside it raises `SolverFailure`).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np
import osqp
import scipy.sparse as sp

from ..errors import SolverFailure

_INF = 1e30  # OSQP_INFTY: OSQP treats bounds beyond it as infinite


@dataclass
class QPProblem:
    """min ½ vᵀHv + cᵀv s.t. Gv ≤ h.  H (n, n), c (n,), G (m, n), h (m,)."""

    H: np.ndarray
    c: np.ndarray
    G: np.ndarray
    h: np.ndarray
    G_version: int = 0  #: bumped by build_qp whenever a limit returns a new G (its values may have changed)
    #: build_qp's buffers for refilling this problem in place (stacked J and e, their per-task views, the row
    #: gains, the limits' last G objects); nothing else reads them
    work: dict = field(default_factory=dict, repr=False, compare=False)


def build_qp(tasks, limits, kin, dt: float, damping: float = 1e-4, out: QPProblem | None = None) -> QPProblem:
    """Sum the tasks' objectives and stack the limits' inequalities at the configuration of `kin`.

    Equivalent to H = λI + Σ_t H_t, c = Σ_t c_t with (H_t, c_t) = t.objective(kin, dt); computed here as one
    stacked product Jᵀ W J over all task rows (one BLAS call instead of one per task), with joint-diagonal
    tasks (posture) added to the diagonal. damping λ: Tikhonov term ½λ‖v‖² that keeps H positive definite.
    `out`: the problem returned by the previous call with the same tasks and limits, refilled in place.
    """
    nv = kin.model.nv
    stacked = [t for t in tasks if not t.diagonal]
    m = sum(t.dim for t in stacked)
    if out is None or out.work.get("rows") != m:
        Gs, hs = zip(*(lim.constraint(kin.q, dt) for lim in limits)) if limits else ((np.zeros((0, nv)),), (np.zeros(0),))
        out = QPProblem(np.zeros((nv, nv)), np.zeros(nv), np.vstack(Gs), np.concatenate(hs))
        W = out.work
        W["rows"], W["J"], W["e"] = m, np.zeros((m, nv)), np.zeros(m)
        starts = np.cumsum([0] + [t.dim for t in stacked])
        W["views"] = [(W["e"][a:a + t.dim], W["J"][a:a + t.dim]) for a, t in zip(starts, stacked)]
    W = out.work
    J, E = W["J"], W["e"]
    diag = np.full(nv, damping)
    c_diag = np.zeros(nv)
    for t in tasks:
        if t.diagonal:
            e, _ = t.compute(kin)
            diag[6:] += t.weight
            c_diag[6:] += t.weight * t.residual(e, dt)
    for t, (Ev, Jv) in zip(stacked, W["views"]):
        t.compute_into(kin, Ev, Jv)
    # r = k e / dt − v_ff row by row, W the row weights
    gains = tuple(t.gain for t in stacked)
    if gains != W.get("gains"):
        W["gains"] = gains
        W["gain"] = np.repeat(gains, [t.dim for t in stacked])
    gain = W["gain"]
    w = np.concatenate([t.weight for t in stacked])
    r = gain * E / dt - np.concatenate([t.feedforward for t in stacked])
    WJ = J * w[:, None]
    np.matmul(J.T, WJ, out=out.H)
    out.H.flat[:: nv + 1] += diag
    np.matmul(WJ.T, r, out=out.c)
    out.c += c_diag
    row = 0
    Gids = []
    for lim in limits:
        G, h = lim.constraint(kin.q, dt)
        m = len(h)
        if G is not W.get("G_src", {}).get(id(lim)):
            out.G[row:row + m] = G
            out.G_version += 1
        Gids.append((id(lim), G))
        out.h[row:row + m] = h
        row += m
    W["G_src"] = dict(Gids)
    return out


@dataclass
class OSQPSettings:
    """OSQP 1.x settings used by `QPSolver` (see osqp.org/docs/interfaces/solver_settings)."""

    eps_abs: float = 1e-3  #: absolute tolerance (units of v, rad/s or m/s: 1e-5 rad per 120 Hz tick)
    eps_rel: float = 1e-3  #: relative tolerance
    max_iter: int = 400  #: ADMM iteration cap; hitting it is a failure
    rho: float = 0.01  #: ADMM step size (start value; 0.01 halved the p99 iteration count vs 0.1)
    adaptive_rho: bool = True  #: adapt rho (refactors the KKT matrix now and then); without it ADMM stalls
    #: when a joint velocity limit is active (P spans 5 decades)
    check_termination: int = 5  #: test convergence every k iterations
    polishing: bool = False  #: solution polishing (slow, rarely needed for IK)
    warm_starting: bool = True  #: start from the previous tick's primal/dual solution
    scaling: int = 0  #: Ruiz equilibration iterations; 0 (off) makes update(Px=…) 3× cheaper (10 vs 31 µs)
    #: and did not cost iterations on this problem


class QPSolver:
    """OSQP behind one seam: `setup(problem)` fixes the sparsity; `solve(problem)` updates values and solves.

    Raises `SolverFailure` (never returns NaN) when OSQP reports anything but solved / solved inaccurate,
    or when the solution is not finite.
    """

    ACCEPT = ("solved", "solved inaccurate")
    _accept = (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE)

    def __init__(self, settings: OSQPSettings | None = None):
        self.settings = dataclasses.replace(settings) if settings else OSQPSettings()  # own copy: cfg stays as given
        self._solver = None
        self.last_status = ""
        self.last_iter = 0

    def setup(self, problem: QPProblem) -> None:
        """Fix the sparsity: P = the full upper triangle of H; A = the distinct rows of G.

        Rows of G that are equal or opposite (e.g. the joint position and velocity limits on one joint, both
        ways) are merged into one two-sided OSQP row l ≤ a v ≤ u, u = min of the h of the rows equal to a,
        l = −min of the h of the rows equal to −a. That halves the KKT system here (64 instead of 151 rows).
        """
        H, G = problem.H, problem.G
        n = H.shape[0]
        # P: full upper triangle, CSC order = (col j, rows 0..j) = H[tril_indices] by symmetry
        self._pidx = np.tril_indices(n)
        self._plin = np.ravel_multi_index(self._pidx, (n, n))
        rows, cols = self._pidx[1], self._pidx[0]
        P = sp.csc_matrix((H[self._pidx], (rows, cols)), shape=(n, n))
        # group the rows of G by their direction up to sign (first non-zero positive)
        keys, plus, minus = [], [], []
        for i, g in enumerate(G):
            nz = np.flatnonzero(g)
            sign = 1.0 if len(nz) == 0 or g[nz[0]] > 0 else -1.0
            key = (sign * g).tobytes()
            if key not in keys:
                keys.append(key)
                plus.append([])
                minus.append([])
            k = keys.index(key)
            (plus if sign > 0 else minus)[k].append(i)
        m = len(h := problem.h)
        width = max(1, max(len(x) for x in plus + minus)) if keys else 1
        pad = lambda lists: np.array([x + [m] * (width - len(x)) for x in lists], dtype=np.intp).reshape(-1, width)
        self._plus, self._minus = pad(plus), pad(minus)  # indices into [h, +inf]
        self._rows = np.array([(plus[k] or minus[k])[0] for k in range(len(keys))], dtype=np.intp)
        self._rsign = np.array([1.0 if plus[k] else -1.0 for k in range(len(keys))])
        self._hext = np.empty(m + 1)
        self._hext[m] = np.inf
        A_dense = G[self._rows] * self._rsign[:, None] if len(keys) else np.zeros((0, n))
        self._amask = A_dense != 0.0
        ar, ac = np.nonzero(self._amask.T)  # column-major order of A's non-zeros
        self._aidx = (ac, ar)
        A = sp.csc_matrix((A_dense[self._aidx], (ac, ar)), shape=A_dense.shape)
        # rows with a single non-zero are bounds on one variable: the solution is projected onto them
        # after each solve, because ADMM meets constraints only to its tolerance (eps_abs + eps_rel·|u|)
        nnz_row = self._amask.sum(axis=1)
        self._box_rows = np.flatnonzero(nnz_row == 1)
        self._box_vars = np.argmax(self._amask[self._box_rows], axis=1) if len(self._box_rows) else np.zeros(0, np.intp)
        self._box_coef = A_dense[self._box_rows, self._box_vars] if len(self._box_rows) else np.zeros(0)
        self._l = self._u = None
        self._Gmask = G != 0.0
        self._G_version = problem.G_version
        l, u = self._bounds(h)
        self._l, self._u = l, u
        s = self.settings
        self._solver = osqp.OSQP()
        self._solver.setup(P, problem.c, A, l, u, verbose=False,
                           eps_abs=s.eps_abs, eps_rel=s.eps_rel, max_iter=s.max_iter, rho=s.rho,
                           adaptive_rho=s.adaptive_rho, check_termination=s.check_termination,
                           polishing=s.polishing, warm_starting=s.warm_starting, scaling=s.scaling)
        self._ext = getattr(self._solver, "_solver", None)

    def _bounds(self, h):
        self._hext[:-1] = h
        hx = self._hext
        if self._plus.shape[1] == 2:  # the G1's case: two limits on each joint
            return (-np.minimum(hx[self._minus[:, 0]], hx[self._minus[:, 1]]),
                    np.minimum(hx[self._plus[:, 0]], hx[self._plus[:, 1]]))
        return -hx[self._minus].min(axis=1), hx[self._plus].min(axis=1)

    def solve(self, problem: QPProblem) -> np.ndarray:
        """(n,) the minimiser v. Sets up on first call.

        The per-tick path talks to OSQP's compiled solver object (`OSQP._solver`: update_data_vec,
        update_data_mat, solve, info, solution) because the Python wrapper's update()/solve() spend more
        time building namespaces and looking up constants than OSQP spends solving (≈ 60 µs of 90 here).
        """
        if self._solver is None:
            self.setup(problem)
            kw = None
        else:
            l, u = self._bounds(problem.h)
            if np.any(l > u):  # OSQP would reject the update silently and solve the old problem
                raise SolverFailure("primal infeasible (a lower bound above its upper bound)")
            self._l, self._u = l, u
            kw = dict(Px=np.take(problem.H, self._plin), q=problem.c, l=np.maximum(l, -_INF), u=np.minimum(u, _INF))
            if problem.G_version != self._G_version:
                if problem.G[~self._Gmask].any():
                    raise SolverFailure("constraint matrix left its setup sparsity pattern")
                A_dense = problem.G[self._rows] * self._rsign[:, None]
                kw["Ax"] = A_dense[self._aidx]
                self._G_version = problem.G_version
        # a NaN or inf anywhere in H or c makes the sum non-finite; h may hold +inf but never NaN
        if not math.isfinite(problem.H.sum() + problem.c.sum()) or math.isnan(problem.h.sum()):
            raise SolverFailure("non-finite problem data")
        ext = self._ext
        if ext is None:  # a future OSQP without the attribute: the public (slower) path
            if kw:
                self._solver.update(**kw)
            res = self._solver.solve(raise_error=False)
            info, x = res.info, res.x
        else:
            if kw:
                ext.update_data_vec(q=kw["q"], l=kw["l"], u=kw["u"])
                ext.update_data_mat(P_x=kw["Px"], P_i=None, A_x=kw.get("Ax"), A_i=None)
            ext.solve()
            info, x = ext.info, ext.solution.x
        self.last_iter = info.iter
        self.last_status = info.status
        if info.status_val not in self._accept or not math.isfinite(x.sum()):
            raise SolverFailure(info.status)
        x = np.array(x)
        if len(self._box_rows):
            r, j, a = self._box_rows, self._box_vars, self._box_coef
            x[j] = np.minimum(np.maximum(x[j], self._l[r] / a), self._u[r] / a)
        return x
