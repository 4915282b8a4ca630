"""The G1 standing in an empty PyBullet world follows a scripted command sequence (walk forward, turn,
side-step, crouch, reach) and prints the tracking errors of each phase.

    python examples/g1_scripted.py [--gui] [--wbc-rate 120] [--physics-rate 240]
"""
from __future__ import annotations

import argparse
import time

import pybullet as p

from hrc_bench.control.wbc import WBCConfig
from hrc_bench.world.g1 import G1Robot
from hrc_bench.world.g1_script import SCRIPT, format_results, make_world, run_script


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gui", action="store_true", help="open the PyBullet GUI and run in real time")
    ap.add_argument("--wbc-rate", type=float, default=120.0, help="whole-body QP rate [Hz]")
    ap.add_argument("--physics-rate", type=float, default=240.0, help="physics rate [Hz]")
    args = ap.parse_args()
    cid = make_world(args.gui, args.physics_rate)
    robot = G1Robot(cid, WBCConfig(wbc_rate=args.wbc_rate))
    t0 = time.perf_counter()
    results = run_script(robot, cid, SCRIPT, args.physics_rate, gui=args.gui)
    wall = time.perf_counter() - t0
    sim = sum(ph.duration for ph in SCRIPT)
    print(format_results(results))
    print(f"\nsimulated {sim:.1f} s in {wall:.2f} s wall (real-time factor {sim / wall:.1f})")
    p.disconnect(cid)


if __name__ == "__main__":
    main()
