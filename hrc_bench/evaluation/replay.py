"""Episode replays: one evaluated episode as a small file that re-simulates bit for bit, or says what differs.

A replay (``<episode key>.json.gz``, gzip'd JSON, format ``FORMAT``) holds what the episode was — the
behaviour digest of the engine that played it (evaluation/behaviour.py), the package version, the platform
(machine, Python, the simulation stack's versions), the manifest entry (``EpisodeSpec``: scenario, partner
model and parameters, seeds, start perturbation), the anchor provider, the agent and the env config's
overrides of the defaults — and what happened: both agents' actions at every policy step
(``actions[agent][k]``, (11,) each; the human's are the partner model's outputs, with ``human_yield[k]``,
how much its body yielded that step, and, only when a partner asked for one, ``human_grip[k]``: the let-go
(false) or grip (true) of a person partner, humans/person.py), a CRC-32 of the global state after every step (``trace``), the
outcome (success, failure cause, the step count and the episode metrics of ``info["episode"]``) and the
final state (base poses of the object, the G1 and the human). ``sha256`` is the SHA-256 of the canonical
JSON of everything else, so an edit is detected. Floats are JSON numbers written with Python's ``repr``,
the shortest text that reads back as the same double: the file is exact, and values are compared bit for
bit (by ``float.hex``), non-finite ones as the strings ``"nan"``, ``"inf"``.

:func:`replay` re-simulates: it rebuilds the env with both agents driven from outside (the partner model
is built and reset, as the seed requires, but never consulted), feeds the recorded actions through the
evaluation's own loop (``EpisodeLoop``), and compares outcome and final state with the file. Errors are
typed: :class:`ReplayFileError` (unreadable, truncated, not a replay, a malformed action),
:class:`ReplayAlteredError` (the content does not match its sha256), :class:`ReplayEngineError` (made under
another behaviour digest) — the input is unusable, exit code 2 — and :class:`ReplayMismatch` (the episode
played out differently; exit code 1), which names every field that differs with both values.

Not replayed: anything outside the engine. The ``vlm`` anchor provider asks a server; its answers are not in
the file, so a replay asks again (and may differ). A replay made by a custom ``env_factory`` replays on the
real env.
"""
from __future__ import annotations

import gzip
import hashlib
import json
import math
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hrc_bench.errors import HRCError

FORMAT = "hrc-bench-replay/1"
"""The replay format this code reads and writes."""
SUFFIX = ".json.gz"
"""File name ending of a replay."""
AGENTS = ("g1", "human")
ACTION_DIM = 11
REQUIRED = ("format", "behaviour_digest", "hrc_bench", "platform", "episode", "anchors", "agent", "env_config",
            "actions", "human_yield", "trace", "outcome", "final_state", "sha256")
"""The keys of a replay file."""


class ReplayError(HRCError):
    """A replay that cannot be used or does not reproduce; ``exit_code`` is what ``hrc-bench replay`` returns."""

    exit_code = 2


class ReplayFileError(ReplayError, ValueError):
    """The file is missing, truncated, not gzip'd JSON, not a replay of this format, or malformed (a missing
    field, an action that is not (11,) finite values in [-1, 1], steps that do not line up)."""


class ReplayAlteredError(ReplayError):
    """The content does not match its ``sha256``: the file was changed after it was written."""


class ReplayEngineError(ReplayError):
    """The replay was made under another behaviour digest (or env config): this engine would play another
    episode, so it is not replayed. The message gives both digests."""


class ReplayMismatch(ReplayError):
    """The re-simulated episode differs from the file. ``differences``: one line per field (its path in the
    file, the recorded and the replayed value); ``report``: the :class:`ReplayReport`."""

    exit_code = 1

    def __init__(self, report: "ReplayReport"):
        self.report, self.differences = report, list(report.differences)
        super().__init__(report.verdict())


# ------------------------------------------------------------------------------------------ exact values
def exact(x):
    """JSON-ready copy that keeps every bit: numpy → Python, tuples → lists, non-finite floats as strings."""
    if isinstance(x, dict):
        return {str(k): exact(v) for k, v in x.items()}
    if isinstance(x, (list, tuple, np.ndarray)):
        return [exact(v) for v in (x.tolist() if isinstance(x, np.ndarray) else x)]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return v if math.isfinite(v) else str(v)
    return x


