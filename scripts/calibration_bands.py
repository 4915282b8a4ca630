"""Protocol v2's calibration bands, checked on a record (issue 14): robot-script's SR per scenario (band
40-70 %) and per partner model x category (band 20-80 %), and, given a reference record on the same
manifest, the reference's overall SR (>= 90 % on test-id) and the paired comparison.

    python scripts/calibration_bands.py runs/v2/robot-script-oracle-test-id [runs/v2/privileged-oracle-test-id]

A run folder or its result.json, complete or not: a partial run is checked on the episodes it has (say so when
quoting it). Intervals: Wilson per cell (descriptive), partner-resampling bootstrap overall.
"""
from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

from hrc_bench.evaluation import stats

SCENARIO_BAND, CELL_BAND, REFERENCE_FLOOR = (0.40, 0.70), (0.20, 0.80), 0.90


def episodes(run: str) -> tuple[list[dict], dict, dict]:
    """(episodes in manifest order, scenario id → category, episode index → partner model) of a run folder or
    its record. A run still in progress has no partner table yet: its models come from the protocol-v2
    manifest of its split (run.json), each episode checked against it by seed."""
    p = Path(run)
    rec = p if p.suffix == ".json" else p / "result.json"
    if rec.exists():
        r = json.loads(rec.read_text())
        eps = sorted(r["episodes"], key=lambda e: e["index"])
        return (eps, {s: m["category"] for s, m in r["scenarios"].items()},
                {e["index"]: r["partners"][e["partner_id"]]["model"] for e in eps})
    from hrc_bench.evaluation.manifest import build_manifest_v2
    from hrc_bench.scenario import load_scenario
    eps = [json.loads(line) for line in (p / "episodes.jsonl").read_text().splitlines() if line.strip()]
    eps = sorted({e["index"]: e for e in eps}.values(), key=lambda e: e["index"])
    spec = {s.index: s for s in build_manifest_v2("all", json.loads((p / "run.json").read_text())["split"])}
    if any(spec[e["index"]].seed != e["seed"] for e in eps):
        raise SystemExit(f"{run}: its episodes are not those of the default protocol-v2 manifest of its split")
    return (eps, {e["scenario_id"]: load_scenario(e["scenario_id"]).category for e in eps},
            {e["index"]: spec[e["index"]].partner["model"] for e in eps})


def band(x: float, lo_hi: tuple[float, float]) -> str:
    return "in" if lo_hi[0] <= x <= lo_hi[1] else "OUT"


def report(run: str) -> list[dict]:
    eps, cats, model = episodes(run)
    ok = [stats.succeeded(e) for e in eps]
    sr, lo, hi = stats.partner_bootstrap_ci(ok, [e["partner_id"] for e in eps])
    print(f"{run}: {sum(ok)}/{len(ok)} = {100 * sr:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}] (partner bootstrap)")
    scen, cell = defaultdict(list), defaultdict(list)
    for e, s in zip(eps, ok):
        scen[e["scenario_id"]].append(s)
        cell[(model[e["index"]], cats[e["scenario_id"]])].append(s)
    out_s = [k for k, v in scen.items() if band(sum(v) / len(v), SCENARIO_BAND) == "OUT"]
    print(f"  per scenario (band {SCENARIO_BAND[0]:.0%}-{SCENARIO_BAND[1]:.0%}; {len(out_s)} of {len(scen)} out):")
    for k in sorted(scen):
        v = scen[k]
        w = stats.wilson_interval(sum(v), len(v))
        print(f"    {k}  {sum(v):3d}/{len(v):3d} = {100 * sum(v) / len(v):5.1f} % [{100 * w[0]:.0f}, {100 * w[1]:.0f}]  "
              f"{band(sum(v) / len(v), SCENARIO_BAND)}")
    order = sorted({c for _, c in cell})
    out_c = [k for k, v in cell.items() if band(sum(v) / len(v), CELL_BAND) == "OUT"]
    print(f"  per model x category (band {CELL_BAND[0]:.0%}-{CELL_BAND[1]:.0%}; {len(out_c)} of {len(cell)} out):")
    for m in sorted({m for m, _ in cell}):
        row = []
        for c in order:
            v = cell.get((m, c), [])
            row.append(f"{c} {sum(v):2d}/{len(v):2d}{'*' if v and band(sum(v) / len(v), CELL_BAND) == 'OUT' else ' '}"
                       if v else f"{c} --")
        print(f"    {m:12s} " + "   ".join(row))
    print("    (* outside the band)")
    return eps


def main(argv: list[str]) -> int:
    if not argv or len(argv) > 2:
        print(__doc__, file=sys.stderr)
        return 2
    base = report(argv[0])
    if len(argv) == 2:
        ref = {e["index"]: e for e in report(argv[1])}
        pairs = [(b, ref[b["index"]]) for b in base if b["index"] in ref and ref[b["index"]]["seed"] == b["seed"]]
        a, b = [stats.succeeded(r) for _, r in pairs], [stats.succeeded(s) for s, _ in pairs]
        cl = [s["partner_id"] for s, _ in pairs]
        mc = stats.mcnemar_exact(a, b)
        d = stats.paired_delta_ci(a, b, cl)
        sr_ref = sum(a) / len(a) if a else float("nan")
        print(f"paired on {len(pairs)} episodes: reference won {mc.b}, lost {mc.c}; exact McNemar p = {mc.p:.2g}; "
              f"ΔSR {100 * d[0]:+.1f} pp [{100 * d[1]:+.1f}, {100 * d[2]:+.1f}] (paired partner bootstrap); "
              f"reference {100 * sr_ref:.1f} % on them ({'>=' if sr_ref >= REFERENCE_FLOOR else '<'} "
              f"{REFERENCE_FLOOR:.0%})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
