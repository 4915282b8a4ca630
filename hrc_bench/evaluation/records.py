"""Result records: one JSON file per evaluation run, checked against the published schema.

The schema is ``hrc_bench/evaluation/schema.json`` (package data), published as ``leaderboard/schema.json``
(the two are kept byte-identical by a test). ``validate`` adds semantic checks that a schema cannot
express: the aggregates must be what the episodes give.
"""
from __future__ import annotations

import datetime as _dt
import functools
import importlib.metadata as md
import json
import subprocess
from pathlib import Path

from hrc_bench.errors import ResultFileError
from hrc_bench.evaluation.behaviour import PROTOCOL_VERSION, cpu_model, installed_behaviour_digest  # noqa: F401 (re-exported)
from hrc_bench.task.anchors import AUDIT_VERSION
from hrc_bench.versions import SIMULATION_STACK  # noqa: F401 (re-exported: what records' versions must agree on)

SCHEMA_PATH = Path(__file__).with_name("schema.json")
RECORD_FORMAT = "hrc-bench-result/1"


@functools.lru_cache(maxsize=1)
def schema() -> dict:
    return json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))


def git_commit() -> tuple[str, bool | None]:
    """``(commit, dirty)`` of the checkout holding hrc_bench, or ``("unknown", None)``."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10)
        if rev.returncode != 0:
            return "unknown", None
        st = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                            capture_output=True, text=True, timeout=10)
        return rev.stdout.strip(), bool(st.stdout.strip()) if st.returncode == 0 else None
    except (OSError, subprocess.SubprocessError):
        return "unknown", None


#: the code that decides what happens in an episode, given the manifest: simulation, control, task,
#: partners and anchors. ``engine_digest`` hashes its files (provenance: which code ran); whether two
#: records are comparable is judged by ``behaviour_digest`` (what the code does), see behaviour.py.
ENGINE_PARTS = ("hrc_bench/cognition", "hrc_bench/control", "hrc_bench/env", "hrc_bench/humans",
                "hrc_bench/task", "hrc_bench/world", "hrc_bench/geometry.py", "hrc_bench/scenario.py")


def is_engine_file(path: str) -> bool:
    """Whether ``path`` (``hrc_bench/...``, forward slashes) is a Python file of ``ENGINE_PARTS``."""
    return path.endswith(".py") and any(path == p or path.startswith(p + "/") for p in ENGINE_PARTS)


def engine_digest(sources) -> str:
    """SHA-256 over ``(path, bytes)`` pairs of the engine's files (those with :func:`is_engine_file`), in
    path order; the same source tree gives the same digest whether read from the installed package or from
    a git commit (``scripts/backfill_engine_digest.py``)."""
    import hashlib
    h = hashlib.sha256()
    for path, data in sorted((p, d) for p, d in sources if is_engine_file(p)):
        h.update(path.encode() + b"\0" + hashlib.sha256(data).digest())
    return h.hexdigest()


def engine_digest_at(commit: str, repo: str | Path = ".") -> str:
    """:func:`engine_digest` of the engine files as committed in ``commit`` of the git checkout ``repo``."""
    def git(*args) -> bytes:
        return subprocess.run(["git", *args], cwd=repo, capture_output=True, check=True, timeout=60).stdout
    paths = [p for p in git("ls-tree", "-r", "--name-only", commit, "--", "hrc_bench").decode().splitlines()
             if is_engine_file(p)]
    if not paths:
        raise ResultFileError(f"commit {commit} of {repo} has no hrc_bench engine files")
    return engine_digest((p, git("show", f"{commit}:{p}")) for p in paths)


@functools.lru_cache(maxsize=1)
def installed_engine_digest() -> str:
    """:func:`engine_digest` of the hrc_bench package this process imports."""
    root = Path(__file__).resolve().parents[1]
    files = [(f"hrc_bench/{f.relative_to(root).as_posix()}", f) for f in root.rglob("*.py")]
    return engine_digest((rel, f.read_bytes()) for rel, f in files if is_engine_file(rel))


def package_version() -> str:
    try:
        return md.version("hrc-bench")
    except md.PackageNotFoundError:
        from hrc_bench import __version__

        return __version__


def agent_info(cfg, agent) -> dict:
    """The ``"agent"`` block: name, versioned id, what it controls, its config and its checkpoint."""
    from hrc_bench.evaluation.runner import file_sha256

    dist = None
    if ":" not in cfg.agent:
        from hrc_bench import plugins

        for p in plugins.info("agents"):
            if p.name == cfg.agent:
                dist = {"name": p.dist, "version": p.dist_version, "entry_point": p.target}
    config = getattr(agent, "config", {}) or {}
    train_seed = cfg.train_seed if cfg.train_seed is not None else config.get("train_seed")
    from hrc_bench.evaluation.episode import clean

    from hrc_bench.evaluation import tracks

    learned = bool(getattr(agent, "learned", not str(agent.id).startswith("robot-script")))
    return {"name": cfg.agent, "id": str(agent.id), "controls": list(agent.controls), "config": clean(config),
            "checkpoint": cfg.checkpoint, "checkpoint_sha256": file_sha256(cfg.checkpoint),
            "train_seed": train_seed, "learned": learned,
            "privileged": bool(getattr(agent, "privileged", False)),
            "reference": bool(getattr(agent, "reference", False) or getattr(agent, "privileged", False)),
            "track": tracks.of_agent(learned, config), "distribution": dist}


def _scenario_meta(sid: str, describe: dict | None) -> dict:
    """Category, carried flag and spec of a scenario: from the env's describe(), else the registered spec."""
    spec = (describe or {}).get("scenario")
    if not spec:
        try:
            from hrc_bench import plugins

            spec = plugins.load("scenarios", sid).to_dict()
        except Exception:
            spec = {}
    cat = spec.get("category") or "?"             # from the spec only: never guessed from the id
    obj = spec.get("object") or {}
    carried = bool(obj["carried"]) if "carried" in obj else (obj.get("kind") not in (None, "cart"))
    return {"category": cat, "carried": carried, "spec": spec}


