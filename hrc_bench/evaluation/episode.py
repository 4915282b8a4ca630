"""One evaluation episode, the unit of work that every backend (in-process, worker pool, Ray) runs.

``EpisodeWorker`` holds what a worker keeps between episodes: the loaded agent and the last envs it built
(reused while the scenario and partner stay the same). ``EpisodeWorker.run(spec)`` never raises for a
problem of the agent or the env: it returns an entry with ``"error"`` set instead.

The env factory seam: ``env_factory(spec, *, learners, anchors, render_mode) -> pettingzoo.ParallelEnv``.
The default builds ``hrc_bench.parallel_env(spec.scenario_id, human=spec.partner["model"],
human_params=spec.partner["params"], anchors=anchors, learners=learners, render_mode=render_mode)``.

``EpisodeLoop`` is the one stepping loop: evaluation plays an agent through it, and a replay
(evaluation/replay.py) plays recorded actions through the same loop.
"""
from __future__ import annotations

import dataclasses
import importlib
import math
import signal
import threading
import time
import traceback
from collections import OrderedDict
from pathlib import Path
from typing import Any, Callable

import numpy as np

from hrc_bench.errors import HRCError
from hrc_bench.evaluation.manifest import EpisodeSpec
from hrc_bench.task.action import validate_actions

from hrc_bench.task.metrics import episode_metric_names

METRIC_KEYS = episode_metric_names()
"""The keys of ``info["episode"]`` an episode entry keeps (defined once, in the task)."""


class AgentTimeout(HRCError, TimeoutError):
    """The agent's ``act()`` (or ``reset()``) took longer than the watchdog allows."""


def default_env_factory(spec: EpisodeSpec, *, learners: tuple[str, ...], anchors: str,
                        render_mode: str | None = None, config=None, profile: str = "eval"):
    """The real env of ``spec``; ``config``: EnvConfig overrides (None: the evaluation defaults); ``profile``:
    the fidelity profile (hrc_bench.env.config.PROFILES)."""
    import hrc_bench

    return hrc_bench.parallel_env(spec.scenario_id, human=spec.partner["model"],
                                  human_params=spec.partner.get("params") or None, anchors=anchors,
                                  learners=tuple(learners), render_mode=render_mode,
                                  partner_id=spec.partner.get("id"),
                                  config=config if profile == "eval" else dict(config or {}, profile=profile))


def episode_key(spec: EpisodeSpec) -> str:
    """The file stem of an episode's video and replay: ``<index, 5 digits>_<scenario id>_<partner id>``."""
    return f"{spec.index:05d}_{spec.scenario_id}_{spec.partner_id}"


def agent_factory(ref: str) -> Callable:
    """The factory of a registered agent name (group ``hrc_bench.agents``) or of a ``"module:attr"`` ref."""
    if ":" in ref:
        mod, _, attr = ref.partition(":")
        return getattr(importlib.import_module(mod), attr)
    from hrc_bench import plugins

    return plugins.load("agents", ref)


def load_agent(ref: str, checkpoint: str | None = None):
    """Build an agent from a registered name (group ``hrc_bench.agents``) or a ``"module:attr"`` factory."""
    return agent_factory(ref)(checkpoint=checkpoint)


def default_checkpoint(ref: str, train_seed: int = 0, track: str | None = None) -> str | None:
    """The checkpoint an agent's distribution ships for ``train_seed`` (trained on ``track``; None: outside any
    track), or None.

    A factory may carry a ``default_checkpoint(train_seed: int, track: str | None = None) -> str | None``
    attribute (the reference agents point it at their committed checkpoints); evaluation uses it when no
    checkpoint is given. A factory whose ``default_checkpoint`` takes no ``track`` ships none for a track.
    """
    fn = getattr(agent_factory(ref), "default_checkpoint", None)
    if fn is None:
        return None
    if track is None:
        return fn(train_seed)
    import inspect
    return fn(train_seed, track=track) if "track" in inspect.signature(fn).parameters else None