def _bits(x) -> str:
    return float(x).hex() if isinstance(x, float) else repr(x)


def differences(recorded, replayed, path: str = "") -> list[str]:
    """``"path: recorded R, replayed P"`` for every leaf where the two differ; floats bit for bit."""
    if isinstance(recorded, dict) and isinstance(replayed, dict):
        out = []
        for k in sorted(set(recorded) | set(replayed)):
            sub = f"{path}.{k}" if path else str(k)
            if k not in recorded or k not in replayed:
                out.append(f"{sub}: recorded {recorded.get(k, '(absent)')!r}, replayed {replayed.get(k, '(absent)')!r}")
            else:
                out += differences(recorded[k], replayed[k], sub)
        return out
    if isinstance(recorded, list) and isinstance(replayed, list) and len(recorded) == len(replayed):
        return [d for i, (a, b) in enumerate(zip(recorded, replayed)) for d in differences(a, b, f"{path}[{i}]")]
    if type(recorded) is type(replayed) and not isinstance(recorded, (dict, list)) \
            and _bits(recorded) == _bits(replayed):
        return []
    if isinstance(recorded, float) and isinstance(replayed, float):
        return [f"{path}: recorded {recorded!r} ({recorded.hex()}), replayed {replayed!r} ({replayed.hex()})"]
    return [f"{path}: recorded {recorded!r}, replayed {replayed!r}"]


# ------------------------------------------------------------------------------------------ recording
@dataclass
class Tape:
    """What every policy step applied, read from the env after the step (``env.applied_actions()``).

    g1, human: one (11,) list per step; human_yield: the human body's yield gain per step; trace: CRC-32 (8 hex
    digits) of the global state (``env.state()``, (420,) float32) after each step."""

    g1: list = field(default_factory=list)
    human: list = field(default_factory=list)
    human_yield: list = field(default_factory=list)
    human_grip: list = field(default_factory=list)
    trace: list = field(default_factory=list)

    def add(self, env) -> None:
        a = env.applied_actions()
        self.g1.append(exact(a["g1"]))
        self.human.append(exact(a["human"]))
        self.human_yield.append(float(a["human_yield"]))
        self.human_grip.append(a.get("human_grip"))
        self.trace.append(state_crc(env))


def state_crc(env) -> str:
    """CRC-32 of the env's global state now, 8 hex digits (where two runs of an episode first part)."""
    return f"{zlib.crc32(np.ascontiguousarray(env.state(), dtype=np.float32).tobytes()):08x}"


def outcome_of(episode: dict, steps: int) -> dict:
    """The ``outcome`` block: success, failure cause, steps and ``info["episode"]``, exact."""
    return {"success": bool(episode.get("success")), "failure": episode.get("failure"), "steps": int(steps),
            "metrics": exact(episode)}


POSE_FIELDS = ("x", "y", "z", "qx", "qy", "qz", "qw")
"""A base pose in ``final_state``: position [m] and orientation quaternion, world frame."""


def final_state_of(env) -> dict:
    """The ``final_state`` block: ``{"object" | "g1" | "human": {"x", "y", "z", "qx", "qy", "qz", "qw"}}``,
    the base poses now (``env.poses()``)."""
    return {body: dict(zip(POSE_FIELDS, exact(pose))) for body, pose in env.poses().items()}


def config_overrides(env) -> dict:
    """The env's config where it differs from the defaults (``EnvConfig``), as nested dicts ({} for the
    evaluation defaults)."""
    from hrc_bench.env.config import EnvConfig

    def diff(now, default):
        if isinstance(now, dict) and isinstance(default, dict):
            return {k: diff(v, default.get(k)) for k, v in now.items() if exact(v) != exact(default.get(k))}
        return now
    return exact(diff(env.describe()["config"], EnvConfig().to_dict()))


def platform_of() -> dict:
    """Where a replay is made: machine type, CPU model, Python and the simulation stack's versions
    (versions.py). Bit-exact replay holds on the same platform; on another CPU the same engine plays the same
    outcome in most episodes but not the same bits (evaluation/behaviour.py, "Across machines")."""
    import platform

    from hrc_bench.evaluation.behaviour import cpu_model
    from hrc_bench.versions import SIMULATION_STACK, installed

    return {"machine": platform.machine(), "cpu": cpu_model(), "python": platform.python_version(),
            "versions": installed(SIMULATION_STACK)}


