"""The physics floor with the G1's legs as kinematic (fixed) joints, against the URDF as installed.

Interleaved A/B in one process (so foreign load hits both alike): raw ``stepSimulation`` at 120 Hz and 10
solver iterations (the ``train`` profile's) of the G1 on a floor with its base held by a constraint, its
revolute joints as position motors, and a 20 kg box; (A) the URDF as installed (29 motors), (B) the same
with the 12 hip/knee/ankle joints made fixed and the leg links' collisions off (17 motors). B's URDF is
derived in a temporary directory from the installed file (mesh paths made absolute) and removed after.
Prints the medians of 15 rounds of 600 steps each. docs/BENCHMARKS.md ("Why 60 policy steps/s ...").

    python scripts/floor_legs_fixed.py
"""
from __future__ import annotations

import os
import re
import statistics
import tempfile
import time

import pybullet as p
import pybullet_data

from hrc_bench.control.g1_model import urdf_path
from hrc_bench.world.quiet import quiet_stdout

LEGS = r"hip|knee|ankle"


def legs_fixed_urdf(folder: str) -> str:
    """Path of a copy of the installed G1 URDF, written in ``folder``, whose leg joints are fixed."""
    src = open(urdf_path()).read()
    robots = os.path.dirname(os.path.dirname(os.path.dirname(urdf_path())))
    text = src.replace('filename="package://example-robot-data/robots/', f'filename="{robots}/')
    text = re.sub(r'<joint name="([^"]+)" type="revolute"',
                  lambda m: m.group(0).replace("revolute", "fixed") if re.search(LEGS, m.group(1)) else m.group(0), text)
    path = os.path.join(folder, "g1_legs_fixed.urdf")
    with open(path, "w") as f:
        f.write(text)
    return path


def world(path: str, legs_collide: bool = True) -> tuple[int, int]:
    """A physics client with the floor, the G1 from ``path`` and a box; returns (client, motors)."""
    c = p.connect(p.DIRECT)
    kw = dict(physicsClientId=c)
    p.setGravity(0, 0, -9.81, **kw)
    p.setTimeStep(1 / 120, **kw)
    p.setPhysicsEngineParameter(numSolverIterations=10, **kw)
    p.loadURDF(pybullet_data.getDataPath() + "/plane.urdf", **kw)
    with quiet_stdout():
        b = p.loadURDF(path, [0, 0, 0.8], flags=p.URDF_USE_INERTIA_FROM_FILE, **kw)
    joints = [j for j in range(p.getNumJoints(b, **kw)) if p.getJointInfo(b, j, **kw)[2] == p.JOINT_REVOLUTE]
    if not legs_collide:
        for j in range(p.getNumJoints(b, **kw)):
            if re.search(LEGS, p.getJointInfo(b, j, **kw)[12].decode()):
                p.setCollisionFilterGroupMask(b, j, 0, 0, **kw)
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[0.3, 0.2, 0.1], **kw)
    p.createMultiBody(20, shape, basePosition=[0.6, 0, 0.9], **kw)
    p.createConstraint(b, -1, -1, -1, p.JOINT_FIXED, [0, 0, 0], [0, 0, 0], [0, 0, 0.8], **kw)
    p.setJointMotorControlArray(b, joints, p.POSITION_CONTROL, targetPositions=[0.0] * len(joints),
                                forces=[50.0] * len(joints), **kw)
    for _ in range(120):
        p.stepSimulation(**kw)
    return c, len(joints)


def us_per_step(client: int, n: int = 600) -> float:
    t = time.perf_counter()
    for _ in range(n):
        p.stepSimulation(physicsClientId=client)
    return (time.perf_counter() - t) / n * 1e6


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        (a, na), (b, nb) = world(urdf_path()), world(legs_fixed_urdf(tmp), legs_collide=False)
    ra, rb = [], []
    for _ in range(15):
        ra.append(us_per_step(a))
        rb.append(us_per_step(b))
    ma, mb = statistics.median(ra), statistics.median(rb)
    print(f"load average {os.getloadavg()[0]:.2f}")
    print(f"G1 as installed ({na} motors): {ma:.0f} µs/step")
    print(f"legs fixed ({nb} motors, leg collisions off): {mb:.0f} µs/step; ratio {mb / ma:.2f}")
    print(f"60 such steps (one 0.5 s policy step at 120 Hz): {60 * ma / 1e3:.1f} ms vs {60 * mb / 1e3:.1f} ms; "
          f"ceiling {1e6 / (60 * ma):.0f} vs {1e6 / (60 * mb):.0f} policy steps/s with nothing else running per tick")


if __name__ == "__main__":
    main()
