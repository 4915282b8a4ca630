"""The 11-value action a ∈ [-1, 1]^11 (SPEC.md §3) and its residual mapping u = u_base + M·a.

M is diagonal (``ActionConfig.scale``, physical units per unit of action):

| index | name       | M      | unit  |
|------:|------------|-------:|-------|
| 0     | v_x        | 0.30   | m/s   |
| 1     | v_y        | 0.20   | m/s   |
| 2     | ω_yaw      | 0.40   | rad/s |
| 3     | H_com      | 0.06   | m     |
| 4     | α_torso    | 0.15   | rad   |
| 5–10  | Δp wrists  | 0.08   | m     |

Validation: an action of the wrong shape, or with a NaN or infinite value, raises :class:`ActionError`
(a ``ValueError``) naming what was wrong. Finite values outside [-1, 1] are clipped to it (not an error):
policies with unbounded Gaussian heads are expected to overshoot.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_bench.control.command import DIM
from hrc_bench.errors import ActionError


@dataclass
class ActionConfig:
    scale: tuple = (0.30, 0.20, 0.40, 0.06, 0.15, 0.08, 0.08, 0.08, 0.08, 0.08, 0.08)



def validate(action, agent: str) -> np.ndarray:
    """Return ``action`` as a float64 (11,) array clipped to [-1, 1], or raise ActionError."""
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ActionError(f"action for {agent!r} is not numeric: {exc}") from exc
    if a.shape != (DIM,):
        raise ActionError(f"action for {agent!r} has shape {a.shape}; expected ({DIM},)")
    bad = ~np.isfinite(a)
    if bad.any():
        raise ActionError(f"action for {agent!r} has non-finite values at indices {np.flatnonzero(bad).tolist()}; "
                          "actions must be finite numbers in [-1, 1]")
    return np.clip(a, -1.0, 1.0)


def to_command(u_base: np.ndarray, a: np.ndarray, cfg: ActionConfig) -> np.ndarray:
    """u = u_base + M·a (physical units, control/command.py)."""
    return u_base + np.asarray(cfg.scale) * a
