"""Every task Jacobian against central finite differences in the tangent space (pin.integrate)."""
import numpy as np
import pinocchio as pin
import pytest

from hrc_bench.control.g1_model import FEET, HANDS, PELVIS, TORSO, build_model, nominal_joints
from hrc_bench.control.tasks import (ComHeightTask, ComPlanarTask, FrameTask, Kinematics, PitchTask, PlanarBaseTask,
                                     PositionTask, PostureTask, UprightTask)

MODEL, _ = build_model()


def _tasks():
    m = MODEL
    rng = np.random.default_rng(0)
    ft = FrameTask(m, FEET[0], 1.0)
    ft.target = pin.SE3(pin.utils.rpyToMatrix(0.1, -0.2, 0.3), np.array([0.1, 0.1, 0.03]))
    pb = PlanarBaseTask(m, PELVIS, 1.0)
    pb.target[:] = [0.2, -0.1, 3.0]  # yaw near ±π exercises the wrap
    pt = PitchTask(m, TORSO, 1.0)
    pt.target = 0.2
    ch = ComHeightTask(1.0)
    ch.target = 0.6
    ps = PositionTask(m, HANDS[1], 1.0)
    ps.target[:] = [0.3, -0.2, 0.8]
    po = PostureTask(m, 1.0)
    po.target[:] = rng.normal(size=m.nv - 6) * 0.1
    cp = ComPlanarTask(1.0)
    cp.target[:] = [0.05, 0.0]
    pbl = PlanarBaseTask(m, PELVIS, 1.0, level=True)
    pbl.target[:] = [0.1, 0.0, -3.0]
    ptr = PitchTask(m, TORSO, 1.0, roll=True)
    ptr.target = -0.1
    return [ft, FrameTask(m, FEET[1], 1.0), pb, pbl, ptr, UprightTask(m, PELVIS, 1.0), UprightTask(m, TORSO, 1.0, axes=(1,)), pt, ch, cp, ps, po]


def _random_q(rng):
    q = np.concatenate([[0.1, -0.2, 0.75], pin.Quaternion(pin.utils.rpyToMatrix(*rng.normal(size=3) * 0.3)).coeffs(),
                        nominal_joints(MODEL) + rng.normal(size=MODEL.nq - 7) * 0.2])
    return q


@pytest.mark.parametrize("task", _tasks(), ids=lambda t: type(t).__name__)
def test_jacobian_matches_finite_differences(task):
    rng = np.random.default_rng(1)
    kin = Kinematics(MODEL)
    eps = 1e-6
    for _ in range(3):
        q = _random_q(rng)
        J = task.jacobian(kin.update(q)).copy()
        Jfd = np.empty_like(J)
        for i in range(MODEL.nv):
            dv = np.zeros(MODEL.nv)
            dv[i] = eps
            ep = task.error(kin.update(pin.integrate(MODEL, q, dv))).copy()
            em = task.error(kin.update(pin.integrate(MODEL, q, -dv))).copy()
            Jfd[:, i] = (ep - em) / (2 * eps)
        np.testing.assert_allclose(J, Jfd, atol=1e-5, rtol=1e-4)


def test_objective_is_the_weighted_least_squares_of_the_task():
    kin = Kinematics(MODEL).update(_random_q(np.random.default_rng(2)))
    t = PositionTask(MODEL, HANDS[0], [1.0, 2.0, 3.0], gain=0.5)
    t.target[:] = [0.3, 0.2, 0.8]
    t.feedforward[:] = [0.1, 0.0, -0.1]
    H, c = t.objective(kin, 0.01)
    J, e = t.jacobian(kin), t.error(kin)
    W = np.diag(t.weight)
    r = 0.5 * e / 0.01 - t.feedforward
    np.testing.assert_allclose(H, J.T @ W @ J)
    np.testing.assert_allclose(c, J.T @ W @ r)
