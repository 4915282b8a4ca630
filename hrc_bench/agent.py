"""The agent (skill policy) interface, entry-point group ``hrc_bench.agents``.

An agent is decentralized: each agent it controls acts from its own 210-value observation only. The
entry point names a factory ``factory(checkpoint: str | None = None, **kwargs) -> Agent``; an agent that
needs no weights ignores ``checkpoint``. Evaluation, seeding, video and result writing live in the engine
(``hrc_bench.evaluation``), never in an agent.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np

AGENT_NAMES = ("g1", "human")


class Agent(Protocol):
    id: str                      #: versioned id, e.g. "happo-v0"
    controls: tuple[str, ...]    #: ("g1",) or ("g1", "human"); the others are driven by the partner model
    config: dict                 #: JSON-serialisable configuration, written into every result
    # Optional: ``privileged = True`` makes evaluation call ``observe_partner(partner: dict)`` after each
    # ``reset`` with the episode's partner (id, model, parameters) and, if the agent has it,
    # ``observe_privileged(state: dict | None)`` before every ``act`` with the env's
    # ``privileged_state()`` (the G1's nominal command, the partner's intent; env/core.py). Only reference
    # rows may use them: the board marks an agent with ``reference = True`` (or privileged) as a reference,
    # never a contestant.

    def reset(self, seed: int) -> None:
        """Start an episode; any stochasticity is drawn from ``seed``."""

    def act(self, observations: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Map ``{agent: obs (210,) float32}`` to ``{agent: a (11,) in [-1, 1]}`` for each agent it controls.

        Each output may depend only on that agent's own observation (decentralized execution).
        """
