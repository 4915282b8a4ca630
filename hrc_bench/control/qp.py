"""The whole-body QP: `build_qp` assembles an inspectable problem from tasks and limits; `QPSolver` solves
it with OSQP on a sparsity pattern fixed at setup (mink's build_ik / solve_ik split, without the rebuild).

    minimise  ½ vᵀ H v + cᵀ v     subject to   G v ≤ h          v ∈ R^nv (nv = 35 for the G1)

OSQP form: P = H (upper triangle, all n(n+1)/2 entries kept so that exact zeros never change the pattern),
A = G (pattern = the non-zeros of G at setup; limits must keep a constant structure), l = −∞, u = h.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import osqp
import scipy.sparse as sp

from ..errors import SolverFailure


@dataclass
class QPProblem:
    """min ½ vᵀHv + cᵀv s.t. Gv ≤ h.  H (n, n), c (n,), G (m, n), h (m,)."""

    H: np.ndarray
    c: np.ndarray
    G: np.ndarray
    h: np.ndarray


def build_qp(tasks, limits, kin, dt: float, damping: float = 1e-4, out: QPProblem | None = None) -> QPProblem:
    """Sum the tasks' objectives and stack the limits' inequalities at the configuration of `kin`.

    damping [1/(unit²)]: Tikhonov term ½ λ‖v‖² that keeps H positive definite. `out`: a problem of the right
    shapes to fill in place (no allocation of the big arrays each tick).
    """
    nv = kin.model.nv
    if out is None:
        Gs, hs = zip(*(lim.constraint(kin.q, dt) for lim in limits)) if limits else ((np.zeros((0, nv)),), (np.zeros(0),))
        out = QPProblem(np.zeros((nv, nv)), np.zeros(nv), np.vstack(Gs), np.concatenate(hs))
    H, c = out.H, out.c
    H[:] = 0.0
    c[:] = 0.0
    H.flat[:: nv + 1] = damping
    for t in tasks:
        Ht, ct = t.objective(kin, dt)
        H += Ht
        c += ct
    row = 0
    for lim in limits:
        G, h = lim.constraint(kin.q, dt)
        m = len(h)
        out.G[row:row + m] = G
        out.h[row:row + m] = h
        row += m
    return out


@dataclass
class OSQPSettings:
    """OSQP 1.x settings used by `QPSolver` (see osqp.org/docs/interfaces/solver_settings)."""

    eps_abs: float = 1e-4  #: absolute tolerance (units of v, rad/s or m/s)
    eps_rel: float = 1e-4  #: relative tolerance
    max_iter: int = 400  #: ADMM iteration cap; hitting it is a failure
    rho: float = 0.1  #: ADMM step size (start value)
    adaptive_rho: bool = True  #: adapt rho (refactors the KKT matrix now and then); without it ADMM stalls
    #: when a joint velocity limit is active (P spans 5 decades)
    check_termination: int = 5  #: test convergence every k iterations
    polishing: bool = False  #: solution polishing (slow, rarely needed for IK)
    warm_starting: bool = True  #: start from the previous tick's primal/dual solution


class QPSolver:
    """OSQP behind one seam: `setup(problem)` fixes the sparsity; `solve(problem)` updates values and solves.

    Raises `SolverFailure` (never returns NaN) when OSQP reports anything but solved / solved inaccurate,
    or when the solution is not finite.
    """

    ACCEPT = ("solved", "solved inaccurate")

    def __init__(self, settings: OSQPSettings | None = None):
        self.settings = settings or OSQPSettings()
        self._solver = None
        self.last_status = ""
        self.last_iter = 0

    def setup(self, problem: QPProblem) -> None:
        n = problem.H.shape[0]
        # P: full upper triangle, CSC order = (col j, rows 0..j) = H[tril_indices] by symmetry
        self._pidx = np.tril_indices(n)
        rows, cols = self._pidx[1], self._pidx[0]
        P = sp.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
        P.sort_indices()
        self._amask = problem.G != 0.0
        ar, ac = np.nonzero(self._amask.T)  # ac = rows of G, column-major order
        self._aidx = (ac, ar)
        A = sp.csc_matrix((problem.G[self._aidx], (ac, ar)), shape=problem.G.shape)
        A.sort_indices()
        assert A.nnz == len(ac) and P.nnz == len(rows)  # construction invariant, not a runtime check
        self._l = np.full(len(problem.h), -np.inf)
        s = self.settings
        self._solver = osqp.OSQP()
        P.data[:] = problem.H[self._pidx]
        self._solver.setup(P, problem.c, A, self._l, problem.h, verbose=False,
                           eps_abs=s.eps_abs, eps_rel=s.eps_rel, max_iter=s.max_iter, rho=s.rho,
                           adaptive_rho=s.adaptive_rho, check_termination=s.check_termination,
                           polishing=s.polishing, warm_starting=s.warm_starting)
        self._G_last = problem.G.copy()

    def solve(self, problem: QPProblem) -> np.ndarray:
        """(n,) the minimiser v. Sets up on first call."""
        if self._solver is None:
            self.setup(problem)
            kw = {}
        else:
            kw = dict(Px=problem.H[self._pidx], q=problem.c, u=problem.h)
            if not np.array_equal(problem.G, self._G_last):
                if problem.G[~self._amask].any():
                    raise SolverFailure("constraint matrix left its setup sparsity pattern")
                kw["Ax"] = problem.G[self._aidx]
                self._G_last[:] = problem.G
        if not (np.isfinite(problem.H).all() and np.isfinite(problem.c).all() and not np.isnan(problem.h).any()):
            raise SolverFailure("non-finite problem data")
        if kw:
            self._solver.update(**kw)
        res = self._solver.solve(raise_error=False)
        self.last_status = res.info.status
        self.last_iter = res.info.iter
        if res.info.status not in self.ACCEPT or res.x is None or not np.isfinite(res.x).all():
            raise SolverFailure(res.info.status)
        return res.x
