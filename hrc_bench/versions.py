"""Installed versions of distributions, as records and caches name them."""
from __future__ import annotations

import importlib.metadata as md


def installed(dists) -> dict[str, str | None]:
    """``{distribution: installed version, or None when it is not installed}``."""
    out: dict[str, str | None] = {}
    for dist in dists:
        try:
            out[dist] = md.version(dist)
        except md.PackageNotFoundError:
            out[dist] = None
    return out
