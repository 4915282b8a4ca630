"""The cognition track: each agent's SR with every anchor provider, paired with its own ``oracle`` record.

The paper's Table IV generalized (issue #19): for each split and agent that has an ``oracle`` record, every
record of the same agent with other anchors (``vision-v1``, ``vlm``, ``straight``, …) is matched episode by
episode (``stats.EPISODE_KEY``) with the oracle record's same episodes — all of them when it covers the
manifest, else the scenarios it covers, which the row names — and tested as the paired comparison against
robot-script is (exact McNemar, partner-bootstrap ΔSR; Holm over the track's rows). Beside the test, the
anchor metrics of the episodes (task/anchors.py): planning failures (a failure whose anchor path crossed a
true wall), the share of the agents' proposals a fallback made, the median anchor clearance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hrc_bench.evaluation import stats
from hrc_bench.task.anchors import AUDIT_VERSION

HEAD = ["Split", "Agent", "Anchors", "Scenarios", "Paired episodes", "SR (partner-resampling 95 %)",
        "oracle SR, same episodes", "by category: SR / oracle SR", "ΔSR vs oracle (pp, partner-bootstrap 95 %)",
        "b (won, oracle lost)", "c (lost, oracle won)", "McNemar p (exact)", "Holm p", "planning failures",
        "fallback proposals", "anchor clearance, median (m)"]

NOTE = ("Each row pairs an agent's record with other anchors with the same agent's oracle record on the episodes "
        "both hold (scenario, episode, partner, seed). b and c count the discordant pairs; the ΔSR interval "
        "resamples partners, then their episodes; Holm's adjustment runs over the rows of this table. Planning "
        "failures: failed episodes whose anchor path crossed a true wall (judged by the engine, never shown to "
        "the provider). Fallback proposals: the agents' proposals (two per plan) that the provider's fallback "
        "made (vlm answered by vision, vision-v1 to vision-v3 by vision-v0); `--` for records made before these were "
        "recorded. \"(audit 1)\": labelled by the audit's first rule, which also counted leaving the arena (no body "
        "stands there) and a first sample clear of a contact by under 0.05 mm as crossings (task/anchors.py "
        "AUDIT_VERSION); the episodes' outcomes do not depend on it. The "
        "`vlm` rows ran against a local stand-in server, not a vision-language model (docs/COGNITION.md).")


@dataclass
class TrackRow:
    split: str
    agent: str
    anchors: str
    scenarios: str
    n: int
    sr: tuple[float, float, float]
    sr_oracle: float
    categories: list[tuple[str, float, float]]
    delta: tuple[float, float, float]
    mc: stats.McNemar
    planning_failures: int | None
    fallbacks: tuple[int, int] | None
    clearance: float | None
    audit: int                       #: the anchor audit's rule that labelled the planning failures (AUDIT_VERSION)
    p_holm: float = float("nan")


def _row(split: str, agent: str, rec: dict, oracle: dict, categories: dict[str, str]) -> TrackRow:
    pairs = stats.pair_within(rec["episodes"], oracle["episodes"])
    a = [stats.succeeded(x) for x, _ in pairs]
    o = [stats.succeeded(y) for _, y in pairs]
    partners = [x["partner_id"] for x, _ in pairs]
    sids = sorted({x["scenario_id"] for x, _ in pairs})
    every = sorted(oracle["aggregates"]["scenarios"])
    where = f"all {len(sids)}" if sids == every else ", ".join(s.split("-")[1] for s in sids)
    cats = []
    for c in dict.fromkeys(categories[s] for s in sids):
        sel = [i for i, (x, _) in enumerate(pairs) if categories[x["scenario_id"]] == c]
        cats.append((c, float(np.mean([a[i] for i in sel])), float(np.mean([o[i] for i in sel]))))
    eps = [x for x, _ in pairs if x.get("error") is None]   # an episode that ended in an error has no metrics
    counted = [e for e in eps if e.get("anchor_fallbacks") is not None and e.get("replans") is not None]
    fb = (sum(e["anchor_fallbacks"] for e in counted), sum(2 * (e["replans"] + 1) for e in counted)) \
        if len(counted) == len(eps) else None
    clear = [e["anchor_clearance_m"] for e in eps if e.get("anchor_clearance_m") is not None]
    return TrackRow(split, agent, rec["anchors"], where, len(pairs), stats.partner_bootstrap_ci(a, partners),
                    float(np.mean(o)), cats, stats.paired_delta_ci(a, o, partners), stats.mcnemar_exact(a, o),
                    sum(bool(e["planning_failure"]) for e in eps) if all(e.get("planning_failure") is not None for e in eps)
                    else None, fb,
                    float(np.median(clear)) if clear else None, int(rec["package"].get("anchor_audit", 1)))


def cognition_track(recs: list[dict], groups, seed_order, order) -> dict:
    """``{"rows": [TrackRow], "notes": [text]}`` over ``recs`` (deduplicated records of one protocol).

    ``groups``: records → ``{(agent id, anchors): [records]}``; ``seed_order``: the sort key of an agent's
    records (the first is paired); ``order``: agent ids in board order (leaderboard.py passes its own)."""
    rows, notes = [], []
    for split in sorted({r["split"] for r in recs}):
        g = groups([r for r in recs if r["split"] == split])
        cats = {s: m["category"] for r in recs if r["split"] == split for s, m in r["scenarios"].items()}
        for agent in order(dict.fromkeys(a for a, _ in g)):
            others = sorted(an for a, an in g if a == agent and an != "oracle")
            if not others:
                continue
            if (agent, "oracle") not in g:
                notes.append(f"{agent}, split {split}: no oracle record to pair the {', '.join(others)} rows with.")
                continue
            base = sorted(g[(agent, "oracle")], key=seed_order)[0]
            for anchors in others:
                for rec in sorted(g[(agent, anchors)], key=seed_order):
                    try:
                        rows.append(_row(split, agent, rec, base, cats))
                    except ValueError as exc:
                        notes.append(f"{agent} ({anchors}), split {split}: not paired with its oracle record — {exc}.")
    for r, h in zip(rows, stats.holm([r.mc.p for r in rows])):
        r.p_holm = h
    return {"rows": rows, "notes": notes}


def _pct(x: float) -> str:
    return f"{100 * x:.1f}"


def _p(p: float) -> str:
    return f"{p:.3f}" if p >= 0.01 else f"{p:.2e}"


def cells(rows: list[TrackRow], esc) -> list[list[str]]:
    """The rows as table cells (already escaped with ``esc``)."""
    out = []
    for r in rows:
        fb = "--" if r.fallbacks is None else f"{r.fallbacks[0]} of {r.fallbacks[1]}"
        out.append([esc(r.split), esc(r.agent), esc(r.anchors), esc(r.scenarios), str(r.n),
                    f"{_pct(r.sr[0])} [{_pct(r.sr[1])}, {_pct(r.sr[2])}]", _pct(r.sr_oracle),
                    esc(" · ".join(f"{c} {_pct(a)} / {_pct(o)}" for c, a, o in r.categories)),
                    f"{100 * r.delta[0]:+.1f} [{100 * r.delta[1]:+.1f}, {100 * r.delta[2]:+.1f}]",
                    str(r.mc.b), str(r.mc.c), _p(r.mc.p), _p(r.p_holm),
                    "--" if r.planning_failures is None
                    else str(r.planning_failures) + ("" if r.audit == AUDIT_VERSION else f" (audit {r.audit})"), fb,
                    "--" if r.clearance is None else f"{r.clearance:.2f}"])
    return out
