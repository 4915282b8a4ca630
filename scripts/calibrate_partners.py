"""Calibrate the partner models' difficulty: robot-script's SR against each model's difficulty parameter.

    python scripts/calibrate_partners.py run  [--levels 6] [--reps 1] [--workers 2]   # resumable
    python scripts/calibrate_partners.py plot                                          # docs/img + summary
    python scripts/calibrate_partners.py run --models hesitant:tolerance_n=8:50   # any parameter, over any span
    python scripts/calibrate_partners.py run --agent privileged                     # the reference's headroom
    python scripts/calibrate_partners.py protocol RUN [REFERENCE_RUN]   # the v2 record, per stratum and category

For every registered partner model that declares ``RANGES`` and ``DIFFICULTY`` (hrc_bench/humans/base.py),
``run`` sweeps the difficulty parameter over ``--levels`` evenly spaced values spanning its id and ood
ranges together, with every other parameter at the middle of its id range, and evaluates ``--agent``
(default robot-script; oracle anchors) on all nine scenarios: one ``hrc-bench evaluate`` run per model in
``runs/calibration/<agent>/<model>-<parameter>/`` (each partner level plays ``--reps`` episodes per scenario, with the
protocol's seeds and start perturbations), resumable like any evaluation. ``plot`` reads those records
and writes ``docs/img/partner_calibration.png`` (robot-script's SR per category against the parameter,
one panel per model, the id range shaded; the privileged reference's SR over all categories dashed, where
it was run) and ``docs/partner_calibration.json`` (per agent, model, level and category: n and
successes, and where they come from). A model with no robot-script record here takes the committed earlier
pass, ``docs/partner_calibration_pass2.json``, when that swept the same parameter. The ranges in hrc_bench/humans/models.py are chosen from this picture so that the script's
SR spans the failure threshold (docs/PARTNERS.md).
"""
from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "runs" / "calibration"
EARLIER = ROOT / "docs" / "partner_calibration_pass2.json"
"""robot-script's sweeps of the earlier pass (session 5, an Intel Xeon), used for a model with no record here."""


def sweep(model_cls, levels: int, key: str | None = None, span: tuple[float, float] | None = None
          ) -> list[tuple[float, dict]]:
    """``[(value, params)]`` for one model: ``key`` (default its DIFFICULTY) swept over id ∪ ood (or over
    ``span``, for a parameter the model does not draw in protocol v2), the rest at their id midpoints."""
    ranges, key = model_cls.RANGES, key or model_cls.DIFFICULTY
    if span is None:
        r = ranges[key]
        lo, hi = min(r.id[0], r.ood[0]), max(r.id[1], r.ood[1])
    else:
        lo, hi = span
    out = []
    for x in np.linspace(lo, hi, levels):
        params = {}
        for name, pr in ranges.items():
            v = round(float(x), 4) if name == key else round(0.5 * (pr.id[0] + pr.id[1]), 4)
            params[name] = (v, round(v + pr.width, 4)) if pr.width is not None else v
        if key not in ranges:                        # a parameter protocol v2 does not draw: swept as given
            params[key] = round(float(x), 4)
        out.append((round(float(x), 4), params))
    return out


def models() -> dict:
    from hrc_bench import plugins
    out = {}
    for name in plugins.names("humans"):
        cls = plugins.load("humans", name)
        if getattr(cls, "RANGES", None) and getattr(cls, "DIFFICULTY", None):
            out[name] = cls
    return out


def run(a: argparse.Namespace) -> int:
    from hrc_bench.evaluation.runner import EvalConfig, evaluate
    chosen = a.models.split(",") if a.models else list(models())
    for name in chosen:
        name, _, key = name.partition(":")               # "hesitant:plant" sweeps another parameter,
        key, _, span = key.partition("=")                # "hesitant:tolerance_n=8:50" over a given span
        cls = models()[name]
        span = tuple(float(x) for x in span.split(":")) if span else None
        plist = [{"id": f"{name}-cal-{k}", "model": name, "params": p}
                 for k, (_, p) in enumerate(sweep(cls, a.levels, key or None, span))]
        cfg = EvalConfig(agent=a.agent, scenarios="all", split="test", episodes=len(plist) * a.reps,
                         workers=a.workers, out=str(OUT / a.agent / f"{name}-{key or cls.DIFFICULTY}"))
        print(f"{a.agent} × {name}: {len(plist)} levels × {a.reps} reps × 9 scenarios", flush=True)
        evaluate(cfg, partners=plist, progress=not a.no_progress)
    return 0


