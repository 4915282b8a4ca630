"""``hrc-bench check-agent NAME``: the checks a plugin author runs before submitting an agent.

Like Gymnasium's ``env_checker``, this is public API (``hrc_bench.testing.check_agent``) and the
project's own tests run it over every registered agent. It plays a few steps of one scenario and checks:

- interface: a versioned ``id`` (``name-vN``), ``controls`` ⊂ {"g1", "human"}, a JSON-serialisable ``config``;
- actions: each ``act()`` output passes the env's action rule (``hrc_bench.task.action.validate_actions``:
  a dict with one action per controlled agent, shape (11,), no NaN/inf); values outside [-1, 1], which
  the env clips, are reported as a note, not a failure;
- determinism: the same seed and the same observations give the same actions;
- decentralization: an agent's action does not change when only the other agent's observation does;
- decision time: the slowest ``act()`` call stays within the 2 Hz policy period (0.5 s).
"""
from __future__ import annotations

import json
import re
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from hrc_bench.agent import AGENT_NAMES
from hrc_bench.errors import ActionError, UnknownNameError
from hrc_bench.evaluation.episode import load_agent
from hrc_bench.evaluation.manifest import EpisodeSpec
from hrc_bench.task.action import validate_actions

DECISION_BUDGET_S = 0.5


@dataclass
class Check:
    name: str
    passed: bool
    detail: str = ""


@dataclass
class AgentReport:
    agent: str
    checks: list[Check] = field(default_factory=list)
    decision_ms: dict = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)  #: what the author should know but is not a failure

    @property
    def ok(self) -> bool:
        return all(c.passed for c in self.checks)

    def add(self, name: str, passed: bool, detail: str = "") -> None:
        self.checks.append(Check(name, bool(passed), detail))

    def __str__(self) -> str:
        lines = [f"check-agent {self.agent}: {'OK' if self.ok else 'FAILED'}"]
        lines += [f"  [{'pass' if c.passed else 'FAIL'}] {c.name}" + (f": {c.detail}" if c.detail else "")
                  for c in self.checks]
        lines += [f"  [note] {n}" for n in self.notes]
        return "\n".join(lines)


def _act_once(agent, obs: dict) -> dict:
    return {a: np.asarray(v, dtype=np.float64) for a, v in agent.act({k: o.copy() for k, o in obs.items()}).items()}