def content(spec, env, tape: Tape, episode: dict, *, anchors: str, agent: dict) -> dict:
    """A replay's content (without ``sha256``) for the episode ``spec`` just played on ``env``."""
    from hrc_bench.evaluation.records import installed_behaviour_digest, package_version

    return {"format": FORMAT, "behaviour_digest": installed_behaviour_digest(), "hrc_bench": package_version(),
            "platform": platform_of(), "episode": spec.to_dict(), "anchors": anchors, "agent": dict(agent),
            "env_config": config_overrides(env), "actions": {"g1": tape.g1, "human": tape.human},
            "human_yield": tape.human_yield, "trace": tape.trace, "outcome": outcome_of(episode, len(tape.trace)),
            "final_state": final_state_of(env),
            # the human's let-go (False) / grip (True) per step, only where a partner asked for one (a person)
            **({"human_grip": tape.human_grip} if any(g is not None for g in tape.human_grip) else {})}


def sha256_of(c: dict) -> str:
    """SHA-256 of the canonical JSON of ``c`` without its ``sha256`` field."""
    body = {k: v for k, v in c.items() if k != "sha256"}
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":"),
                                     allow_nan=False).encode()).hexdigest()


def encode(c: dict) -> bytes:
    """The file's bytes: ``c`` with its ``sha256``, as compact JSON, gzip'd (mtime 0: the same episode gives the
    same bytes)."""
    c = dict(c, sha256=sha256_of(c))
    text = json.dumps(c, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return gzip.compress(text.encode(), compresslevel=9, mtime=0)


def write(path: str | Path, c: dict) -> Path:
    """Write the replay ``c`` to ``path`` atomically; returns the path."""
    from hrc_bench.evaluation.log import atomic_write_bytes

    atomic_write_bytes(path, encode(c))
    return Path(path)


# ------------------------------------------------------------------------------------------ reading
def read(path: str | Path) -> dict:
    """A replay's content, checked: readable, of this format, unaltered (sha256), well-formed.

    Raises:
        ReplayFileError: missing, truncated, not gzip'd JSON, another format, a missing field, a malformed action.
        ReplayAlteredError: the content does not match its sha256.
    """
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ReplayFileError(f"{path}: cannot read the replay ({exc.strerror or exc})") from exc
    try:
        text = gzip.decompress(raw)
    except EOFError as exc:
        raise ReplayFileError(f"{path}: the replay is truncated (its gzip stream ends early after "
                              f"{len(raw)} bytes)") from exc
    except (OSError, zlib.error) as exc:
        raise ReplayFileError(f"{path}: not a gzip'd replay ({exc})") from exc
    try:
        c = json.loads(text)
    except ValueError as exc:
        raise ReplayFileError(f"{path}: the replay is not valid JSON ({exc})") from exc
    if not isinstance(c, dict) or "format" not in c:
        raise ReplayFileError(f"{path}: not an hrc-bench replay (no 'format' field)")
    if c["format"] != FORMAT:
        raise ReplayFileError(f"{path}: replay format {c['format']!r} is not readable here; valid: {FORMAT!r}")
    missing = [k for k in REQUIRED if k not in c]
    if missing:
        raise ReplayFileError(f"{path}: the replay lacks {', '.join(missing)}")
    actual = sha256_of(c)
    if actual != c["sha256"]:
        raise ReplayAlteredError(f"{path}: the content does not match its sha256 (recorded {str(c['sha256'])[:12]}…, "
                                 f"content {actual[:12]}…): the file was altered after it was written")
    _check_steps(c, path)
    return c


def _check_steps(c: dict, path) -> None:
    """Every step has one (11,) action per agent, finite and in [-1, 1], a yield gain in [0, 1] and a trace."""
    acts = c["actions"]
    if not isinstance(acts, dict) or sorted(acts) != sorted(AGENTS):
        raise ReplayFileError(f"{path}: 'actions' must hold exactly {list(AGENTS)}, "
                              f"got {sorted(acts) if isinstance(acts, dict) else type(acts).__name__}")
    n = len(c["trace"])
    for name, seq in (("actions.g1", acts["g1"]), ("actions.human", acts["human"]), ("human_yield", c["human_yield"])):
        if not isinstance(seq, list) or len(seq) != n:
            raise ReplayFileError(f"{path}: {name} has {len(seq) if isinstance(seq, list) else 'no'} steps, "
                                  f"the trace {n}")
    if n < 1:
        raise ReplayFileError(f"{path}: the replay has no steps")
    for agent in AGENTS:
        for k, a in enumerate(acts[agent]):
            arr = np.asarray(a, dtype=object)
            if arr.shape != (ACTION_DIM,) or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                     and math.isfinite(v) and -1.0 <= v <= 1.0 for v in a):
                raise ReplayFileError(f"{path}: action of {agent!r} at step {k} is {a!r}; expected {ACTION_DIM} "
                                      "finite numbers in [-1, 1]")
    for k, y in enumerate(c["human_yield"]):
        if not (isinstance(y, (int, float)) and 0.0 <= y <= 1.0):
            raise ReplayFileError(f"{path}: human_yield at step {k} is {y!r}; expected a number in [0, 1]")
    grips = c.get("human_grip")
    if grips is not None and (not isinstance(grips, list) or len(grips) != n
                              or any(g not in (None, True, False) for g in grips)):
        raise ReplayFileError(f"{path}: human_grip must be one of null, true, false per step ({n} steps)")


