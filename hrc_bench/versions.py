"""Installed versions of distributions, as records and caches name them."""
from __future__ import annotations

import importlib.metadata as md

ENV_DISTRIBUTIONS = ("hrc-bench", "pybullet", "pin", "osqp", "gymnasium", "pettingzoo", "numpy", "example-robot-data")
"""The distributions an env's ``describe()`` reports the versions of."""


def installed(dists) -> dict[str, str | None]:
    """``{distribution: installed version, or None when it is not installed}``."""
    out: dict[str, str | None] = {}
    for dist in dists:
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            out[dist] = None
    return out
