import math

import numpy as np
import pybullet as p
import pytest

from hrc_bench.world.grasp import ObjectKinematics, SpringGrasp


@pytest.fixture
def world():
    c = p.connect(p.DIRECT)
    box = p.createMultiBody(5.0, p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.2, 0.1], physicsClientId=c),
                            basePosition=[0.1, -0.2, 0.8], baseOrientation=p.getQuaternionFromEuler([0.1, -0.05, 0.7]),
                            physicsClientId=c)
    holder = p.createMultiBody(1.0, p.createCollisionShape(p.GEOM_SPHERE, radius=0.05, physicsClientId=c),
                               basePosition=[1.0, 0.0, 0.8], physicsClientId=c)
    p.resetBaseVelocity(box, [0.2, -0.1, 0.05], [0.3, -0.2, 0.4], physicsClientId=c)
    yield c, box, holder
    p.disconnect(c)


def _array_force(g, kin, hand, vel):
    """F on the object as the array code computed it (k (hand − grasp) + d (v_hand − v_grasp), bounded)."""
    r = kin.rot @ g.local
    gp, gv = kin.pos + r, kin.lin_a + np.cross(np.asarray(kin.ang), r)
    f = g.k * (np.asarray(hand) - gp) + g.d * (np.asarray(vel) - gv)
    n = math.sqrt(f.dot(f))
    return f * (g.max_force / n) if n > g.max_force else f


@pytest.mark.parametrize("offset", [0.01, 0.3, 2.0])   # well inside the bound, near it, far over it
def test_the_spring_force_is_the_array_formula_to_the_last_bit(world, offset):
    c, box, holder = world
    kin = ObjectKinematics(c, box)
    g = SpringGrasp(c, box, [0.3, 0.1, 0.0], holder, stiffness=800.0, damping=60.0, max_force=250.0,
                    kinematics=kin)
    gp = g.grasp_point()[0]
    hand, vel = gp + np.array([offset, -0.5 * offset, 0.2 * offset]), np.array([0.1, 0.4, -0.2])
    g.apply(hand, vel)
    want = _array_force(g, kin, hand, vel)
    assert np.linalg.norm(want) <= g.max_force * (1 + 1e-12)
    assert g.force().tobytes() == (-want).tobytes()
    g.apply(tuple(hand.tolist()), tuple(vel.tolist()))   # tuples (PyBullet's link states) are the same input
    assert g.force().tobytes() == (-want).tobytes()


def test_a_released_grasp_applies_and_feels_nothing(world):
    c, box, holder = world
    g = SpringGrasp(c, box, [0.3, 0.1, 0.0], holder, kinematics=ObjectKinematics(c, box))
    g.release()
    g.apply(np.zeros(3), np.zeros(3))
    assert not g.force().any()
