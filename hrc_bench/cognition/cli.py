"""``hrc-bench egomap``: write each agent's egocentric map, with its grid and the anchors, as PNGs.

    python -m hrc_bench.cognition.cli HRC-S33-v0 --out runs/egomap --provider vision --t 6

Without a running env the object's pose at time ``t`` is taken on the oracle's anchor path, travelled at
``NOMINAL_SPEED`` from the start (pass ``object_pose`` to place it yourself); the views are then cast in 2-D
(:mod:`hrc_bench.cognition.raycast2d`) and the chosen provider plans from them through the
:class:`~hrc_bench.cognition.replan.CognitionLayer` (so the anchors drawn are the consensus ones).
"""
from __future__ import annotations

import argparse
import os
from pathlib import Path

import cv2
import numpy as np

from hrc_bench import plugins
from hrc_bench.cognition import egomap
from hrc_bench.cognition.oracle import OracleProvider
from hrc_bench.cognition.paths import seg_lengths
from hrc_bench.cognition.raycast2d import make_views
from hrc_bench.cognition.replan import CognitionLayer

NOMINAL_SPEED = 0.3  #: object speed along the oracle path used to place the object at time t [m/s]


def pose_at(spec, t: float) -> np.ndarray:
    """The object's pose after ``t`` [s] at ``NOMINAL_SPEED`` along the oracle's path from the start."""
    start = np.array([spec.start.x, spec.start.y, spec.start.yaw])
    path = np.vstack([start, OracleProvider().plan(spec, spec.start)])
    s = np.concatenate([[0.0], np.cumsum(seg_lengths(path))])
    d = min(max(t, 0.0) * NOMINAL_SPEED, s[-1])
    k = min(int(np.searchsorted(s, d, side="right")) - 1, len(path) - 2)
    u = 0.0 if s[k + 1] == s[k] else (d - s[k]) / (s[k + 1] - s[k])
    a, b = path[k], path[k + 1]
    dyaw = (b[2] - a[2] + np.pi) % (2 * np.pi) - np.pi
    return np.array([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]), a[2] + u * dyaw])


def egomap_command(scenario_id: str, out_dir, provider: str = "oracle", t: float = 0.0,
                   object_pose=None) -> list[Path]:
    """Write ``<out_dir>/<Sxy>_<agent>_<provider>_t<t>.png`` for both agents; returns the paths."""
    spec = plugins.load("scenarios", scenario_id)
    pose = np.asarray(object_pose, float) if object_pose is not None else pose_at(spec, t)
    views = make_views(spec, pose)
    layer = CognitionLayer.make(provider)
    layer.reset(spec, np.random.default_rng(0), views)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for agent, v in views.items():
        em = egomap.build(v)
        src = layer.sources.get(agent, provider)
        img = egomap.render(em, v, layer.anchors, title=f"{spec.code} {agent} t={t:g}s {provider} ({src})")
        p = out / f"{spec.code}_{agent}_{provider}_t{t:g}.png"
        cv2.imwrite(os.fspath(p), img)
        paths.append(p)
    return paths


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="hrc-bench egomap", description=__doc__.splitlines()[0])
    ap.add_argument("scenario", help=f"scenario id, one of {', '.join(plugins.names('scenarios'))}")
    ap.add_argument("--out", default="runs/egomap", help="output folder")
    ap.add_argument("--provider", default="oracle", help=f"one of {', '.join(plugins.names('anchor_providers'))}")
    ap.add_argument("--t", type=float, default=0.0, help="time step [s] (object placed on the oracle path)")
    a = ap.parse_args(argv)
    for p in egomap_command(a.scenario, a.out, a.provider, a.t):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
