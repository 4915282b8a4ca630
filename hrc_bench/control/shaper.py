"""Command shaper: turns the 2 Hz step changes of u (11,) into smooth references at the WBC rate.

Each channel is a second-order rate/acceleration-limited follower (time-optimal "bang-bang" approach to
the target): its rate never exceeds `rate[i]`, its rate changes by at most `accel[i]·dt` per tick, and it
decelerates in time to stop on the target without overshoot. The limits (docs/CONTROLLER.md §Shaper)
are chosen so that a full-range step settles within one 0.5 s policy period for the posture and wrists,
well inside the G1's joint velocity limits (20–37 rad/s).
"""
from __future__ import annotations

import math

import numpy as np

from . import command as C

#: default rate limits |du/dt| per channel [unit/s]: vx, vy (m/s²), ω (rad/s²), H_com (m/s),
#: pitch (rad/s), wrists (m/s)
DEFAULT_RATE = np.array([1.0, 0.8, 2.0, 0.3, 0.8] + [0.6] * 6)
#: default acceleration limits |d²u/dt²| per channel [unit/s²]
DEFAULT_ACCEL = np.array([4.0, 4.0, 8.0, 2.0, 4.0] + [4.0] * 6)


class CommandShaper:
    """Rate- and acceleration-limited tracking of the latest command, per channel.

    target: the saturated command (11,); value / rate: the shaped reference and its derivative (11,).
    """

    def __init__(self, rate=DEFAULT_RATE, accel=DEFAULT_ACCEL, lower=None, upper=None):
        self.rate = np.asarray(rate, float).copy()
        self.accel = np.asarray(accel, float).copy()
        self.lower = np.full(C.DIM, -np.inf) if lower is None else np.asarray(lower, float)
        self.upper = np.full(C.DIM, np.inf) if upper is None else np.asarray(upper, float)
        self.value = np.zeros(C.DIM)
        self.velocity = np.zeros(C.DIM)
        self.target = np.zeros(C.DIM)

    def reset(self, u: np.ndarray) -> None:
        self.value[:] = np.clip(u, self.lower, self.upper)
        self.target[:] = self.value
        self.velocity[:] = 0.0

    def set_target(self, u: np.ndarray) -> None:
        """u (11,): the new command; saturated to [lower, upper]."""
        self.target[:] = np.clip(u, self.lower, self.upper)

    def step(self, dt: float) -> np.ndarray:
        """Advance by dt [s]; returns the shaped reference (11,) (a view, do not keep).

        Channel by channel in floats (the human's shaper runs at every physics tick, where numpy's per-call
        overhead on 11 values dominated), operation for operation as :meth:`_step_arrays`, to the same bits;
        a non-finite state or a zero acceleration limit takes the array code itself."""
        tg, va, ve = self.target.tolist(), self.value.tolist(), self.velocity.tolist()
        if not any(ve) and tg == va:       # at rest on the target: nothing to do
            return self.value
        rate, accel = self.rate.tolist(), self.accel.tolist()
        if not all(map(math.isfinite, tg + va + ve + rate)) or not all(a * dt * dt > 0.0 for a in accel):
            return self._step_arrays(dt)
        for i, (t, x, v) in enumerate(zip(tg, va, ve)):
            adt = accel[i] * dt
            e = t - x
            if e == 0.0 and v == 0.0:      # this channel at rest on its target: it lands on it exactly
                va[i], ve[i] = t, 0.0
                continue
            ae = abs(e)
            n = 0.5 * (math.sqrt(1.0 + 8.0 * ae / (adt * dt)) - 1.0)
            vstop = adt * math.floor(n)
            vdes = (1.0 if e > 0 else -1.0 if e < 0 else 0.0) * min(rate[i], vstop)
            v = v + min(max(vdes - v, -adt), adt)
            if v * e > 0 and abs(v) * dt > ae:   # never step past the target
                v = e / dt
            x = x + v * dt
            if abs(t - x) <= adt * dt and abs(v) <= adt:   # within one tick of rest at the target: land on it
                x, v = t, 0.0
            va[i], ve[i] = x, v
        self.value, self.velocity = np.array(va), np.array(ve)
        return self.value

    def _step_arrays(self, dt: float) -> np.ndarray:
        """:meth:`step` over the (11,) arrays at once."""
        e = self.target - self.value
        if not (e.any() or self.velocity.any()):  # at rest on the target: nothing to do
            return self.value
        adt = self.accel * dt
        # largest speed n·a·dt from which the discrete deceleration v, v − a dt, …, a dt still stops on
        # the target: dt · a dt · n(n+1)/2 = |e|
        n = 0.5 * (np.sqrt(1.0 + 8.0 * np.abs(e) / (adt * dt)) - 1.0)
        vstop = adt * np.floor(n)
        vdes = np.sign(e) * np.minimum(self.rate, vstop)
        self.velocity += np.clip(vdes - self.velocity, -adt, adt)
        # never step past the target
        over = (self.velocity * e > 0) & (np.abs(self.velocity) * dt > np.abs(e))
        self.velocity = np.where(over, e / dt, self.velocity)
        self.value += self.velocity * dt
        # within one tick of rest at the target: land on it exactly
        e = self.target - self.value
        snap = (np.abs(e) <= adt * dt) & (np.abs(self.velocity) <= adt)
        self.value = np.where(snap, self.target, self.value)
        self.velocity = np.where(snap, 0.0, self.velocity)
        return self.value
