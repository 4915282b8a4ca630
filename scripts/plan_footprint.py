"""Draw what the vision providers plan from the agents' fused maps, with the formation's footprint.

    python scripts/plan_footprint.py            # → docs/img/vision_plans_S21_S33.png

Rows: S21 (narrow gate) and S33 (pivot), each at the start and at a pose further on, and S22 at a pose a
drifter pushed the formation to on test-id; columns: vision-v0, vision-v1 and vision-v2. Each panel: the two agents' fused map (white: seen free, grey: unknown, black: ray hits), the
true walls outlined in red (drawn here for the reader; no provider reads them), the plan's anchors inside
the seen map with the formation's footprint at each (blue), the guess beyond it (dashed; v1: the frontier's geodesic), and the
object's pose (green). Views come from the 2-D ray caster (cognition/raycast2d.py), as in the tests.
"""
from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from hrc_bench import plugins  # noqa: E402
from hrc_bench.cognition.footprint import Formation, FormationChecker, wall_corners  # noqa: E402
from hrc_bench.cognition.raycast2d import make_views  # noqa: E402
from hrc_bench.cognition.vision import (FootprintVisionConfig, FootprintVisionProvider, VisionConfig,  # noqa: E402
                                        VisionProvider, fuse, vision_v2)

ROOT = Path(__file__).resolve().parents[1]
CASES = [("HRC-S21-v0", None), ("HRC-S21-v0", (1.6, 0.6, 0.0)),
         ("HRC-S33-v0", None), ("HRC-S33-v0", (2.0, 0.0, 0.4)), ("HRC-S22-v0", (1.47, 0.72, 0.37))]
V1_MAPS = VisionConfig(egomap=FootprintVisionConfig().egomap, res=0.05, dilate_px=0)
PROVIDERS = [("vision-v0", VisionProvider, VisionConfig()),
             ("vision-v1", FootprintVisionProvider, V1_MAPS), ("vision-v2", vision_v2, V1_MAPS)]


def panel(ax, sid, pose, name, cls, fcfg):
    spec = plugins.load("scenarios", sid)
    pose = pose or (spec.start.x, spec.start.y, spec.start.yaw)
    views = make_views(spec, pose)
    v = views["g1"]
    fz = fuse([v, v.partner], fcfg)
    img = np.full(fz.free.shape, 0.6)
    img[fz.free] = 1.0
    img[fz.occ] = 0.0
    n = fz.free.shape[0]
    ext = (fz.origin[0], fz.origin[0] + n * fz.res, fz.origin[1], fz.origin[1] + n * fz.res)
    ax.imshow(img, origin="lower", cmap="gray", vmin=0, vmax=1, extent=ext, interpolation="nearest")
    for w in spec.walls:
        c = np.vstack([wall_corners(w), wall_corners(w)[:1]])
        ax.plot(c[:, 0], c[:, 1], color="red", lw=0.8)
    prov = cls()
    a = prov.propose(v)
    known = prov.last_frontier_index
    form = Formation.from_scenario(spec)
    full = np.vstack([pose, a])
    for p in full[: known + 1]:
        c = form.box_corners(p)
        ax.fill(c[:, 0], c[:, 1], fc=(0.2, 0.4, 1.0, 0.10), ec=(0.2, 0.4, 1.0, 0.8), lw=0.6)
        for x, y, r in form.disc_centres(p):
            ax.add_patch(plt.Circle((x, y), r, fc="none", ec=(0.2, 0.4, 1.0, 0.8), lw=0.6))
    ax.plot(full[: known + 1, 0], full[: known + 1, 1], "o-", color=(0.1, 0.2, 0.9), ms=2, lw=1)
    ax.plot(full[known:, 0], full[known:, 1], "--", color=(0.1, 0.2, 0.9), lw=0.8)
    c = form.box_corners(pose)
    ax.fill(c[:, 0], c[:, 1], fc=(0.1, 0.7, 0.2, 0.5), ec="green", lw=0.8)
    chk = FormationChecker(spec.walls, form)   # the wall bodies, judged as the anchor audit judges (task/anchors.py)
    seen = full[: known + 1]
    free = all(chk.segment_clearance(seen[i], seen[i + 1], from_clear=i == 0) > 0 for i in range(len(seen) - 1))
    x0, x1, y0, y1 = spec.arena
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    fell_back = " (v0's plan)" if getattr(prov, "last_source", name) == "vision" and name != "vision-v0" else ""
    ax.set_title(f"{sid[4:7]} {name}{fell_back}: {known} of {len(a)} anchors seen; "
                 f"{'clear of' if free else 'CROSSES'} the true walls", fontsize=7)
    ax.tick_params(labelsize=6)


def main(out: str = "docs/img/vision_plans_S21_S33.png") -> Path:
    fig, axes = plt.subplots(len(CASES), len(PROVIDERS), figsize=(4.5 * len(PROVIDERS), 2.6 * len(CASES)))
    for i, (sid, pose) in enumerate(CASES):
        for j, (name, cls, fcfg) in enumerate(PROVIDERS):
            panel(axes[i, j], sid, pose, name, cls, fcfg)
    fig.suptitle("What the vision providers plan from the fused maps (white free, grey unknown, black hits); "
                 "red: the true walls, which they do not read", fontsize=8)
    fig.tight_layout()
    path = ROOT / out
    fig.savefig(path, dpi=130)
    return path


if __name__ == "__main__":
    print(main(*sys.argv[1:]))
