"""``hrc-bench leaderboard``: validate every record under ``leaderboard/`` and render the tables.

Outputs, all regenerated from the records (never edited by hand):

- ``leaderboard/README.md``: Table III layout (category × scenario rows, one column per agent with SR and
  its Wilson 95 % interval, an overall row, and the Arch. gain Δ column = mean SR of the learned agents ÷
  robot-script SR − 1), the Γ and α̇ tables in the same layout, the IQM over training seeds where an agent
  has several, the Table IV ablation layout (records whose anchors are not ``oracle``, next to the same
  agents' oracle rows), one row per record (its SR, Γ, failure causes, git commit and behaviour digest: where
  each pooled figure comes from), and the list of invalid records with path and reason.
- Statistics v2 (``stats_v2``): the overall SR of every agent with its partner-resampling interval and the
  macro-average over partner models; the paired comparison of every learned agent (each training seed, and
  its seeds pooled) with robot-script on the same episodes: b, c, ΔSR with its partner-bootstrap interval,
  exact McNemar p, Holm-adjusted p, P(improvement), and the minimal detectable difference of the manifest.
- ``leaderboard/index.html`` with ``leaderboard/plots/*.png`` (SR by category with interval error bars,
  Γ and α̇ by scenario, the performance profile).
- Typical failures: with ``replays`` (the CLI's default ``docs/replays``), each scenario that has a replay
  ``FAILURE_REPLAY`` there (scripts/failure_replays.py makes them) gets a row linking it — and the MP4 of the
  same name, when there is one — with its agent, partner, cause and time (read and sha-checked, never run).

- The cognition track (evaluation/cognition_track.py): each agent's records with other anchors, paired with its
  own oracle record on the same episodes, with the anchor metrics (planning failures, fallbacks, clearance).
- SR by partner model and by partner model × category (the cells protocol v2's ranges are calibrated on).
- How much the policy decides (evaluation/agreement.py): per section, the shared episodes every contestant
  record wins, every one loses, and the rest, with the mean pairwise discordance and the reference's headroom.
- Archived: once any record uses the newest protocol (``evaluation/manifest.py`` ``PROTOCOLS``), records of an
  older one leave every table, pairing and warning and are listed, one row each, in their own section
  (:func:`current_protocol`).
- Partner generalization (evaluation/generalization.py): protocol v2 records on the ``train`` split, beside
  the same agents' test-id and test-ood SR, with the gaps. Records on a training split (``TRAINING_SPLITS``)
  appear there only, never in a ranking, a pairing or a Holm family; protocol v1's train split is refused.
Every other partner split is an evaluation split. The statistics v2 sections show every split side by side (a record is only ever paired with records of
its own split) and the gap between splits; the Table III–IV layouts show the first split in name order.
Main tables use records with ``anchors == "oracle"`` and ``complete == true``. Several records of one agent
id (several training seeds) are pooled: SR over all their episodes, with the Wilson interval of the pool. If
there are two records of the same agent, anchors, training seed and split, the newest (``created``) wins.
Every text that comes from a record is HTML-escaped (in the Markdown too, where a ``|`` would also break the
table).
"""
from __future__ import annotations

import html
import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hrc_bench.errors import ResultFileError
from hrc_bench.scenario import CATEGORIES
from hrc_bench.evaluation import records as rec_mod
from hrc_bench.evaluation.behaviour import canonical_digest, same_behaviour
from hrc_bench.evaluation import stats
from hrc_bench.evaluation import crossplay
from hrc_bench.evaluation import generalization
from hrc_bench.evaluation import agreement
from hrc_bench.evaluation.cognition_track import HEAD as COGNITION_HEAD, NOTE as COGNITION_NOTE, cells as track_cells, \
    cognition_track
from hrc_bench.evaluation.log import atomic_write_text
from hrc_bench.evaluation.manifest import PROTOCOLS, protocol_of

CATEGORY_ORDER = tuple(CATEGORIES)   # the order hrc_bench.scenario defines them in
SCRIPT_PREFIX = "robot-script"
#: partner splits agents are trained with: a record on one is not an evaluation result, so the board shows it
#: in the partner-generalization table only (protocol v2; v1's is refused). Every other split is shown, each on
#: its own (a record is only compared with records of its split).
TRAINING_SPLITS = ("train",)


def record_protocol(r: dict) -> str:
    """The protocol a record was made on: its config's ``protocol`` when recorded (and its split is one of that
    protocol's), else its split's (``train`` alone belongs to both: v1 unless the record says v2)."""
    p = (r.get("config") or {}).get("protocol")
    return p if p in PROTOCOLS and r["split"] in PROTOCOLS[p] else protocol_of(r["split"])


def is_training_record(r: dict) -> bool:
    return r["split"] in TRAINING_SPLITS


def esc(text) -> str:
    """HTML-escape any text from a record (and ``|``, which would split a Markdown table cell)."""
    return html.escape(str(text), quote=True).replace("|", "&#124;")


@dataclass
class Report:
    records: list[tuple[str, dict]] = field(default_factory=list)
    bad: list[tuple[str, str]] = field(default_factory=list)
    readme: Path | None = None
    html: Path | None = None
    behaviour_digest: str | None = None   #: the installed engine's, to flag rows this checkout would not reproduce
    shown: list[dict] = field(default_factory=list)   #: the valid records of the current protocol (not archived)


def collect(folder: str | Path) -> Report:
    """Load every ``*.json`` under ``folder`` except the schema; invalid ones go to ``report.bad``."""
    folder = Path(folder)
    rep = Report()
    for path in sorted(folder.rglob("*.json")):
        if path.name == "schema.json" or any(p.startswith(".") for p in path.relative_to(folder).parts):
            continue
        rel = str(path.relative_to(folder))
        try:
            r = rec_mod.load(path)
        except ResultFileError as exc:
            rep.bad.append((rel, str(exc).removeprefix(f"{path}: ")))
            continue
        if is_training_record(r) and record_protocol(r) == "v1":
            rep.bad.append((rel, f"split is {r['split']!r}, protocol v1's training split; the leaderboard takes "
                                 "evaluation splits, and protocol v2's train split for its generalization table"))
            continue
        if not r["complete"]:
            rep.bad.append((rel, "incomplete run (not every manifest episode is in the record)"))
            continue
        rep.records.append((rel, r))
    return rep


def _dedupe(recs: list[dict]) -> list[dict]:
    best: dict[tuple, dict] = {}
    for r in recs:
        k = (r["agent"]["id"], r["anchors"], r["agent"].get("train_seed"), r["split"], r["agent"].get("track"))
        if k not in best or r["created"] > best[k]["created"]:
            best[k] = r
    return list(best.values())


def _groups(recs: list[dict]) -> dict[tuple[str, str], list[dict]]:
    g: dict[tuple[str, str], list[dict]] = {}
    for r in recs:
        g.setdefault((r["agent"]["id"], r["anchors"]), []).append(r)
    return g


COGNITION_TITLE = ("Cognition track: each agent with anchors from the agents' own view, paired with its oracle "
                   "anchors (the paper's Table IV generalized)")


def _order(agent_ids) -> list[str]:
    return sorted(agent_ids, key=lambda a: (not a.startswith(SCRIPT_PREFIX), a))


def _is_learned(group: list[dict]) -> bool:
    return bool(group[0]["agent"].get("learned", not group[0]["agent"]["id"].startswith(SCRIPT_PREFIX)))


def _is_reference(group: list[dict]) -> bool:
    """A reference row (e.g. privileged-v0, which may know its partner): shown and paired against the
    baseline, but not a contestant (never in the Arch. gain Δ, always labelled)."""
    a = group[0]["agent"]
    return bool(a.get("reference") or a.get("privileged"))


@dataclass
class Pooled:
    """Aggregates of one (agent, anchors) group, pooled over its records (training seeds)."""

    scenarios: dict[str, dict]
    categories: dict[str, dict]
    overall: dict
    n_seeds: int
    per_seed_sr: dict  # {train_seed: {scenario: sr}}
    partner_models: dict  # {partner model: aggregate over its episodes, all scenarios}
    partner_cells: dict = field(default_factory=dict)  # {(partner model, category): aggregate of those episodes}


def pool(group: list[dict]) -> Pooled:
    cats, eps, per_seed, by_model, by_cell = {}, [], {}, {}, {}
    for r in group:
        cats.update({s: m["category"] for s, m in r["scenarios"].items()})
        eps.extend(r["episodes"])
        per_seed[r["agent"].get("train_seed")] = {s: a["sr"] for s, a in r["aggregates"]["scenarios"].items()}
        for e in r["episodes"]:
            model = (r.get("partners", {}).get(e["partner_id"]) or {}).get("model", "unknown")
            by_model.setdefault(model, []).append(e)
            by_cell.setdefault((model, cats.get(e["scenario_id"], "?")), []).append(e)
    agg = stats.aggregate_record(eps, cats)
    models = {m: stats.aggregate(v, carried=False) for m, v in sorted(by_model.items())}
    cells = {k: stats.aggregate(v, carried=False) for k, v in by_cell.items()}
    return Pooled(agg["scenarios"], agg["categories"], agg["overall"], len(group), per_seed, models, cells)


