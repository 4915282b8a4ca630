"""The G1 in PyBullet DIRECT: mass, reset, the scripted sequence's tracking errors, stepping, pull-back,
balance and several clients in one process."""
import numpy as np
import pybullet as p
import pytest

from hrc_bench.control import command as C
from hrc_bench.control.wbc import WBCConfig
from hrc_bench.world.g1 import G1Robot
from hrc_bench.world.g1_script import SCRIPT, make_world, run_script

PHYSICS_DT = 1 / 240


@pytest.fixture(scope="module")
def world():
    """The controller's tracking on its own: the balance regulation (which moves the pelvis back over the
    feet under a forward load, at the wrists' expense) is off here and tested below."""
    cid = make_world()
    robot = G1Robot(cid, WBCConfig(balance_gain=0.0))
    yield cid, robot
    p.disconnect(cid)


@pytest.fixture(scope="module")
def script_results(world):
    cid, robot = world
    robot.reset((0.0, 0.0, 0.0), robot.ctrl.default_wrists)
    return {r.name + str(i): r for i, r in enumerate(run_script(robot, cid))}


def test_total_mass_matches_pinocchio(world):
    cid, robot = world
    n = p.getNumJoints(robot.body_id, physicsClientId=cid)
    mass = sum(p.getDynamicsInfo(robot.body_id, j, physicsClientId=cid)[0] for j in range(-1, n))
    assert abs(mass - robot.ctrl.mass) < 1e-3
    assert abs(robot.ctrl.mass - 33.34) < 0.01


def test_reset_stands_with_the_hands_at_the_targets(world):
    cid, robot = world
    targets = robot.ctrl.default_wrists + np.array([[0.1, -0.03, 0.05], [0.1, 0.03, 0.05]])
    robot.reset((1.0, -2.0, 0.7), targets)
    s = robot.state()
    np.testing.assert_allclose(s.base_xy, [1.0, -2.0], atol=1e-3)
    assert abs(s.yaw - 0.7) < 1e-3
    R = np.array([[np.cos(0.7), -np.sin(0.7)], [np.sin(0.7), np.cos(0.7)]])
    world_t = targets.copy()
    world_t[:, :2] = s.base_xy + targets[:, :2] @ R.T
    assert np.abs(s.wrists - world_t).max() < 0.005
    H, pitch = robot.nominal_posture()
    assert abs(s.com_height - H) < 1e-3 and abs(s.torso_pitch - pitch) < 1e-3
    # it stays there
    for _ in range(120):
        robot.pre_step(PHYSICS_DT)
        p.stepSimulation(physicsClientId=cid)
    assert np.abs(robot.state().wrists - world_t).max() < 0.01
    lo, hi = robot.command_limits()
    assert lo.shape == hi.shape == (C.DIM,) and np.all(lo < hi)
    assert lo[C.VX] == -0.5 and hi[C.VX] == 1.0 and hi[C.VY] == 0.3 and hi[C.WZ] == 1.0


def test_walking_velocities_track_within_10_percent(script_results):
    moving = [r for r in script_results.values() if np.any(r.v_cmd != 0)]
    assert len(moving) == 3
    for r in moving:
        assert r.v_rel_err < 0.10, (r.name, r.v_cmd, r.v_meas)


@pytest.mark.parametrize("key", [ph.name + str(i) for i, ph in enumerate(SCRIPT)])
def test_posture_and_wrists_track(script_results, key):
    r = script_results[key]
    assert r.com_err < 0.01, r
    assert np.degrees(r.pitch_err) < 2.0, r
    assert r.wrist_err < 0.02, r
    assert r.qp_failures == 0
    assert r.margin_min > 0.0


def test_feet_step_rather_than_slide(script_results):
    for r in script_results.values():
        if np.any(r.v_cmd != 0):
            assert r.foot_lift > 0.04, (r.name, r.foot_lift)


def test_a_push_beyond_the_constraint_force_moves_the_robot_and_the_reference_follows(world):
    cid, robot = world
    robot.reset((0.0, 0.0, 0.0), robot.ctrl.default_wrists)
    for _ in range(120):  # 0.5 s, 200 N beyond the base constraint's bound
        robot.pre_step(PHYSICS_DT)
        p.applyExternalForce(robot.body_id, -1, [-(robot.cfg.base_max_force + 200.0), 0, 0], [0, 0, 0],
                             p.LINK_FRAME, physicsClientId=cid)
        p.stepSimulation(physicsClientId=cid)
    s = robot.state()
    assert s.base_xy[0] < -0.2  # pushed back
    gap = np.hypot(*(robot.ctrl.q_ref[:2] - s.base_xy))
    # the reference did not wind up: at most the drift bound plus one WBC period of motion
    assert gap < robot.cfg.base_max_drift + np.hypot(*s.base_vel_xy) * robot.ctrl.dt + 0.01