def _cells(rec: dict, swept: str) -> dict:
    """``{(category, value): [n, successes]}`` of one calibration record swept over ``swept``."""
    cats = {s: m["category"] for s, m in rec["scenarios"].items()}
    level = {pid: p["params"][swept] for pid, p in rec["partners"].items()}
    cell = defaultdict(lambda: [0, 0])
    for e in rec["episodes"]:
        x = level[e["partner_id"]]
        x = x[0] if isinstance(x, (list, tuple)) else x
        c = cell[(cats[e["scenario_id"]], x)]
        c[0] += 1
        c[1] += bool(e["success"]) and e.get("error") is None
    return cell


def _record(agent: str, name: str, key: str) -> dict | None:
    f = OUT / agent / f"{name}-{key}" / "result.json"
    return json.loads(f.read_text()) if f.exists() else None


def _save(fig, summary: dict, name: str) -> int:
    """Write ``docs/img/<name>.png`` and ``docs/<name>.json``."""
    fig.tight_layout()
    img = ROOT / "docs" / "img" / f"{name}.png"
    fig.savefig(img, dpi=110)
    (ROOT / "docs" / f"{name}.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(f"→ {img.relative_to(ROOT)} and docs/{name}.json")
    return 0


def plot(a: argparse.Namespace) -> int:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    earlier = json.loads(EARLIER.read_text()) if EARLIER.exists() else {}
    def cells_of(agent: str, name: str, key: str):
        """(cells, source) from this machine's records, else robot-script's from the earlier committed pass when
        it swept the same parameter (same behaviour: letting go is off for these models)."""
        rec = _record(agent, name, key)
        if rec is not None:
            return _cells(rec, key), "runs/calibration"
        old = earlier.get(name) if agent == "robot-script" else None
        if old and old["parameter"] == key:
            cell = defaultdict(lambda: [0, 0])
            for c in old["cells"]:
                cell[(c["category"], c["value"])] = [c["n"], c["successes"]]
            return cell, EARLIER.name
        return None, None

    found = {name: cls for name, cls in models().items() if cells_of("robot-script", name, cls.DIFFICULTY)[0]}
    if not found:
        print(f"no robot-script calibration records under {OUT}; run `{sys.argv[0]} run` first", file=sys.stderr)
        return 1
    summary: dict = {}
    cols = min(4, len(found))
    rows = -(-len(found) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 2.8 * rows), squeeze=False)
    for ax in axes.flat[len(found):]:
        ax.set_visible(False)
    for ax, (name, cls) in zip(axes.flat, sorted(found.items())):
        key, r = cls.DIFFICULTY, cls.RANGES[cls.DIFFICULTY]
        for agent in ("robot-script", "privileged"):
            cell, source = cells_of(agent, name, key)
            if cell is None:
                continue
            summary.setdefault(agent, {})[name] = {
                "parameter": key, "id": list(r.id), "ood": list(r.ood), "source": source,
                "cells": [{"category": c, "value": x, "n": n, "successes": k} for (c, x), (n, k) in sorted(cell.items())]}
            xs = sorted({x for _, x in cell})
            if agent == "robot-script":
                for cat in sorted({c for c, _ in cell}):
                    ax.plot(xs, [100 * cell[(cat, x)][1] / cell[(cat, x)][0] for x in xs], marker="o", label=cat)
            else:
                tot = [[sum(v[i] for (c, y), v in cell.items() if y == x) for i in (0, 1)] for x in xs]
                ax.plot(xs, [100 * k / n for n, k in tot], color="k", ls="--", marker="x", label="privileged, all")
        ax.axvspan(*r.id, color="0.9", zorder=0, label="id range")
        ax.axhspan(20, 80, color="tab:green", alpha=0.07, zorder=0)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel(key, fontsize=8)
        ax.set_ylim(-5, 105)
        ax.tick_params(labelsize=7)
    for row in axes:
        row[0].set_ylabel("SR (%)", fontsize=8)
    axes.flat[0].legend(fontsize=6)
    fig.suptitle("SR against each partner model's difficulty parameter (oracle anchors)\na point: robot-script, one "
                 "episode per scenario of a category; dashed: the privileged reference over all nine scenarios; "
                 "grey: the id range; green band: 20-80 %", fontsize=8)
    return _save(fig, summary, "partner_calibration")


def _record_of(path: str) -> dict:
    """A result record from a file or a run folder (its ``result.json``)."""
    f = Path(path)
    return json.loads((f / "result.json" if f.is_dir() else f).read_text())