def _scenario_rows(recs: list[dict]) -> list[tuple[str, str, str]]:
    """``[(category, scenario_id, name)]`` in category order."""
    meta = {}
    for r in recs:
        for sid, m in r["scenarios"].items():
            meta.setdefault(sid, (m["category"], m["spec"].get("name", "")))
    return sorted(((c, s, n) for s, (c, n) in meta.items()),
                  key=lambda t: (CATEGORY_ORDER.index(t[0]) if t[0] in CATEGORY_ORDER else 9, t[1]))


def _pct(x) -> str:
    return "--" if x is None else f"{100 * x:.1f}"


def _sr_cell(a: dict | None) -> str:
    if not a or not a["n"]:
        return "--"
    lo, hi = a["sr_ci95"]
    return f"{100 * a['sr']:.1f} [{100 * lo:.1f}, {100 * hi:.1f}]"


def _ms_cell(mean, std) -> str:
    if mean is None:
        return "--"
    return f"{mean:.1f} ± {std:.1f}" if std is not None else f"{mean:.1f}"


TEAM_ROWS = (("concurrent_motion", "Concurrent motion (share of time both move)", "mean", 1),
             ("idle_g1", "G1 idle while the human moves (share)", "mean", 1),
             ("idle_human", "Human idle while the G1 moves (share)", "mean", 1),
             ("lead_lag_s", "Leader–follower delay (s; > 0: the human leads)", "median", 1),
             ("object_jerk_rms", "Object jerk, RMS (m/s³)", "mean", 1),
             ("hand_force_p95_n", "Human hand force, 95th percentile (N)", "mean", 1),
             ("hand_force_peak_n", "Human hand force, peak (N)", "max", 1),
             ("time_over_limit_s", "Time over 140 N, ISO/TS 15066 hand (s per episode)", "mean", 2))
"""The team metrics on the board (task/team.py): key, label, how episodes are pooled, decimals."""


def team_table(groups: dict[str, list[dict]]) -> list[list[str]]:
    """One row per team metric, one column per agent (its records' episodes pooled); "--" where the records
    predate the metric. Sampled at the policy rate (2 Hz) from the step-mean hand forces."""
    rows = []
    for key, label, how, dec in TEAM_ROWS:
        cells = []
        for recs in groups.values():
            x = [e[key] for r in recs for e in r["episodes"] if e.get(key) is not None and e.get("error") is None]
            if not x:
                cells.append("--")
                continue
            v = {"mean": np.mean, "median": np.median, "max": np.max}[how](np.asarray(x, float))
            cells.append(f"{v:.{dec + 1 if abs(v) < 1 else dec}f} (n={len(x)})")
        rows.append([esc(label)] + cells)
    return rows


def _tables(recs: list[dict]) -> dict:
    """Everything the README and the HTML page show, as rows of already-escaped strings."""
    main = _groups([r for r in recs if r["anchors"] == "oracle"])
    ids = _order(a for a, _ in main)
    pooled = {a: pool(main[(a, "oracle")]) for a in ids}
    learned_ids = [a for a in ids if _is_learned(main[(a, "oracle")]) and not _is_reference(main[(a, "oracle")])]
    rows = _scenario_rows([r for r in recs if r["anchors"] == "oracle"])
    heads = [esc(a) + (f" ({pooled[a].n_seeds} seeds)" if pooled[a].n_seeds > 1 else "")
             + (" (reference)" if _is_reference(main[(a, "oracle")]) else "") for a in ids]

    def delta(key):
        script = [a for a in ids if a.startswith(SCRIPT_PREFIX)]
        if not script or not learned_ids:
            return "--"
        s = key(pooled[script[0]])
        ls = [v for v in (key(pooled[a]) for a in learned_ids) if v is not None]
        d = stats.arch_gain(ls, s) if s else None
        return "--" if d is None else f"{round(100 * d, 1) + 0.0:+.1f} %"     # + 0.0: no "-0.0 %"

    sr, gamma, tilt = [], [], []
    for cat, sid, name in rows:
        label = [esc(cat), esc(f"{sid.split('-')[1]} {name}".strip())]
        get = lambda p, sid=sid: p.scenarios.get(sid)
        sr.append(label + [_sr_cell(get(pooled[a])) for a in ids]
                  + [delta(lambda p, sid=sid: (p.scenarios.get(sid) or {}).get("sr"))])
        gamma.append(label + [_ms_cell(*(lambda x: (x["gamma_mean"], x["gamma_std"]) if x else (None, None))(get(pooled[a])))
                              for a in ids])
        tilt.append(label + [_ms_cell(*(lambda x: (x["tilt_rate_mean"], x["tilt_rate_std"]) if x else (None, None))(get(pooled[a])))
                             for a in ids])
    sr.append(["**Overall**", ""] + [_sr_cell(pooled[a].overall) for a in ids] + [delta(lambda p: p.overall["sr"])])
    gamma.append(["**Overall**", ""] + [_ms_cell(pooled[a].overall["gamma_mean"], pooled[a].overall["gamma_std"])
                                        for a in ids])
    tilt.append(["**Overall**", ""] + [_ms_cell(pooled[a].overall["tilt_rate_mean"], pooled[a].overall["tilt_rate_std"])
                                       for a in ids])

    team_rows = team_table({a: main[(a, "oracle")] for a in ids})

    # SR by partner model: where the agents fail (the same test partners for every row)
    def episodes(cells):             # one count, or each distinct one where pooled seeds hold more ("81 / 162")
        return " / ".join(str(n) for n in sorted({c["n"] for c in cells if c}))

    models = sorted({m for a in ids for m in pooled[a].partner_models})
    partner_rows = [[esc(m), episodes([pooled[a].partner_models.get(m) for a in ids])]
                    + [_sr_cell(pooled[a].partner_models.get(m)) for a in ids] for m in models]
    keys = {k for a in ids for k in pooled[a].partner_cells}
    cat_order = [c for c in CATEGORY_ORDER if any(k[1] == c for k in keys)] + sorted({k[1] for k in keys} - set(CATEGORY_ORDER))
    cell_rows = [[esc(m), esc(c), episodes([pooled[a].partner_cells.get((m, c)) for a in ids])]
                 + [_sr_cell(pooled[a].partner_cells.get((m, c))) for a in ids]
                 for m in models for c in cat_order if (m, c) in keys]

    iqm_rows = []
    for a in ids:
        ps = pooled[a].per_seed_sr
        if len(ps) < 2:
            continue
        common = sorted(set.intersection(*(set(v) for v in ps.values())))
        seeds = sorted(ps, key=str)
        m = np.array([[ps[k][s] for s in common] for k in seeds])
        v, lo, hi = stats.iqm_stratified_ci(m)
        per_seed = " · ".join(f"s{k} {100 * float(np.mean(row)):.1f}" for k, row in zip(seeds, m))
        iqm_rows.append([esc(a), str(len(ps)), str(len(common)), f"{100 * v:.1f} [{100 * lo:.1f}, {100 * hi:.1f}]",
                         esc(per_seed)])

    # Table IV: ablations (anchors != oracle) next to the same agents' oracle rows.
    abl = _groups([r for r in recs if r["anchors"] != "oracle"])
    abl_rows, abl_sids = [], []
    if abl:
        abl_sids = sorted({s for g in abl.values() for r in g for s in r["scenarios"]})
        keys = sorted(set(abl) | {(a, "oracle") for a, _ in abl if (a, "oracle") in main},
                      key=lambda k: (k[0].startswith(SCRIPT_PREFIX) is False, k[0], k[1] != "oracle", k[1]))
        for k in keys:
            g = abl.get(k) or main.get(k)
            p = pool(g)
            learned = _is_learned(g)
            if k[1] == "straight":
                variant = "no cognition (straight-line anchors)" + ("" if learned else ", no skill layer")
            elif not learned:
                variant = "no skill layer (a = 0)"
            else:
                variant = "full hierarchy"
            cells = []
            for s in abl_sids:
                a = p.scenarios.get(s)
                cells += [_sr_cell(a), _ms_cell(a["gamma_mean"], a["gamma_std"]) if a else "--"]
            abl_rows.append([esc(variant), esc(k[0]), esc(k[1])] + cells)
    refs = [a for a in ids if _is_reference(main[(a, "oracle")])]
    agree = agreement.table([r for a in ids if a not in refs for r in sorted(main[(a, "oracle")], key=_seed_order)],
                            [r for a in refs for r in sorted(main[(a, "oracle")], key=_seed_order)], esc)
    return {"team": team_rows, "ids": ids, "heads": heads, "pooled": pooled, "rows": rows, "sr": sr,
            "agreement": agree,
            "gamma": gamma, "tilt": tilt,
            "partners": partner_rows, "partner_cells": cell_rows, "iqm": iqm_rows, "abl": abl_rows, "abl_sids": abl_sids}


# --------------------------------------------------------------------------------------- statistics v2
def _seed_order(r: dict) -> tuple:
    s = r["agent"].get("train_seed")
    return (s is None, s or 0)


def _splits(recs: list[dict]) -> list[str]:
    """The evaluation splits the records hold, in name order (the first is the one the Table III–IV layouts show);
    training splits are not among them."""
    return sorted({r["split"] for r in recs if not is_training_record(r)})


