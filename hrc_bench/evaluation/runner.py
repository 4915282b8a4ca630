"""``hrc-bench evaluate``: run an agent over the fixed episode manifest and write a result record.

Pipeline: ``EvalConfig`` → ``build_manifest`` → skip what ``<out>/episodes.jsonl`` already holds → run the
rest on a backend (``workers=0``: in this process; ``local``: a pool of spawned worker processes, one env
per worker reused across episodes; ``ray``: the same worker as Ray actors) → append each finished episode
to the log (with ``replays``, its replay too, ``<out>/replays/``) → aggregate → validate → write
``<out>/result.json`` atomically.

Failure handling. The agent's ``reset()``/``act()`` run under a watchdog (``act_timeout_s``, SIGALRM in
the worker); a timeout, an exception, or a bad action (wrong keys/shape, NaN, or a ValueError from the
env) makes that episode an error, the worker is replaced after a timeout, and the run goes on. Each
episode also has a hard wall-clock limit (``episode_timeout_s``) enforced from the parent: a worker past
it is killed and replaced. A worker process that dies marks its episode as an error. Errors count as
failures in SR, appear as ``"error"`` in the failure breakdown, and make ``evaluate`` exit non-zero.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import multiprocessing as mp
import os
import sys
import time
from collections import deque
from dataclasses import dataclass, field
from multiprocessing.connection import wait as mp_wait
from pathlib import Path
from typing import Callable

from hrc_bench.errors import HRCError, ResultFileError
from hrc_bench.evaluation.episode import EpisodeWorker, default_checkpoint, error_entry, load_agent
from hrc_bench.evaluation.log import EpisodeLog, atomic_write_json
from hrc_bench.evaluation.manifest import (DEFAULT_BASE_SEED, DEFAULT_EPISODES_PER_SCENARIO, EpisodeSpec,
                                           build_manifest, default_episodes, manifest_digest, protocol_of,
                                           resolve_scenarios)


class EvaluationError(HRCError, RuntimeError):
    """The evaluation itself could not run (e.g. the agent does not load in a worker)."""


@dataclass
class EvalConfig:
    """Everything that defines one evaluation run; written, resolved, into the result record."""

    agent: str                               #: registered agent name, or "module:factory"
    checkpoint: str | None = None            #: passed to the agent factory
    scenarios: tuple[str, ...] | str = "all"  #: "all", "S11,S12" or a tuple of ids
    split: str = "test"                      #: partner split (v1: train, test; v2: train, test-id, test-ood)
    episodes: int | None = DEFAULT_EPISODES_PER_SCENARIO  #: episodes per scenario (None: the protocol's default)
    base_seed: int = DEFAULT_BASE_SEED       #: root of the manifest's SeedSequence
    anchors: str = "oracle"                  #: anchor provider ("straight", "oracle", "vision", "vlm")
    workers: int = 1                         #: worker processes / actors (0: run in this process)
    backend: str = "local"                   #: "local" or "ray"
    ray_address: str | None = None           #: ray.init(address=...); None starts a local Ray
    out: str = "runs/eval"                   #: output folder (log, result.json, videos/)
    record: int = 0                          #: write MP4 videos of the first N episodes
    replays: bool = False                    #: keep a replay of every episode in <out>/replays/ (evaluation/replay.py)
    act_timeout_s: float = 10.0              #: watchdog on each act()/reset() call [s]
    episode_timeout_s: float = 600.0         #: hard wall-clock limit of one episode [s]
    retry_errors: bool = False               #: on resume, rerun episodes logged as errors
    train_seed: int | None = None            #: the checkpoint's training seed (leaderboard IQM)
    protocol: str | None = None              #: "v1" or "v2"; None: the split's (manifest.protocol_of)
    profile: str = "eval"                    #: fidelity profile of the env (env/config.py PROFILES; board: eval)
    amend: bool = False                      #: resume into a folder whose manifest changed (:func:`spec_matches`)
    from_record: str | None = None           #: seed an empty ``out`` from this record's episodes (:func:`seed_from_record`)
    track: str | None = None                 #: training track (evaluation/tracks.py): score the committed checkpoint trained on it

    def resolved(self) -> "EvalConfig":
        if self.backend not in ("local", "ray"):
            from hrc_bench.errors import UnknownNameError

            raise UnknownNameError("backend", self.backend, ("local", "ray"))
        from hrc_bench.env.config import PROFILES
        if self.profile not in PROFILES:
            from hrc_bench.errors import UnknownNameError

            raise UnknownNameError("fidelity profile", self.profile, PROFILES)
        if self.track is not None:
            from hrc_bench.evaluation import tracks
            tracks.get(self.track)       # UnknownNameError naming the tracks
        protocol = protocol_of(self.split, self.protocol)
        episodes = default_episodes(self.split, protocol) if self.episodes is None else self.episodes
        if episodes < 1 or self.workers < 0:
            raise ValueError("episodes must be >= 1 and workers >= 0")
        return dataclasses.replace(self, scenarios=resolve_scenarios(self.scenarios), protocol=protocol,
                                   episodes=episodes)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["scenarios"] = list(d["scenarios"]) if not isinstance(d["scenarios"], str) else d["scenarios"]
        return d


@dataclass
class EvalResult:
    record: dict
    path: Path
    errors: int
    ran: int                 #: episodes run by this call (the rest came from the log)
    skipped: int             #: episodes already in the log

    @property
    def exit_code(self) -> int:
        return 1 if self.errors else 0


def file_sha256(path: str | None) -> str | None:
    """SHA-256 of a checkpoint file, of a folder's files (sorted relative paths and contents), or of a
    comma-separated list of files (their contents in order: a checkpoint argument that names several, such as
    the crossplay agent's pair); None when a path does not exist."""
    if not path:
        return None
    p = Path(path)
    if p.exists():
        files = [p] if p.is_file() else sorted(q for q in p.rglob("*") if q.is_file())
    else:
        files = [Path(q.strip()) for q in str(path).split(",")] if "," in str(path) else []
        if not files or not all(q.is_file() for q in files):
            return None
    h = hashlib.sha256()
    for q in files:
        if p.is_dir():
            h.update(str(q.relative_to(p)).encode())
        with open(q, "rb") as f:
            for chunk in iter(lambda: f.read(1 << 20), b""):
                h.update(chunk)
    return h.hexdigest()


# --------------------------------------------------------------------------------------------- local pool
def _worker_main(conn, init_kwargs: dict) -> None:
    """Body of one spawned worker process: build the agent once, then play the episodes it is sent."""
    try:
        worker = EpisodeWorker(**init_kwargs)
    except BaseException as exc:
        conn.send(("fatal", f"{type(exc).__name__}: {exc}"))
        return
    conn.send(("ready", None))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            break
        if msg is None:
            break
        conn.send(("done", worker.run(EpisodeSpec.from_dict(msg))))
    worker.close()


class _Slot:
    def __init__(self, ctx, init_kwargs: dict, startup_timeout_s: float):
        self.conn, child = ctx.Pipe(duplex=True)
        self.proc = ctx.Process(target=_worker_main, args=(child, init_kwargs), daemon=True)
        self.proc.start()
        child.close()
        self.ready = False
        self.spec: EpisodeSpec | None = None
        self.deadline = time.monotonic() + startup_timeout_s

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(5)
        self.conn.close()

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except (OSError, BrokenPipeError):
            pass
        self.proc.join(5)
        self.kill()


class LocalPool:
    """K spawned worker processes, each with its own pipe, so that one episode's worker can be killed."""

    def __init__(self, workers: int, init_kwargs: dict, episode_timeout_s: float,
                 startup_timeout_s: float = 300.0, start_method: str = "spawn"):
        self.n, self.init_kwargs = max(1, workers), init_kwargs
        self.episode_timeout_s, self.startup_timeout_s = episode_timeout_s, startup_timeout_s
        self.ctx = mp.get_context(start_method)

    def run(self, specs: list[EpisodeSpec], on_result: Callable[[dict], None]) -> None:
        pending = deque(specs)
        slots = [_Slot(self.ctx, self.init_kwargs, self.startup_timeout_s) for _ in range(min(self.n, len(specs)))]

        def replace(i: int) -> None:
            slots[i].kill()
            slots[i] = _Slot(self.ctx, self.init_kwargs, self.startup_timeout_s)

        try:
            while pending or any(s.spec is not None for s in slots):
                for s in slots:
                    if s.ready and s.spec is None and pending:
                        s.spec = pending.popleft()
                        s.conn.send(s.spec.to_dict())
                        s.deadline = time.monotonic() + self.episode_timeout_s
                timeout = max(0.0, min(s.deadline for s in slots if s.spec is not None or not s.ready)
                              - time.monotonic())
                ready = set(mp_wait([s.conn for s in slots] + [s.proc.sentinel for s in slots], timeout))
                for i, s in enumerate(slots):
                    if s.conn in ready or s.proc.sentinel in ready:
                        msg = None
                        try:
                            if s.conn.poll():
                                msg = s.conn.recv()
                        except (EOFError, OSError):
                            msg = None
                        if msg is None and not s.proc.is_alive():
                            s.proc.join(1)
                            if not s.ready:
                                raise EvaluationError(f"a worker process died while starting (exit code "
                                                      f"{s.proc.exitcode})")
                            if s.spec is None:  # died while idle: just replace it
                                replace(i)
                                continue
                            on_result(error_entry(s.spec, f"worker process died (exit code "
                                                          f"{s.proc.exitcode}); worker replaced"))
                            replace(i)
                            continue
                        if msg is None:
                            continue
                        kind, payload = msg
                        if kind == "fatal":
                            raise EvaluationError(f"the agent could not be built in a worker: {payload}")
                        if kind == "ready":
                            s.ready = True
                        elif kind == "done":
                            restart = payload.pop("_replace_worker", False)
                            s.spec = None
                            on_result(payload)
                            if restart:
                                replace(i)
                now = time.monotonic()
                for i, s in enumerate(slots):
                    if now < s.deadline:
                        continue
                    if s.spec is not None:
                        on_result(error_entry(s.spec, f"timeout: the episode exceeded the "
                                                      f"{self.episode_timeout_s:g} s wall-clock limit; "
                                                      f"worker killed and replaced"))
                        replace(i)
                    elif not s.ready:
                        raise EvaluationError(f"a worker did not start within {self.startup_timeout_s:g} s")
        finally:
            for s in slots:
                s.stop()


class InProcess:
    """workers=0: play the episodes in this process (for debugging; only the SIGALRM watchdog applies)."""

    def __init__(self, init_kwargs: dict):
        self.init_kwargs = init_kwargs

    def run(self, specs: list[EpisodeSpec], on_result: Callable[[dict], None]) -> None:
        worker = EpisodeWorker(**self.init_kwargs)
        try:
            for spec in specs:
                entry = worker.run(spec)
                if entry.pop("_replace_worker", False):
                    worker.close()
                    worker = EpisodeWorker(**self.init_kwargs)
                on_result(entry)
        finally:
            worker.close()


# --------------------------------------------------------------------------------------------- evaluate
def spec_matches(entry: dict, spec: EpisodeSpec, errors: bool = False) -> bool:
    """Whether a logged episode is the episode ``spec`` describes: same scenario, episode number, seeds,
    start perturbation, partner id and drawn partner parameters (read from the entry's ``env_describe``).

    This is what ``--amend`` keeps when a run resumes into a folder whose manifest changed (a recalibrated
    partner range, docs/PARTNERS.md): with the same agent, checkpoint and behaviour digest (the lock checks
    them) such an episode would play again bit for bit on this CPU, so only the changed ones are played. An
    entry logged as an error, or without ``env_describe`` (a worker logs it with the first episode of each
    env it builds; protocol v2 builds one per episode, since every episode draws its own partner), never
    matches: it is played again. ``errors=True``: an entry logged as an error matches too when it names the
    same episode (what an amended folder keeps as that episode's current entry, for ``--retry-errors``)."""
    if entry.get("error") is not None and not errors:
        return False
    params = entry.get("partner_params")    # an entry seeded from a record carries the parameters it played
    if params is None:
        params = ((entry.get("env_describe") or {}).get("partner") or {}).get("params")
    if params is None:
        return False
    same = (entry.get("scenario_id") == spec.scenario_id and int(entry.get("episode", -1)) == spec.episode
            and int(entry.get("seed", -1)) == spec.seed and int(entry.get("agent_seed", -1)) == spec.agent_seed
            and entry.get("partner_id") == spec.partner_id
            and [round(float(x), 6) for x in entry.get("start_perturbation", ())]
            == [round(float(x), 6) for x in spec.start_perturbation])
    return same and all(json.dumps(params.get(k)) == json.dumps(v) for k, v in spec.partner.get("params", {}).items())


def seed_from_record(out: Path, record: dict, lock: dict, source: str = "") -> None:
    """Turn an empty run folder into the run a committed record came from, so that ``--amend`` re-plays only
    the episodes a changed manifest changed (run folders are not committed; a record is, and it keeps every
    episode's seeds, perturbation and drawn partner parameters).

    It writes ``run.json`` (this run's lock ``lock`` with the record's manifest digest, and ``seeded_from``)
    and ``episodes.jsonl`` (the record's episodes; the first of each scenario carries the record's env
    description). The record must be of the same agent, checkpoint, anchors, split, fidelity profile and
    behaviour digest as this run, played on the same CPU model: only then would a kept episode play again
    bit for bit (:func:`spec_matches`).

    A folder this record seeded before is left as it is, so the same command line resumes it.

    Raises:
        ResultFileError: ``out`` already holds another run, or the record differs from this run (the field and both
            values named)."""
    from hrc_bench.evaluation.behaviour import cpu_model

    if (out / "run.json").exists() or (out / "episodes.jsonl").exists():
        held = json.loads((out / "run.json").read_text()) if (out / "run.json").exists() else {}
        if (held.get("seeded_from") or {}).get("record") == source:
            return                # seeded from this record before: the same command line resumes it
        raise ResultFileError(f"{out} already holds a run; --from-record seeds an empty folder (resume this one "
                              f"without --from-record, or use another --out)")
    agent, pkg, cfg = record.get("agent", {}), record.get("package", {}), record.get("config", {})
    theirs = {"agent_id": agent.get("id"), "checkpoint_sha256": agent.get("checkpoint_sha256"),
              "anchors": record.get("anchors"), "split": record.get("split"),
              "profile": cfg.get("profile", "eval"), "behaviour_digest": pkg.get("behaviour_digest"),
              "cpu": pkg.get("cpu")}
    ours = {**{k: lock.get(k) for k in theirs}, "profile": lock.get("profile", "eval"), "cpu": cpu_model()}
    for k in theirs:
        if theirs[k] != ours[k]:
            why = (" (its episodes would not play again bit for bit here)" if k in ("behaviour_digest", "cpu")
                   else "")
            raise ResultFileError(f"{source or 'the record'} cannot seed this run: its {k} is {theirs[k]!r}, this "
                                  f"run's is {ours[k]!r}{why}")
    first: set[str] = set()
    lines = []
    for e in sorted(record.get("episodes", []), key=lambda e: e["index"]):
        e = dict(e)
        sid = e["scenario_id"]
        if sid not in first and sid in record.get("env", {}):
            first.add(sid)
            e["env_describe"] = {**record["env"][sid], "scenario": record["scenarios"][sid]["spec"]}
        lines.append(json.dumps(e, sort_keys=True))
    (out / "episodes.jsonl").write_text("".join(line + "\n" for line in lines))
    atomic_write_json(out / "run.json", {**lock, "manifest_digest": record["manifest"]["digest"],
                                         "seeded_from": {"record": source, "created": record.get("created"),
                                                         "git_commit": pkg.get("git_commit")}})


def _claim(out: Path):
    """An exclusive ``flock`` on ``<out>/.writer`` (the open file; the claim ends when it is closed or the
    process exits): two evaluations resuming into one folder at once would interleave their logs.

    Raises:
        ResultFileError: another process holds the folder (its pid is named)."""
    import fcntl
    import os

    f = open(out / ".writer", "a+")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.seek(0)
        pid = f.read().strip() or "?"
        f.close()
        raise ResultFileError(f"{out} is being written by another evaluation (pid {pid}); wait for it to end "
                              f"or stop it, then resume") from None
    f.seek(0)
    f.truncate()
    f.write(str(os.getpid()))
    f.flush()
    return f


def _lock(cfg: EvalConfig, digest: str, agent_id: str, behaviour: str) -> dict:
    """What must match for a run to resume into an existing output folder (``behaviour_digest``: where the
    folder's lock has it; folders made before it was locked take it on their next resume)."""
    lock = {"agent": cfg.agent, "agent_id": agent_id, "checkpoint_sha256": file_sha256(cfg.checkpoint),
            "anchors": cfg.anchors, "split": cfg.split, "manifest_digest": digest, "behaviour_digest": behaviour}
    if cfg.profile != "eval":          # (absent for eval, so the run folders made before profiles still resume)
        lock["profile"] = cfg.profile
    return lock


def evaluate(cfg: EvalConfig, env_factory: Callable | None = None, *, partners: list[dict] | None = None,
             progress: bool = True) -> EvalResult:
    """Run (or resume) one evaluation and write ``<cfg.out>/result.json``.

    Args:
        cfg: the run's configuration.
        env_factory: ``f(spec, *, learners, anchors, render_mode) -> ParallelEnv`` (picklable for the
            process and Ray backends); None builds the real env.
        partners: the split's partner list (None: ``hrc_bench.humans.splits.partners(cfg.split)``).
        progress: show a tqdm progress bar on stderr.

    Raises:
        ResultFileError: ``cfg.out`` holds a run of a different agent, checkpoint or manifest.
        EvaluationError: the agent could not be built in a worker.
    """
    from hrc_bench.evaluation import records

    cfg = cfg.resolved()
    if cfg.checkpoint is None:  # a learned reference agent evaluates its shipped checkpoint by default
        shipped = default_checkpoint(cfg.agent, cfg.train_seed or 0, cfg.track)
        if shipped is not None:
            cfg = dataclasses.replace(cfg, checkpoint=shipped, train_seed=cfg.train_seed or 0)
        elif cfg.track is not None:
            raise HRCError(f"{cfg.agent} ships no checkpoint trained on track {cfg.track} with train seed "
                           f"{cfg.train_seed or 0}; pass --checkpoint, or train one (hrc-bench train --track "
                           f"{cfg.track}, docs/TRAINING.md)")
    if env_factory is None and cfg.profile != "eval":
        import functools

        from hrc_bench.evaluation.episode import default_env_factory
        env_factory = functools.partial(default_env_factory, profile=cfg.profile)
    agent = load_agent(cfg.agent, cfg.checkpoint)  # fail early, in this process, on a bad name
    if cfg.track is not None:
        from hrc_bench.evaluation import tracks
        trained_on = tracks.of_agent(True, getattr(agent, "config", None))
        if trained_on != cfg.track:
            raise HRCError(f"--track {cfg.track}: checkpoint {cfg.checkpoint} was trained on "
                           f"{'track ' + trained_on if trained_on else 'no track'}")
    if isinstance(getattr(agent, "config", None), dict) and agent.config.get("untrained"):
        print(f"warning: {cfg.agent} has no checkpoint (none given, none shipped for train seed "
              f"{cfg.train_seed or 0}); evaluating its untrained initialisation", file=sys.stderr)
    if env_factory is None:
        import hrc_bench

        if not hasattr(hrc_bench, "parallel_env"):
            raise EvaluationError("hrc_bench.parallel_env is not available in this install; the env package "
                                  "(ENV_CONTRACT.md) is needed to evaluate on the real scenarios")
    manifest = build_manifest(cfg.scenarios, cfg.split, cfg.episodes, cfg.base_seed, partners=partners,
                              protocol=cfg.protocol)
    digest = manifest_digest(manifest)
    agent_info = records.agent_info(cfg, agent)
    source = records.git_commit()   # the code this process imported; edits made while it runs are not in it
    records.installed_engine_digest()  # hashed now (cached for the process), for the same reason
    behaviour = records.installed_behaviour_digest()   # the canonical rollouts, run now (~8 s, or the cache)

    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    writer = _claim(out)   # held until this function returns (or the process ends): one writer per folder
    try:
        lock = _lock(cfg, digest, agent_info["id"], behaviour)
        lock_path = out / "run.json"
        if cfg.from_record:
            seed_from_record(out, records.load(cfg.from_record), lock, source=str(cfg.from_record))
        old = json.loads(lock_path.read_text()) if lock_path.exists() else None
        if old is not None:
            history = ("amended_from", "seeded_from")     # how the folder came to be, not what it must match
            keys = (set(lock) | set(old)) - set(history)
            diff = sorted(k for k in keys if old.get(k) != lock.get(k) and not (k == "behaviour_digest" and k not in old))
            if cfg.amend and diff == ["manifest_digest"]:
                lock.update({k: old[k] for k in history if k in old})
                lock["amended_from"] = list(old.get("amended_from", [])) + [old["manifest_digest"]]
                atomic_write_json(lock_path, lock)
            elif diff:
                hint = (" (--amend keeps the episodes the new manifest did not change)" if diff == ["manifest_digest"]
                        else "")
                raise ResultFileError(f"{out} holds a different run (differs in {', '.join(diff)}){hint}; "
                                      f"use another --out or delete that folder")
            elif "behaviour_digest" not in old:
                atomic_write_json(lock_path, {**old, "behaviour_digest": lock["behaviour_digest"]})
        else:
            atomic_write_json(lock_path, lock)

        log = EpisodeLog(out / "episodes.jsonl")
        amend_mode = "amended_from" in lock or "amended_from" in (old or {})   # the log may hold earlier manifests

        def current_entries() -> dict[int, dict]:
            """The entry that stands for each index: the last one logged, or, in a folder that was amended (the
            log holds entries of earlier manifests, possibly written after newer ones), the last one that
            :func:`spec_matches` the manifest's episode."""
            if not amend_mode:
                return log.read()
            cur = {}
            for i, entries in log.history().items():
                if i < len(manifest):
                    ok = [e for e in entries if spec_matches(e, manifest[i], errors=True)]
                    if ok:
                        cur[i] = ok[-1]
            return cur

        logged = current_entries()
        done = {i for i, e in logged.items() if i < len(manifest) and (e.get("error") is None or not cfg.retry_errors)}
        if cfg.replays:   # an episode logged without its replay (a run first made without --replays) is played again
            from hrc_bench.evaluation.episode import episode_key
            from hrc_bench.evaluation.replay import SUFFIX

            done = {i for i in done if logged[i].get("error") is not None or logged[i].get("replay_error")
                    or (out / "replays" / f"{episode_key(manifest[i])}{SUFFIX}").exists()}
        todo = [s for s in manifest if s.index not in done]
        todo.sort(key=lambda s: (s.env_key, s.index))  # consecutive episodes reuse a worker's env

        init_kwargs = dict(agent_ref=cfg.agent, checkpoint=cfg.checkpoint, anchors=cfg.anchors,
                           env_factory=env_factory, act_timeout_s=cfg.act_timeout_s, record=cfg.record,
                           video_dir=str(out / "videos"), replay_dir=str(out / "replays") if cfg.replays else None)
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(manifest), initial=len(manifest) - len(todo), desc=f"evaluate {agent_info['id']}",
                       unit="ep", file=sys.stderr, dynamic_ncols=True)
        n_err = 0

        def on_result(entry: dict) -> None:
            nonlocal n_err
            log.append(entry)
            n_err += entry.get("error") is not None
            if bar is not None:
                bar.update(1)
                bar.set_postfix(errors=n_err)

        try:
            if todo:
                if cfg.backend == "ray":
                    from hrc_bench.evaluation.ray_backend import RayPool

                    RayPool(cfg.workers, init_kwargs, cfg.episode_timeout_s, address=cfg.ray_address).run(todo, on_result)
                elif cfg.workers == 0:
                    InProcess(init_kwargs).run(todo, on_result)
                else:
                    LocalPool(cfg.workers, init_kwargs, cfg.episode_timeout_s).run(todo, on_result)
        finally:
            if bar is not None:
                bar.close()

        entries = current_entries()
        episodes = [entries[s.index] for s in manifest if s.index in entries]
        record = records.build_record(cfg, manifest, episodes, agent_info, git=source)
        records.validate(record)
        path = out / "result.json"
        atomic_write_json(path, record)
        return EvalResult(record=record, path=path, errors=sum(e.get("error") is not None for e in episodes),
                          ran=len(todo), skipped=len(manifest) - len(todo))
    finally:
        writer.close()


