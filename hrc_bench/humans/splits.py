"""Partner splits: protocol v1's fixed lists, and protocol v2's per-episode draws from the registry.

Protocol v1 (``"train"``, ``"test"``; archived rows): for every built-in model, each swept parameter has a
train range and a test range that do not overlap (``RANGES`` below); ``partners`` draws ``per_model``
partners per model from its split's ranges with a fixed seed, so the lists are the same on every machine.

Protocol v2 (``"train"``, ``"test-id"``, ``"test-ood"``): every registered partner model that declares
``RANGES`` (``{param: ParamRange}``) and ``DIFFICULTY`` takes part — a third-party plugin included, with no
edit here. ``v2_partners(split)`` lists the split's partners: each model × ``STRATA`` difficulty strata
(stratum 0 the easiest third of the difficulty parameter's range); ``draw_params`` draws one episode's
parameters for one of them (train and test-id from the id ranges, test-ood from the ood ranges), its
difficulty moved toward the hard (or easy) end of its range by the scenario's ``partner_shift``
(:func:`difficulty_shift`) and a range's own part for the scenario's category (``ParamRange.by_category``):
the calibration of docs/PARTNERS.md. The
manifest (hrc_bench/evaluation/manifest.py) seeds the draws, so train and test-id differ by seed only.
Every result records the partner's id, model and drawn parameters.
"""
from __future__ import annotations

import numpy as np

# model -> parameter -> {"train": (lo, hi), "test": (lo, hi)}; ranges are disjoint per parameter.
# Tuple-valued parameters (a duration range) are drawn as (x, x + width) with width from _PAIR; their ranges
# are chosen so the whole drawn intervals stay disjoint.
RANGES: dict[str, dict[str, dict[str, tuple[float, float]]]] = {
    "leader": {"speed_scale": {"train": (0.80, 1.00), "test": (1.02, 1.15)},
               "ramp_s": {"train": (1.0, 2.0), "test": (2.2, 3.0)}},
    "follower": {"mass": {"train": (15.0, 30.0), "test": (32.0, 45.0)},
                 "damping": {"train": (30.0, 50.0), "test": (52.0, 70.0)}},
    "role-switch": {"mean_switch_s": {"train": (6.0, 10.0), "test": (3.5, 5.5)}},
    "hesitant": {"go_s": {"train": (3.0, 6.0), "test": (1.2, 2.3)},
                 "stop_s": {"train": (0.5, 1.0), "test": (1.6, 2.2)}},
    "noisy": {"vel_std": {"train": (0.03, 0.07), "test": (0.08, 0.12)},
              "tremor_m": {"train": (0.005, 0.012), "test": (0.013, 0.02)}},
    "drifter": {"offset_m": {"train": (0.10, 0.22), "test": (0.24, 0.35)},
                "yaw_lead": {"train": (0.10, 0.20), "test": (0.22, 0.30)}},
    "fatigued": {"tau_s": {"train": (50.0, 90.0), "test": (25.0, 45.0)},
                 "min_speed": {"train": (0.6, 0.8), "test": (0.45, 0.58)}},
}
SPLITS = ("train", "test")
_PAIR = {"go_s": 0.6, "stop_s": 0.5}  # tuple-valued parameters: (x, x + width)


def partners(split: str, per_model: int = 3, seed: int = 2026) -> list[dict]:
    """Partners of a split: ``[{"id": "follower-test-0", "model": "follower", "params": {...}}, ...]``."""
    if split not in SPLITS:
        from hrc_bench.errors import UnknownNameError
        raise UnknownNameError("partner split", split, SPLITS)
    out = []
    rng = np.random.default_rng([seed, SPLITS.index(split)])
    for model in sorted(RANGES):
        for k in range(per_model):
            params = {}
            for name, ranges in sorted(RANGES[model].items()):
                lo, hi = ranges[split]
                x = round(float(rng.uniform(lo, hi)), 4)
                params[name] = (x, round(x + _PAIR[name], 4)) if name in _PAIR else x
            out.append({"id": f"{model}-{split}-{k}", "model": model, "params": params})
    return out


# ------------------------------------------------------------------------------------------- protocol v2
V2_SPLITS = ("train", "test-id", "test-ood")
STRATA = 3
"""Difficulty strata per model: each v2 partner id is one model's stratum (``drifter-test-id-2``)."""


def v2_models() -> dict[str, type]:
    """``{model name: class}`` of every registered partner model that declares RANGES and DIFFICULTY."""
    from hrc_bench import plugins
    out = {}
    for name in plugins.names("humans"):
        try:
            cls = plugins.load("humans", name)
        except Exception:          # a broken plugin is reported by `hrc-bench list`; it takes no part here
            continue
        ranges, key = getattr(cls, "RANGES", None), getattr(cls, "DIFFICULTY", None)
        if ranges and key in ranges:
            out[name] = cls
    return out


def _check_v2(split: str) -> None:
    if split not in V2_SPLITS:
        from hrc_bench.errors import UnknownNameError
        raise UnknownNameError("protocol-v2 partner split", split, V2_SPLITS)


def v2_partners(split: str) -> list[dict]:
    """``[{"id": "drifter-test-id-0", "model": "drifter", "stratum": 0}, ...]``: models in name order, each
    with its ``STRATA`` strata (no parameters: those are drawn per episode by :func:`draw_params`)."""
    _check_v2(split)
    return [{"id": f"{m}-{split}-{k}", "model": m, "stratum": k} for m in sorted(v2_models()) for k in range(STRATA)]


MAX_SHIFT = 0.9
"""The largest |difficulty shift| :func:`difficulty_shift` gives (a draw keeps at least 10 % of its range)."""


def difficulty_shift(scenario) -> float:
    """How far every model's difficulty draw is moved toward the hard end on ``scenario`` (a ScenarioSpec,
    or None: 0): the scenario's ``partner_shift``, clipped to ±``MAX_SHIFT``. This is protocol v2's calibration
    per scenario (docs/PARTNERS.md): a scenario that is easy for every partner draws harder partners, always
    within each model's declared range (per category, ``ParamRange.by_category``)."""
    if scenario is None:
        return 0.0
    return float(np.clip(float(getattr(scenario, "partner_shift", 0.0)), -MAX_SHIFT, MAX_SHIFT))


def draw_params(model: str, split: str, stratum: int, rng: np.random.Generator, registry: dict | None = None,
                scenario=None) -> dict:
    """One episode's parameters for ``model``'s ``stratum`` in ``split``: every declared parameter drawn
    uniformly from its id range (train, test-id) or ood range (test-ood); the difficulty parameter from
    the stratum's third of that range, moved by :func:`difficulty_shift` for ``scenario`` (a ScenarioSpec;
    None: not moved); a range with a ``by_category`` entry for the scenario's category draws from that. ``registry``: a :func:`v2_models` result to reuse (reading the entry points costs
    ~10 ms)."""
    _check_v2(split)
    cls = (registry if registry is not None else v2_models())[model]
    ood = split == "test-ood"
    shift, cat = difficulty_shift(scenario), getattr(scenario, "category", None)
    out = {}
    for name, r in sorted(cls.RANGES.items()):
        hard = name == cls.DIFFICULTY    # only the difficulty parameter is stratified and shifted
        out[name] = r.draw(rng, ood=ood, stratum=stratum if hard else None, strata=STRATA,
                           shift=shift if hard else 0.0, category=cat)
    return out
