"""``hrc-bench bench``: the speed benchmark — physics floor, env step cost, QP, evaluation, training, memory.

One run measures, on this machine:

| section    | what                                                                                      |
|------------|-------------------------------------------------------------------------------------------|
| floor      | raw ``p.stepSimulation`` of each scenario's world (the env's own world right after reset: floor, walls, object, G1 URDF under position motors holding its pose, human capsule, the base constraints, same rate and solver iterations) with no controller, sensors or Python logic |
| env        | wall time of one policy step (120 physics steps: WBC, partner, grasps, sensors, observation) with the robot-script action (a = 0) and the default partner/anchors; physics steps/s; real-time factor = simulated / wall seconds; ratio env ÷ (120 × raw step); its breakdown by the engine's timing hooks (``hrc_bench.env.timing``), and a reset's (rebuild, placing with the G1's IK, settle, rest) |
| controller | QP build + solve median / p99 [µs] and the controller tick, model only, random 2 Hz commands |
| evaluation | ``evaluate`` (robot-script, local pool) with 1 and 2 workers: episodes/min, env steps/s, scaling |
| training   | the installed agent package's training hook (:func:`training_hook`; the reference agents time their rollout collector) with 1 and 2 worker processes; skipped, with the reason, when none is installed |
| memory     | a spawned child builds one env and resets it N times: peak RSS (VmHWM), RSS growth |

Everything runs on one core except the 2-worker figures. Results are written as JSON (``BenchConfig.out``)
with the resolved config and the machine; the printed tables give where a step and a reset spend their time,
the raw physics ceiling, and each target with its value and PASS/MISS (a miss with its factor).
Timing is wall-clock (``time.perf_counter``): on a shared machine, record the load next to the figures.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import platform
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from hrc_bench.env.timing import SECTIONS
from hrc_bench.evaluation.behaviour import cpu_model  # one definition: records and bench name the CPU alike
from hrc_bench.world.quiet import quiet_stdout

def all_scenarios() -> tuple[str, ...]:
    """Every registered scenario id (hrc_bench.plugins, group ``scenarios``)."""
    from hrc_bench import plugins
    return tuple(plugins.names("scenarios"))


@dataclass
class BenchConfig:
    """Sizes of each measurement (defaults: the full run, a few minutes on 2 cores)."""

    scenarios: tuple[str, ...] = field(default_factory=all_scenarios)  #: scenarios of the floor / env-cost sections
    raw_steps: int = 1200                   #: raw physics steps per scenario (floor)
    env_steps: int = 8                      #: timed policy steps per scenario (episodes that end are reset, untimed)
    warmup_steps: int = 1                   #: untimed policy steps after each reset
    reset_samples: int = 5                  #: resets timed per scenario (at least; episodes that end add more)
    qp_ticks: int = 3000                    #: controller ticks of random commands (QP timing)
    eval_scenarios: tuple[str, ...] = ("HRC-S11-v0", "HRC-S21-v0")  #: evaluation throughput scenarios
    eval_episodes: int = 2                  #: episodes per evaluation scenario (per worker count)
    eval_time_limit_s: float | None = None  #: cap on each evaluation episode's simulated time (None: the scenario's)
    train_envs: int = 2                     #: sub-envs of the training rollout
    train_rollout_steps: int = 8            #: vector steps collected per worker count
    memory_scenario: str = "HRC-S33-v0"     #: scenario of the memory child
    resets: int = 1000                      #: resets in the memory child (growth measured over them, not extrapolated)
    workers: tuple[int, ...] = (1, 2)       #: worker counts of the evaluation / training sections
    profile: str = "eval"                   #: fidelity profile measured (env/config.py PROFILES); "train" also
    #: measures "eval" in the same run, for the ratio
    seed: int = 0
    out: str = "runs/bench/bench.json"

    @classmethod
    def quick(cls, **kw) -> "BenchConfig":
        """The smallest run that fills every field (the test suite's preset, ~20 s)."""
        base = dict(scenarios=("HRC-S11-v0",), raw_steps=240, env_steps=1, warmup_steps=0, qp_ticks=300,
                    reset_samples=1,
                    eval_scenarios=("HRC-S11-v0",), eval_episodes=1, eval_time_limit_s=1.5,
                    train_rollout_steps=1, resets=2)
        base.update(kw)
        return cls(**base)

    def to_dict(self) -> dict:
        return json.loads(json.dumps(dataclasses.asdict(self)))


@dataclass(frozen=True)
class Target:
    key: str            #: dotted path into the result
    label: str
    op: str             #: ">=" or "<="
    value: float
    unit: str = ""
    profile: str | None = None   #: judged only in a run of this profile (None: every run)


TARGETS = (
    Target("env.min_real_time_factor", "real-time factor, one core (worst scenario)", ">=", 15.0, "×"),
    Target("env.max_ratio_env_to_raw", "env cost ÷ raw physics (worst scenario)", "<=", 1.5, "×"),
    Target("env.max_wbc_tick_median_us", "in-env WBC tick, median (worst scenario)", "<=", 150.0, "µs"),
    Target("controller.qp_build_plus_solve.median_us", "QP build + solve, median", "<=", 100.0, "µs"),
    Target("controller.qp_build_plus_solve.p99_us", "QP build + solve, p99", "<=", 300.0, "µs"),
    Target("evaluation.episodes_per_min_max_workers", "evaluation, episodes/min on the most workers (2)", ">=",
           40.0, "/min"),
    Target("evaluation.scaling", "evaluation scaling, 2 workers ÷ 1 (episodes/min)", ">=", 1.7, "×"),
    Target("env.max_reset_ms", "reset, median per scenario (worst scenario)", "<=", 50.0, "ms"),
    Target("memory.peak_mb", "peak RSS of one env instance", "<=", 400.0, "MB"),
    Target("memory.growth_mb_per_1000_resets", "RSS growth per 1000 resets (slope over `resets`)", "<=", 10.0,
           "MB"),
    Target("env.min_policy_steps_per_s_amortized", "train profile: policy steps/s, one core, resets amortized "
           "(worst scenario)", ">=", 60.0, "steps/s", profile="train"),
)


# ------------------------------------------------------------------------------------------------- helpers
def machine() -> dict:
    mem = _proc_status_kb("/proc/meminfo", "MemTotal")
    return {"cpu": cpu_model(), "cores": os.cpu_count(), "ram_gb": round(mem / 2 ** 20, 1) if mem else None,
            "load_avg_1_5_15": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
            "python": platform.python_version(), "platform": platform.platform()}


def timing_stats(ts) -> dict:
    """median / p99 / mean [µs] of durations ``ts`` [s]."""
    a = np.asarray(ts, float) * 1e6
    return {"median_us": float(np.median(a)), "p99_us": float(np.percentile(a, 99)), "mean_us": float(a.mean()),
            "n": int(len(a))}


def _proc_status_kb(path: str, key: str) -> int | None:
    try:
        with open(path) as f:
            for line in f:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def rss_mb() -> float:
    """Resident set size of this process [MB] (``/proc/self/status`` VmRSS)."""
    kb = _proc_status_kb("/proc/self/status", "VmRSS")
    if kb is None:
        import resource
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return kb / 1024


def peak_rss_mb() -> float:
    """Peak resident set size of this process [MB] (VmHWM, or ``ru_maxrss``)."""
    kb = _proc_status_kb("/proc/self/status", "VmHWM")
    if kb is None:
        import resource
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return kb / 1024


# ---------------------------------------------------------------------------------------------- controller
def bench_controller(ticks: int, seed: int = 0) -> dict:
    """Model-only controller timing: random 2 Hz commands (uniform in the command bounds); QP build, OSQP
    solve and the whole tick (shaper, gait, QP, integrate). Shared with ``benchmarks/bench_wbc.py``."""
    from hrc_bench.control.wbc import G1WholeBodyController, WBCConfig
    from hrc_bench.env.timing import StepTimers

    c = G1WholeBodyController(WBCConfig())
    c.reset()
    c.timers = timers = StepTimers(keep=("qp_build", "qp_solve"))   # the controller's own timing hook
    t_build, t_solve = timers.durations["qp_build"], timers.durations["qp_solve"]
    t_tick, iters = [], []
    lo, hi = c.command_limits()
    rng = np.random.default_rng(seed)
    per_cmd = int(round(c.cfg.wbc_rate / 2))
    for _ in range(min(200, ticks)):  # warm-up
        c.tick()
    t_build.clear(), t_solve.clear()
    for k in range(ticks):
        if k % per_cmd == 0:
            c.set_command(rng.uniform(lo, hi))
        t = time.perf_counter()
        c.tick()
        t_tick.append(time.perf_counter() - t)
        iters.append(c.solver.last_iter)
    qp = np.asarray(t_build) + np.asarray(t_solve)
    return {"build_qp": timing_stats(t_build), "osqp_solve": timing_stats(t_solve),
            "qp_build_plus_solve": timing_stats(qp), "controller_tick": timing_stats(t_tick),
            "osqp_iterations_median": float(np.median(iters)), "osqp_iterations_p99": float(np.percentile(iters, 99)),
            "qp_failures": int(c.qp_failures)}


# ----------------------------------------------------------------------------------------- floor and env
AMORTIZE_STEPS = 42
"""Episode length [policy steps] over which a reset's cost is spread in ``policy_steps_per_s_amortized``
(the mean robot-script episode of the v1 board is ~42 steps)."""


def bench_scenario(scenario: str, cfg: BenchConfig, profile: str = "eval") -> dict:
    """Floor and env cost of one scenario, in one env instance (default partner and anchors) of fidelity
    ``profile``. The breakdown of a step comes from the engine's own timing hooks (``hrc_bench.env.timing``:
    physics, controller, partner, sensing, cognition; the rest is the remainder)."""
    import pybullet as p

    from hrc_bench.env.core import HRCCore
    from hrc_bench.env.timing import RESET_SECTIONS, StepTimers

    timers = StepTimers(keep=("controller",))  # every WBC tick's duration, for its in-env statistics
    with quiet_stdout():
        env = HRCCore(scenario, timers=timers, config={"profile": profile})
        env.reset(seed=cfg.seed)
    try:
        # floor: the world as reset left it (motors hold the last targets, constraints in place), stepped raw
        c = env.world.client
        for _ in range(min(60, cfg.raw_steps)):
            p.stepSimulation(physicsClientId=c)
        raw = []
        for _ in range(cfg.raw_steps):
            t0 = time.perf_counter()
            p.stepSimulation(physicsClientId=c)
            raw.append(time.perf_counter() - t0)
        raw_s = float(np.median(raw))
        # env: policy steps with a = 0 for the G1 (robot-script) and the partner model for the human. Every step
        # is timed, including the first after a reset (some scenarios fail at their first step, e.g. S32 on
        # tilt); resets are not timed and are capped at env_steps + 2.
        steps, parts, ticks, ends, resets, reset_s, reset_parts = [], [], [], {}, 0, [], []

        def timed_reset(seed: int) -> None:
            timers.take()
            t0 = time.perf_counter()
            with quiet_stdout():
                env.reset(seed=seed)
            reset_s.append(time.perf_counter() - t0)
            reset_parts.append(timers.take()[0])

        while len(steps) < cfg.env_steps and resets < cfg.env_steps + 2:
            timed_reset(cfg.seed + resets)
            for _ in range(cfg.warmup_steps if resets == 0 else 0):
                if not env.task.done:
                    env.step({})
            resets += 1
            timers.take()
            while not env.task.done and len(steps) < cfg.env_steps:
                t0 = time.perf_counter()
                env.step({})
                steps.append(time.perf_counter() - t0)
                seconds, calls = timers.take()
                parts.append(seconds)
                ticks.append(calls["physics"])
            if env.task.done:
                ends[env.task.failure or "success"] = ends.get(env.task.failure or "success", 0) + 1
        if not steps:
            raise RuntimeError(f"{scenario}: every episode ended during the warm-up; use warmup_steps=0")
        while len(reset_s) < cfg.reset_samples:   # more resets for the reset median (each after a step)
            if not env.task.done:
                env.step({})
            timed_reset(cfg.seed + len(reset_s))
        step_s = float(np.median(steps))
        part = {k: float(np.median([d.get(k, 0.0) for d in parts])) for k in SECTIONS}
        part["rest"] = max(0.0, step_s - sum(part.values()))
        reset_part = {k: float(np.median([d.get(k, 0.0) for d in reset_parts])) for k in RESET_SECTIONS}
        reset_part["rest"] = max(0.0, float(np.median(reset_s)) - sum(reset_part.values()))
        n_sub = float(np.median(ticks))  # physics steps per policy step (120 unless a drop cut one short)
        wbc_ticks = timers.durations["controller"]
        sim_s = n_sub * env.world.dt
    finally:
        env.close()
    reset_med = float(np.median(reset_s))
    return {"profile": profile, "policy_steps_per_s": 1.0 / step_s,
            "policy_steps_per_s_amortized": 1.0 / (step_s + reset_med / AMORTIZE_STEPS), "reset_ms": reset_med * 1e3,
            "raw_step_us": raw_s * 1e6, "raw_steps_per_s": 1.0 / raw_s,
            "raw_real_time_factor": env.world.dt / raw_s,
            "env_step_ms": step_s * 1e3, "env_step_p90_ms": float(np.percentile(steps, 90)) * 1e3,
            "physics_steps_per_s": n_sub / step_s, "real_time_factor": sim_s / step_s,
            "ratio_env_to_raw": step_s / (n_sub * raw_s),
            "breakdown_ms": {k: v * 1e3 for k, v in part.items()},
            "reset_breakdown_ms": {k.removeprefix("reset_"): v * 1e3 for k, v in reset_part.items()},
            "in_env_physics_step_us": part["physics"] / n_sub * 1e6,
            "wbc_tick_in_env": timing_stats(wbc_ticks) if wbc_ticks else None,
            "timed_steps": len(steps), "resets": resets, "reset_samples": len(reset_s), "episode_ends": ends}


# -------------------------------------------------------------------------------------------- evaluation
def capped_env_factory(time_limit_s: float, spec, *, learners, anchors, render_mode=None):
    """The evaluation's default env with its episodes cut at ``time_limit_s`` simulated seconds (a timeout)."""
    from hrc_bench.evaluation.episode import default_env_factory

    env = default_env_factory(spec, learners=learners, anchors=anchors, render_mode=render_mode)
    core = env.core
    core.spec = dataclasses.replace(core.spec, time_limit=min(core.spec.time_limit, time_limit_s))
    return env


def bench_evaluation(cfg: BenchConfig, workers: int) -> dict:
    import functools

    from hrc_bench.evaluation.runner import EvalConfig, evaluate

    factory = None if cfg.eval_time_limit_s is None else functools.partial(capped_env_factory, cfg.eval_time_limit_s)

    with tempfile.TemporaryDirectory(prefix="hrc-bench-eval-") as tmp:
        ecfg = EvalConfig(agent="robot-script", scenarios=tuple(cfg.eval_scenarios), episodes=cfg.eval_episodes,
                          workers=workers, out=tmp, base_seed=cfg.seed + 1, profile=cfg.profile)
        t0 = time.perf_counter()
        with quiet_stdout():
            res = evaluate(ecfg, env_factory=factory, progress=False)
        wall = time.perf_counter() - t0
        eps = res.record.get("episodes") or []
    n = res.ran
    steps = sum(int(e.get("steps") or 0) for e in eps)
    busy = sum(float(e.get("wall_s") or 0.0) for e in eps)  # inside episodes, summed over workers
    return {"workers": workers, "episodes": n, "errors": res.errors, "wall_s": wall, "episodes_per_min": 60 * n / wall,
            "env_steps": steps, "env_steps_per_s": steps / wall, "episode_wall_s_sum": busy,
            "startup_and_overhead_s": max(0.0, wall - busy / workers)}


# ---------------------------------------------------------------------------------------------- training
TRAINING_KEYS = ("workers", "num_envs", "env_steps", "wall_s", "env_steps_per_s")  #: what a hook returns


def training_hook() -> tuple[Callable | None, str]:
    """The training-throughput hook of an installed agent package: ``(hook, "module:attr [dist version]")``,
    or ``(None, why there is none)``.

    The engine has no trainer of its own. An agent package registers one entry point named ``training`` in
    the group ``hrc_bench.bench`` (the reference agents: ``hrc_bench_agents.throughput:rollout_throughput``),
    a function called once per worker count as

        hook(num_envs: int, workers: int, rollout_steps: int, seed: int[, profile: str]) -> dict

    (keywords only; ``profile``, the sub-envs' fidelity profile, is passed only in a ``--profile`` run other
    than eval) that collects ``rollout_steps`` vector steps from ``num_envs`` sub-envs in ``workers``
    processes (policy forward pass and env step, auto-resets included) and returns at least
    :data:`TRAINING_KEYS`: ``workers``, ``num_envs``, ``env_steps``, ``wall_s`` [s] and ``env_steps_per_s``;
    further JSON-serialisable keys are written as given. A hook that fails to import (e.g. torch missing)
    is reported as the reason, and the section is skipped.
    """
    from hrc_bench import plugins
    from hrc_bench.errors import PluginLoadError

    eps = plugins.entry_points("bench")
    if "training" not in eps:
        return None, ("no installed package registers a training hook (entry point 'training' in group "
                      "'hrc_bench.bench'); the reference agents do: pip install 'hrc-bench[agents]'")
    ep = eps["training"]
    try:
        hook = plugins.load("bench", "training")
    except PluginLoadError as exc:
        return None, str(exc)
    dist = getattr(ep, "dist", None)
    return hook, f"{ep.value} [{dist.name} {dist.version}]" if dist else ep.value


def bench_training(cfg: BenchConfig, log=print) -> dict:
    """The training section: the hook's figures for each worker count and the scaling between the extremes;
    ``{"skipped": why, "by_workers": {}, "scaling": None}`` without a hook (:func:`training_hook`)."""
    from hrc_bench.errors import PluginResultError

    hook, what = training_hook()
    if hook is None:
        log(f"  skipped: {what}")
        return {"by_workers": {}, "scaling": None, "skipped": what}
    tr = {}
    for w in cfg.workers:
        with quiet_stdout():
            kw = {} if cfg.profile == "eval" else {"profile": cfg.profile}   # an older hook takes no profile
            r = hook(num_envs=cfg.train_envs, workers=w, rollout_steps=cfg.train_rollout_steps, seed=cfg.seed, **kw)
        missing = [k for k in TRAINING_KEYS if not isinstance(r, dict) or k not in r]
        if missing:
            raise PluginResultError(f"training hook {what} returned no {', '.join(missing)}; a hook returns at "
                                    f"least {', '.join(TRAINING_KEYS)} (hrc_bench.bench.training_hook)")
        tr[str(w)] = r
    lo, hi = str(min(cfg.workers)), str(max(cfg.workers))
    return {"by_workers": tr, "scaling": tr[hi]["env_steps_per_s"] / tr[lo]["env_steps_per_s"], "hook": what}


# ------------------------------------------------------------------------------------------------ memory
def _memory_child(conn, scenario: str, resets: int, seed: int) -> None:
    try:
        from hrc_bench.env.core import HRCCore

        import_mb = rss_mb()
        with quiet_stdout():
            env = HRCCore(scenario)
            env.reset(seed=seed)
        first = rss_mb()
        trace, t_reset = [(1, first)], []
        warm = max(1, min(10, resets // 5))
        for i in range(2, resets + 2):
            t0 = time.perf_counter()
            with quiet_stdout():
                env.reset(seed=seed + i)
            t_reset.append(time.perf_counter() - t0)
            trace.append((i, rss_mb()))
        env.close()
        # VmHWM is synced lazily by the kernel and can read a little below a VmRSS sampled earlier
        peak = max(peak_rss_mb(), max(mb for _, mb in trace))
        conn.send({"ok": True, "import_mb": import_mb, "after_first_reset_mb": first, "peak_mb": peak,
                   "trace": trace, "warm": warm, "reset_s_median": float(np.median(t_reset)) if t_reset else None})
    except BaseException as exc:  # reported, not raised: the parent decides
        conn.send({"ok": False, "error": f"{type(exc).__name__}: {exc}"})


def bench_memory(cfg: BenchConfig) -> dict:
    """A spawned child (nothing inherited): RSS after imports, after building and resetting one env, and over
    ``cfg.resets`` further resets; growth = a least-squares slope after a warm-up, per 1000 resets."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_memory_child, args=(child, cfg.memory_scenario, cfg.resets, cfg.seed))
    proc.start()
    child.close()
    msg = parent.recv()
    proc.join()
    if not msg.get("ok"):
        raise RuntimeError(f"memory child failed: {msg.get('error')}")
    trace = np.asarray(msg.pop("trace"), float)
    warm = msg.pop("warm")
    tail = trace[trace[:, 0] > warm] if len(trace) > warm + 1 else trace
    slope = float(np.polyfit(tail[:, 0], tail[:, 1], 1)[0]) if len(tail) >= 2 else 0.0
    msg.pop("ok")
    msg.update({"resets": cfg.resets, "final_mb": float(trace[-1, 1]),
                "growth_mb": float(trace[-1, 1] - tail[0, 1]),
                "growth_mb_per_1000_resets": slope * 1000, "env_share_mb": msg["peak_mb"] - msg["import_mb"],
                "rss_trace_mb": trace[:: max(1, len(trace) // 20), 1].round(1).tolist()})
    return msg


# ------------------------------------------------------------------------------------------------ run
def _get(d: dict, key: str):
    for k in key.split("."):
        d = d[k]
    return d


def verdicts(result: dict) -> list[dict]:
    out = []
    for t in TARGETS:
        if t.profile is not None and t.profile != result.get("profile", "eval"):
            continue
        v = float(_get(result, t.key))
        ok = v >= t.value if t.op == ">=" else v <= t.value
        gap = (t.value / v if t.op == ">=" else v / t.value) if v > 0 else math.inf
        out.append({"key": t.key, "target": f"{t.op} {t.value:g} {t.unit}".strip(), "value": v, "pass": bool(ok),
                    "gap_factor": None if ok else gap})
    return out


def run(cfg: BenchConfig, log=print) -> dict:
    """Run every section and write ``cfg.out``; returns the result dict."""
    import pybullet  # noqa: F401  (its banner before the first section's output)

    t_start = time.perf_counter()
    res: dict = {"format": "hrc-bench-bench/1", "config": cfg.to_dict(), "machine": machine(),
                 "note": "wall-clock figures; machine may be shared, see machine.load_avg_1_5_15"}
    log("controller (QP) …")
    res["controller"] = bench_controller(cfg.qp_ticks, cfg.seed)
    res["profile"] = cfg.profile
    for profile in dict.fromkeys(("eval", cfg.profile)):   # the eval profile first, then the one asked for
        log(f"floor and env cost per scenario ({profile} profile) …")
        per = {}
        for s in cfg.scenarios:
            per[s] = bench_scenario(s, cfg, profile)
            log(f"  {s}: env {per[s]['env_step_ms']:.0f} ms/step ({per[s]['policy_steps_per_s']:.1f} steps/s), "
                f"RTF {per[s]['real_time_factor']:.1f}, ratio {per[s]['ratio_env_to_raw']:.2f}")
        env = {"profile": profile, "per_scenario": per,
               "min_real_time_factor": min(v["real_time_factor"] for v in per.values()),
               "median_real_time_factor": float(np.median([v["real_time_factor"] for v in per.values()])),
               "min_policy_steps_per_s_amortized": min(v["policy_steps_per_s_amortized"] for v in per.values()),
               "max_ratio_env_to_raw": max(v["ratio_env_to_raw"] for v in per.values()),
               "max_reset_ms": max(v["reset_ms"] for v in per.values()),
               "max_wbc_tick_median_us": max(v["wbc_tick_in_env"]["median_us"] for v in per.values()
                                             if v["wbc_tick_in_env"]),
               "median_ratio_env_to_raw": float(np.median([v["ratio_env_to_raw"] for v in per.values()]))}
        res["env" if profile == cfg.profile else "env_eval"] = env
    if cfg.profile != "eval":     # the profile's speed-up over eval, per scenario, measured in this run
        ev = res["env_eval"]["per_scenario"]
        res["env"]["speedup_vs_eval"] = {s: ev[s]["env_step_ms"] / v["env_step_ms"]
                                         for s, v in res["env"]["per_scenario"].items()}
    log("evaluation throughput …")
    ev = {str(w): bench_evaluation(cfg, w) for w in cfg.workers}
    lo, hi = str(min(cfg.workers)), str(max(cfg.workers))
    res["evaluation"] = {"by_workers": ev, "scaling": ev[hi]["episodes_per_min"] / ev[lo]["episodes_per_min"],
                         "episodes_per_min_max_workers": ev[hi]["episodes_per_min"],
                         "scaling_steps": (ev[hi]["env_steps_per_s"] / ev[lo]["env_steps_per_s"]
                                           if ev[lo]["env_steps_per_s"] > 0 else 0.0)}
    log("training throughput …")
    res["training"] = bench_training(cfg, log)
    log(f"memory ({cfg.resets} resets in a child process) …")
    res["memory"] = bench_memory(cfg)
    res["wall_s"] = time.perf_counter() - t_start
    res["targets"] = verdicts(res)
    out = Path(cfg.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(res, indent=2))
    os.replace(tmp, out)
    return res


def format_table(res: dict) -> str:
    m = res["machine"]
    load = m.get("load_avg_1_5_15")
    lines = [f"machine: {m['cpu']}, {m['cores']} cores, {m['ram_gb']} GB RAM, Python {m['python']}"
             + (f", load average {load[0]:.2f} (shared machine: figures vary with it)" if load else "")]
    for key in ("env_eval", "env"):
        if key not in res:
            continue
        lines += ["", f"{res[key].get('profile', 'eval')} profile:",
                  "| scenario | raw step [µs] | env step [ms] | policy steps/s (resets amortized) | RTF | env ÷ raw |",
                  "|---|---|---|---|---|---|"]
        for s, v in res[key]["per_scenario"].items():
            amort = f" ({v['policy_steps_per_s_amortized']:.1f})" if "policy_steps_per_s_amortized" in v else ""
            lines.append(f"| {s} | {v['raw_step_us']:.0f} | {v['env_step_ms']:.0f} | "
                         f"{v['policy_steps_per_s']:.1f}{amort} | {v['real_time_factor']:.1f} | {v['ratio_env_to_raw']:.2f} |")
        lines += ["", f"where one policy step and one reset go, {res[key].get('profile', 'eval')} profile [ms] (the "
                  "engine's timing hooks, medians; a reset's rest: partner, sensing, cognition, task):",
                  "| scenario | physics | controller | partner | sensing | cognition | rest | reset: build | place (IK) "
                  "| settle | rest |", "|---|---|---|---|---|---|---|---|---|---|---|"]
        for s, v in res[key]["per_scenario"].items():
            b, r = v.get("breakdown_ms", {}), v.get("reset_breakdown_ms", {})
            lines.append(f"| {s} | " + " | ".join(f"{b.get(k, 0.0):.1f}" for k in (*SECTIONS, "rest")) + " | "
                         + " | ".join(f"{r.get(k, 0.0):.1f}" for k in ("build", "place", "settle", "rest")) + " |")
        floor = min(v["raw_real_time_factor"] for v in res[key]["per_scenario"].values())
        lines.append(f"physics alone (raw stepSimulation, zero Python) runs at RTF {floor:.1f} on the slowest "
                     "scenario here: the ceiling of any engine that keeps this physics")
    if "speedup_vs_eval" in res.get("env", {}):
        lines.append("speed-up over eval: " + ", ".join(f"{s.split('-')[1]} {x:.2f}×"
                                                          for s, x in res["env"]["speedup_vs_eval"].items()))
    c = res["controller"]
    ev, tr, mem = res["evaluation"]["by_workers"], res["training"]["by_workers"], res["memory"]
    lines += ["", f"QP build + solve: median {c['qp_build_plus_solve']['median_us']:.0f} µs, p99 "
              f"{c['qp_build_plus_solve']['p99_us']:.0f} µs; controller tick median {c['controller_tick']['median_us']:.0f} µs, "
              f"p99 {c['controller_tick']['p99_us']:.0f} µs"]
    for w, v in ev.items():
        lines.append(f"evaluation, {w} worker(s): {v['episodes']} episodes in {v['wall_s']:.1f} s = "
                     f"{v['episodes_per_min']:.1f} episodes/min, {v['env_steps_per_s']:.2f} env steps/s")
    for w, v in tr.items():
        lines.append(f"training rollout, {w} worker(s), {v['num_envs']} sub-envs: {v['env_steps_per_s']:.2f} env steps/s")
    if res["training"].get("skipped"):
        lines.append(f"training rollout: skipped, {res['training']['skipped']}")
    lines.append(f"memory: peak {mem['peak_mb']:.0f} MB (imports {mem['import_mb']:.0f} MB), growth "
                 f"{mem['growth_mb']:+.1f} MB over {mem['resets']} resets "
                 f"({mem['growth_mb_per_1000_resets']:+.1f} MB per 1000, linear)")
    lines += ["", "| target | required | measured | |", "|---|---|---|---|"]
    labels = {t.key: t.label for t in TARGETS}
    for v in res["targets"]:
        miss = "" if v["pass"] else f" (×{v['gap_factor']:.2f} off)"
        lines.append(f"| {labels[v['key']]} | {v['target']} | {v['value']:.4g} | {'PASS' if v['pass'] else 'MISS'}{miss} |")
    lines.append(f"\nbench wall time {res['wall_s']:.0f} s; JSON: {res['config']['out']}")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------- CLI
def add_arguments(p) -> None:
    d = BenchConfig()
    p.add_argument("--quick", action="store_true", help="the smallest run that fills every field (~20 s)")
    p.add_argument("--scenarios", default=None, help="comma list of scenario ids/codes (default: all nine)")
    p.add_argument("--env-steps", type=int, default=None, help=f"timed policy steps per scenario (default {d.env_steps})")
    p.add_argument("--raw-steps", type=int, default=None, help=f"raw physics steps per scenario (default {d.raw_steps})")
    p.add_argument("--qp-ticks", type=int, default=None, help=f"controller ticks (default {d.qp_ticks})")
    p.add_argument("--resets", type=int, default=None, help=f"resets in the memory child (default {d.resets})")
    p.add_argument("--profile", default=d.profile, help="fidelity profile to measure: eval (default) or another of PROFILES "
                   "(hrc_bench/env/config.py; then eval too, in the same run, for the ratio)")
    p.add_argument("--out", default=d.out, help=f"JSON output (default {d.out})")


def run_cli(a) -> int:
    from hrc_bench.evaluation.manifest import resolve_scenarios

    over = {k: v for k, v in {"env_steps": a.env_steps, "raw_steps": a.raw_steps, "qp_ticks": a.qp_ticks,
                              "resets": a.resets}.items() if v is not None}
    if a.scenarios:
        over["scenarios"] = tuple(resolve_scenarios(a.scenarios))
    over["out"] = a.out
    over["profile"] = a.profile
    cfg = BenchConfig.quick(**over) if a.quick else BenchConfig(**over)
    res = run(cfg, log=lambda s: print(s, file=sys.stderr, flush=True))
    print(format_table(res))
    return 0
