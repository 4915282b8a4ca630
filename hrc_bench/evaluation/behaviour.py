"""The engine's identity by what it does: the behaviour digest.

``behaviour_digest()`` is the SHA-256 of the protocol version and of a fixed set of short canonical
rollouts: one per built-in scenario (those the ``hrc-bench`` distribution registers), each with a built-in
partner model (cycled over the scenarios in name order) driving the human, the G1 driven by a fixed
pseudo-random action sequence, ``STEPS`` policy steps after ``reset(seed=SEED)``. Every step contributes the
G1's and the human's observations (``ParallelEnv.state()``), the shared reward and its terms, terminated/truncated, the hand forces
the human feels, the tilt, success and failure, and the episode metrics when the episode ends; floats are
rounded to ``DECIMALS`` decimals (µm / µrad / µN for SI values) before hashing, so the digest reads
behaviour, not the last bit of a reordered sum.

Two records with the same behaviour digest ran an engine that behaves the same on these rollouts: a
refactor that changes no behaviour keeps every record valid, a change of physics, control, task, partner
or cognition code that alters a rollout changes the digest (tests/evaluation/test_behaviour.py checks
both directions). The file hash of the engine code (``records.installed_engine_digest``) is still recorded
as provenance, but the board compares behaviour digests.

**Across machines.** The episodes are chaotic enough that the last bit matters: a different BLAS kernel
(OpenBLAS picks one per CPU) changes a canonical rollout by ≤ 3·10⁻⁶ after one policy step, ≤ 3·10⁻⁵ after
two, and by up to centimetres and 0.5 N after four (measured here with ``OPENBLAS_CORETYPE`` set to four
kernels, docs/EVALUATION.md). So the exact digest differs from CPU to CPU. The committed **reference**
(``behaviour_reference.json.gz``: the canonical rollouts of one machine, their digest, the CPU that made
them) fixes the identity: an engine whose rollouts match the reference within ``TOLERANCE`` — every number
of the first ``TOLERANCE["steps"]`` steps within atol + rtol·|x|, and on the later steps every flag
(terminated, truncated, success, failure) and the length equal — has the reference's digest, whatever CPU
it runs on. A change of behaviour moves the first steps by far more (a 5 % stiffer G1 grasp: ~10⁻³, tested)
and gets the exact digest of its own rollouts; ``hrc-bench digest --write-reference`` then commits the new
reference with the re-evaluated records. The reference also lists digests measured to be the same
behaviour on other machines (``equivalent``, each with its evidence), which the board treats as this one.

Cost: 11 s measured here for the nine scenarios (one process, other work running). The result is cached on disk under ``$HRC_BENCH_CACHE``
(default ``~/.cache/hrc-bench``), keyed by everything that decides it: the source files of the engine (all
of hrc_bench but its evaluation, reporting and CLI code, ``NOT_RUN``) and of the scenario package, the
simulation stack's versions, Python, the machine type and the rollout settings — the same key means the
same deterministic computation. ``hrc-bench digest`` prints it (``--trace FILE`` writes what is hashed).
"""
from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import platform
from pathlib import Path

import numpy as np

PROTOCOL_VERSION = "v1"
"""Version of the evaluation protocol (manifest, splits, reward, success rules) the digest is taken under."""
STEPS = 4
"""Policy steps per canonical rollout (2 s of simulated time at 2 Hz)."""
SEED = 7
"""``reset(seed=...)`` of every canonical rollout, and the seed of the G1's action sequence."""
DECIMALS = 6
"""Decimals kept of every float before hashing."""
TOLERANCE = {"steps": 2, "atol": 2e-4, "rtol": 1e-4}
"""How close an engine's canonical rollouts must be to the reference's to share its digest (see above)."""
REFERENCE = Path(__file__).with_name("behaviour_reference.json.gz")
"""The committed reference rollouts (``write_reference``)."""
DISTRIBUTION = "hrc-bench"
"""The distribution whose registered scenarios and partner models make the canonical set."""