def current_protocol(recs: list[dict]) -> tuple[list[dict], list[dict]]:
    """(shown, archived): the records of the newest protocol version (evaluation/manifest.py ``PROTOCOLS``) that
    any record uses, and the older ones, archived (a protocol's episodes and partners differ from the next's, so
    its rows are not comparable with the newer rows; docs/EVALUATION.md)."""
    order = list(PROTOCOLS)
    newest = max((record_protocol(r) for r in recs), key=order.index, default=None)
    return ([r for r in recs if record_protocol(r) == newest],
            [r for r in recs if record_protocol(r) != newest])


def _baseline(groups: dict[tuple[str, str], list[dict]]) -> str | None:
    """The robot-script agent id among the oracle groups (the first in name order), or None."""
    ids = [a for a, anchors in groups if anchors == "oracle" and a.startswith(SCRIPT_PREFIX)
           and not _is_learned(groups[(a, anchors)])]
    return sorted(ids)[0] if ids else None


def _episode_arrays(recs: list[dict]) -> tuple[list[bool], list[str], list[str]]:
    """Per episode of the records: outcome, partner id (the cluster) and partner model."""
    y, cl = stats.outcomes(recs)
    models = [(r.get("partners", {}).get(e["partner_id"]) or {}).get("model", "unknown")
              for r in recs for e in r["episodes"]]
    return y, cl, models


def _sr_matrix(recs: list[dict], sids: list[str]) -> np.ndarray:
    """(records, scenarios) SRs from each record's aggregates, records in training-seed order."""
    return np.array([[r["aggregates"]["scenarios"][s]["sr"] for s in sids] for r in sorted(recs, key=_seed_order)])


@dataclass
class PairedRow:
    """One row of the paired comparison: an agent's records (one seed, or its seeds stacked) against the
    baseline's same episodes. delta: (ΔSR, low, high) as fractions; poi: P(improvement) or None."""
    split: str
    agent: str
    seeds: str
    pooled: bool
    mc: stats.McNemar
    sr: float
    sr_base: float
    delta: tuple[float, float, float]
    poi: float | None
    p_holm: float = float("nan")
    seed_test: stats.SeedTest | None = None


def _paired_row(split, agent, recs, base, poi) -> PairedRow:
    """Stack the pairs of every record in ``recs`` with the baseline record ``base``; ValueError when one does
    not share the baseline's manifest."""
    po = stats.paired_outcomes([pr for r in recs for pr in stats.pair_episodes(r["episodes"], base["episodes"])])
    seeds = ", ".join("--" if r["agent"].get("train_seed") is None else str(r["agent"]["train_seed"]) for r in recs)
    return PairedRow(split, agent, seeds, len(recs) > 1, po.mc, po.sr_a, po.sr_b, po.delta, poi)


@dataclass
class SeedPair:
    """Two training seeds of one agent on the episodes they share: seeds (A's, B's), po: A against B (McNemar
    with b: A won and B lost, both SRs, ΔSR A − B with its partner-resampling interval)."""
    split: str
    agent: str
    seeds: tuple[str, str]
    po: stats.PairedOutcomes


def _seed_pairs(split: str, agent: str, group: list[dict]) -> list[SeedPair]:
    """Every pair of ``group``'s records (one agent's seeds, in seed order) that share a manifest."""
    out = []
    for i, a in enumerate(group):
        for b in group[i + 1:]:
            try:
                po = stats.paired_outcomes(stats.pair_episodes(a["episodes"], b["episodes"]))
            except ValueError:
                continue
            out.append(SeedPair(split, agent, (str(a["agent"].get("train_seed")), str(b["agent"].get("train_seed"))),
                                po))
    return out


def paired_comparison(recs: list[dict]) -> dict:
    """The learned agents against robot-script, split by split, on the episodes they share.

    Returns ``{"rows": [PairedRow], "notes": [text], "mdd": [text], "baselines": {split: agent id},
    "seed_pairs": [SeedPair]}`` (every pair of a learned agent's seeds on a split, against each other). Per
    learned (agent, split): one row per training seed, and, with ≥ 2 seeds that share the baseline's episodes,
    a pooled row stacking their pairs (the baseline's episode is reused once per seed) with P(improvement)
    over the seeds. Holm's adjustment runs over every row of every split (one family). A record that does not
    share the baseline's manifest is a note, not a row. ``mdd``: per split, the minimal detectable difference
    for one seed's N = the baseline's episodes at the discordance the per-seed rows show.
    """
    rows, notes, mdd, baselines, seed_pairs = [], [], [], {}, []
    for split in _splits(recs):
        groups = _groups([r for r in recs if r["split"] == split and r["anchors"] == "oracle"])
        base_id = _baseline(groups)
        if base_id is None:
            notes.append(f"split {split}: no robot-script record with oracle anchors, so nothing to pair against.")
            continue
        base_group = sorted(groups[(base_id, "oracle")], key=_seed_order)
        base = base_group[0]
        baselines[split] = base_id
        if len(base_group) > 1:
            notes.append(f"split {split}: {base_id} has {len(base_group)} records; paired against the first "
                         f"(training seed {base['agent'].get('train_seed')}).")
        base_sids = sorted(base["aggregates"]["scenarios"])
        for agent in _order(a for a, _ in groups):
            group = sorted(groups[(agent, "oracle")], key=_seed_order)
            if not (_is_learned(group) or _is_reference(group)):
                continue
            ok, seed_rows = [], []
            for r in group:
                try:
                    seed_rows.append(_paired_row(split, agent, [r], base, None))
                    ok.append(r)
                except ValueError as exc:
                    notes.append(f"{agent}, training seed {r['agent'].get('train_seed')}, split {split}: no paired "
                                 f"comparison with {base_id} — {exc}.")
            if len(ok) > 1:
                poi = stats.probability_of_improvement(_sr_matrix(ok, base_sids), _sr_matrix([base], base_sids))
                pooled = _paired_row(split, agent, ok, base, poi)
                pooled.seed_test = stats.seed_level_test([r.delta[0] for r in seed_rows])
                rows.append(pooled)
                seed_pairs += _seed_pairs(split, agent, ok)
            rows += seed_rows
        singles = [r for r in rows if r.split == split and not r.pooled]
        if singles:
            n, psi = len(base["episodes"]), sum(r.mc.b + r.mc.c for r in singles) / sum(r.mc.n for r in singles)
            sr_mean = float(np.mean([(r.sr + r.sr_base) / 2 for r in singles]))
            d_pair, d_unpair = stats.mdd_paired(n, psi), stats.mdd_unpaired(n, sr_mean)
            fmt = lambda d: "not reached" if d is None else f"±{100 * d:.1f} pp"
            mdd.append(f"Minimal detectable difference, split {split}: one seed on the shared manifest (N = {n} "
                       f"paired episodes), 80 % power, two-sided α = {stats.ALPHA}: paired (McNemar, normal "
                       f"approximation) at the observed discordance ψ = (b + c)/n = {psi:.3f}: {fmt(d_pair)}; "
                       f"unpaired (two independent samples of {n}, the comparison Wilson intervals invite) at "
                       f"SR {100 * sr_mean:.1f} %: {fmt(d_unpair)}.")
    for r, h in zip(rows, stats.holm([r.mc.p for r in rows])):
        r.p_holm = h
    return {"rows": rows, "notes": notes, "mdd": mdd, "baselines": baselines, "seed_pairs": seed_pairs}


def _p_cell(p: float) -> str:
    return f"{p:.3f}" if p >= 0.01 else f"{p:.2e}"


def _pp_ci(v: tuple[float, float, float], signed: bool = False) -> str:
    f = "{:+.1f}" if signed else "{:.1f}"
    return f"{f.format(100 * v[0])} [{f.format(100 * v[1])}, {f.format(100 * v[2])}]"


def paired_head(multi_split: bool) -> list[str]:
    return (["Split"] if multi_split else []) + [
        "Agent", "Train seeds", "Paired episodes", "b (agent won, script lost)", "c (agent lost, script won)",
        "ΔSR (pp, partner-bootstrap 95 %)", "McNemar p (exact)", "Holm p", "P(improvement)",
        "Seed-level p (t over the seeds' ΔSR)"]


def paired_cells(rows: list[PairedRow], multi_split: bool) -> list[list[str]]:
    return [([esc(r.split)] if multi_split else []) + [
        esc(r.agent) + (" (pooled)" if r.pooled else ""), esc(r.seeds), str(r.mc.n), str(r.mc.b), str(r.mc.c),
        _pp_ci(r.delta, signed=True), _p_cell(r.mc.p), _p_cell(r.p_holm),
        "--" if r.poi is None else f"{r.poi:.2f}", _seed_test_cell(r.seed_test)] for r in rows]


def _seed_test_cell(t: stats.SeedTest | None) -> str:
    if t is None:
        return "--"
    if t.p != t.p:                                   # nan: the seeds' ΔSRs are all alike
        return f"-- (seeds alike, {t.df} df)"
    return f"{_p_cell(t.p)} (t {t.t:.2f}, {t.df} df)"