def check_engine(c: dict, path="replay") -> None:
    """Raise :class:`ReplayEngineError` when ``c`` was made under another behaviour digest than this engine's."""
    from hrc_bench.evaluation.records import installed_behaviour_digest

    from hrc_bench.evaluation.behaviour import same_behaviour
    here = installed_behaviour_digest()
    if not same_behaviour(c["behaviour_digest"], here):
        raise ReplayEngineError(f"{path} was made under behaviour digest {c['behaviour_digest']} (hrc-bench "
                                f"{c.get('hrc_bench')}); this engine's is {here}: it would play another episode. "
                                "Replay it with the engine that made it (`hrc-bench digest` prints yours)")


# ------------------------------------------------------------------------------------------ replaying
@dataclass
class ReplayReport:
    """What a replay found. ``differences`` is empty when the episode reproduced: bit for bit on the platform
    that made it; on another platform (``other_platform``) with the same outcome (success, failure cause,
    steps), the bit-level differences then kept as ``bit_differences``."""

    path: Path
    content: dict
    steps: int
    wall_s: float
    differences: list = field(default_factory=list)
    video: str | None = None
    other_platform: bool = False
    bit_differences: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.differences

    def verdict(self) -> str:
        e, o = self.content["episode"], self.content["outcome"]
        what = "success" if o["success"] else f"failure {o['failure']!r}"
        t = o["metrics"].get("duration_s")
        head = (f"{self.path}: {e['scenario_id']} episode {e['episode']} (index {e['index']}, partner "
                f"{e['partner'].get('id')}, seed {e['seed']}), {o['steps']} steps, {what}"
                + (f" at {t:g} s" if isinstance(t, (int, float)) else ""))
        if self.ok and self.other_platform:
            lines = [f"replay OK (another platform) — {head}",
                     f"  the same outcome (success, failure cause, steps); {len(self.bit_differences)} metric or "
                     f"pose value(s) differ in their last digits (behaviour digest "
                     f"{self.content['behaviour_digest'][:12]}); re-simulated in {self.wall_s:.1f} s",
                     f"  made on {self.content.get('platform')}, replayed on {platform_of()}: bit-exact replay "
                     "holds on the CPU and stack that made it"]
            lines += [f"  - {d}" for d in self.bit_differences[:5]]
        elif self.ok:
            lines = [f"replay OK — {head}",
                     f"  outcome, metrics, state trace and final poses match bit for bit (behaviour digest "
                     f"{self.content['behaviour_digest'][:12]}); re-simulated in {self.wall_s:.1f} s"]
        else:
            lines = [f"replay MISMATCH — {head}", f"  {len(self.differences)} difference(s):"]
            lines += [f"  - {d}" for d in self.differences[:40]]
            if len(self.differences) > 40:
                lines.append(f"  … and {len(self.differences) - 40} more")
            here = platform_of()
            if self.content.get("platform") != here:
                lines.append(f"  note: made on {self.content.get('platform')}, replayed on {here}; bit-exact replay "
                             "holds on the same platform and simulation stack")
        if self.video:
            lines.append(f"  video → {self.video}")
        return "\n".join(lines)