def canonical_cases(scenarios=None) -> list[tuple[str, str]]:
    """``[(scenario id, partner model)]`` of the canonical set: every scenario the hrc-bench distribution
    registers (or ``scenarios``), each with the built-in partner models cycled in name order."""
    from hrc_bench import plugins

    def builtin(group):
        return sorted(p.name for p in plugins.info(group) if p.dist == DISTRIBUTION)
    ids = sorted(scenarios) if scenarios is not None else builtin("scenarios")
    # scripted models only: an interactive one (a person at the keyboard) has nothing to replay here
    from hrc_bench.humans.base import is_interactive
    models = [m for m in builtin("humans") if not is_interactive(m)]
    if not ids or not models:
        from hrc_bench.errors import HRCError
        raise HRCError(f"no scenarios or partner models registered by {DISTRIBUTION!r}: is the package installed?")
    return [(sid, models[i % len(models)]) for i, sid in enumerate(ids)]


def _canon(x):
    """JSON-ready copy with floats rounded to DECIMALS (non-finite floats as strings)."""
    if isinstance(x, dict):
        return {str(k): _canon(v) for k, v in sorted(x.items())}
    if isinstance(x, (list, tuple)):
        return [_canon(v) for v in x]
    if isinstance(x, np.ndarray):
        return _canon(x.tolist())
    if isinstance(x, (bool, np.bool_)) or x is None or isinstance(x, str):
        return bool(x) if isinstance(x, np.bool_) else x
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return round(v, DECIMALS) + 0.0 if math.isfinite(v) else str(v)
    return str(x)


def rollout(scenario_id: str, partner: str, steps: int = STEPS, config=None) -> list[dict]:
    """One canonical rollout: a list of per-step records (step 0 is the reset)."""
    import hrc_bench

    env = hrc_bench.parallel_env(scenario_id, human=partner, learners=("g1",), config=config)
    try:
        obs, _ = env.reset(seed=SEED)
        trace = [{"state": env.state()}]
        rng = np.random.default_rng([SEED, steps])
        for _ in range(steps):
            a = (0.6 * rng.uniform(-1.0, 1.0, 11)).astype(np.float32)
            obs, rew, term, trunc, info = env.step({"g1": a})
            i = info["g1"]
            trace.append({"state": env.state(), "reward": rew["g1"], "terminated": term["g1"], "truncated": trunc["g1"],
                          "reward_terms": i.get("reward_terms"), "hand_force": i.get("hand_force"),
                          "tilt_deg": i.get("tilt_deg"), "success": i.get("success"), "failure": i.get("failure"),
                          "episode": i.get("episode")})
            if term["g1"] or trunc["g1"]:
                break
    finally:
        env.close()
    return _canon(trace)


def canonical_rollouts(scenarios=None, steps: int = STEPS, config=None) -> dict:
    """``{"protocol", "steps", "cases": [{"scenario", "partner", "trace"}]}``: what the digest hashes."""
    cases = [{"scenario": sid, "partner": model, "trace": rollout(sid, model, steps, config)}
             for sid, model in canonical_cases(scenarios)]
    return {"protocol": PROTOCOL_VERSION, "steps": steps, "cases": cases}


