"""Cross-play: one MARL checkpoint's learned G1 beside another checkpoint's learned human (issue #17).

As in the human–AI coordination literature (Overcooked-AI), a MARL agent trains its G1 beside its own learned
human; cross-play pairs that G1 with the humans other runs learned, and the board sets those scores beside
self-play (the same run's human) and the scripted test partners (hrc_bench/evaluation/crossplay.py):

    hrc-bench evaluate --agent crossplay --checkpoint G1_CKPT,HUMAN_CKPT --split test-id --episodes 7

``G1_CKPT`` and ``HUMAN_CKPT`` are checkpoints (training or evaluation-only) of agents that learned a human
(ippo, mappo, happo, hatrpo, pcgrad); the same path twice is self-play. The agent controls both: the G1 acts
with the first's G1 actor, the human with the second's human actor, each on its own observation, deterministic
(:class:`~hrc_bench_agents.common.policy_agent.PolicyAgent`); the manifest's scripted partners do not act. Its
id names the pair, ``xp-<g1 agent>-s<seed>-<human agent>-s<seed>-v0``, so every pair is its own board record;
``config["crossplay"]`` holds each side's agent, checkpoint, SHA-256, train seed, steps and track. Both sides
must come from the same training track (budgets never mix).
"""
from __future__ import annotations

import json

from hrc_bench.evaluation.crossplay import source_label as label
from hrc_bench_agents.common.policy_agent import PolicyAgent
from hrc_bench_agents.common.trainer import load_checkpoint

NAME = "crossplay"
SIDES = ("g1", "human")


def _side(path: str, actor: str) -> tuple[PolicyAgent, dict]:
    from hrc_bench.evaluation.runner import file_sha256

    ck = load_checkpoint(path)
    if actor not in ck["controls"]:
        raise ValueError(f"crossplay: checkpoint {path} ({ck['agent']}) has no {actor} actor, it has "
                         f"{list(ck['controls'])}; the {actor} side needs an agent that learned one "
                         "(ippo, mappo, happo, hatrpo, pcgrad)")
    agent = PolicyAgent.from_checkpoint(ck["agent"], path, controls=(actor,))
    cfg = json.loads(ck["config_json"])
    return agent, {"agent": ck["agent"], "checkpoint": str(path), "checkpoint_sha256": file_sha256(path),
                   "train_seed": cfg.get("seed"), "global_step": ck["global_step"], "track": cfg.get("track")}


def load(checkpoint: str | None = None, **_ignored) -> PolicyAgent:
    """The pair ``"G1_CKPT,HUMAN_CKPT"`` (module docstring); ValueError naming the form otherwise."""
    paths = [p.strip() for p in (checkpoint or "").split(",")]
    if len(paths) != 2 or not all(paths):
        raise ValueError(f"crossplay takes --checkpoint G1_CKPT,HUMAN_CKPT (two checkpoints of agents that learned "
                         f"a human; the same twice is self-play), got {checkpoint!r}")
    (g1, g1_src), (human, human_src) = _side(paths[0], "g1"), _side(paths[1], "human")
    if g1_src["track"] != human_src["track"]:
        raise ValueError(f"crossplay pairs sides of one training track: {paths[0]} was trained on "
                         f"{g1_src['track'] or 'no track'}, {paths[1]} on {human_src['track'] or 'no track'}")
    agent = PolicyAgent(NAME, {"g1": g1.actors["g1"], "human": human.actors["human"]},
                        {"checkpoint": checkpoint, "crossplay": {"g1": g1_src, "human": human_src},
                         "train_config": {"track": g1_src["track"]}})
    agent.id = f"xp-{label(g1_src)}-{label(human_src)}-v0"
    return agent
