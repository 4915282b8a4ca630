"""A third-person camera for ``render_mode="rgb_array"`` (headless: PyBullet's TinyRenderer)."""
from __future__ import annotations

import numpy as np
import pybullet as p


def third_person(world, size: tuple[int, int], distance: float = 5.5, yaw_deg: float = -50.0,
                 pitch_deg: float = -48.0) -> np.ndarray:
    """(H, W, 3) uint8 frame of ``world`` (:class:`~hrc_bench.world.world.World`) looking at the object from
    behind-left and above. size: (W, H) [px]; distance [m] from the point 0.5 m above the object's CoM
    projection; yaw_deg / pitch_deg: the camera's orientation [°]."""
    w, h = size
    c = world.client
    pos, _ = p.getBasePositionAndOrientation(world.bodies()["object"], physicsClientId=c)
    view = p.computeViewMatrixFromYawPitchRoll([pos[0], pos[1], 0.5], distance, yaw_deg, pitch_deg, 0, 2,
                                               physicsClientId=c)
    proj = p.computeProjectionMatrixFOV(55, w / h, 0.1, 30, physicsClientId=c)
    _, _, rgba, _, _ = p.getCameraImage(w, h, view, proj, renderer=p.ER_TINY_RENDERER, shadow=0,
                                        lightDirection=[1, 1, 2], physicsClientId=c)
    return np.asarray(rgba, np.uint8).reshape(h, w, 4)[:, :, :3].copy()
