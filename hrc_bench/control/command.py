"""The 11-value agent command u (SPEC.md §3) in physical units, shared by the G1 and the human.

    u = [v_x, v_y, ω_yaw, H_com, α_torso, Δp_left (3), Δp_right (3)]

index  name         unit   frame / meaning
0      v_x          m/s    base forward velocity, the agent's own heading frame
1      v_y          m/s    base lateral velocity (left positive), heading frame
2      ω_yaw        rad/s  base yaw rate
3      H_com        m      CoM height above the floor (absolute)
4      α_torso      rad    torso pitch, forward positive (absolute)
5:8    Δp_left      m      left wrist offset from its task-specific base pose, heading frame (x fwd, y left, z up)
8:11   Δp_right     m      right wrist offset, same frame
"""
from __future__ import annotations

import numpy as np

DIM = 11
NAMES = ("v_x", "v_y", "omega_yaw", "com_height", "torso_pitch",
         "dp_left_x", "dp_left_y", "dp_left_z", "dp_right_x", "dp_right_y", "dp_right_z")
VX, VY, WZ, HCOM, PITCH = 0, 1, 2, 3, 4
LEFT = slice(5, 8)
RIGHT = slice(8, 11)


def zeros() -> np.ndarray:
    return np.zeros(DIM)
