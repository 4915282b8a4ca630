import math

import numpy as np
import pybullet as p
import pytest

import hrc_bench
from hrc_bench.task.observation import DIM, FRAME, SLICES


def test_layout_is_210_named_slices():
    assert DIM == 210
    assert SLICES["prev1"].stop - SLICES["prev1"].start == FRAME.stop == 58
    assert sum(s.stop - s.start for s in SLICES.values()) == 210


def _sense(core):
    """The world as it is now (no step), through the sensing piece's public API: (snapshot, observations)."""
    snap = core.sensing.read(core.spec, core.world.obj.state())
    anchors = core.cognition.next_anchors(snap.obj.pose2d)[:, :2]
    return snap, core.sensing.observe(core.spec, snap, anchors, object_wall_force=0.0)


@pytest.fixture
def env():
    e = hrc_bench.parallel_env("HRC-S21-v0")
    e.reset(seed=0)
    yield e
    e.close()


def test_moving_the_object_shifts_corner_and_com_slices(env):
    core = env.core
    _, before = _sense(core)
    body, c = core.world.bodies()["object"], core.world.client
    pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=c)
    p.resetBasePositionAndOrientation(body, [pos[0] + 1.0, pos[1], pos[2]], orn, physicsClientId=c)
    snap, after = _sense(core)
    for agent in ("g1", "human"):
        yaw = snap.states[agent].yaw
        shift = np.array([math.cos(yaw), -math.sin(yaw)])  # world +x in the agent's heading frame
        com_b, com_a = before[agent][SLICES["obj_com"]], after[agent][SLICES["obj_com"]]
        np.testing.assert_allclose(com_a[:2] - com_b[:2], shift, atol=1e-4)
        assert abs(com_a[2] - com_b[2]) < 1e-4
        cb = before[agent][SLICES["obj_corners"]].reshape(4, 3)
        ca = after[agent][SLICES["obj_corners"]].reshape(4, 3)
        np.testing.assert_allclose(ca[:, :2] - cb[:, :2], np.tile(shift, (4, 1)), atol=1e-4)
        # the agents themselves did not move
        np.testing.assert_allclose(after[agent][SLICES["ego_pos"]], before[agent][SLICES["ego_pos"]], atol=1e-6)
        # the previous frame of the new observation is the old current frame
        np.testing.assert_allclose(after[agent][SLICES["prev1"]], before[agent][FRAME], atol=1e-6)


def test_rays_see_the_gate_wall(env):
    _, obs = _sense(env.core)
    rays = obs["g1"][SLICES["rays"]]
    assert np.all((rays >= 0) & (rays <= 1))
    assert rays.max() > 0  # the S21 gate wall is within the 4 m range of the G1 or the partner is seen


def test_contact_flags_show_both_grasps(env):
    _, obs = _sense(env.core)
    np.testing.assert_array_equal(obs["g1"][SLICES["contacts"]][:3], [1, 1, 1])
