"""QP layer: fixed sparsity across updates, agreement with a dense solve, and the failure path."""
import numpy as np
import pytest

from hrc_bench.control import command as C
from hrc_bench.control.qp import OSQPSettings, QPProblem, QPSolver
from hrc_bench.control.wbc import G1WholeBodyController, WBCConfig
from hrc_bench.errors import SolverFailure


def _box_problem(H, c, lo, hi):
    n = len(c)
    G = np.vstack([np.eye(n), -np.eye(n)])
    return QPProblem(H, c, G, np.concatenate([hi, -lo]))


def test_pattern_survives_entries_that_were_zero_at_setup():
    n = 4
    H = np.eye(n)  # off-diagonal zeros at setup
    s = QPSolver(OSQPSettings(eps_abs=1e-8, eps_rel=1e-8, max_iter=10000))
    x = s.solve(_box_problem(H, -np.ones(n), -10 * np.ones(n), 10 * np.ones(n)))
    np.testing.assert_allclose(x, np.ones(n), atol=1e-5)
    rng = np.random.default_rng(0)
    A = rng.normal(size=(n, n))
    H2 = A @ A.T + np.eye(n)
    c2 = rng.normal(size=n)
    x = s.solve(_box_problem(H2, c2, -10 * np.ones(n), 10 * np.ones(n)))
    np.testing.assert_allclose(x, np.linalg.solve(H2, -c2), atol=1e-4)


def test_infeasible_bounds_raise_solver_failure():
    n = 3
    s = QPSolver()
    s.solve(_box_problem(np.eye(n), np.zeros(n), -np.ones(n), np.ones(n)))
    with pytest.raises(SolverFailure) as exc:
        s.solve(_box_problem(np.eye(n), np.zeros(n), np.ones(n), -np.ones(n)))  # lo > hi
    assert "infeasible" in exc.value.status


def test_non_finite_data_raise_instead_of_returning_nan():
    s = QPSolver()
    prob = _box_problem(np.eye(2), np.array([np.nan, 0.0]), -np.ones(2), np.ones(2))
    with pytest.raises(SolverFailure):
        s.solve(prob)


def test_controller_falls_back_to_holding_q_ref_when_the_qp_fails():
    c = G1WholeBodyController(WBCConfig())
    c.reset()
    u = C.zeros()
    u[C.HCOM], u[C.PITCH] = c.nominal
    u[C.VX] = 0.5
    c.set_command(u)
    for _ in range(30):
        c.tick()
    assert c.qp_failures == 0
    c.solver.settings.max_iter = 1  # takes effect at the next setup
    c.solver.setup(c.problem)
    q_before = c.q_ref.copy()
    q = c.tick()
    assert c.qp_failures == 1
    np.testing.assert_array_equal(q, q_before)
    assert np.all(c.v_ref == 0.0) and np.all(c.loco.v_body == 0.0)
    assert np.isfinite(q).all()


def test_unreachable_wrist_targets_raise_a_controller_error():
    from hrc_bench.errors import ControllerError
    c = G1WholeBodyController()
    with pytest.raises(ControllerError, match="unreachable"):
        c.reset((0, 0, 0), c.default_wrists + np.array([[1.0, 0, 0], [1.0, 0, 0]]))


def test_bad_commands_are_rejected_with_a_typed_error():
    """A command is not an action (those are validated where they enter the engine): a bad one is a bug of
    the caller, a ControllerError, never a NaN in the QP."""
    from hrc_bench.errors import ActionError, ControllerError
    c = G1WholeBodyController()
    c.reset()
    for bad in (np.full(11, np.nan), np.zeros(5)):
        with pytest.raises(ControllerError, match=r"finite \(11,\)") as e:
            c.set_command(bad)
        assert not isinstance(e.value, ActionError)


def test_pull_back_turns_and_moves_the_whole_reference_rigidly():
    import pinocchio as pin
    c = G1WholeBodyController()
    c.reset((0.0, 0.0, 0.0))
    feet0 = [f.pos.copy() for f in c.loco.feet]
    c.pull_back(np.array([0.0, 0.0]), 0.5)  # measured yaw 0.5 rad off: turn back to the 0.2 bound
    R = pin.Quaternion(c.q_ref[3:7]).matrix()
    assert np.isclose(np.arctan2(R[1, 0], R[0, 0]), 0.3)
    assert np.isclose(c.loco.base[2], 0.3)
    for f, p0 in zip(c.loco.feet, feet0):
        assert np.isclose(f.yaw, 0.3)
        assert np.isclose(np.linalg.norm(f.pos[:2] - c.q_ref[:2]), np.linalg.norm(p0[:2]))
    c.pull_back(np.array([0.5, 0.0]), 0.3)  # 0.5 m away: translated to 0.1 m
    assert np.isclose(np.hypot(*(c.q_ref[:2] - [0.5, 0.0])), c.cfg.base_max_drift)
    assert np.isclose(c.loco.base[0], 0.4)
    q = c.tick()
    assert np.isfinite(q).all() and c.qp_failures == 0
