"""Train and test partner splits with disjoint parameter ranges (agents are scored on unseen partners).

For every model, each swept parameter has a train range and a test range that do not overlap; ``partners``
draws ``per_model`` partners per model from its split's ranges with a fixed seed, so the lists are the same
on every machine. Every result records the partner's id, model and parameters.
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
