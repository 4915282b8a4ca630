"""The G1 whole-body controller (model side, no simulator): command shaper → locomotion model →
whole-body differential-IK QP (Pinocchio + OSQP) → reference configuration q_ref at the WBC rate.

The QP's variable is the full floating-base velocity v (nv = 35) of the Pinocchio model; each tick

    q_ref ← pin.integrate(q_ref, v · dt)

and the simulator side (`hrc_bench.world.g1.G1Robot`) tracks q_ref: the base through a bounded-force
constraint, the 29 joints through position motors. All numbers are documented in docs/CONTROLLER.md.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..errors import ControllerError, SolverFailure
from . import command as C
from .balance import BalanceMonitor, margin, support_polygon, zmp, zmp_xy
from .g1_model import FEET, HANDS, PELVIS, SOLE_CORNERS, SOLE_HEIGHT, TORSO, build_model, nominal_joints
from .limits import JointPositionLimit, JointVelocityLimit
from .locomotion import GaitConfig, KinematicGait, LocomotionModel, rot2
from .qp import OSQPSettings, QPSolver, build_qp
from .shaper import DEFAULT_ACCEL, DEFAULT_RATE, CommandShaper
from .tasks import Kinematics, PitchTask
from .wbc_tasks import TickReference, make_tasks

#: the QP's tasks by name (control/wbc_tasks.py ``WBC_TASKS``), in row order
DEFAULT_TASKS = ("foot_left", "foot_right", "pelvis", "torso", "com_height", "com_xy", "wrist_left", "wrist_right",
                 "posture")


SOLE_CENTRE_X = float(SOLE_CORNERS[:, 0].mean())  # sole centre ahead of the ankle [m]


@dataclass
class WBCConfig:
    """Every rate, gain and limit of the G1 controller (docs/CONTROLLER.md gives the sources)."""

    wbc_rate: float = 120.0  #: whole-body QP rate f_high [Hz]; a divisor of the physics rate works best
    tasks: tuple = DEFAULT_TASKS  #: the QP's tasks by name, in row order (control/wbc_tasks.py registers them)
    # --- task weights [1/unit²] and per-tick gains k (share of the error removed per tick) ---
    w_foot: tuple = (1000.0, 1000.0, 1000.0, 300.0, 300.0, 300.0)  #: stance/swing foot pose (pos, rot)
    w_base: tuple = (100.0, 100.0, 100.0)  #: pelvis x, y, yaw
    w_upright: float = 10.0  #: pelvis roll/pitch level
    w_pitch: float = 300.0  #: torso pitch
    w_torso_roll: float = 300.0  #: torso roll kept level (else the QP lowers the CoM by rolling the waist)
    w_com: float = 1000.0  #: CoM height (above the wrists: an unreachable hand target must not crouch the robot)
    w_com_xy: float = 100.0  #: CoM ground projection, only while the locomotion model gives one (level 2)
    w_wrist: float = 30.0  #: each wrist position
    w_posture: float = 0.05  #: joint posture regularisation
    damping: float = 1e-4  #: Tikhonov ½λ‖v‖²
    gain: float = 0.2  #: task gain k for every task but posture (time constant dt/k ≈ 42 ms at 120 Hz)
    gain_posture: float = 0.1  #: posture task gain
    # --- hard limits ---
    joint_velocity_scale: float = 0.5  #: share of the URDF joint velocity limits (20–37 rad/s) allowed
    joint_position_gain: float = 0.95  #: approach rate to joint position limits (mink's default)
    joint_position_margin: float = 0.01  #: keep-out margin inside the URDF range [rad]
    # --- command shaper and ranges (after saturation) ---
    shaper_rate: tuple = tuple(DEFAULT_RATE)  #: |du/dt| per channel
    shaper_accel: tuple = tuple(DEFAULT_ACCEL)  #: |d²u/dt²| per channel
    com_range: tuple = (-0.12, 0.01)  #: H_com bounds relative to the reset stance [m] (reachable within 5 mm)
    pitch_range: tuple = (-0.1, 0.4)  #: torso pitch bounds [rad]
    wrist_range: float = 0.25  #: |Δp| per axis [m]
    gait: GaitConfig = field(default_factory=GaitConfig)  #: level-1 locomotion
    # --- simulator side (G1Robot) ---
    base_max_force: float = 600.0  #: bounded force of the base constraint [N] (≈ 1.8 × body weight)
    base_max_drift: float = 0.10  #: measured–reference base distance beyond which the reference is pulled back [m]
    base_max_yaw_drift: float = 0.2  #: measured–reference yaw gap beyond which the reference is turned back [rad]
    motor_position_gain: float = 0.3  #: PyBullet POSITION_CONTROL positionGain (implicit PD, dimensionless)
    motor_velocity_gain: float = 1.0  #: PyBullet POSITION_CONTROL velocityGain
    motor_force_scale: float = 1.0  #: share of the URDF effort limits (5–139 N·m) the motors may use
    # --- interaction admittance (G1Robot): the base yields to the force felt at the hands ---
    admittance_damping: float = 100.0  #: Δv = F_xy / b [N·s/m]; 0 turns it off
    admittance_yaw_damping: float = 0.0  #: Δω = τ_z / b_yaw [N·m·s/rad]; 0: off (the hands' internal squeeze makes τ_z noisy)
    admittance_max: tuple = (0.3, 0.2, 0.5)  #: |Δv_x|, |Δv_y| [m/s], |Δω| [rad/s]
    admittance_tau: float = 0.1  #: low-pass of the hand forces [s]
    # --- balance regulation: shift the pelvis over the feet to keep the ZMP (hand forces included) centred ---
    balance_gain: float = 2.0  #: integral gain of the pelvis offset on the ZMP error [1/s]; 0 turns it off
    balance_offset_max: float = 0.10  #: largest pelvis offset from the locomotion reference [m]
    # --- balance ---
    balance_grace: float = 0.5  #: margin < 0 for longer than this [s] is "balance lost"
    support: str = "feet_hull"  #: "feet_hull" (both soles, level 1) or "stance" (stance soles only)
    osqp: OSQPSettings = field(default_factory=OSQPSettings)


@dataclass
class MeasuredState:
    """Quantities of one configuration (world frame)."""

    com: np.ndarray  # (3,)
    torso_pitch: float
    wrists: np.ndarray  # (2, 3)
    feet: np.ndarray  # (2, 3) ankle_roll_link positions
    feet_yaw: np.ndarray  # (2,)
    base: np.ndarray  # (3,) pelvis x, y, yaw


class G1WholeBodyController:
    """Command → q_ref for the G1. Call `reset`, then `set_command` (2 Hz) and `tick` (WBC rate).

    locomotion: the `LocomotionModel` (default: level-1 `KinematicGait(cfg.gait)`); a level-2 LIPM/ZMP
    generator plugs in here and sets `LocomotionRef.com_xy`, which switches the CoM-xy task on.
    """

    def __init__(self, cfg: WBCConfig | None = None, locomotion: LocomotionModel | None = None):
        self.cfg = cfg = cfg or WBCConfig()
        self.model, data = build_model()
        self.mass = float(pin.computeTotalMass(self.model))
        self.kin = Kinematics(self.model, data)
        self.kin_meas = Kinematics(self.model)
        m = self.model
        #: the QP's tasks (control/wbc_tasks.py), each following its share of the tick's reference
        self.tasks = make_tasks(cfg.tasks, m, cfg)
        self.task_by_name = dict(zip(cfg.tasks, self.tasks))
        self.limits = [JointPositionLimit(m, cfg.joint_position_gain, cfg.joint_position_margin),
                       JointVelocityLimit(m, cfg.joint_velocity_scale)]
        self.solver = QPSolver(cfg.osqp)
        self.problem = None
        self.shaper = CommandShaper(cfg.shaper_rate, cfg.shaper_accel)
        self.loco = locomotion if locomotion is not None else KinematicGait(cfg.gait)
        self.monitor = BalanceMonitor(cfg.balance_grace)
        self.dt = 1.0 / cfg.wbc_rate
        self.q_nominal = np.concatenate([[0, 0, 0.8, 0, 0, 0, 1], nominal_joints(m)])
        self.qp_failures = 0
        #: None, or an object with ``add(section, seconds)`` (env/timing.py ``Timers``) that each tick reports
        #: its "qp_build" and "qp_solve" wall time [s] to (``hrc-bench bench``)
        self.timers = None
        self._hull_cache = None
        self._origin_q = None  # origin_stance()
        self.q_ref = self.q_nominal.copy()
        self.v_ref = np.zeros(m.nv)
        self.balance_offset = np.zeros(2)  # pelvis x-y offset from the locomotion reference [m] (regulate_balance)
        self.hand_forces_filtered = np.zeros((2, 3))  # low-passed hand forces of the admittance [N] (control)
        # the admittance filter's share per control period, 1 − exp(−dt/τ) (τ = 0: no filter)
        self._filter_a = 1.0 - np.exp(-self.dt / cfg.admittance_tau) if cfg.admittance_tau > 0 else 1.0
        self._command = None  # the last set_command's u (11,), before the admittance; None since reset
        self._fids = {n: m.getFrameId(n) for n in (*FEET, *HANDS, PELVIS, TORSO)}
        self._measure_fids = [self._fids[n] for n in (*FEET, *HANDS, PELVIS, TORSO)]
        self._stand_on_floor(self.q_nominal)
        self.default_wrists = self._heading_wrists(self.q_nominal)

    # ------------------------------------------------------------------ set-up
    def _stand_on_floor(self, q):
        """Shift q's base height so that the feet's soles touch z = 0."""
        self.kin.update(q)
        q[2] += SOLE_HEIGHT - self.kin.placement(self._fids[FEET[0]]).translation[2]

    def _heading_wrists(self, q) -> np.ndarray:
        """(2, 3) hand positions of configuration q in its pelvis heading frame."""
        s = self.measure(q)
        R = rot2(s.base[2])
        out = s.wrists.copy()
        out[:, :2] = (s.wrists[:, :2] - s.base[:2]) @ R
        return out

    def reset(self, base=(0.0, 0.0, 0.0), wrist_targets: np.ndarray | None = None) -> np.ndarray:
        """Stand at base (x, y, yaw) with the hands at wrist_targets (2, 3) [m] in the heading frame
        (None: the nominal arm pose). Returns q_ref (nq,). Raises ControllerError if unreachable."""
        x, y, yaw = map(float, base)
        self.solver = QPSolver(self.cfg.osqp)  # a fresh solver: no warm start carried over between episodes
        self.balance_offset[:] = 0.0  # the IK below stands on the locomotion reference, whatever came before
        q = self.q_nominal.copy()
        q[:2] = x, y
        q[3:7] = pin.Quaternion(pin.utils.rpyToMatrix(0, 0, yaw)).coeffs()
        self._stand_on_floor(q)
        s = self.measure(q)
        R = rot2(yaw)
        offsets = (s.feet[:, :2] - np.array([x, y])) @ R
        self.wrist_base = self.default_wrists.copy() if wrist_targets is None else np.array(wrist_targets, float).reshape(2, 3)
        u = C.zeros()
        u[C.HCOM], u[C.PITCH] = s.com[2], s.torso_pitch
        self.q_ref = q
        self.loco.reset(np.array([x, y, yaw]), offsets, SOLE_HEIGHT)
        self.shaper.reset(u)
        self.qp_failures = 0
        # IK: hold feet, base and posture, bring the hands to their targets (converges in ~60 ticks)
        com = self.task_by_name.get("com_height")
        if com is not None:
            com.weight[:] = 0.0  # let the CoM height settle where the arms put it
        for _ in range(400):
            self.shaper.target[C.HCOM] = self.shaper.value[C.HCOM] = self.measure(self.q_ref).com[2]
            self._solve_tick(self.dt, advance=False)
            if np.abs(self.v_ref).max() * self.dt < 1e-6:  # converged (typically 60–120 iterations)
                break
        if com is not None:
            com.weight[:] = self.cfg.w_com
        s = self.measure(self.q_ref)
        err = np.abs(s.wrists - self.wrist_world(np.zeros(6))).max()
        if err > 0.02:
            raise ControllerError(f"wrist targets {self.wrist_base.tolist()} unreachable (residual {err:.3f} m); "
                                  f"the nominal pose is {self.default_wrists.round(3).tolist()}")
        self.nominal = (float(s.com[2]), float(s.torso_pitch))
        u[C.HCOM], u[C.PITCH] = self.nominal
        lo, hi = self.command_limits()
        self.shaper.lower, self.shaper.upper = lo, hi
        self.shaper.reset(u)
        self.v_ref[:] = 0.0
        self.qp_failures = 0
        self.monitor.reset()
        self.balance_offset[:] = 0.0
        self.hand_forces_filtered[:] = 0.0
        self._command = None
        return self.q_ref

    def origin_stance(self) -> np.ndarray:
        """(nq,) the configuration ``reset()`` gives at the origin with the nominal arms: computed by the first
        call (a reset, ~30 ms of IK), then kept (a copy each call). A G1 (re)built in the simulator stands so
        until its first reset; a rebuilt world, which keeps the controller, then costs no IK for it."""
        if self._origin_q is None:
            self._origin_q = self.reset((0.0, 0.0, 0.0), self.default_wrists).copy()
        return self._origin_q.copy()

    def regulate_balance(self, s: MeasuredState, hand_forces: np.ndarray, dt: float) -> None:
        """Integrate the pelvis offset against the quasi-static ZMP's distance from the centre of the feet.

        Holding a load ahead of the body, or being pulled at the hands, moves the ZMP toward the toes; moving
        the hips back over the feet moves the CoM, and so the ZMP, back. The offset is added to the pelvis
        task's x-y target (the feet keep their own targets), within ``balance_offset_max``."""
        if self.cfg.balance_gain <= 0:
            return
        p = zmp(s.com, self.mass, s.wrists, hand_forces)
        if not np.all(np.isfinite(p)):
            return
        centre = s.feet[:, :2].mean(axis=0)
        centre = centre + rot2(s.base[2]) @ np.array([SOLE_CENTRE_X, 0.0])
        self.balance_offset -= self.cfg.balance_gain * (p - centre) * dt
        n = float(np.hypot(*self.balance_offset))
        if n > self.cfg.balance_offset_max:
            self.balance_offset *= self.cfg.balance_offset_max / n

    def command_limits(self) -> tuple[np.ndarray, np.ndarray]:
        """(11,), (11,) lower/upper bounds of u after saturation (physical units, control/command.py)."""
        g = self.cfg.gait
        h0 = getattr(self, "nominal", (self.measure(self.q_nominal).com[2], 0.0))[0]
        lo = np.array([g.v_min[0], g.v_min[1], g.v_min[2], h0 + self.cfg.com_range[0], self.cfg.pitch_range[0]]
                      + [-self.cfg.wrist_range] * 6)
        hi = np.array([g.v_max[0], g.v_max[1], g.v_max[2], h0 + self.cfg.com_range[1], self.cfg.pitch_range[1]]
                      + [self.cfg.wrist_range] * 6)
        return lo, hi

    def set_command(self, u: np.ndarray) -> None:
        """u (11,) physical command (control/command.py); saturated to `command_limits()`.

        Not an action: the policy's action is validated once where it enters the engine
        (`hrc_bench.task.action.validate`). A non-finite or misshapen command here is a bug in the caller
        (it would reach the QP as NaN), reported as a `ControllerError`."""
        u = np.asarray(u, float)
        if u.shape != (C.DIM,) or not np.isfinite(u).all():
            raise ControllerError(f"internal: the controller's command must be a finite ({C.DIM},) array of "
                                  f"physical units, got shape {u.shape}")
        self._command = np.array(u, float)
        self.shaper.set_target(u)

    # ------------------------------------------------------------------ the control period
    def control(self, q_meas: np.ndarray, hand_forces: np.ndarray, n: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """One control period of ``n`` WBC ticks from the measured configuration q_meas (nq,) and the forces
        the object exerts on the hands, hand_forces (2, 3) [N] world. In order: measure → keep the reference
        within reach of the measured pelvis (``pull_back``) → balance monitor → balance regulation → the
        admittance's correction of the last command (``admittance``) → n shaper + QP ticks. Returns
        (q_ref (nq,), v_ref (nv,)) for the simulator to track (views: copy to keep)."""
        T = n * self.dt
        s = self.measure(q_meas)
        self.pull_back(q_meas[:2], float(s.base[2]))
        self.monitor.update(self.balance_margin(s, hand_forces), T)
        self.regulate_balance(s, hand_forces, T)
        if self._command is not None:
            u = self._command.copy()
            u[:3] += self.admittance(s, hand_forces)
            self.shaper.set_target(u)
        for _ in range(n):
            q = self.tick()
        return q, self.v_ref

    def admittance(self, s: MeasuredState, hand_forces: np.ndarray) -> np.ndarray:
        """(3,) base-velocity correction (v_x, v_y [m/s], ω [rad/s], heading frame) from the hand forces
        (2, 3) [N] world, low-passed over ``admittance_tau`` (one filter step per call: call once per control
        period): Δv = F_xy / b, Δω = τ_z / b_yaw, each within ``admittance_max``; zero when b ≤ 0."""
        cfg = self.cfg
        f_filt = self.hand_forces_filtered
        f_filt += self._filter_a * (hand_forces - f_filt)
        if cfg.admittance_damping <= 0:
            return np.zeros(3)
        yaw = s.base[2]
        c, si = np.cos(yaw), np.sin(yaw)
        f = f_filt.sum(axis=0)
        r = s.wrists[:, :2] - s.base[:2]
        tau = float(np.sum(r[:, 0] * f_filt[:, 1] - r[:, 1] * f_filt[:, 0]))
        d = np.array([(c * f[0] + si * f[1]) / cfg.admittance_damping,
                      (-si * f[0] + c * f[1]) / cfg.admittance_damping,
                      tau / cfg.admittance_yaw_damping if cfg.admittance_yaw_damping > 0 else 0.0])
        lim = np.asarray(cfg.admittance_max)
        return np.clip(d, -lim, lim)

    # ------------------------------------------------------------------ the tick
    def wrist_world(self, dp: np.ndarray, base=None) -> np.ndarray:
        """(2, 3) world hand targets for offsets dp (6,) from the wrist base pose, heading frame of `base`."""
        b = self.loco.base if base is None else base
        local = self.wrist_base + np.asarray(dp).reshape(2, 3)
        out = local.copy()
        out[:, :2] = b[:2] + local[:, :2] @ rot2(b[2]).T
        return out

    def _solve_tick(self, dt, advance=True):
        if advance:
            u = self.shaper.step(dt)
            ref = self.loco.step(u[:3], dt)
        else:
            u = self.shaper.value
            ref = self.loco.ref()
        r = TickReference.build(u, self.shaper.velocity if advance else np.zeros(C.DIM), ref, self.wrist_base,
                                self.balance_offset)
        for t in self.tasks:
            t.follow(r)
        self.kin.update(self.q_ref)
        tm = self.timers
        t0 = time.perf_counter() if tm is not None else 0.0
        self.problem = build_qp(self.tasks, self.limits, self.kin, dt, self.cfg.damping, self.problem)
        t1 = time.perf_counter() if tm is not None else 0.0
        try:
            v = self.solver.solve(self.problem)
        except SolverFailure:
            # safe fallback: hold q_ref, stop the base reference (the next tick starts from here)
            self.qp_failures += 1
            self.v_ref[:] = 0.0
            self.loco.v_body[:] = 0.0
            return self.q_ref
        finally:
            if tm is not None:
                tm.add("qp_build", t1 - t0)
                tm.add("qp_solve", time.perf_counter() - t1)
        self.v_ref[:] = v
        self.q_ref = pin.integrate(self.model, self.q_ref, v * dt)
        return self.q_ref

    def tick(self, dt: float | None = None) -> np.ndarray:
        """One WBC step of dt [s] (default 1/wbc_rate). Returns q_ref (nq,); `v_ref` holds its velocity (nv,).
        A failed QP (counted in `qp_failures`) holds the last q_ref with zero velocity."""
        return self._solve_tick(self.dt if dt is None else dt)

    def pull_back(self, base_xy: np.ndarray, yaw: float | None = None) -> None:
        """Keep the reference within reach of the measured pelvis (position base_xy (2,) [m], yaw [rad]).

        Beyond base_max_yaw_drift the whole reference (q_ref, locomotion base, feet) is rotated about the
        reference pelvis so that the yaw gap is exactly that bound; beyond base_max_drift it is translated
        toward the measured pelvis so that the distance is exactly base_max_drift. Nothing winds up.
        """
        q = self.q_ref
        if yaw is not None:
            R = pin.Quaternion(q[3:7]).matrix()
            dy = float((yaw - math.atan2(R[1, 0], R[0, 0]) + math.pi) % (2 * math.pi) - math.pi)
            lim = self.cfg.base_max_yaw_drift
            if abs(dy) > lim:
                th = dy - math.copysign(lim, dy)
                q[3:7] = pin.Quaternion(pin.utils.rpyToMatrix(0.0, 0.0, th) @ R).coeffs()
                self.loco.shift(np.zeros(2), th, pivot=q[:2].copy())
        d = np.asarray(base_xy) - q[:2]
        n = float(np.hypot(*d))
        if n > self.cfg.base_max_drift:
            delta = d * (1.0 - self.cfg.base_max_drift / n)
            q[:2] += delta
            self.loco.shift(delta)

    # ------------------------------------------------------------------ measurement
    def measure(self, q: np.ndarray) -> MeasuredState:
        """Kinematic quantities of configuration q (nq,) (forward kinematics only)."""
        m, d = self.model, self.kin_meas.data
        pin.forwardKinematics(m, d, q)
        com = pin.centerOfMass(m, d, pin.KinematicLevel.POSITION, False).copy()
        oMf = [pin.updateFramePlacement(m, d, i) for i in self._measure_fids]
        Rl, Rr, Rp, Rt = (M.rotation for M in (oMf[0], oMf[1], oMf[4], oMf[5]))
        feet = np.array([oMf[0].translation, oMf[1].translation])
        fyaw = np.array([math.atan2(Rl[1, 0], Rl[0, 0]), math.atan2(Rr[1, 0], Rr[0, 0])])
        return MeasuredState(com, PitchTask.pitch_of(Rt), np.array([oMf[2].translation, oMf[3].translation]),
                             feet, fyaw, np.array([q[0], q[1], math.atan2(Rp[1, 0], Rp[0, 0])]))

    def balance_margin(self, s: MeasuredState, hand_forces: np.ndarray) -> float:
        """Signed distance [m] of the quasi-static ZMP (hand forces (2, 3) [N] world) to the support polygon."""
        feet = [i for i in range(2) if self.cfg.support == "feet_hull" or s.feet[i, 2] < SOLE_HEIGHT + 0.01]
        if not feet:
            return -np.inf
        # the hull is recomputed only when a supporting foot has moved by more than 1 mm / 1 mrad
        key = np.concatenate([s.feet[feet, :2].ravel(), s.feet_yaw[feet]])
        cache = self._hull_cache
        if cache is None or len(cache[0]) != len(key) or np.abs(cache[0] - key).max() > 1e-3:
            cache = self._hull_cache = (key, support_polygon(s.feet[feet, :2], s.feet_yaw[feet]))
        return margin(zmp_xy(s.com, self.mass, s.wrists, hand_forces), cache[1])
