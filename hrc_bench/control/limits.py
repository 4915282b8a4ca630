"""Hard limits of the whole-body QP (mink style): each returns (G, h) with G v ≤ h, v the (nv,) velocity.

Both limits here act on the 29 joint velocities only and have a constant G, so the QP's constraint matrix
keeps one sparsity pattern (and one set of values) for the whole run; only h changes each tick.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin


def _selection(model: pin.Model) -> np.ndarray:
    nj = model.nv - 6
    G = np.zeros((2 * nj, model.nv))
    G[:nj, 6:] = np.eye(nj)
    G[nj:, 6:] = -np.eye(nj)
    return G


class JointPositionLimit:
    """q_min ≤ q + v dt ≤ q_max on the joints, as   v ≤ g (q_max − q)/dt,  −v ≤ g (q − q_min)/dt.

    gain g ∈ (0, 1] lets the joint approach its limit geometrically (mink's default 0.95); margin [rad]
    keeps the reference strictly inside the URDF range.
    """

    def __init__(self, model: pin.Model, gain: float = 0.95, margin: float = 0.01):
        self.G = _selection(model)
        self.lower = model.lowerPositionLimit[7:] + margin
        self.upper = model.upperPositionLimit[7:] - margin
        self.gain = gain

    def constraint(self, q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        qj = q[7:]
        # never ask for more than "stop here": a reference already outside the range is allowed back in
        up = np.maximum(self.gain * (self.upper - qj) / dt, 0.0)
        lo = np.maximum(self.gain * (qj - self.lower) / dt, 0.0)
        return self.G, np.concatenate([up, lo])


class JointVelocityLimit:
    """|v_j| ≤ scale · v_max,j with v_max from the URDF (20–37 rad/s for the G1)."""

    def __init__(self, model: pin.Model, scale: float = 0.5):
        self.G = _selection(model)
        vmax = scale * model.velocityLimit[6:]
        self.h = np.concatenate([vmax, vmax])

    def constraint(self, q: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        return self.G, self.h
