"""Installed versions of distributions, as records and caches name them."""
from __future__ import annotations

import importlib.metadata as md

SIMULATION_STACK = ("pybullet", "numpy", "pin", "osqp", "example-robot-data")
"""The distributions whose releases change a rollout's numbers, not only its API (physics, linear algebra,
the controller's kinematics and QP, the robot model); the leaderboard warns when its rows disagree on any."""
ENV_DISTRIBUTIONS = ("hrc-bench",) + SIMULATION_STACK + ("gymnasium", "pettingzoo")
"""The distributions an env's ``describe()`` — and so a record's ``versions`` block — reports."""


def installed(dists) -> dict[str, str | None]:
    """``{distribution: installed version, or None when it is not installed}``."""
    out: dict[str, str | None] = {}
    for dist in dists:
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            out[dist] = None
    return out