def paired_verdict(rows: list[PairedRow]) -> str:
    """One sentence naming the rows where the test (Holm-adjusted, 5 %) finds a difference, or none."""
    sig = [r for r in rows if r.p_holm < stats.ALPHA]
    if not rows:
        return ""
    if not sig:
        return (f"No row differs from the baseline at Holm-adjusted p < {stats.ALPHA}: on these episodes no agent is "
                "shown to be better or worse than robot-script.")
    text = (f"Rows with Holm-adjusted p < {stats.ALPHA}: " + "; ".join(
        f"{esc(r.agent)} seeds {esc(r.seeds)} ({esc(r.split)}): ΔSR {100 * r.delta[0]:+.1f} pp" for r in sig) + ".")
    # a seed that differs while the agent's seeds pooled do not: the checkpoint differs, the agent is not shown to
    lone = [p for p in rows if p.pooled and p.p_holm >= stats.ALPHA
            and any(r.agent == p.agent and r.split == p.split and not r.pooled for r in sig)]
    return text + "".join(
        f" {esc(p.agent)} ({esc(p.split)}) with its seeds {esc(p.seeds)} pooled is not shown different (ΔSR "
        f"{100 * p.delta[0]:+.1f} pp, Holm p {p.p_holm:.2g}): that is one checkpoint, not the agent." for p in lone)


SEED_PAIRS_TITLE = "Seed against seed: how far one agent's training seeds differ"
SEED_PAIRS_HEAD = ["Split", "Agent", "Seeds A / B", "Paired episodes", "SR A (Wilson 95 %)", "SR B (Wilson 95 %)",
                   "b (A won, B lost)", "c (A lost, B won)", "ΔSR A − B (pp, partner-bootstrap 95 %)",
                   "McNemar p (exact)"]
SEED_PAIRS_NOTE = ("Every pair of one agent's training seeds on the episodes both played (same code and budget, "
                   "another seed). McNemar tests the two checkpoints on these episodes and carries no variance "
                   "between training seeds, so a small p here says that a one-seed row of that agent judges its "
                   "checkpoint, not the agent: read the pooled row and P(improvement) for the agent. Descriptive of "
                   "the seed spread; no multiplicity adjustment.")


def _wins_cell(wins: int, n: int) -> str:
    return _pp_ci((wins / n, *stats.wilson_interval(wins, n)))


def seed_pair_cells(pairs: list[SeedPair]) -> list[list[str]]:
    return [[esc(q.split), esc(q.agent), f"{esc(q.seeds[0])} / {esc(q.seeds[1])}", str(q.po.mc.n),
             _wins_cell(q.po.wins_a, q.po.mc.n), _wins_cell(q.po.wins_b, q.po.mc.n), str(q.po.mc.b), str(q.po.mc.c),
             _pp_ci(q.po.delta, signed=True), _p_cell(q.po.mc.p)] for q in pairs]


PAIRED_NOTE = ("Each learned agent's episodes are matched with robot-script's same episodes (scenario, episode, "
               "partner, seed). b and c count the discordant pairs; McNemar's exact test is the binomial test of "
               "b against b + c. It treats the pairs as independent: outcomes cluster by partner, and a pooled row "
               "reuses each robot-script episode once per seed, so read its p as optimistic there. The ΔSR interval "
               "resamples partners and then their episodes (two-stage cluster bootstrap, "
               f"{stats.N_RESAMPLES} resamples, fixed seed) and is the clustering-aware figure; it is a per-row "
               f"{100 * stats.CONFIDENCE:.0f} % interval, not adjusted for the number of rows. Holm's adjustment of "
               "the p-values runs over every row of the table. P(improvement): per scenario, the share of (agent "
               "seed, robot-script run) pairs the agent's SR wins (ties ½), averaged over scenarios; descriptive, "
               "without an interval. Seed-level p (pooled rows): Student's t of the seeds' own ΔSRs against 0, "
               "the training seed as the unit, so the spread between seeds is its error term (three seeds need "
               "|t| > 9.9 for p < 0.01); not in the Holm family.")

def overall_clustered(recs: list[dict]) -> dict:
    """Per agent (oracle anchors, seeds pooled) and split: episodes, partners, SR with its Wilson interval (episodes
    as if independent), its partner-resampling interval and the macro-average over partner models with its
    interval; with several splits, the gap of each further split to the first with an unpaired interval.

    Returns ``{"head": [...], "rows": [[cells]]}`` (cells escaped)."""
    splits = _splits(recs)
    by_split = {s: _groups([r for r in recs if r["split"] == s and r["anchors"] == "oracle"]) for s in splits}
    ids = _order({a for g in by_split.values() for a, _ in g})
    multi = len(splits) > 1
    pre = (lambda s: f"{s}: ") if multi else (lambda s: "")
    head = ["Agent"]
    for s in splits:
        head += [pre(s) + "Episodes", pre(s) + "Partners", pre(s) + "SR (Wilson 95 %, episodes as independent)",
                 pre(s) + "SR (partner-resampling 95 %)", pre(s) + "Macro SR over partner models (95 %)"]
    head += [f"Gap {splits[0]} − {s} (pp, 95 %)" for s in splits[1:]]
    rows = []
    for a in ids:
        cells, arrays = [esc(a)], {}
        for s in splits:
            g = by_split[s].get((a, "oracle"))
            if not g:
                cells += ["--"] * 5
                continue
            y, cl, models = _episode_arrays(g)
            arrays[s] = (y, cl)
            lo, hi = stats.wilson_interval(sum(y), len(y))
            sr = stats.partner_bootstrap_ci(y, cl)
            macro = stats.macro_sr_ci(y, cl, models)
            cells += [str(len(y)) + (f" ({len(g)} seeds)" if len(g) > 1 else ""), str(len(set(cl))),
                      _pp_ci((sum(y) / len(y), lo, hi)), _pp_ci(sr), _pp_ci(macro[:3]) + f" ({macro[3]} models)"]
        for s in splits[1:]:
            if splits[0] in arrays and s in arrays:
                cells.append(_pp_ci(stats.independent_difference_ci(*arrays[splits[0]], *arrays[s]), signed=True))
            else:
                cells.append("--")
        rows.append(cells)
    return {"head": head, "rows": rows}


OVERALL_NOTE = ("The Wilson interval treats every episode as independent; outcomes cluster strongly by partner, so "
                "the partner-resampling interval (partners resampled, then each partner's episodes; "
                f"{stats.N_RESAMPLES} resamples, fixed seed) is the honest one for the overall SR. The macro SR "
                "weighs every partner model the same; its interval resamples partners within each model, so it "
                "holds the set of partner models fixed (given these models), while in the partner-resampling "
                "interval which models appear varies too.")
SPLIT_GAP_NOTE = ("A gap compares different partners (unpaired): each split is resampled on its own and the "
                  "interval is that of the differences.")


def profiles(recs: list[dict]) -> dict[str, list[float]]:
    """``{label: every (seed, scenario) SR}`` per agent (oracle anchors) and split, for the performance profile."""
    splits = _splits(recs)
    out = {}
    for s in splits:
        groups = _groups([r for r in recs if r["split"] == s and r["anchors"] == "oracle"])
        for a in _order(a for a, _ in groups):
            vals = [x["sr"] for r in groups[(a, "oracle")] for x in r["aggregates"]["scenarios"].values()]
            out[a + (f" [{s}]" if len(splits) > 1 else "")] = vals
    return out


def track_groups(recs: list[dict]) -> dict[str | None, list[dict]]:
    """The board per training track (hrc_bench/evaluation/tracks.py), so that budgets never mix:
    ``{None: …}`` (the main tables: the rows that do not learn and the learned rows trained outside any
    track) and, for every track with a learned row, ``{name: …}`` (that track's learned rows beside the rows
    that do not learn, the baselines of every track), tracks in their defined order."""
    from hrc_bench.evaluation import tracks
    untrained = [r for r in recs if not r["agent"].get("learned")]
    by = {None: untrained + [r for r in recs if r["agent"].get("learned") and not r["agent"].get("track")]}
    names = {r["agent"]["track"] for r in recs if r["agent"].get("learned") and r["agent"].get("track")}
    for name in sorted(names, key=lambda n: (list(tracks.TRACKS).index(n) if n in tracks.TRACKS else len(tracks.TRACKS), n)):
        by[name] = untrained + [r for r in recs if r["agent"].get("learned") and r["agent"].get("track") == name]
    return by


def track_title(name: str) -> str:
    from hrc_bench.evaluation import tracks
    t = tracks.TRACKS.get(name)
    budget = f"{t.env_steps:,} env steps of training" if t else "a track this checkout does not define"
    return f"Track {name}: {budget} (docs/TRAINING.md)"


def stats_v2(recs: list[dict]) -> dict:
    """Everything the 'Statistics v2' sections show, from the (deduplicated) records of every split: the
    evaluation splits' in every section, the training split's in ``generalization`` only."""
    evals = [r for r in recs if not is_training_record(r)]
    base = _baseline(_groups(evals))
    return {"splits": _splits(evals), "paired": paired_comparison(evals), "overall": overall_clustered(evals),
            "profiles": profiles(evals), "generalization": generalization.table(recs, base, _order, _seed_order, esc)}


IQM_HEAD = ["Agent", "Seeds", "Scenarios", "IQM SR", "Per seed (SR %)"]
RECORDS_HEAD = ["Record", "Agent", "Train seed", "Track", "Anchors", "Episodes", "SR", "Γ (s)",
                "Failures: timeout / collision / balance / other", "Commit", "Behaviour"]


