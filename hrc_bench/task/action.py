"""The 11-value action a ∈ [-1, 1]^11 (SPEC.md §3) and its residual mapping u = u_base + M·a.

M is diagonal (``ActionConfig.scale``, physical units per unit of action):

| index | name       | M      | unit  |
|------:|------------|-------:|-------|
| 0     | v_x        | 0.30   | m/s   |
| 1     | v_y        | 0.20   | m/s   |
| 2     | ω_yaw      | 0.40   | rad/s |
| 3     | H_com      | 0.06   | m     |
| 4     | α_torso    | 0.15   | rad   |
| 5–10  | Δp wrists  | 0.08   | m     |

The one action rule (:func:`validate`; :func:`validate_actions` for one step's dict). It is applied where an
action enters the engine — the PettingZoo ``step`` (which the gymnasium ``step`` goes through), evaluation and
``check-agent`` (an agent's output, before any env sees it) and the partner model's output — and nowhere else:

- the action is read as float64 (``np.asarray(action, dtype=np.float64)``, so float32 values are exact);
- anything that is not numeric, not of shape (11,), or holds a NaN or ±inf raises :class:`ActionError`
  (a ``ValueError``) naming the agent, the expected shape (11,) and what was given;
- finite values outside [-1, 1] are clipped to it (not an error): policies with unbounded Gaussian heads are
  expected to overshoot.

The rule is idempotent (``validate(validate(a)) == validate(a)``), so an action validated by evaluation and
again by the env it is passed to is the same action.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from hrc_bench.control.command import DIM
from hrc_bench.errors import ActionError, UnknownNameError


@dataclass
class ActionConfig:
    scale: tuple = (0.30, 0.20, 0.40, 0.06, 0.15, 0.08, 0.08, 0.08, 0.08, 0.08, 0.08)



def validate(action, agent: str) -> np.ndarray:
    """The action rule: ``action`` as a new float64 (11,) array clipped to [-1, 1], or :class:`ActionError`.

    Args:
        action: anything ``np.asarray`` reads (list, float32/float64 array, CPU tensor), shape (11,).
        agent: who gave it (``"g1"``, ``"human"``, ``"human (partner model)"``), named in the error.
    """
    expected = f"a finite float array of shape ({DIM},) (values outside [-1, 1] are clipped)"
    try:
        a = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ActionError(f"action for {agent!r} is not numeric ({type(action).__name__}: {exc}); "
                          f"expected {expected}") from exc
    if a.shape != (DIM,):
        raise ActionError(f"action for {agent!r} has shape {a.shape}; expected {expected}")
    bad = ~np.isfinite(a)
    if bad.any():
        kinds = " and ".join(k for k, m in (("NaN", np.isnan(a)), ("inf", np.isinf(a))) if m.any())
        raise ActionError(f"action for {agent!r} has non-finite values ({kinds} at indices "
                          f"{np.flatnonzero(bad).tolist()}); expected {expected}")
    return np.clip(a, -1.0, 1.0)


def validate_actions(actions, agents: Sequence[str]) -> dict[str, np.ndarray]:
    """One step's actions: a dict with exactly one action for each of ``agents``, each through :func:`validate`.

    Returns ``{agent: float64 (11,)}`` in the order of ``agents``.

    Raises:
        ActionError: ``actions`` is not a dict, lacks an agent of ``agents``, or one action breaks the rule.
        UnknownNameError: ``actions`` names an agent not in ``agents`` (the message lists the acting agents).
    """
    agents = list(agents)
    if not isinstance(actions, Mapping):
        raise ActionError(f"actions must be a dict {{agent: action of shape ({DIM},)}} for the acting agents "
                          f"{agents}; got {type(actions).__name__}")
    for a in actions:
        if a not in agents:
            raise UnknownNameError("acting agent", a, agents)
    missing = [a for a in agents if a not in actions]
    if missing:
        raise ActionError(f"no action for {missing}; expected one action of shape ({DIM},) for each of {agents}")
    return {a: validate(actions[a], a) for a in agents}


def validate_human_overrides(acts: Mapping, human_yield, human_grip) -> tuple[float | None, bool | None]:
    """The step's overrides of a learner-driven human body (``HRCCore.step``), read once: ``human_yield`` (its
    yield gain, a number in [0, 1]) and ``human_grip`` (let go / grip again, a bool), each None or given with
    the human's action in ``acts`` only. Returns (float | None, bool | None); :class:`ActionError` otherwise."""
    for name, v in (("human_yield", human_yield), ("human_grip", human_grip)):
        if v is not None and "human" not in acts:
            raise ActionError(f"{name} is given with the human's action only; the partner model sets its own "
                              f"when it drives the human")
    if human_yield is not None:
        if not 0.0 <= human_yield <= 1.0:
            raise ActionError(f"human_yield must be in [0, 1], got {human_yield!r}")
        human_yield = float(human_yield)
    if human_grip is not None:
        if not isinstance(human_grip, (bool, np.bool_)):
            raise ActionError(f"human_grip must be True, False or None, got {human_grip!r}")
        human_grip = bool(human_grip)
    return human_yield, human_grip


def to_command(u_base: np.ndarray, a: np.ndarray, cfg: ActionConfig) -> np.ndarray:
    """u = u_base + M·a (physical units, control/command.py)."""
    return u_base + np.asarray(cfg.scale) * a