def check_agent(name_or_agent, scenario: str = "HRC-S11-v0", *, checkpoint: str | None = None,
                steps: int = 8, seed: int = 0, env_factory: Callable | None = None,
                partner: dict | None = None) -> AgentReport:
    """Run the checks; returns an :class:`AgentReport` (``report.ok``, ``str(report)``). Never raises for a
    faulty agent: each problem is a failed check.

    Args:
        name_or_agent: a registered agent name, ``"module:factory"``, or an agent object.
        scenario: the scenario whose observations feed the agent. steps: policy steps to play.
        env_factory / partner: the seam of ``hrc_bench.evaluation.episode`` (default: the real env with
            the ``follower`` partner).
    """
    from hrc_bench.evaluation.episode import default_env_factory

    label = name_or_agent if isinstance(name_or_agent, str) else type(name_or_agent).__name__
    rep = AgentReport(agent=label)
    try:
        agent = load_agent(name_or_agent, checkpoint) if isinstance(name_or_agent, str) else name_or_agent
    except Exception as exc:
        rep.add("loads", False, f"{type(exc).__name__}: {exc}")
        return rep
    rep.add("loads", True)
    aid, controls = str(getattr(agent, "id", "")), tuple(getattr(agent, "controls", ()))
    rep.add("versioned id", re.search(r"-v[0-9]+$", aid) is not None, repr(aid))
    rep.add("controls", bool(controls) and set(controls) <= set(AGENT_NAMES),
            f"{controls!r} (valid: ('g1',) or ('g1', 'human'))")
    try:
        json.dumps(getattr(agent, "config", None))
        rep.add("config is JSON", isinstance(getattr(agent, "config", None), dict))
    except (TypeError, ValueError) as exc:
        rep.add("config is JSON", False, str(exc))
    if not rep.ok:
        return rep

    spec = EpisodeSpec(index=0, scenario_id=scenario, episode=0,
                       partner=partner or {"model": "follower", "params": {}, "id": "follower"},
                       seed=seed, agent_seed=seed, start_perturbation=(0.0, 0.0, 0.0))
    factory = env_factory or default_env_factory
    try:
        env = factory(spec, learners=controls, anchors="oracle", render_mode=None)
        obs, _ = env.reset(seed=seed)
    except Exception as exc:
        rep.add("env builds", False, f"{type(exc).__name__}: {exc}")
        return rep

    # Roll out, keeping the observations so that they can be replayed. Each output goes through the env's
    # action rule; the first one it rejects ends the rollout.
    trace_obs, trace_act, times, invalid = [], [], [], None
    try:
        agent.reset(seed)
        for _ in range(steps):
            live = list(env.agents)
            if not live:
                break
            o = {a: np.asarray(obs[a], dtype=np.float32) for a in live}
            t = time.perf_counter()
            out = agent.act({k: v.copy() for k, v in o.items()})
            times.append(time.perf_counter() - t)
            try:
                valid = validate_actions(out, live)
            except (ActionError, UnknownNameError) as exc:
                invalid = f"step {len(trace_act)}: {exc}"
                break
            trace_obs.append(o)
            trace_act.append({a: np.asarray(v, dtype=np.float64) for a, v in out.items()})
            obs, _, _, _, _ = env.step(valid)
    except Exception as exc:
        rep.add("acts without raising", False, f"{type(exc).__name__}: {exc}")
        env.close()
        return rep
    env.close()
    rep.add("acts without raising", True)
    rep.add("valid actions", invalid is None, invalid or "")
    if not trace_act:
        return rep
    allv = np.stack([v for acts in trace_act for v in acts.values()])
    over = np.abs(allv) > 1.0
    if over.any():
        rep.notes.append(f"{int(over.any(axis=1).sum())} of {len(allv)} actions had values outside [-1, 1] "
                         f"(min {allv.min():.3g}, max {allv.max():.3g}); the env clips them")

    # Determinism: same seed, same observations → same actions.
    try:
        agent.reset(seed)
        again = [_act_once(agent, o) for o in trace_obs]
        same = all(np.array_equal(x[a], y[a], equal_nan=True) for x, y in zip(trace_act, again) for a in x)
        rep.add("deterministic under a seed", same)
    except Exception as exc:
        rep.add("deterministic under a seed", False, f"{type(exc).__name__}: {exc}")

    # Decentralization: perturb only the other agent's observation.
    if len(controls) > 1:
        try:
            rng = np.random.default_rng(seed)
            changed = []
            o, acts = trace_obs[0], trace_act[0]  # the first step after reset(seed), for recurrent agents
            for a in controls:
                other = {k: (v if k == a else (v + rng.normal(size=v.shape)).astype(np.float32))
                         for k, v in o.items()}
                agent.reset(seed)
                if not np.allclose(_act_once(agent, other)[a], acts[a], atol=1e-6, equal_nan=True):
                    changed.append(a)
            rep.add("decentralized", not changed,
                    f"{sorted(set(changed))} changed when only the partner's observation did" if changed else "")
        except Exception as exc:
            rep.add("decentralized", False, f"{type(exc).__name__}: {exc}")

    t = np.asarray(times)
    rep.decision_ms = {"mean": float(1e3 * t.mean()), "max": float(1e3 * t.max())}
    rep.add("decision time", t.max() <= DECISION_BUDGET_S,
            f"mean {1e3 * t.mean():.2f} ms, max {1e3 * t.max():.2f} ms (budget {1e3 * DECISION_BUDGET_S:.0f} ms)")
    return rep