def summary(result: EvalResult) -> str:
    """Human-readable end-of-run summary."""
    rec = result.record
    agg = rec["aggregates"]
    lines = [f"{rec['agent']['id']} · anchors={rec['anchors']} · {len(rec['episodes'])} episodes "
             f"({result.ran} run now, {result.skipped} from the log) → {result.path}"]
    if rec["agent"].get("checkpoint"):
        lines.append(f"  checkpoint {rec['agent']['checkpoint']} (train seed {rec['agent'].get('train_seed')}, "
                     f"sha256 {str(rec['agent'].get('checkpoint_sha256'))[:12]})")
    for sid, a in agg["scenarios"].items():
        lo, hi = a["sr_ci95"] if a["sr_ci95"] else (float("nan"), float("nan"))
        g = f"Γ {a['gamma_mean']:.1f}s" if a["gamma_mean"] is not None else "Γ --"
        lines.append(f"  {sid}: SR {100 * a['sr']:5.1f}% [{100 * lo:.1f}, {100 * hi:.1f}]  {g}  "
                     f"errors {a['n_error']}  failures {a['failures']}")
    o = agg["overall"]
    lines.append(f"  overall: SR {100 * o['sr']:.1f}%  errors {o['n_error']}")
    if result.errors:
        lines.append(f"{result.errors} episode(s) ended in an error; first: "
                     + next(e["error"] for e in rec["episodes"] if e.get("error")))
    return "\n".join(lines)