def digest_of(rollouts: dict) -> str:
    """SHA-256 of the canonical JSON of :func:`canonical_rollouts`' result."""
    blob = json.dumps(rollouts, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(blob.encode()).hexdigest()


#: files of hrc_bench that a rollout never runs (evaluation, reporting, the CLI): left out of the cache key,
#: so editing them does not rerun the rollouts. This file itself is kept in.
NOT_RUN = ("evaluation/", "cli.py", "bench.py", "testing/")


def _source_digest(package_dir: Path) -> str:
    h = hashlib.sha256()
    for f in sorted(package_dir.rglob("*.py")):
        rel = f.relative_to(package_dir).as_posix()
        if rel.startswith(NOT_RUN) and rel != "evaluation/behaviour.py":
            continue
        h.update(rel.encode() + b"\0" + hashlib.sha256(f.read_bytes()).digest())
    return h.hexdigest()


def cache_key(scenarios=None, steps: int = STEPS, config=None) -> str:
    """Everything that decides the digest: source files of hrc_bench and of the scenario package, the
    simulation stack's versions, Python, machine type, CPU model, the committed reference and the rollout
    settings."""
    import importlib

    from hrc_bench.versions import SIMULATION_STACK, installed

    parts = {"protocol": PROTOCOL_VERSION, "steps": steps, "seed": SEED, "decimals": DECIMALS,
             "scenarios": sorted(scenarios) if scenarios is not None else None,
             "config": json.dumps(config, sort_keys=True, default=str) if config is not None else None,
             "python": platform.python_version(), "machine": platform.machine(), "cpu": cpu_model(),
             "reference": hashlib.sha256(REFERENCE.read_bytes()).hexdigest() if REFERENCE.exists() else None,
             "versions": installed(SIMULATION_STACK + ("gymnasium", "pettingzoo", "scipy"))}
    for pkg in ("hrc_bench", "hrc_bench_envs"):
        try:
            parts[pkg] = _source_digest(Path(importlib.import_module(pkg).__file__).parent)
        except ImportError:
            parts[pkg] = None
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``; ``platform.processor()`` elsewhere): the exact rollouts, and
    so the bits of every episode, are the same on one CPU model with one software stack, not across models."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _numeric(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def deviation(rollouts: dict, reference: dict, steps: int | None = None) -> tuple[bool, float, str]:
    """Compare two :func:`canonical_rollouts` results: ``(within TOLERANCE, worst excess, where)``.

    The first ``steps`` (default ``TOLERANCE["steps"]``) policy steps of each case (and its reset) must hold
    the same keys and every number within atol + rtol·|reference|; the later steps the same keys and flags
    (booleans, strings, None) with numbers not compared; every case the same scenario, partner and length.
    ``worst`` is the largest |Δ| / (atol + rtol·|x|) seen (≤ 1 when within), ``where`` its path."""
    steps = TOLERANCE["steps"] if steps is None else steps
    atol, rtol = TOLERANCE["atol"], TOLERANCE["rtol"]
    worst, where = 0.0, ""

    def walk(a, b, path, tight):
        nonlocal worst, where
        if _numeric(a) and _numeric(b):
            if tight:
                excess = abs(a - b) / (atol + rtol * abs(b))
                if excess > worst:
                    worst, where = excess, path
            return True
        if isinstance(a, dict) and isinstance(b, dict):
            return a.keys() == b.keys() and all(walk(a[k], b[k], f"{path}/{k}", tight) for k in a)
        if isinstance(a, list) and isinstance(b, list):
            return len(a) == len(b) and all(walk(x, y, f"{path}[{i}]", tight) for i, (x, y) in enumerate(zip(a, b)))
        return a == b

    same = (rollouts.get("protocol") == reference.get("protocol") and rollouts.get("steps") == reference.get("steps")
            and len(rollouts.get("cases", [])) == len(reference.get("cases", [])))
    for ca, cb in zip(rollouts.get("cases", []), reference.get("cases", [])) if same else ():
        same = (ca["scenario"], ca["partner"], len(ca["trace"])) == (cb["scenario"], cb["partner"], len(cb["trace"]))
        for k, (x, y) in enumerate(zip(ca["trace"], cb["trace"])) if same else ():
            same = walk(x, y, f"{ca['scenario']}/step{k}", k <= steps)
            if not same:
                where = f"{ca['scenario']}/step{k}: structure or flags differ"
                break
        if not same:
            break
    return bool(same and worst <= 1.0), (worst if same else math.inf), where


@functools.lru_cache(maxsize=1)
def reference() -> dict | None:
    """The committed reference ``{"digest", "rollouts", "made_on", "equivalent"}``, or None without one."""
    import gzip
    try:
        return json.loads(gzip.decompress(REFERENCE.read_bytes()))
    except FileNotFoundError:
        return None