def protocol(a: argparse.Namespace) -> int:
    """The calibration as the protocol plays it: SR per model, category and difficulty stratum of a v2
    record (27 episodes per model × category, 9 per stratum), at the stratum's mean drawn difficulty, with
    each category's id range (``ParamRange.by_category``) drawn under the curves."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = [("robot-script", _record_of(a.record))] + ([("reference", _record_of(a.reference))] if a.reference else [])
    found = models()
    cats = sorted({m["category"] for m in recs[0][1]["scenarios"].values()})
    summary: dict = {"split": recs[0][1]["split"], "records": {}}
    cols = min(4, len(found))
    fig, axes = plt.subplots(-(-len(found) // cols), cols, figsize=(3.3 * cols, 2.9 * -(-len(found) // cols)),
                             squeeze=False)
    for ax in axes.flat[len(found):]:
        ax.set_visible(False)
    colors = dict(zip(cats, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")))
    for ax, (name, cls) in zip(axes.flat, sorted(found.items())):
        key, r = cls.DIFFICULTY, cls.RANGES[cls.DIFFICULTY]
        for k, cat in enumerate(cats):
            lo, hi = r.by_category.get(cat, r.id)
            ax.plot([lo, hi], [-3 - 3 * k] * 2, color=colors[cat], lw=3, solid_capstyle="butt")
        for label, rec in recs:
            cat_of = {s: m["category"] for s, m in rec["scenarios"].items()}
            cell = defaultdict(lambda: [0, 0, 0.0])
            for e in rec["episodes"]:
                if e.get("partner_model") != name:
                    continue
                x = (e.get("partner_params") or {}).get(key)
                x = x[0] if isinstance(x, (list, tuple)) else x
                c = cell[(cat_of[e["scenario_id"]], int(e["partner_id"].rsplit("-", 1)[1]))]
                c[0] += 1
                c[1] += bool(e["success"]) and e.get("error") is None
                c[2] += float(x)
            summary["records"].setdefault(label, {})[name] = [
                {"category": c, "stratum": k, "n": n, "successes": s_, "mean_" + key: round(v / n, 4)}
                for (c, k), (n, s_, v) in sorted(cell.items())]
            for cat in cats:
                pts = sorted((v / n, 100 * s_ / n) for (c, _), (n, s_, v) in cell.items() if c == cat)
                if pts:
                    ax.plot(*zip(*pts), color=colors[cat], marker="o" if label == "robot-script" else "x",
                            ls="-" if label == "robot-script" else "--", lw=1,
                            label=f"{cat}" if label == "robot-script" else f"{cat}, {label}")
        ax.axhspan(20, 80, color="tab:green", alpha=0.07, zorder=0)
        ax.set_title(f"{name} ({'lower' if r.harder == 'low' else 'higher'} is harder)", fontsize=9)
        ax.set_xlabel(key, fontsize=8)
        ax.set_ylim(-5 - 3 * len(cats), 105)
        ax.tick_params(labelsize=7)
    for row in axes:
        row[0].set_ylabel("SR (%)", fontsize=8)
    axes.flat[0].legend(fontsize=5.5)
    fig.suptitle(f"Protocol v2 {summary['split']}: SR per difficulty stratum (9 episodes: 3 scenarios × 3 draws) "
                 "against its mean drawn difficulty; solid: robot-script, dashed: the reference;\nbars at the "
                 "bottom: each category's id range; green band: 20-80 %", fontsize=8)
    return _save(fig, summary, "partner_calibration_v2")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--levels", type=int, default=6)
    r.add_argument("--reps", type=int, default=1)
    r.add_argument("--workers", type=int, default=2)
    r.add_argument("--agent", default="robot-script", help="agent to evaluate (default robot-script)")
    r.add_argument("--models", default=None,
                   help="comma list, each MODEL or MODEL:PARAM to sweep another parameter (default: every "
                        "model with RANGES, each its DIFFICULTY)")
    r.add_argument("--no-progress", action="store_true")
    r.set_defaults(fn=run)
    sub.add_parser("plot").set_defaults(fn=plot)
    pr = sub.add_parser("protocol", help="SR per model, category and stratum of a protocol-v2 record")
    pr.add_argument("record", help="robot-script's v2 record (result.json or its run folder)")
    pr.add_argument("reference", nargs="?", default=None, help="the reference's record, drawn dashed")
    pr.set_defaults(fn=protocol)
    a = p.parse_args(argv)
    return a.fn(a)


if __name__ == "__main__":
    sys.exit(main())