def _episode_keys() -> tuple[str, ...]:
    from hrc_bench.task.metrics import episode_metric_names
    return (("index", "scenario_id", "episode", "partner_id", "seed", "agent_seed", "start_perturbation", "error")
            + episode_metric_names() + ("wall_s", "decision_ms_mean", "decision_ms_max"))


EPISODE_KEYS = _episode_keys()
"""What a record keeps of each episode: its manifest entry, the task's metrics (one list, task/metrics.py)
and the wall-clock figures."""


def build_record(cfg, manifest, episodes: list[dict], agent: dict, git: tuple[str, bool | None] | None = None) -> dict:
    """The result record of a run from its config, manifest, logged episodes and agent block. ``git`` is
    ``(commit, dirty)`` of the checkout when the run started (default: now, :func:`git_commit`)."""
    from hrc_bench.evaluation import stats
    from hrc_bench.evaluation.manifest import manifest_digest

    describes: dict[str, dict] = {}
    for e in episodes:
        d = e.get("env_describe")
        if d:
            describes.setdefault(d.get("scenario_id") or e["scenario_id"], d)
    scen_ids = sorted({s.scenario_id for s in manifest})
    scenarios = {sid: _scenario_meta(sid, describes.get(sid)) for sid in scen_ids}
    partners = {}
    for s in manifest:
        partners.setdefault(s.partner_id, {"model": s.partner.get("model"), "params": s.partner.get("params", {})})
    versions = {}
    for d in describes.values():
        versions.update(d.get("versions") or {})
    versions.setdefault("hrc_bench", package_version())
    commit, dirty = git if git is not None else git_commit()
    per_scenario_digest = {sid: manifest_digest([s for s in manifest if s.scenario_id == sid]) for sid in scen_ids}
    specs = {s.index: s for s in manifest}
    eps = []
    for e in sorted(episodes, key=lambda e: e["index"]):
        d = {k: e.get(k) for k in EPISODE_KEYS}
        spec = specs.get(e["index"])
        if spec is not None:     # the partner this episode played: protocol v2 draws its parameters per episode
            d["partner_model"], d["partner_params"] = spec.partner.get("model"), spec.partner.get("params")
        if e.get("video"):
            d["video"] = e["video"]
        eps.append(d)
    rec = {
        "format": RECORD_FORMAT,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "agent": agent,
        "anchors": cfg.anchors,
        "split": cfg.split,
        "package": {"name": "hrc-bench", "version": package_version(), "git_commit": commit, "git_dirty": dirty,
                    "engine_digest": installed_engine_digest(), "behaviour_digest": installed_behaviour_digest(),
                    "protocol": getattr(cfg, "protocol", None) or PROTOCOL_VERSION, "cpu": cpu_model(),
                    "anchor_audit": AUDIT_VERSION},
        "versions": {k: str(v) for k, v in versions.items()},
        "config": cfg.to_dict(),
        "manifest": {"digest": manifest_digest(manifest), "per_scenario": per_scenario_digest,
                     "episodes_per_scenario": cfg.episodes, "base_seed": cfg.base_seed, "count": len(manifest)},
        "scenarios": scenarios,
        "partners": partners,
        "env": {sid: {k: v for k, v in d.items() if k != "scenario"} for sid, d in sorted(describes.items())},
        "complete": len(eps) == len(manifest),
        "episodes": eps,
        "aggregates": stats.aggregate_record(eps, {s: m["category"] for s, m in scenarios.items()}),
    }
    from hrc_bench.evaluation.episode import clean

    return clean(rec)


def validate(record: dict, path: str | None = None) -> None:
    """Raise ResultFileError (naming the path and the first problem) unless ``record`` is a valid record."""
    import jsonschema

    where = f"{path}: " if path else ""
    validator = jsonschema.Draft202012Validator(schema())
    errors = sorted(validator.iter_errors(record), key=lambda e: list(e.absolute_path))
    if errors:
        e = errors[0]
        loc = "/".join(str(p) for p in e.absolute_path) or "(top level)"
        more = f" (+{len(errors) - 1} more)" if len(errors) > 1 else ""
        raise ResultFileError(f"{where}schema violation at {loc}: {e.message}{more}")
    from hrc_bench.evaluation import stats

    cats = {s: m["category"] for s, m in record["scenarios"].items()}
    again = stats.aggregate_record(record["episodes"], cats)
    for sid, a in again["scenarios"].items():
        stored = record["aggregates"]["scenarios"].get(sid)
        if stored is None or stored["n"] != a["n"] or stored["n_success"] != a["n_success"]:
            raise ResultFileError(f"{where}aggregates of {sid} do not match its episodes "
                                  f"(stored {stored and stored['n_success']}/{stored and stored['n']}, "
                                  f"episodes give {a['n_success']}/{a['n']})")
    idx = [e["index"] for e in record["episodes"]]
    if len(set(idx)) != len(idx):
        raise ResultFileError(f"{where}duplicate episode indices")


def load(path: str | Path) -> dict:
    """Read and validate one record file; raises ResultFileError with the path and the reason."""
    path = Path(path)
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ResultFileError(f"{path}: not readable JSON: {exc}") from exc
    if not isinstance(rec, dict):
        raise ResultFileError(f"{path}: a record must be a JSON object")
    validate(rec, str(path))
    return rec