def write_reference(rollouts: dict, equivalent: dict | None = None, path: Path | None = None) -> str:
    """Make ``rollouts`` (this machine's canonical rollouts) the reference; returns its digest."""
    from hrc_bench.evaluation.replay import platform_of
    digest = digest_of(rollouts)
    _write_reference({"digest": digest, "protocol": PROTOCOL_VERSION, "tolerance": TOLERANCE,
                      "made_on": platform_of(), "equivalent": equivalent or {}, "rollouts": rollouts}, path)
    return digest


def _write_reference(body: dict, path: Path | None) -> None:
    import gzip
    (path or REFERENCE).write_bytes(gzip.compress(json.dumps(body, sort_keys=True, separators=(",", ":")).encode(),
                                                 mtime=0))
    reference.cache_clear()


def add_equivalent(digest: str, evidence: str, path: Path | None = None) -> None:
    """List ``digest`` (the exact digest of this engine on another machine) as the reference's equivalent,
    with ``evidence``: how it was shown to behave the same there (e.g. re-evaluated outcomes)."""
    ref = reference()
    if ref is None:
        from hrc_bench.errors import HRCError
        raise HRCError("no behaviour reference to add an equivalent digest to: `hrc-bench digest --write-reference`")
    if not (len(digest) == 64 and all(c in "0123456789abcdef" for c in digest)) or not evidence.strip():
        raise ValueError("an equivalent digest is 64 lowercase hex digits and needs its evidence")
    _write_reference(dict(ref, equivalent={**ref.get("equivalent", {}), digest: evidence.strip()}), path)


def identify(rollouts: dict, default_set: bool = True) -> tuple[str, str]:
    """``(digest, how)`` of ``rollouts``: the reference's digest when they match it within TOLERANCE (``how``
    says so, with the worst deviation), else their exact digest (``how`` says how far from the reference)."""
    exact = digest_of(rollouts)
    ref = reference() if default_set else None
    if ref is None:
        return exact, "exact (no reference to compare with)"
    if exact == ref["digest"]:
        return exact, "exact, the reference's"
    ok, worst, where = deviation(rollouts, ref["rollouts"])
    if ok:
        return ref["digest"], (f"the reference's, within tolerance (exact {exact[:12]} on this CPU; worst "
                               f"deviation {worst:.2f} of the tolerance at {where})")
    return exact, f"its own: differs from the reference ({ref['digest'][:12]}) beyond tolerance at {where}"


def canonical_digest(d: str | None) -> str | None:
    """The reference's digest for ``d`` when ``d`` is listed among its ``equivalent`` digests (the same
    behaviour measured on another machine), else ``d``."""
    ref = reference()
    return ref["digest"] if ref is not None and d in ref.get("equivalent", {}) else d


def same_behaviour(a: str | None, b: str | None) -> bool:
    """Two behaviour digests name the same behaviour: equal, or one the reference's and the other listed
    among its ``equivalent`` digests."""
    return bool(a and b) and canonical_digest(a) == canonical_digest(b)


def cache_dir() -> Path:
    return Path(os.environ.get("HRC_BENCH_CACHE") or Path.home() / ".cache" / "hrc-bench") / "behaviour"


def behaviour_digest(scenarios=None, steps: int = STEPS, config=None, cache: bool = True) -> str:
    """The behaviour digest (64 hex digits) of the installed engine; see the module docstring."""
    path = cache_dir() / f"{cache_key(scenarios, steps, config)}.json"
    if cache and path.exists():
        try:
            return json.loads(path.read_text())["digest"]
        except (OSError, ValueError, KeyError):
            pass                                   # a damaged cache entry is recomputed
    default_set = scenarios is None and steps == STEPS and config is None
    digest = identify(canonical_rollouts(scenarios, steps, config), default_set)[0]
    if cache:
        try:
            from hrc_bench.evaluation.log import atomic_write_text
            path.parent.mkdir(parents=True, exist_ok=True)
            atomic_write_text(path, json.dumps({"digest": digest, "protocol": PROTOCOL_VERSION}))
        except OSError:
            pass                                   # a read-only home: no cache, same digest
    return digest


@functools.lru_cache(maxsize=1)
def installed_behaviour_digest() -> str:
    """:func:`behaviour_digest` of the installed engine (all built-in scenarios), cached for the process."""
    return behaviour_digest()