def record_rows(records: list[tuple[str, dict]], kept: list[dict]) -> list[list[str]]:
    """One row per record, the provenance of every pooled figure: ``records`` is ``[(path, record)]``, ``kept``
    the records the tables use (:func:`_dedupe`); any other is marked ``(superseded)``: a newer one of the same
    agent, anchors, training seed and track replaces it. Track: the training track of a learned record
    (hrc_bench/evaluation/tracks.py), ``--`` for one trained outside any track and for an agent that does not
    learn.

    Failures split by cause (``other`` = errors and any cause that is not one of the three); the commit is
    the short ``package.git_commit`` (``*`` when the checkout was dirty), the engine the short
    ``package.behaviour_digest``."""
    used = {id(r) for r in kept}

    def order(pr):
        a, seed = pr[1]["agent"], pr[1]["agent"].get("train_seed")
        return (not a["id"].startswith(SCRIPT_PREFIX), a["id"], pr[1]["anchors"], seed is not None, seed or 0,
                id(pr[1]) not in used)

    rows = []
    for path, r in sorted(records, key=order):
        o, pkg, seed = r["aggregates"]["overall"], r.get("package") or {}, r["agent"].get("train_seed")
        f = dict(o["failures"])
        causes = [f.pop(k, 0) for k in ("timeout", "collision", "balance")] + [sum(f.values())]
        commit = (pkg.get("git_commit") or "--")[:8] + ("*" if pkg.get("git_dirty") else "")
        rows.append([f"`{esc(path)}`" + ("" if id(r) in used else " (superseded)"), esc(r["agent"]["id"]),
                     "--" if seed is None else esc(seed), _track_cell(r), esc(r["anchors"]), str(o["n"]), _sr_cell(o),
                     _ms_cell(o["gamma_mean"], o["gamma_std"]), " / ".join(map(str, causes)), esc(commit),
                     esc((pkg.get("behaviour_digest") or "--")[:12])])
    return rows


def _track_cell(r: dict) -> str:
    from hrc_bench.evaluation.tracks import trained_on
    t = trained_on(r["agent"])
    return "--" if t is None else esc(t)


FAILURE_REPLAY = "{scenario}-failure.json.gz"
"""The file name of a scenario's typical-failure replay in the replays folder (evaluation/replay.py); a video
of it is the same name ending in ``.mp4``."""
FAILURES_HEAD = ["Category", "Scenario", "Agent", "Partner", "Failure", "Episode", "Replay", "Video"]


def failure_rows(folder: Path, replays: Path, scenarios: list[tuple[str, str, str]]) -> list[list[str]]:
    """One row per scenario of ``scenarios`` (``[(category, id, name)]``) with a typical-failure replay in
    ``replays``: links relative to the board ``folder``; a replay that does not read, or made under another
    behaviour digest than the installed engine's, says so in its row; the Video column only when a video exists."""
    import os

    from hrc_bench.evaluation import replay as rp

    here = rec_mod.installed_behaviour_digest()
    rows = []
    for cat, sid, name in scenarios:
        f = replays / FAILURE_REPLAY.format(scenario=sid)
        if not f.exists():
            continue
        label = f"{esc(sid.split('-')[1])} {esc(name)}".strip()
        link = lambda p: esc(Path(os.path.relpath(p, folder)).as_posix())
        try:
            c = rp.read(f)
        except rp.ReplayError as exc:
            rows.append([esc(cat), label, "--", "--", f"unreadable replay: {esc(exc)}", "--", "--", "--"])
            continue
        e, o = c["episode"], c["outcome"]
        t = o["metrics"].get("duration_s")
        video = f.with_name(f.name[: -len(rp.SUFFIX)] + ".mp4")
        stale = ("" if same_behaviour(c["behaviour_digest"], here)
                 else f" (behaviour {esc(c['behaviour_digest'][:12])}, not this engine's)")
        rows.append([esc(cat), label, esc(c["agent"].get("id")), esc(e["partner"].get("id")),
                     esc(o["failure"]) + (f" at {t:g} s" if isinstance(t, (int, float)) else ""),
                     f"{esc(e['index'])} (seed {esc(e['seed'])})", f"[replay]({link(f)}){stale}",
                     f"[mp4]({link(video)})" if video.exists() else "--"])
    if all(r[-1] == "--" for r in rows):     # no videos at all: no Video column
        rows = [r[:-1] for r in rows]
    return rows


FAILURES_NOTE = ("A replay holds the episode's manifest entry and both agents' actions; `hrc-bench replay FILE "
                 "[--video out.mp4]` re-simulates it, checks that the outcome and final state match bit for bit "
                 "and renders it (docs/EVALUATION.md). The typical failure of a scenario is robot-script's most "
                 "common failure cause there, the episode of median duration among those "
                 "(scripts/failure_replays.py).")