def test_hand_forces_that_tip_the_robot_are_balance_lost(world):
    cid, robot = world
    robot.reset((0.0, 0.0, 0.0), robot.ctrl.default_wrists)
    robot.set_hand_forces(np.array([[80.0, 0, 0], [80.0, 0, 0]]))  # pulled forward at ~0.7 m height
    for k in range(int((robot.cfg.balance_grace + 0.1) / PHYSICS_DT)):
        robot.pre_step(PHYSICS_DT)
        p.stepSimulation(physicsClientId=cid)
    s = robot.state()
    assert s.balance_margin < 0 and s.balance_lost
    robot.set_hand_forces(np.zeros((2, 3)))
    for k in range(12):
        robot.pre_step(PHYSICS_DT)
        p.stepSimulation(physicsClientId=cid)
    assert robot.state().balance_margin > 0 and not robot.state().balance_lost


def test_two_clients_are_independent():
    a, b = make_world(), make_world()
    try:
        ra, rb = G1Robot(a), G1Robot(b)
        u = C.zeros()
        u[C.HCOM], u[C.PITCH] = ra.nominal_posture()
        u[C.VX] = 0.5
        ra.set_command(u)
        for _ in range(240):
            for r, c in ((ra, a), (rb, b)):
                r.pre_step(PHYSICS_DT)
                p.stepSimulation(physicsClientId=c)
        assert ra.state().base_xy[0] > 0.2
        # rb, never commanded, moves exactly as a robot alone in its own world does (the balance regulation
        # settles its pelvis by a few mm): nothing leaks between clients
        c = make_world()
        rc = G1Robot(c)
        for _ in range(240):
            rc.pre_step(PHYSICS_DT)
            p.stepSimulation(physicsClientId=c)
        np.testing.assert_allclose(rb.state().base_xy, rc.state().base_xy, atol=1e-9)
        assert abs(rb.state().base_xy[0]) < 0.02
        p.disconnect(c)
    finally:
        p.disconnect(a)
        p.disconnect(b)


@pytest.mark.parametrize("rate", [100.0, 480.0])
def test_wbc_rates_that_do_not_divide_or_exceed_the_physics_rate(rate):
    from hrc_bench.control.wbc import WBCConfig
    from hrc_bench.world.g1_script import Phase
    cid = make_world()
    try:
        robot = G1Robot(cid, WBCConfig(wbc_rate=rate))
        (r,) = run_script(robot, cid, [Phase("walk", 3.0, v=(0.5, 0.0, 0.0))])
        assert r.v_rel_err < 0.10 and r.qp_failures == 0, r
    finally:
        p.disconnect(cid)


def test_qp_failures_surface_in_the_state_and_the_robot_holds_still(world):
    cid, robot = world
    robot.reset((0.0, 0.0, 0.0), robot.ctrl.default_wrists)
    u = C.zeros()
    u[C.HCOM], u[C.PITCH] = robot.nominal_posture()
    u[C.VX] = 0.5
    robot.set_command(u)
    robot.ctrl.solver.settings.max_iter = 1
    robot.ctrl.solver.setup(robot.ctrl.problem)
    try:
        for _ in range(48):
            robot.pre_step(PHYSICS_DT)
            p.stepSimulation(physicsClientId=cid)
        s = robot.state()
        assert s.qp_failures > 0
        assert np.isfinite(s.base_xy).all() and np.isfinite(s.wrists).all()
        assert abs(s.base_xy[0]) < 0.02  # the fallback zeroes the base velocity: the robot does not walk off
    finally:
        assert robot.cfg.osqp.max_iter > 1  # the solver's settings are its own copy
        robot.ctrl.solver.settings.max_iter = robot.cfg.osqp.max_iter
        robot.ctrl.solver.setup(robot.ctrl.problem)
        robot.reset((0.0, 0.0, 0.0), robot.ctrl.default_wrists)
    assert robot.state().qp_failures == 0


def test_the_resolved_config_is_json_serialisable(world):
    import dataclasses
    import json
    _, robot = world
    rec = json.loads(json.dumps(dataclasses.asdict(robot.cfg)))
    assert rec["wbc_rate"] == 120.0 and rec["gait"]["swing_time"] == 0.4 and rec["osqp"]["warm_starting"]


def test_balance_regulation_keeps_the_zmp_inside_under_a_forward_load():
    """Holding 4 kg at the hands and pulled forward by 2 × 10 N: without the regulation the ZMP sits on the
    toes' edge; with it the pelvis moves back and the margin stays positive."""
    forces = np.array([[10.0, 0.0, -20.0], [10.0, 0.0, -20.0]])
    margins = {}
    for gain in (0.0, WBCConfig().balance_gain):
        cid = make_world()
        robot = G1Robot(cid, WBCConfig(balance_gain=gain))
        robot.reset((0.0, 0.0, 0.0), robot.ctrl.default_wrists)
        u = np.zeros(C.DIM)
        u[C.HCOM], u[C.PITCH] = robot.nominal_posture()
        robot.set_command(u)
        ms = []
        for k in range(480):
            robot.set_hand_forces(forces)
            robot.pre_step(PHYSICS_DT)
            p.stepSimulation(physicsClientId=cid)
            if k >= 240:
                ms.append(robot.state().balance_margin)
        margins[gain] = min(ms)
        if gain > 0:
            assert robot.ctrl.balance_offset[0] < -0.01  # the pelvis went back
        p.disconnect(cid)
    assert margins[WBCConfig().balance_gain] > 0.02
    assert margins[WBCConfig().balance_gain] > margins[0.0] + 0.02
