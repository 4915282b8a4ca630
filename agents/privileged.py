"""privileged: a scripted reference that may read what a contestant may not — the headroom on the board.

It is not a contestant (``reference = True``; the board shows it as a reference row): it shows that the
protocol's episodes are solvable, and how far robot-script (a = 0) is from that. On top of the nominal
controller it adds two residuals to the G1's command (u = u_base + M·a, ``ActionConfig.scale``):

- **Cross-track PI** on the object's lateral offset from the anchor path, from the env's
  ``privileged_state()`` (env/core.py): e = path_error · n [m], with n the path's left normal, both in the
  G1's heading frame; I ← clip(I + e·dt, ±I_max); the object is pushed back toward the path at
  v = clip(k_p·e + k_i·I, ±v_max)·n [m/s], a_{vx,vy} += v / M. The integral removes the steady offset a
  constant sideways pull (a drifter) leaves on the proportional nominal controller; taking the offset
  across the path, not along the G1's own y axis, keeps it right when the G1 walks beside or across its
  load (privileged-v0 read the first anchor's y in the G1's frame, which saturated on S32).
- **Walking at the partner's pace** (privileged): before every action evaluation hands it the env's
  ``privileged_state()`` (env/core.py): the G1's nominal command u_base and the partner model's intent f,
  the share of the nominal velocity the partner means to walk at over the coming policy period
  (humans/base.py ``PartnerModel.intent``: a leader's ramp and speed scale, a hesitant partner's pauses, a
  fatigued one's slowing). It walks at the same share: a_{vx,vy,ω} += ``match`` · (f − 1) · u_base / M, so
  the two do not pull against each other and a partner that lets go when pulled too hard
  (``tolerance_n``) is not pulled. A partner whose pace depends on what it feels (a follower, a role-switch
  partner while it follows) has no intent (None): then it leads, pushing a cart the more firmly the more
  damped the follower (:meth:`lead_share`), so that a heavily damped one is still brought home within the
  time limit.
- **Leading gently** (privileged-v2) a follower that lets go (its ``tolerance_n`` T known): the G1's speed is
  an integral on the internal force of the last period (``privileged_state()["internal_force"]``), toward
  ``gentle``·T, speeding up by at most ``accel_share``·T/m per second (:meth:`gentle_share`): leading blindly
  at the plan's pace, a follower of damping b is pushed by about b·v plus its mass's inertia at the start,
  and lets go. privileged-v1 is ``PrivilegedReference`` without it (a partner with no tolerance).

- **Pulling a tiring partner along, when it would run out of time** (privileged-v4) and its known
  ``tolerance_n`` T allows it: with a fatigued partner the pace it means (its intent f) falls to
  ``min_speed`` of the plan's, and walking at it can run out of time (privileged-v2 timed out on 4 of S13's 9
  test-id fatigued episodes). Only when the path left at its pace would take longer than the time left
  (less ``deadline_margin``; ``path_left_m`` and ``time_left_s`` of the privileged state) does the G1 walk
  faster than f, while the internal force of the last period stays below ``gentle``·T: the same integral as
  for a follower (:meth:`pull_share`), speeding up by at most ``pull_accel`` per second. privileged-v3 pulled
  always, and lost carried loads and low-tolerance partners on S12 that walking at their pace keeps (a
  partial test-id run: 35 of 45 fatigued episodes).

- **Meeting a role-switch partner that starts to follow** (privileged-v3): its follower phases start from
  rest, so the G1 drops at once to the speed at which such a follower, walking steadily, feels ``gentle``·T
  (:meth:`follower_cap`) instead of braking by the integral over the 1 s the partner's patience lasts (a
  one-off probe on 45 role-switch test-id episodes of S11, S13 and S31–S33: 42 won, against 37 by
  privileged-v2 on nearly the same draws).

- **Moving with a noisy partner** (privileged-v5): a noisy partner adds a random velocity to its command
  every policy period (humans/models.py ``Noisy``); the privileged state tells what it will add over the
  coming one (``partner_velocity_ahead``, the G1's heading frame) and the G1 walks with it,
  a_{vx,vy} += ``comply`` · v_ahead / M, so the object is not stretched and squeezed between them (noisy
  partners cost privileged-v4 17 of its 63 test-id losses, all of them balance), with the objects of
  ``comply_kinds`` only (the long board): a one-off probe on the 54 noisy test-id episodes of SCT and SLH
  won SLH 26 of 27 against v4's 23 and SCT (a carried table) 16 against 18, two of those collisions at
  S21's gate. ``comply = 0`` is privileged-v4. (Tried and not kept: trimming a leader's pace by the internal force, to stop lagging it,
  lost 3 more of the 54 leader episodes of OSP and SLH to collisions and saved none of S32's drops: there a
  leader above ~0.86 of the plan's pace walks faster than the G1 can side-step, docs/PARTNERS.md.)

It reads only the privileged state (and the partner's identity), which no contestant gets; without it
(``observe_privileged`` not called) it is robot-script. ``privileged-v0`` had a "wait for a stopped partner" rule on the measured partner velocity
instead (off, it cost balance: docs/experiments/v2probe-privileged-wait-test-id-21.json).
"""
from __future__ import annotations