def _md_table(head: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def _splits_line(t: dict, n_records: int) -> str:
    """The board's opening line: records, partner splits (which one the Table III–IV layouts show), anchors."""
    splits = t["v2"]["splits"]
    if len(splits) <= 1:
        where = f"partner split `{esc(splits[0])}`" if splits else "no partner split"
    else:
        where = (f"partner splits {', '.join(f'`{esc(s)}`' for s in splits)}: the Table III–IV layouts show "
                 f"`{esc(t['split'])}`; the statistics v2 sections show every split side by side")
    return f"{n_records} valid record(s); {where}; oracle anchors unless stated."


DESCRIPTIVE_NOTE = ("Per-scenario and per-category cells are descriptive: each Wilson interval treats its episodes as "
                    "independent (they cluster by partner), and two agents' overlapping or disjoint intervals are "
                    "not a test of one against the other — the paired comparison below is.")


CELLS_NOTE = ("Protocol v2's partner ranges are calibrated so that robot-script's cells lie within 20–80 % "
              "(docs/PARTNERS.md); a cell is a few dozen episodes, so its interval is wide.")


def _v2_markdown(v2: dict) -> list[str]:
    """The statistics v2 sections of the README (overall SR with partner clustering, paired comparison)."""
    pc, multi = v2["paired"], len(v2["splits"]) > 1
    parts = ["## Overall SR with partner clustering (SR %, seeds pooled)", "",
             _md_table(v2["overall"]["head"], v2["overall"]["rows"]), "", OVERALL_NOTE
             + (" " + SPLIT_GAP_NOTE if multi else ""), "",
             "## Paired comparison against robot-script", ""]
    if pc["rows"]:
        parts += [_md_table(paired_head(multi), paired_cells(pc["rows"], multi)), "", PAIRED_NOTE, "",
                  paired_verdict(pc["rows"]), ""]
    else:
        parts += ["No learned agent shares episodes with a robot-script record, so there is no paired comparison.", ""]
    parts += [esc(m) for m in pc["mdd"]] + ([""] if pc["mdd"] else [])
    if pc.get("seed_pairs"):
        parts += [f"## {SEED_PAIRS_TITLE}", "", _md_table(SEED_PAIRS_HEAD, seed_pair_cells(pc["seed_pairs"])), "",
                  SEED_PAIRS_NOTE, ""]
    parts += [f"- {esc(m)}" for m in pc["notes"]] + ([""] if pc["notes"] else [])
    if v2.get("generalization"):
        parts += [f"## {GENERALIZATION_TITLE}", "", _md_table(generalization.HEAD, v2["generalization"]), "",
                  generalization.NOTE, ""]
    return parts


GENERALIZATION_TITLE = "Partner generalization: SR on the train partners and on the test splits (SR %, seeds pooled)"


TRACKS_NOTE = ("The tables above hold the rows that do not learn and any learned row trained outside a track; "
               "each track's learned rows are shown in their own section, beside those baselines, and never "
               "in a table of another budget.")


PARTNERS_TITLE = "Success rate by partner model (SR %, Wilson 95 % interval, all scenarios pooled)"


def agreement_title(split: str | None) -> str:
    return "How much the policy decides: episodes every contestant ends alike" + (f" (split {split})" if split else "")


def _agreement_markdown(t: dict, level: str = "## ") -> list[str]:
    a = t.get("agreement")
    if not a or not a.rows:
        return []
    return [f"{level}{esc(agreement_title(t.get('split')))}", "", _md_table(agreement.HEAD, a.rows), "",
            agreement.summary(a) + " " + agreement.NOTE, ""]


def _tracks_markdown(t: dict) -> list[str]:
    """One section per training track: its SR table, its statistics v2 (paired against robot-script) and its
    SR by partner model (where a track's agents gain or lose against the baselines)."""
    parts = []
    for name, tt, v2 in t.get("tracks", []):
        h = ["Category", "Scenario"] + tt["heads"]
        parts += [f"## {esc(track_title(name))}", "", _md_table(h + ["Arch. gain Δ"], tt["sr"]), ""]
        parts += [line.replace("## ", "### ", 1) if line.startswith("## ") else line for line in _v2_markdown(v2)]
        parts += [f"### {PARTNERS_TITLE}", "", _md_table(["Partner model", "Episodes"] + tt["heads"], tt["partners"]),
                  ""] + _agreement_markdown(tt, "### ")
    return parts + ([TRACKS_NOTE, ""] if parts else [])


def render_markdown(t: dict, rep: Report, plots: list[str]) -> str:
    h = ["Category", "Scenario"] + t["heads"]
    parts = ["# hrc-bench leaderboard", "",
             "Generated by `hrc-bench leaderboard` from the result records in this folder "
             "(schema: [`hrc_bench/evaluation/schema.json`](../hrc_bench/evaluation/schema.json); protocol: "
             "`docs/EVALUATION.md`). Do not edit by hand; records reach `results/` through `hrc-bench submit`.", "",
             _splits_line(t, len(rep.records)), ""]
    if not t["ids"]:
        parts += ["No valid records with oracle anchors yet.", ""]
    else:
        parts += ["## Success rate (SR %, Wilson 95 % interval, descriptive) — layout of the paper's Table III", "",
                  _md_table(h + ["Arch. gain Δ"], t["sr"]), "",
                  "Δ = mean SR of the learned agents ÷ robot-script SR − 1. Errors count as failures. "
                  + DESCRIPTIVE_NOTE, ""] + _v2_markdown(t["v2"]) + _tracks_markdown(t) + [
                  "## Completion time Γ (s, mean ± std over successful episodes)", "", _md_table(h, t["gamma"]), "",
                  "## Object tilt rate α̇ (°/s, mean ± std over successful episodes; carried objects only)", "",
                  _md_table(h, t["tilt"]), "",
                  f"## {PARTNERS_TITLE}", "",
                  _md_table(["Partner model", "Episodes"] + t["heads"], t["partners"]), "",
                  "## Success rate by partner model × category (SR %, Wilson 95 % interval, descriptive)", "",
                  _md_table(["Partner model", "Category", "Episodes"] + t["heads"], t["partner_cells"]), "",
                  CELLS_NOTE, ""] + _agreement_markdown(t) + [
                  "## Team: fluency and human safety (descriptive; episodes pooled, n = episodes with the metric)",
                  "", _md_table(["Metric"] + t["heads"], t["team"]), "",
                  "Defined in `hrc_bench/task/team.py` (Hoffman's fluency measures; the 140 N hand limit of "
                  "ISO/TS 15066:2016 Table A.2), sampled at the policy rate; `--` for records made before the "
                  "metrics existed.", ""]
    if t["iqm"]:
        parts += ["## IQM over training seeds (SR %, stratified bootstrap 95 % interval)", "",
                  _md_table(IQM_HEAD, t["iqm"]), "",
                  "Per seed: the seed's SR averaged over the common scenarios.", ""]
    if t["abl"]:
        sub = [x for s in t["abl_sids"] for x in (f"{esc(s.split('-')[1])} SR", f"{esc(s.split('-')[1])} Γ (s)")]
        parts += ["## Ablations — layout of the paper's Table IV", "",
                  _md_table(["Variant", "Agent", "Anchors"] + sub, t["abl"]), ""]
    cog = t.get("cognition") or {"rows": [], "notes": []}
    if cog["rows"]:
        parts += [f"## {COGNITION_TITLE}", "", _md_table(COGNITION_HEAD, track_cells(cog["rows"], esc)), "",
                  COGNITION_NOTE, ""] + [f"- {esc(m)}" for m in cog["notes"]] + ([""] if cog["notes"] else [])
    for m in t.get("crossplay") or []:
        parts += [f"## {esc(crossplay.title(m))}", "", _md_table(crossplay.head(m), crossplay.cells(m, esc)), "",
                  crossplay.NOTE, ""]
    if t.get("failures"):
        head = FAILURES_HEAD[: len(t["failures"][0])]
        parts += ["## Typical failures (replays)", "", _md_table(head, t["failures"]), "", FAILURES_NOTE, ""]
    if t["records"]:
        parts += ["## Records", "", "Every valid record, one row each: the tables above pool an agent's training "
                  "seeds, and a newer record of the same agent, anchors and seed replaces an older one.", "",
                  _md_table(RECORDS_HEAD, t["records"]), ""]
    rows, versions = t.get("archived", ([], []))
    if rows:
        parts += [f"## Archived: protocol {', '.join(versions)} (not comparable with the rows above)", "",
                  "Records of an earlier protocol: other partners and episodes, so neither their SR nor a pairing "
                  "carries over to the current protocol. Kept for the record, one row each, not in any table "
                  "above.", "", _md_table(RECORDS_HEAD, rows), ""]
    if plots:
        parts += ["## Plots", ""] + [f"![{esc(p)}]({esc(p)})" for p in plots] + [""]
    with_errors = [(p, r) for p, r in rep.records if r["aggregates"]["overall"]["n_error"]]
    if with_errors:
        parts += ["Records with episodes that ended in an error (counted as failures):", ""]
        parts += [f"- `{esc(p)}`: {r['aggregates']['overall']['n_error']} of {r['aggregates']['overall']['n']}"
                  for p, r in with_errors] + [""]
    for w in board_warnings(rep.shown, rep.behaviour_digest):
        parts += [f"## Warning: {w.title}", "", w.intro, ""] + [f"- {esc(m)}" for m in w.lines] + [""]
    if rep.bad:
        parts += ["## Invalid records (not shown above)", ""] + [f"- `{esc(p)}`: {esc(r)}" for p, r in rep.bad] + [""]
    return "\n".join(parts)


def _html_table(head: list[str], rows: list[list[str]]) -> str:
    def cell(c):  # cells are escaped already; the Markdown bold marker becomes <b>
        return f"<b>{c[2:-2]}</b>" if c.startswith("**") and c.endswith("**") else c
    th = "".join(f"<th>{cell(c)}</th>" for c in head)
    trs = "".join("<tr>" + "".join(f"<td>{cell(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{th}</tr></thead><tbody>{trs}</tbody></table>"


def _seed_pairs_html(pc: dict) -> list[str]:
    if not pc.get("seed_pairs"):
        return []
    return [f"<h3>{esc(SEED_PAIRS_TITLE)}</h3>", _html_table(SEED_PAIRS_HEAD, seed_pair_cells(pc["seed_pairs"])),
            f"<p>{esc(SEED_PAIRS_NOTE)}</p>"]


def _generalization_html(v2: dict) -> list[str]:
    if not v2.get("generalization"):
        return []
    return [f"<h3>{esc(GENERALIZATION_TITLE)}</h3>", _html_table(generalization.HEAD, v2["generalization"]),
            f"<p>{esc(generalization.NOTE)}</p>"]


def _agreement_html(t: dict, tag: str = "h2") -> list[str]:
    a = t.get("agreement")
    if not a or not a.rows:
        return []
    return [f"<{tag}>{esc(agreement_title(t.get('split')))}</{tag}>", _html_table(agreement.HEAD, a.rows),
            f"<p>{agreement.summary(a)} {esc(agreement.NOTE)}</p>"]


def render_html(t: dict, rep: Report, plots: list[str]) -> str:
    h = ["Category", "Scenario"] + t["heads"]
    spans = lambda text: re.sub(r"`([^`]*)`", r"<code>\1</code>", text)
    body = [f"<h1>hrc-bench leaderboard</h1><p>{spans(_splits_line(t, len(rep.records)))}</p>"]
    if t["ids"]:
        v2, multi = t["v2"], len(t["v2"]["splits"]) > 1
        pc = v2["paired"]
        body += ["<h2>Success rate (SR %, Wilson 95 % interval, descriptive)</h2>",
                 _html_table(h + ["Arch. gain Δ"], t["sr"]),
                 f"<p>Δ = mean SR of the learned agents ÷ robot-script SR − 1. {esc(DESCRIPTIVE_NOTE)}</p>",
                 "<h2>Overall SR with partner clustering</h2>",
                 _html_table(v2["overall"]["head"], v2["overall"]["rows"]),
                 f"<p>{esc(OVERALL_NOTE + (' ' + SPLIT_GAP_NOTE if multi else ''))}</p>",
                 "<h2>Paired comparison against robot-script</h2>"]
        if pc["rows"]:
            body += [_html_table(paired_head(multi), paired_cells(pc["rows"], multi)), f"<p>{esc(PAIRED_NOTE)}</p>",
                     f"<p>{paired_verdict(pc['rows'])}</p>"]
        else:
            body += ["<p>No learned agent shares episodes with a robot-script record, so there is no paired "
                     "comparison.</p>"]
        body += [f"<p>{esc(m)}</p>" for m in pc["mdd"]] + _seed_pairs_html(pc)
        if pc["notes"]:
            body += ["<ul>"] + [f"<li>{esc(m)}</li>" for m in pc["notes"]] + ["</ul>"]
        body += _generalization_html(v2)
        for name, tt, tv2 in t.get("tracks", []):
            tmulti, tpc = len(tv2["splits"]) > 1, tv2["paired"]
            body += [f"<h2>{esc(track_title(name))}</h2>",
                     _html_table(["Category", "Scenario"] + tt["heads"] + ["Arch. gain Δ"], tt["sr"]),
                     _html_table(tv2["overall"]["head"], tv2["overall"]["rows"])]
            if tpc["rows"]:
                body += [_html_table(paired_head(tmulti), paired_cells(tpc["rows"], tmulti)),
                         f"<p>{paired_verdict(tpc['rows'])}</p>"] + _seed_pairs_html(tpc)
            body += _generalization_html(tv2)
            body += [f"<h3>{esc(PARTNERS_TITLE)}</h3>",
                     _html_table(["Partner model", "Episodes"] + tt["heads"], tt["partners"])] + _agreement_html(tt, "h3")
        if t.get("tracks"):
            body += [f"<p>{esc(TRACKS_NOTE)}</p>"]
        body += ["<h2>Completion time Γ (s)</h2>", _html_table(h, t["gamma"]),
                 "<h2>Object tilt rate α̇ (°/s)</h2>", _html_table(h, t["tilt"]),
                 "<h2>Success rate by partner model</h2>",
                 _html_table(["Partner model", "Episodes"] + t["heads"], t["partners"]),
                 "<h2>Success rate by partner model × category</h2>",
                 _html_table(["Partner model", "Category", "Episodes"] + t["heads"], t["partner_cells"]),
                 f"<p>{esc(CELLS_NOTE)}</p>"] + _agreement_html(t) + [
                 "<h2>Team: fluency and human safety</h2>", _html_table(["Metric"] + t["heads"], t["team"])]
    if t["iqm"]:
        body += ["<h2>IQM over training seeds</h2>", _html_table(IQM_HEAD, t["iqm"])]
    if t["abl"]:
        sub = [x for s in t["abl_sids"] for x in (f"{esc(s.split('-')[1])} SR", f"{esc(s.split('-')[1])} Γ (s)")]
        body += ["<h2>Ablations (Table IV layout)</h2>", _html_table(["Variant", "Agent", "Anchors"] + sub, t["abl"])]
    cog = t.get("cognition") or {"rows": [], "notes": []}
    if cog["rows"]:
        body += [f"<h2>{esc(COGNITION_TITLE)}</h2>", _html_table(COGNITION_HEAD, track_cells(cog["rows"], esc)),
                 f"<p>{spans(esc(COGNITION_NOTE))}</p>"] + [f"<p>{esc(m)}</p>" for m in cog["notes"]]
    for m in t.get("crossplay") or []:
        body += [f"<h2>{esc(crossplay.title(m))}</h2>", _html_table(crossplay.head(m), crossplay.cells(m, esc)),
                 f"<p>{esc(crossplay.NOTE)}</p>"]
    if t.get("failures"):
        linked = [[re.sub(r"\[([^\]]*)\]\(([^)]*)\)", r"<a href='\2'>\1</a>", c) for c in row] for row in t["failures"]]
        body += ["<h2>Typical failures (replays)</h2>", _html_table(FAILURES_HEAD[: len(linked[0])], linked),
                 f"<p>{spans(esc(FAILURES_NOTE))}</p>"]
    if t["records"]:
        code = [[re.sub(r"`([^`]*)`", r"<code>\1</code>", c) for c in row] for row in t["records"]]
        body += ["<h2>Records</h2>", _html_table(RECORDS_HEAD, code)]
    rows, versions = t.get("archived", ([], []))
    if rows:
        code = [[re.sub(r"`([^`]*)`", r"<code>\1</code>", c) for c in row] for row in rows]
        body += [f"<h2>Archived: protocol {esc(', '.join(versions))} (not comparable with the rows above)</h2>",
                 _html_table(RECORDS_HEAD, code)]
    if plots:
        body += ["<h2>Plots</h2><div class='plots'>"] + [f"<img src='{esc(p)}' alt='{esc(p)}'>" for p in plots] + ["</div>"]
    for w in board_warnings(rep.shown, rep.behaviour_digest):
        intro = re.sub(r"`([^`]*)`", r"<code>\1</code>", w.intro)
        body += [f"<h2>Warning: {esc(w.title)}</h2><p>{intro}</p><ul>"] + [
            f"<li>{esc(m)}</li>" for m in w.lines] + ["</ul>"]
    if rep.bad:
        body += ["<h2>Invalid records</h2><ul>"] + [f"<li><code>{esc(p)}</code>: {esc(r)}</li>" for p, r in rep.bad] + ["</ul>"]
    style = ("body{font-family:sans-serif;margin:2em;max-width:80em}table{border-collapse:collapse;margin:1em 0}"
             "td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}td:first-child,td:nth-child(2)"
             "{text-align:left}.plots img{max-width:32em;margin:.5em}")
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>hrc-bench leaderboard</title>"
            f"<style>{style}</style></head><body>" + "\n".join(body) + "</body></html>\n")


def render_plots(t: dict, folder: Path) -> list[str]:
    """SR by category (Wilson error bars), Γ and α̇ by scenario, and the performance profile (every split);
    returns paths relative to ``folder``."""
    if not t["ids"]:
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir = folder / "plots"
    out_dir.mkdir(parents=True, exist_ok=True)
    ids, pooled = t["ids"], t["pooled"]
    written = []
    with plt.rc_context({"text.parse_math": False, "text.usetex": False}):  # agent names are plain text
        def bars(groups, value, err, fname, ylabel, title):
            fig, ax = plt.subplots(figsize=(7, 3.6), dpi=100)
            w = 0.8 / max(1, len(ids))
            x = np.arange(len(groups))
            for i, a in enumerate(ids):
                vals, lo, hi = [], [], []
                for g in groups:
                    v, e = value(pooled[a], g), err(pooled[a], g)
                    vals.append(np.nan if v is None else v)
                    lo.append(0 if e is None else e[0])
                    hi.append(0 if e is None else e[1])
                ax.bar(x + (i - (len(ids) - 1) / 2) * w, vals, w, yerr=[lo, hi], capsize=3, label=a)
            ax.set_xticks(x, groups)
            ax.set_ylabel(ylabel)
            ax.set_title(title)
            ax.legend(fontsize=7)
            fig.tight_layout()
            tmp = out_dir / f".{fname}.tmp.png"
            fig.savefig(tmp)
            plt.close(fig)
            tmp.replace(out_dir / fname)
            written.append(f"plots/{fname}")

        cats = [c for c in CATEGORY_ORDER if any(c in pooled[a].categories for a in ids)]

        def cat_sr(p, c):
            a = p.categories.get(c)
            return None if not a else 100 * a["sr"]

        def cat_err(p, c):
            a = p.categories.get(c)
            if not a or not a["sr_ci95"]:
                return None
            return (100 * (a["sr"] - a["sr_ci95"][0]), 100 * (a["sr_ci95"][1] - a["sr"]))

        bars(cats, cat_sr, cat_err, "sr_by_category.png", "SR (%)", "Success rate by category (Wilson 95 %)")
        sids = [s for _, s, _ in t["rows"]]
        short = [s.split("-")[1] for s in sids]

        def by_s(key_m, key_s):
            return (lambda p, g: (p.scenarios.get(sids[short.index(g)]) or {}).get(key_m),
                    lambda p, g: (lambda v: None if v is None else (v, v))(
                        (p.scenarios.get(sids[short.index(g)]) or {}).get(key_s)))

        bars(short, *by_s("gamma_mean", "gamma_std"), "gamma.png", "Γ (s)", "Completion time (mean ± std)")
        carried = [s.split("-")[1] for c, s, _ in t["rows"] if c in stats.CARRIED_CATEGORIES]
        if carried:
            short_c = carried
            bars(short_c, *by_s("tilt_rate_mean", "tilt_rate_std"), "tilt_rate.png", "α̇ (°/s)",
                 "Object tilt rate, carried objects (mean ± std)")
        prof = t.get("v2", {}).get("profiles", {})
        if prof:  # performance profile: share of (seed, scenario) SRs ≥ τ
            taus = np.linspace(0.0, 1.0, 201)
            fig, ax = plt.subplots(figsize=(7, 3.6), dpi=100)
            styles = ["-", "--", ":", "-."]
            for i, (label, vals) in enumerate(prof.items()):
                ax.step(100 * taus, stats.performance_profile(vals, taus), where="pre",
                        label=f"{label} (n={len(vals)})", linestyle=styles[(i // 10) % len(styles)])
            ax.set_xlabel("SR threshold τ (%)")
            ax.set_ylabel("fraction of (seed, scenario) SRs ≥ τ")
            ax.set_title("Performance profile (descriptive)")
            ax.set_ylim(-0.02, 1.02)
            ax.legend(fontsize=7)
            fig.tight_layout()
            tmp = out_dir / ".performance_profile.png.tmp.png"
            fig.savefig(tmp)
            plt.close(fig)
            tmp.replace(out_dir / "performance_profile.png")
            written.append("plots/performance_profile.png")
        for name, tt in [(None, t)] + [(n, tt) for n, tt, _ in t.get("tracks", [])]:
            fname = "agreement.png" if name is None else f"agreement_track{name}.png"
            a = tt.get("agreement")
            if a and agreement.plot(a, out_dir / fname, "Episodes every contestant ends alike"
                                    + ("" if name is None else f", track {name}")
                                    + f" ({t.get('split')}, {len(a.policies)} contestant records)"):
                written.append(f"plots/{fname}")
    return written


def _row_label(r: dict) -> str:
    """How a warning names a record: ``agent-id (anchors)``."""
    return r["agent"]["id"] + f" ({r['anchors']})"


def manifest_mismatches(recs: list[dict]) -> list[tuple[str, dict[str, list[str]]]]:
    """Scenarios whose records were not evaluated on the same episodes: ``[(scenario, {digest: [agent ids]})]``.

    Rows of one table are only comparable when their episodes agree: the same (episode, partner, seed, start
    perturbation) list per scenario. The key is computed from the record's own episodes, so the manifest
    index (which depends on which other scenarios ran in the same call) does not matter. Records of different
    partner splits are never compared with each other (each split is its own set of rows); with several splits
    the scenario is named ``"<scenario> (split <split>)"``."""
    import hashlib
    by_sid: dict[tuple[str, str], dict[str, list[str]]] = {}
    for r in recs:
        per: dict[str, list] = {}
        for e in r["episodes"]:
            per.setdefault(e["scenario_id"], []).append(
                [e["episode"], e["partner_id"], e["seed"], [round(float(v), 9) for v in e["start_perturbation"]]])
        for sid, eps in per.items():
            digest = hashlib.sha256(json.dumps(sorted(eps)).encode()).hexdigest()
            by_sid.setdefault((r["split"], sid), {}).setdefault(digest, []).append(_row_label(r))
    multi = len({split for split, _ in by_sid}) > 1
    return [(f"{sid} (split {split})" if multi else sid, d) for (split, sid), d in sorted(by_sid.items(),
                                                                                           key=lambda kv: kv[0][::-1])
            if len(d) > 1]


def engine_groups(recs: list[dict]) -> dict[str, list[str]]:
    """``{behaviour digest: [agent (anchors) …]}`` over the records; ``"not recorded"`` for records made before
    records carried ``package.behaviour_digest``. Rows are comparable only within one digest: another digest
    means the engine behaved differently on the canonical rollouts (hrc_bench/evaluation/behaviour.py) — its
    simulation, controller, task, partner or cognition code, or the protocol, was different. Digests the
    committed reference lists as ``equivalent`` (the same behaviour on another machine) count as its own."""
    out: dict[str, list[str]] = {}
    for r in recs:
        d = canonical_digest((r.get("package") or {}).get("behaviour_digest"))
        out.setdefault(d or "not recorded", []).append(_row_label(r))
    return {k: sorted(set(v)) for k, v in out.items()}


def engine_warnings(recs: list[dict]) -> list[str]:
    """One line per behaviour digest when the records carry more than one (else none)."""
    groups = engine_groups(recs)
    known = [k for k in groups if k != "not recorded"]
    if len(known) <= 1:
        return []
    return [f"engine {k[:12]}: {', '.join(v)}" for k, v in sorted(groups.items())]


def _mismatch_lines(recs: list[dict]) -> list[str]:
    out = []
    for sid, d in manifest_mismatches(recs):
        groups = "; ".join(f"{', '.join(ids)} [{dg[:8]}]" for dg, ids in d.items())
        out.append(f"{sid}: {groups}")
    return out


def stack_groups(recs: list[dict]) -> dict[str, dict[str, list[str]]]:
    """``{distribution: {version: [agent (anchors) …]}}`` for each of ``records.SIMULATION_STACK`` that the
    records name in more than one version. A record that does not name a distribution (or names it as not
    installed) is not judged for it, as a record without a behaviour digest is not judged for that."""
    out: dict[str, dict[str, list[str]]] = {}
    for dist in rec_mod.SIMULATION_STACK:
        by_version: dict[str, list[str]] = {}
        for r in recs:
            v = (r.get("versions") or {}).get(dist)
            if v not in (None, "None"):
                by_version.setdefault(str(v), []).append(_row_label(r))
        if len(by_version) > 1:
            out[dist] = {v: sorted(set(ids)) for v, ids in sorted(by_version.items())}
    return out


def cpu_warnings(recs: list[dict]) -> list[str]:
    """One line per CPU model when the records were made on more than one (a record made before records named
    the CPU counts as "not recorded"); else none."""
    groups: dict[str, list[str]] = {}
    for r in recs:
        groups.setdefault((r.get("package") or {}).get("cpu") or "not recorded", []).append(_row_label(r))
    return [f"{cpu}: {', '.join(sorted(set(v)))}" for cpu, v in sorted(groups.items())] if len(groups) > 1 else []


def stack_warnings(recs: list[dict]) -> list[str]:
    """One line per simulation-stack distribution whose version differs between records (else none)."""
    return [f"{dist} " + "; ".join(f"{v}: {', '.join(ids)}" for v, ids in by_v.items())
            for dist, by_v in stack_groups(recs).items()]


@dataclass(frozen=True)
class BoardWarning:
    """One warning section of the board: a title, one sentence on what it means, one line per group."""
    title: str
    intro: str
    lines: list[str]


def stale_rows(recs: list[dict], current: str | None) -> list[str]:
    """Rows whose recorded behaviour digest is not ``current`` (the installed engine's): this checkout would
    not reproduce them. Rows without a digest are not judged."""
    if current is None:
        return []
    return sorted({_row_label(r) + f" [{d[:12]}]" for r in recs
                   if (d := (r.get("package") or {}).get("behaviour_digest")) and not same_behaviour(d, current)})


CPU_NOISE = ("the success of 2 episodes (both balance failures became successes), the failure cause of 2 more and "
             "the step count of 22 (on AMD EPYC, 2026-12-17, against the board's record)")
"""What re-evaluating robot-script on another CPU changed (measured; docs/EVALUATION.md)."""


def board_warnings(recs: list[dict], current: str | None = None) -> list[BoardWarning]:
    """Every reason the board's rows may not be comparable, or not reproducible with the installed engine
    (behaviour digest ``current``), each with the rows it concerns; empty when all rows ran the same
    episodes, engine behaviour and simulation stack. Both renderers and the CLI read this."""
    out = [BoardWarning("records this checkout's engine would not reproduce",
                        f"These rows were made with an engine that behaves differently from the installed one "
                        f"(behaviour digest {str(current)[:12]}; `hrc-bench digest`): re-evaluate them before "
                        "comparing them with new rows:", stale_rows(recs, current)),
           BoardWarning("records evaluated on different episodes",
                   "These rows are not directly comparable (different manifest digests):",
                   # a cross-play cell runs one block of the manifest by design and is compared only inside
                   # the cross-play matrix, paired by episode: its episodes are checked against the other cells
                   _mismatch_lines([r for r in recs if not crossplay.is_crossplay(r)])
                   + _mismatch_lines([r for r in recs if crossplay.is_crossplay(r)])),
           BoardWarning("records made with a differently behaving engine",
                   "These rows ran an engine that behaves differently on the canonical rollouts "
                   "(`package.behaviour_digest`: simulation, control, task, partner or cognition code, or the "
                   "protocol; re-evaluate the older rows to compare them):", engine_warnings(recs)),
           BoardWarning("records made with different versions of the simulation stack",
                   "These rows ran on different releases of a package that changes the numbers, not only the API "
                   "(the record's `versions`; install the versions of `constraints.txt` and re-evaluate the "
                   "other rows to compare them):", stack_warnings(recs)),
           BoardWarning("records made on different CPUs",
                   "The same engine plays the last digits of an episode differently on another CPU, and so a few "
                   "outcomes: robot-script's 180 protocol-v1 episodes re-evaluated on another CPU changed "
                   f"{CPU_NOISE} (docs/EVALUATION.md, \"Across machines\"). Paired tests between rows made on "
                   "different CPUs include that noise:", cpu_warnings(recs))]
    return [w for w in out if w.lines]


def render(folder: str | Path = "leaderboard", replays: str | Path | None = None) -> Report:
    """Validate the records under ``folder`` and write ``README.md``, ``index.html`` and ``plots/``;
    ``replays``: a folder of typical-failure replays to link (``FAILURE_REPLAY``; None: none)."""
    folder = Path(folder)
    rep = collect(folder)
    rep.behaviour_digest = rec_mod.installed_behaviour_digest()
    rep.shown, archived = current_protocol([r for _, r in rep.records])
    every, old = _dedupe([r for r in rep.shown if not crossplay.is_crossplay(r)]), {id(r) for r in archived}
    xp = _dedupe([r for r in rep.shown if crossplay.is_crossplay(r) and not is_training_record(r)])  # own agent ids
    evaluated = [r for r in every if not is_training_record(r)]
    by_track = track_groups(every)        # training-split records too: stats_v2 shows them in generalization only
    recs = by_track.pop(None)
    splits = _splits(every)
    primary = splits[0] if splits else None
    t = _tables([r for r in recs if r["split"] == primary])
    t["split"], t["v2"] = primary, stats_v2(recs)
    t["tracks"] = [(name, _tables([r for r in g if r["split"] == primary]), stats_v2(g)) for name, g in by_track.items()]
    for _, tt, _ in t["tracks"]:
        tt["split"] = primary
    t["cognition"] = cognition_track([r for r in recs if not is_training_record(r)], _groups, _seed_order, _order)
    t["crossplay"] = crossplay.matrices(xp + evaluated)
    t["records"] = record_rows([(p, r) for p, r in rep.records if id(r) not in old], kept=every + xp)
    t["archived"] = (record_rows([(p, r) for p, r in rep.records if id(r) in old], kept=_dedupe(archived)),
                     sorted({record_protocol(r) for r in archived}))
    if replays is not None:
        t["failures"] = failure_rows(folder, Path(replays),
                                     _scenario_rows([r for r in recs if r["split"] == primary]))
    plots = render_plots(t, folder)
    rep.readme, rep.html = folder / "README.md", folder / "index.html"
    atomic_write_text(rep.readme, render_markdown(t, rep, plots))
    atomic_write_text(rep.html, render_html(t, rep, plots))
    return rep
