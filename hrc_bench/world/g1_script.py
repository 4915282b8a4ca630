"""A scripted command sequence for the G1 in an empty world (walk, turn, side-step, crouch, reach) and the
tracking errors it produces. Shared by tests/world/test_g1.py, examples/g1_scripted.py and
benchmarks/bench_wbc.py.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pybullet as p
import pybullet_data

from ..control import command as C
from ..control.locomotion import rot2, wrap
from ..control.wbc import WBCConfig
from .g1 import G1Robot


@dataclass
class Phase:
    """Hold one command for `duration` [s]; errors are measured over the last `window` [s]."""

    name: str
    duration: float
    v: tuple = (0.0, 0.0, 0.0)  # v_x [m/s], v_y [m/s], ω [rad/s] heading frame
    dcom: float = 0.0  # CoM height offset from the nominal stance [m]
    pitch: float | None = None  # torso pitch [rad]; None = nominal
    dp: tuple = (0.0,) * 6  # wrist offsets [m] heading frame
    window: float = 1.6  # two gait periods


SCRIPT = (
    Phase("stand", 1.0, window=0.5),
    Phase("walk forward", 4.0, v=(0.5, 0.0, 0.0)),
    Phase("stop", 1.5, window=0.5),
    Phase("turn", 4.0, v=(0.0, 0.0, 0.5)),
    Phase("stop", 1.5, window=0.5),
    Phase("side-step", 4.0, v=(0.0, 0.2, 0.0)),
    Phase("stop", 1.5, window=0.5),
    Phase("crouch", 2.5, dcom=-0.10, pitch=0.15, window=0.5),
    Phase("stand up", 2.0, window=0.5),
    Phase("reach", 2.0, dp=(0.10, 0.05, 0.10, 0.10, -0.05, 0.10), window=0.5),
)


@dataclass
class PhaseResult:
    name: str
    v_cmd: np.ndarray  # (3,)
    v_meas: np.ndarray  # (3,) mean over the window (displacement / time), heading frame
    v_rel_err: float  # max over the commanded axes of |v_meas − v_cmd| / |v_cmd| (0 when standing)
    com_err: float  # max |H_com − H*| over the window [m]
    pitch_err: float  # max |α − α*| over the window [rad]
    wrist_err: float  # max wrist position error over the window [m]
    foot_lift: float  # highest foot sole above the floor during the phase [m]
    margin_min: float  # smallest balance margin [m]
    qp_failures: int
    extra: dict = field(default_factory=dict)


def make_world(gui: bool = False, physics_rate: float = 240.0, solver_iterations: int = 10) -> int:
    """A PyBullet client with gravity and a plane; returns its id."""
    cid = p.connect(p.GUI if gui else p.DIRECT)
    p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
    p.setGravity(0, 0, -9.81, physicsClientId=cid)
    p.setPhysicsEngineParameter(fixedTimeStep=1.0 / physics_rate, numSolverIterations=solver_iterations,
                                physicsClientId=cid)
    p.loadURDF("plane.urdf", physicsClientId=cid)
    return cid


def run_script(robot: G1Robot, client: int, script=SCRIPT, physics_rate: float = 240.0,
               gui: bool = False, on_step=None) -> list[PhaseResult]:
    """Run the phases; returns one PhaseResult each. on_step(robot) is called after every physics step."""
    dt = 1.0 / physics_rate
    H0, th0 = robot.nominal_posture()
    results = []
    steps_per_policy = int(round(physics_rate / 2))  # the command is re-sent at 2 Hz like an agent would
    for ph in script:
        u = C.zeros()
        u[:3] = ph.v
        u[C.HCOM] = H0 + ph.dcom
        u[C.PITCH] = th0 if ph.pitch is None else ph.pitch
        u[5:11] = ph.dp
        n = int(round(ph.duration * physics_rate))
        nw = int(round(ph.window * physics_rate))
        com_e = pitch_e = wrist_e = lift = 0.0
        mmin = np.inf
        fails0 = robot.ctrl.qp_failures
        start = None
        for k in range(n):
            if k % steps_per_policy == 0:
                robot.set_command(u)
            robot.pre_step(dt)
            p.stepSimulation(physicsClientId=client)
            if gui:
                time.sleep(dt)
            if on_step is not None:
                on_step(robot)
            for fl in robot.foot_links:
                lift = max(lift, p.getLinkState(robot.body_id, fl, physicsClientId=client)[4][2] - 0.035)
            if k >= n - nw:
                s = robot.state()
                if start is None:
                    start = (s.base_xy.copy(), s.yaw)
                com_e = max(com_e, abs(s.com_height - u[C.HCOM]))
                pitch_e = max(pitch_e, abs(s.torso_pitch - u[C.PITCH]))
                R = rot2(s.yaw)
                target = robot.ctrl.wrist_base + u[5:11].reshape(2, 3)
                tw = target.copy()
                tw[:, :2] = s.base_xy + target[:, :2] @ R.T
                wrist_e = max(wrist_e, float(np.linalg.norm(s.wrists - tw, axis=1).max()))
                mmin = min(mmin, s.balance_margin)
        s = robot.state()
        T = nw * dt
        d = rot2(start[1]).T @ (s.base_xy - start[0])
        v_meas = np.array([d[0] / T, d[1] / T, wrap(s.yaw - start[1]) / T])
        v_cmd = np.array(ph.v, float)
        axes = np.abs(v_cmd) > 1e-9
        v_rel = float(np.max(np.abs(v_meas[axes] - v_cmd[axes]) / np.abs(v_cmd[axes]))) if axes.any() else 0.0
        desc = []
        if axes.any():
            desc.append("v=" + ",".join(f"{x:g}" for x in v_cmd))
        if ph.dcom:
            desc.append(f"ΔH={ph.dcom:+g} m")
        if ph.pitch is not None:
            desc.append(f"α={ph.pitch:g} rad")
        if any(ph.dp):
            desc.append("Δp=" + ",".join(f"{x:+g}" for x in ph.dp))
        results.append(PhaseResult(ph.name, v_cmd, v_meas, v_rel, com_e, pitch_e, wrist_e, lift, mmin,
                                   robot.ctrl.qp_failures - fails0, {"command": " ".join(desc) or "nominal"}))
    return results


def format_results(results: list[PhaseResult]) -> str:
    rows = ["| phase | command | v measured (x, y, ω) | v err | CoM err [cm] | pitch err [°] | wrist err [cm] | foot lift [cm] | min margin [cm] | QP fails |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        rows.append(f"| {r.name} | {r.extra.get('command', '')} | {np.round(r.v_meas, 3).tolist()} | "
                    f"{100 * r.v_rel_err:.1f} % | {100 * r.com_err:.2f} | {np.degrees(r.pitch_err):.2f} | "
                    f"{100 * r.wrist_err:.2f} | {100 * r.foot_lift:.1f} | {100 * r.margin_min:.1f} | {r.qp_failures} |")
    return "\n".join(rows)


def default_robot(client: int, cfg: WBCConfig | None = None) -> G1Robot:
    return G1Robot(client, cfg)
