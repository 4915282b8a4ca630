"""Benchmark of the G1 whole-body controller: QP build and solve times, whole controller tick, the
PyBullet-side tick, and the scripted sequence's tracking errors. Prints a Markdown table; --json writes
the figures. Not a test: run it on a quiet machine and record the figures in docs/CONTROLLER.md.

    python benchmarks/bench_wbc.py [--ticks 3000] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np
import pybullet as p

from hrc_bench.bench import bench_controller, cpu_model as _cpu, timing_stats as _stats
from hrc_bench.world.g1 import G1Robot
from hrc_bench.world.g1_script import SCRIPT, format_results, make_world, run_script


def bench_sim() -> tuple[dict, list]:
    """The scripted sequence in PyBullet DIRECT (240 Hz physics, 10 solver iterations, WBC 120 Hz)."""
    cid = make_world()
    robot = G1Robot(cid)
    t_pre, t_step = [], []
    pre = robot.pre_step

    def timed_pre(dt):
        due = robot._t_acc + dt + 1e-9 >= robot.ctrl.dt
        t = time.perf_counter()
        pre(dt)
        if due:
            t_pre.append(time.perf_counter() - t)

    robot.pre_step = timed_pre
    step = p.stepSimulation

    def timed_step(**kw):
        t = time.perf_counter()
        step(**kw)
        t_step.append(time.perf_counter() - t)

    p.stepSimulation = timed_step
    t0 = time.perf_counter()
    try:
        results = run_script(robot, cid)
    finally:
        p.stepSimulation = step
    wall = time.perf_counter() - t0
    sim = sum(ph.duration for ph in SCRIPT)
    p.disconnect(cid)
    return {"g1robot_wbc_tick": _stats(t_pre), "physics_step": _stats(t_step), "script_sim_s": sim,
            "script_wall_s": wall, "real_time_factor": sim / wall}, results


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=3000, help="controller ticks of random commands")
    ap.add_argument("--json", help="write the figures to this file")
    args = ap.parse_args()
    ctrl = bench_controller(args.ticks)
    sim, results = bench_sim()
    machine = {"cpu": _cpu(), "cores": os.cpu_count(), "python": platform.python_version()}
    print(f"machine: {machine['cpu']}, {machine['cores']} cores, Python {machine['python']}\n")
    print("| quantity | median [µs] | p99 [µs] |\n|---|---|---|")
    for name, key, src in (("build_qp (tasks → H, c, G, h)", "build_qp", ctrl),
                           ("OSQP update + solve", "osqp_solve", ctrl),
                           ("QP total (build + solve)", "qp_build_plus_solve", ctrl),
                           ("controller tick (shaper, gait, QP, integrate)", "controller_tick", ctrl),
                           ("G1Robot WBC tick (PyBullet read/write + controller)", "g1robot_wbc_tick", sim),
                           ("PyBullet stepSimulation (240 Hz, 10 iterations)", "physics_step", sim)):
        print(f"| {name} | {src[key]['median_us']:.0f} | {src[key]['p99_us']:.0f} |")
    print(f"\nOSQP iterations: median {ctrl['osqp_iterations_median']:.0f}, p99 {ctrl['osqp_iterations_p99']:.0f}; "
          f"QP failures {ctrl['qp_failures']} in {args.ticks} random-command ticks")
    print(f"scripted sequence: {sim['script_sim_s']:.1f} s simulated in {sim['script_wall_s']:.2f} s "
          f"(real-time factor {sim['real_time_factor']:.1f})\n")
    print(format_results(results))
    if args.json:
        rec = {"machine": machine, "controller": ctrl, "simulation": sim,
               "tracking": [{k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in vars(r).items()}
                            for r in results]}
        with open(args.json, "w") as f:
            json.dump(rec, f, indent=2)


if __name__ == "__main__":
    main()