import numpy as np

from hrc_bench.humans.models import Follower
from hrc_bench.task.action import ActionConfig

M = np.asarray(ActionConfig().scale, dtype=np.float64)
"""The action scale M (11,): u = u_base + M·a."""


class PrivilegedReference:
    """Agent factory and agent in one (no weights): ``PrivilegedReference(checkpoint=None, **gains)``."""

    id = "privileged-v5"
    controls = ("g1",)
    learned = False
    privileged = True          #: evaluation calls observe_partner / observe_privileged (hrc_bench/agent.py)
    reference = True           #: the board shows it as a reference row, not a contestant

    def __init__(self, checkpoint: str | None = None, kp: float = 1.0, ki: float = 0.5, i_max: float = 0.4,
                 v_max: float = 0.2, dt: float = 0.5, match: float = 1.0, b_ref: float = 30.0,
                 lead_max: float = 1.8, gentle: float = 0.7, v_min: float = 0.08, accel_share: float = 0.2,
                 force_gain: float = 0.01, pull_accel: float = 0.02, cap: bool = True,
                 deadline_margin: float = 0.8, comply: float = 1.0,
                 comply_kinds: tuple = ("long",)):
        self.kp, self.ki, self.i_max, self.v_max = float(kp), float(ki), float(i_max), float(v_max)
        self.dt, self.match, self.b_ref, self.lead_max = float(dt), float(match), float(b_ref), float(lead_max)
        self.gentle, self.v_min, self.accel_share = float(gentle), float(v_min), float(accel_share)
        self.force_gain, self.pull_accel, self.cap = float(force_gain), float(pull_accel), bool(cap)
        self.deadline_margin = float(deadline_margin)
        self.comply, self.comply_kinds = float(comply), tuple(comply_kinds)
        self.config = {"kp_1_s": self.kp, "ki_1_s2": self.ki, "i_max_m_s": self.i_max, "v_max_m_s": self.v_max,
                       "dt_s": self.dt, "match": self.match, "b_ref_n_s_m": self.b_ref, "lead_max": self.lead_max,
                       "gentle": self.gentle, "v_min_m_s": self.v_min, "accel_share": self.accel_share,
                       "force_gain_m_s2_n": self.force_gain, "pull_accel_m_s2": self.pull_accel,
                       "follower_cap": self.cap, "deadline_margin": self.deadline_margin,
                       "comply": self.comply, "comply_kinds": list(self.comply_kinds)}
        self.speed = 0.0
        self.partner: dict = {}
        self.state: dict | None = None
        self.integral = 0.0

    def reset(self, seed: int) -> None:
        self.integral, self.partner, self.state, self.speed = 0.0, {}, None, 0.0

    def observe_partner(self, partner: dict) -> None:
        """The episode's partner ``{"id", "model", "params", ...}`` (privileged information)."""
        self.partner = dict(partner)

    def observe_privileged(self, state: dict | None) -> None:
        """The env's ``privileged_state()`` before the coming action (env/core.py)."""
        self.state = state

    def lead_share(self, object_kind: str | None) -> float:
        """The share of the nominal velocity it walks at with a partner that has no intent (a follower): a
        heavily damped follower needs a firmer lead to finish in time, so pushing a cart it walks at
        clip(b / ``b_ref``, 1, ``lead_max``) for the partner's known damping b [N·s/m]; carrying, or when b
        is not known, at the plan's pace (1): dragging a follower through a carried load costs the G1 its
        balance (measured with b_ref 30 by a one-off script, not committed, that played the follower
        episodes of the first 21 per scenario of test-id: 11 of the 12 SCT and S33 ones lost balance)."""
        b = (self.partner.get("params") or {}).get("damping")
        if b is None or object_kind != "cart":
            return 1.0
        return float(np.clip(float(b) / self.b_ref, 1.0, self.lead_max))

    def follower_mass(self) -> float | None:
        """The mass m [kg] of the partner's follower behaviour, from its known parameters (the follower
        model's default where they do not say), or None for a partner that never follows."""
        model = self.partner.get("model")
        if model not in ("follower", "role-switch"):
            return None
        return float((self.partner.get("params") or {}).get("mass", Follower.Params().mass))

    def gentle_share(self, share: float, speed_nom: float, internal_force: float | None) -> float:
        """The share of the nominal planar speed ``speed_nom`` [m/s] to walk at with a follower that lets go
        above its known ``tolerance_n`` T: the G1 regulates the internal force of the last period toward
        ``gentle``·T, v ← v + clip(``force_gain``·(``gentle``·T − |f|)·dt, ·, ``accel_share``·T/m·dt), so it
        never speeds up faster than a follower of mass m can follow without being pushed by more than
        ``accel_share``·T, and slows down in proportion when the force rises; within [``v_min``, share ×
        speed_nom]. Without a tolerance, or for another model: ``share`` unchanged."""
        tol, m = (self.partner.get("params") or {}).get("tolerance_n"), self.follower_mass()
        if not tol or m is None or speed_nom <= 1e-6:
            self.speed = share * speed_nom
            return share
        f = abs(float(internal_force or 0.0))
        cap = self.cap and self.partner.get("model") == "role-switch"
        if cap:                  # never faster than a follower of damping b can walk feeling gentle·T
            self.speed = min(self.speed, self.follower_cap(float(tol)))
        dv = min(self.force_gain * (self.gentle * float(tol) - f), self.accel_share * float(tol) / m) * self.dt
        self.speed = float(np.clip(self.speed + dv, self.v_min, max(self.v_min, share * speed_nom)))
        if cap:
            self.speed = max(self.v_min, min(self.speed, self.follower_cap(float(tol))))
        return self.speed / speed_nom

    def follower_cap(self, tol: float) -> float:
        """The speed [m/s] at which the partner's follower behaviour, walking steadily, feels ``gentle``·T:
        follower-v0 walks at v = (F − deadband) / b, so v = (``gentle``·T − deadband) / b for its known damping
        b (the model's default where the parameters do not say); at least ``v_min``. Only for a role-switch
        partner: when it starts to follow it stands still, so walking on at a leader's pace squeezes it at
        once, and it leads again soon; a follower is led from rest by the integral alone (capped, 4 of the
        first 4 S21 follower episodes tried timed out at 45 s, a one-off probe)."""
        par, d = self.partner.get("params") or {}, Follower.Params()
        return max(self.v_min, (self.gentle * tol - float(par.get("deadband", d.deadband))) / float(par.get("damping", d.damping)))

    def late(self, t: float, speed_nom: float, path_left_m: float | None, time_left_s: float | None) -> bool:
        """Whether walking the path left at a fatigued partner's pace now (its known ``min_speed`` and
        ``tau_s``: 1 − (1 − min_speed)(1 − e^(−t/τ)) of ``speed_nom`` [m/s], its start-up ramp left out)
        takes longer than ``deadline_margin`` of the time left; unknown (None) counts as not late."""
        par = self.partner.get("params") or {}
        if path_left_m is None or time_left_s is None or "min_speed" not in par or "tau_s" not in par:
            return False
        pace = 1.0 - (1.0 - float(par["min_speed"])) * (1.0 - np.exp(-float(t) / float(par["tau_s"])))
        return float(path_left_m) / max(pace * speed_nom, 1e-3) > self.deadline_margin * max(float(time_left_s), 0.0)

    def pull_share(self, intent: float, speed_nom: float, internal_force: float | None, late: bool = True) -> float:
        """The share of the nominal planar speed ``speed_nom`` [m/s] to walk at with a partner that means to
        walk at ``intent`` of it: for a fatigued partner with a known ``tolerance_n`` T that would be
        ``late`` (:meth:`late`) at its own pace, v ← clip(v +
        min(``force_gain``·(``gentle``·T − |f|), ``pull_accel``)·dt, intent·speed_nom, speed_nom), so the
        G1 pulls it along faster than it means to go only while the internal force f of the last period stays
        below ``gentle``·T, and falls back to its pace as the force rises; ``intent`` unchanged otherwise."""
        tol = (self.partner.get("params") or {}).get("tolerance_n")
        if self.partner.get("model") != "fatigued" or not tol or speed_nom <= 1e-6 or not late:
            self.speed = float(intent) * speed_nom
            return float(intent)
        f = abs(float(internal_force or 0.0))
        dv = min(self.force_gain * (self.gentle * float(tol) - f), self.pull_accel) * self.dt
        lo = float(intent) * speed_nom
        self.speed = float(np.clip(max(self.speed, lo) + dv, lo, max(lo, speed_nom)))
        return self.speed / speed_nom

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        a = np.zeros(11, dtype=np.float64)
        st = self.state
        if st is not None:
            tx, ty = np.asarray(st["path_tangent"], float)
            n = np.array([-ty, tx])                                   # the path's left normal, G1 frame
            e = float(np.asarray(st["path_error"], float) @ n)        # > 0: the path lies to the object's left
            self.integral = float(np.clip(self.integral + e * self.dt, -self.i_max, self.i_max))
            v = float(np.clip(self.kp * e + self.ki * self.integral, -self.v_max, self.v_max)) * n
            a[:2] += v / M[:2]
            u = np.asarray(st["g1_nominal"], float)
            f = st.get("partner_intent")
            if f is None:                     # a partner that goes where it is pushed: lead it, gently if it lets go
                f = self.gentle_share(self.lead_share(st.get("object_kind")), float(np.hypot(*u[:2])),
                                      st.get("internal_force"))
            else:
                sp = float(np.hypot(*u[:2]))
                f = self.pull_share(float(f), sp, st.get("internal_force"),
                                    self.late(float(st.get("t", 0.0)), sp, st.get("path_left_m"), st.get("time_left_s")))
            if self.match:
                a[:3] += self.match * (float(f) - 1.0) * u[:3] / M[:3]
            ahead = st.get("partner_velocity_ahead")
            if ahead is not None and self.comply and st.get("object_kind") in self.comply_kinds:   # walk with
                # what a noisy partner is about to add (the long board; the table lost more than it won)
                a[:2] += self.comply * np.asarray(ahead, float)[:2] / M[:2]
        return {"g1": np.clip(a, -1.0, 1.0).astype(np.float32)}