def clean(x: Any) -> Any:
    """JSON-safe copy: numpy scalars → Python, non-finite floats → None, tuples → lists."""
    if isinstance(x, dict):
        return {str(k): clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return clean(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(float(x)) else None
    if x is None or isinstance(x, str):
        return x
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return clean(dataclasses.asdict(x))
    return str(x)  # anything else is written as its text rather than breaking the log


class _Watchdog:
    """SIGALRM timer around one call (main thread only; elsewhere the backend's hard deadline applies)."""

    def __init__(self, seconds: float | None, what: str):
        self.seconds, self.what = seconds, what
        self.active = bool(seconds) and threading.current_thread() is threading.main_thread() \
            and hasattr(signal, "setitimer")

    def _fire(self, signum, frame):
        raise AgentTimeout(f"{self.what} did not return within {self.seconds:g} s")

    def __enter__(self):
        if self.active:
            self._old = signal.signal(signal.SIGALRM, self._fire)
            signal.setitimer(signal.ITIMER_REAL, self.seconds)
        return self

    def __exit__(self, *exc):
        if self.active:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self._old)
        return False


class EpisodeLoop:
    """The one stepping loop (ENV_CONTRACT.md) that evaluation and replay share.

    ``play`` resets ``env`` to the episode (``reset(seed, options={"start_perturbation": ...})``), then, until
    every agent is terminated or truncated: ``act`` → the action rule (task/action.py) → ``env.step``.
    ``stage`` says where it is (``"env.reset"``, ``"agent.reset"``, ``"agent.act"``, ``"env.step"``), so a
    caller can name it when something raises.
    """

    def __init__(self, env):
        self.env, self.stage, self.steps = env, "env.reset", 0

    def play(self, spec: EpisodeSpec, act: Callable[[dict], dict], *, start: Callable[[], None] | None = None,
             frames=None, tape=None, human_yield: Callable[[int], float] | None = None,
             human_grip: Callable[[int], bool | None] | None = None) -> dict:
        """Play ``spec`` and return the last step's ``infos[agent]["episode"]``.

        Args:
            act: ``{agent: obs (210,)}`` of the live agents → ``{agent: action (11,)}``.
            start: called after the reset, before the first action (the agent's ``reset``).
            frames: gets ``add(env.render())`` after the reset and after every step (a VideoRecorder).
            tape: gets ``add(env)`` after every step (a replay's Tape).
            human_yield: ``k -> float``, the human body's yield gain passed with step ``k``'s actions (a
                replay feeding back what the partner model set; ``env.step(actions, human_yield=...)``).
            human_grip: ``k -> None | bool``, likewise the let-go (False) / grip (True) of step ``k``.

        Raises:
            HRCError: the episode ended without ``infos[agent]["episode"]`` (env contract); whatever the env
                or ``act`` raise passes through, with ``stage`` telling where.
        """
        env, self.steps = self.env, 0
        self.stage = "env.reset"
        obs, infos = env.reset(seed=spec.seed, options={"start_perturbation": list(spec.start_perturbation)})
        if start is not None:
            self.stage = "agent.reset"
            start()
        if frames is not None:
            frames.add(env.render())
        episode = None
        live = list(env.agents)
        while live:
            self.stage = "agent.act"
            actions = validate_actions(act({a: obs[a] for a in live}), live)  # before the (any) env sees them
            self.stage = "env.step"
            body = {}
            if human_yield is not None:
                body["human_yield"] = human_yield(self.steps)
            if human_grip is not None and human_grip(self.steps) is not None:
                body["human_grip"] = human_grip(self.steps)
            obs, _, terms, truncs, infos = env.step(actions, **body)
            self.steps += 1
            if tape is not None:
                tape.add(env)
            if frames is not None:
                frames.add(env.render())
            for a in list(infos):
                if isinstance(infos[a], dict) and infos[a].get("episode") is not None:
                    episode = infos[a]["episode"]
            live = [a for a in live if not (terms.get(a, False) or truncs.get(a, False))]
        if episode is None:
            raise HRCError("the episode ended without infos[agent]['episode'] (env contract)")
        return episode


class EpisodeWorker:
    """Agent + env cache of one worker; ``run(spec)`` plays one episode and returns its log entry.

    Args:
        agent_ref: registered agent name or ``"module:attr"``. checkpoint: passed to the agent factory.
        anchors: anchor provider name. env_factory: the seam above (None → the real env).
        act_timeout_s: watchdog on each ``act()``/``reset()`` call [s]. record: episodes with
        ``index < record`` are rendered to ``video_dir/<episode_key>.mp4``. replay_dir: if given, every
        episode that ends without an error is kept as ``replay_dir/<episode_key>.json.gz``
        (evaluation/replay.py; its path in the entry's ``"replay"``, or why not in ``"replay_error"``).
    """

    MAX_CACHED_ENVS = 2

    def __init__(self, agent_ref: str, checkpoint: str | None = None, anchors: str = "oracle",
                 env_factory: Callable | None = None, act_timeout_s: float | None = 10.0,
                 record: int = 0, video_dir: str | None = None, replay_dir: str | None = None):
        self.agent_ref, self.replay_dir = agent_ref, replay_dir
        self.agent = load_agent(agent_ref, checkpoint)
        self.controls = tuple(self.agent.controls)
        self.anchors = anchors
        self.env_factory = env_factory or default_env_factory
        self.act_timeout_s = act_timeout_s
        self.record, self.video_dir = int(record), video_dir
        self._envs: OrderedDict[tuple, Any] = OrderedDict()

    def _env(self, spec: EpisodeSpec, render_mode: str | None):
        key = spec.env_key + (render_mode,)
        describe = None
        if key in self._envs:
            self._envs.move_to_end(key)
        else:
            env = self.env_factory(spec, learners=self.controls, anchors=self.anchors, render_mode=render_mode)
            self._envs[key] = env
            while len(self._envs) > self.MAX_CACHED_ENVS:
                _, old = self._envs.popitem(last=False)
                try:
                    old.close()
                except Exception:
                    pass
            describe = env.describe() if hasattr(env, "describe") else None
        return self._envs[key], key, describe

    def _drop_env(self, key) -> None:
        env = self._envs.pop(key, None)
        if env is not None:
            try:
                env.close()
            except Exception:
                pass

    def run(self, spec: EpisodeSpec) -> dict:
        entry: dict[str, Any] = {"index": spec.index, "scenario_id": spec.scenario_id, "episode": spec.episode,
                                 "partner_id": spec.partner_id, "seed": spec.seed, "agent_seed": spec.agent_seed,
                                 "start_perturbation": list(spec.start_perturbation), "error": None}
        t0 = time.perf_counter()
        decision_s: list[float] = []
        stage, key, recorder, loop = "env construction", None, None, None
        try:
            render = "rgb_array" if spec.index < self.record else None
            env, key, describe = self._env(spec, render)
            if describe is not None:
                entry["env_describe"] = clean(describe)
            if render:
                from hrc_bench.evaluation.video import VideoRecorder

                recorder = VideoRecorder(Path(self.video_dir) / f"{episode_key(spec)}.mp4")
            tape = self._tape(env, entry)
            loop = EpisodeLoop(env)

            privileged = bool(getattr(self.agent, "privileged", False))   # a reference row: it may know
            observe = getattr(self.agent, "observe_privileged", None) if privileged else None   # its partner
            if observe is not None and not hasattr(env, "privileged_state"):
                raise HRCError(f"agent {self.agent_ref!r} reads privileged_state(), which "
                               f"{type(env).__name__} does not offer (hrc_bench's ParallelEnv does)")

            def start() -> None:
                with _Watchdog(self.act_timeout_s, "agent.reset()"):
                    self.agent.reset(spec.agent_seed)
                    if privileged:
                        self.agent.observe_partner(dict(spec.partner))

            def act(obs: dict) -> dict:
                ts = time.perf_counter()
                with _Watchdog(self.act_timeout_s, "agent.act()"):
                    if observe is not None:
                        observe(env.privileged_state())
                    raw = self.agent.act(obs)
                decision_s.append(time.perf_counter() - ts)
                return raw

            episode = loop.play(spec, act, start=start, frames=recorder, tape=tape)
            entry.update({k: clean(episode.get(k)) for k in METRIC_KEYS})
            if tape is not None:
                self._keep_replay(spec, env, tape, episode, entry)
        except Exception as exc:  # the run goes on; the episode is an error
            stage = loop.stage if loop is not None else stage
            entry["error"] = f"{stage}: {type(exc).__name__}: {exc}"
            entry["traceback"] = traceback.format_exc(limit=6)[-2000:]
            if isinstance(exc, AgentTimeout):
                entry["_replace_worker"] = True  # a hung agent is not trusted with another episode
            if key is not None:
                self._drop_env(key)  # an env that raised mid-episode is not reused
        finally:
            if recorder is not None:
                try:
                    entry["video"] = recorder.close()
                except Exception as exc:
                    entry["video_error"] = f"{type(exc).__name__}: {exc}"
        if entry["error"] is not None:
            entry.update({k: None for k in METRIC_KEYS})
            entry["success"] = False
        entry["wall_s"] = round(time.perf_counter() - t0, 4)
        entry["decision_ms_mean"] = round(1e3 * float(np.mean(decision_s)), 3) if decision_s else None
        entry["decision_ms_max"] = round(1e3 * float(np.max(decision_s)), 3) if decision_s else None
        return entry

    def _tape(self, env, entry: dict):
        """A replay's Tape when replays are kept and ``env`` reports its applied actions, else None."""
        if self.replay_dir is None:
            return None
        if not hasattr(env, "applied_actions"):
            entry["replay_error"] = (f"{type(env).__name__} has no applied_actions(): only hrc_bench's "
                                     "ParallelEnv can be replayed")
            return None
        from hrc_bench.evaluation.replay import Tape
        return Tape()

    def _keep_replay(self, spec: EpisodeSpec, env, tape, episode: dict, entry: dict) -> None:
        """Write the episode's replay; a failure to write is noted in the entry, the episode stands."""
        from hrc_bench.evaluation import replay
        try:
            content = replay.content(spec, env, tape, episode, anchors=self.anchors,
                                     agent={"name": self.agent_ref, "id": str(getattr(self.agent, "id", "?")),
                                            "controls": list(self.controls)})
            entry["replay"] = str(replay.write(Path(self.replay_dir) / f"{episode_key(spec)}{replay.SUFFIX}",
                                               content))
        except Exception as exc:
            entry["replay_error"] = f"{type(exc).__name__}: {exc}"

    def close(self) -> None:
        for key in list(self._envs):
            self._drop_env(key)


def error_entry(spec: EpisodeSpec, message: str) -> dict:
    """The log entry of an episode whose worker hung or died (no metrics)."""
    entry = {"index": spec.index, "scenario_id": spec.scenario_id, "episode": spec.episode,
             "partner_id": spec.partner_id, "seed": spec.seed, "agent_seed": spec.agent_seed,
             "start_perturbation": list(spec.start_perturbation), "error": message,
             "wall_s": None, "decision_ms_mean": None, "decision_ms_max": None}
    entry.update({k: None for k in METRIC_KEYS})
    entry["success"] = False
    return entry