class _Feed:
    """The recorded actions as the loop's ``act`` and ``human_yield``."""

    class Overrun(Exception):
        pass

    def __init__(self, c: dict):
        self.acts, self.yields, self.k = c["actions"], c["human_yield"], 0
        self.grips = c.get("human_grip") or [None] * len(self.yields)

    def act(self, obs: dict) -> dict:
        k = self.k
        if k >= len(self.yields):
            raise self.Overrun()
        self.k += 1
        return {a: self.acts[a][k] for a in obs}

    def human_yield(self, k: int) -> float:
        return float(self.yields[k])

    def human_grip(self, k: int) -> bool | None:
        return self.grips[k]


def replay(path: str | Path, video: str | Path | None = None, *, env_factory=None) -> ReplayReport:
    """Re-simulate the replay at ``path`` and check it reproduces bit for bit; returns the report.

    Args:
        video: also render the episode to this MP4 (evaluation/video.py).
        env_factory: the env seam of evaluation/episode.py with a ``config`` keyword (None: the real env).

    Raises:
        ReplayFileError, ReplayAlteredError, ReplayEngineError: the file cannot be replayed (exit code 2).
        ReplayMismatch: the episode played out differently; names every field that differs (exit code 1).
    """
    from hrc_bench.evaluation.episode import EpisodeLoop, default_env_factory
    from hrc_bench.evaluation.manifest import EpisodeSpec

    path = Path(path)
    c = read(path)
    check_engine(c, path)
    spec = EpisodeSpec.from_dict(c["episode"])
    factory = env_factory or default_env_factory
    t0 = time.perf_counter()
    env = factory(spec, learners=AGENTS, anchors=c["anchors"], render_mode="rgb_array" if video else None,
                  config=c["env_config"] or None)
    recorder = None
    if video:
        from hrc_bench.evaluation.video import VideoRecorder
        recorder = VideoRecorder(video)
    feed, tape, diffs = _Feed(c), Tape(), []
    try:
        try:
            episode = EpisodeLoop(env).play(spec, feed.act, frames=recorder, tape=tape,
                                            human_yield=feed.human_yield, human_grip=feed.human_grip)
        except _Feed.Overrun:
            episode = None
            diffs.append(f"outcome.steps: recorded {c['outcome']['steps']}, replayed: still running after the "
                         f"{len(c['trace'])} recorded steps")
        if episode is not None:
            diffs += differences(c["outcome"], outcome_of(episode, len(tape.trace)), "outcome")
        diffs += differences(c["final_state"], final_state_of(env), "final_state")   # where it ended or stopped
        first = next((k for k, (a, b) in enumerate(zip(c["trace"], tape.trace)) if a != b), None)
        if first is not None:
            diffs.insert(0, f"trace: the state first differs after step {first + 1} of {len(c['trace'])}")
        for agent in AGENTS:    # what the env applied is what was fed (the action rule is idempotent)
            fed = c["actions"][agent][:len(tape.trace)]
            applied = getattr(tape, agent)
            diffs += differences(fed, applied, f"actions.{agent}") if fed != applied else []
    finally:
        env.close()
        shot = recorder.close() if recorder is not None else None
    other, bits = c.get("platform") != platform_of(), []
    if other and episode is not None:     # another CPU: the outcome must match, the last bits need not
        got = outcome_of(episode, len(tape.trace))
        if all(got[k] == c["outcome"][k] for k in ("success", "failure", "steps")):
            bits, diffs = [d for d in diffs if not d.startswith("actions.")], [d for d in diffs if d.startswith("actions.")]
    report = ReplayReport(path=path, content=c, steps=len(tape.trace), wall_s=time.perf_counter() - t0,
                          differences=diffs, video=shot, other_platform=other, bit_differences=bits)
    if diffs:
        raise ReplayMismatch(report)
    return report
