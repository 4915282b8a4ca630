"""``hrc-bench leaderboard``: validate every record under ``leaderboard/`` and render the tables.

Outputs, all regenerated from the records (never edited by hand):

- ``leaderboard/README.md``: Table III layout (category × scenario rows, one column per agent with SR and
  its Wilson 95 % interval, an overall row, and the Arch. gain Δ column = mean SR of the learned agents ÷
  robot-script SR − 1), the Γ and α̇ tables in the same layout, the IQM over training seeds where an agent
  has several, the Table IV ablation layout (records whose anchors are not ``oracle``, next to the same
  agents' oracle rows), one row per record (its SR, Γ, failure causes, git commit and behaviour digest: where
  each pooled figure comes from), and the list of invalid records with path and reason.
- ``leaderboard/index.html`` with ``leaderboard/plots/*.png`` (SR by category with interval error bars,
  Γ and α̇ by scenario).

Main tables use records with ``anchors == "oracle"``, ``split == "test"`` and ``complete == true``. Several
records of one agent id (several training seeds) are pooled: SR over all their episodes, with the Wilson
interval of the pool. If there are two records of the same agent, anchors and training seed, the newest
(``created``) wins. Every text that comes from a record is HTML-escaped (in the Markdown too, where a
``|`` would also break the table).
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
from hrc_bench.evaluation import stats
from hrc_bench.evaluation.log import atomic_write_text

CATEGORY_ORDER = tuple(CATEGORIES)   # the order hrc_bench.scenario defines them in
SCRIPT_PREFIX = "robot-script"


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
        if r["split"] != "test":
            rep.bad.append((rel, f"split is {r['split']!r}; the leaderboard takes test-split records only"))
            continue
        if not r["complete"]:
            rep.bad.append((rel, "incomplete run (not every manifest episode is in the record)"))
            continue
        rep.records.append((rel, r))
    return rep


def _dedupe(recs: list[dict]) -> list[dict]:
    best: dict[tuple, dict] = {}
    for r in recs:
        k = (r["agent"]["id"], r["anchors"], r["agent"].get("train_seed"))
        if k not in best or r["created"] > best[k]["created"]:
            best[k] = r
    return list(best.values())


def _groups(recs: list[dict]) -> dict[tuple[str, str], list[dict]]:
    g: dict[tuple[str, str], list[dict]] = {}
    for r in recs:
        g.setdefault((r["agent"]["id"], r["anchors"]), []).append(r)
    return g


def _order(agent_ids) -> list[str]:
    return sorted(agent_ids, key=lambda a: (not a.startswith(SCRIPT_PREFIX), a))


def _is_learned(group: list[dict]) -> bool:
    return bool(group[0]["agent"].get("learned", not group[0]["agent"]["id"].startswith(SCRIPT_PREFIX)))


@dataclass
class Pooled:
    """Aggregates of one (agent, anchors) group, pooled over its records (training seeds)."""

    scenarios: dict[str, dict]
    categories: dict[str, dict]
    overall: dict
    n_seeds: int
    per_seed_sr: dict  # {train_seed: {scenario: sr}}
    partner_models: dict  # {partner model: aggregate over its episodes, all scenarios}


def pool(group: list[dict]) -> Pooled:
    cats, eps, per_seed, by_model = {}, [], {}, {}
    for r in group:
        cats.update({s: m["category"] for s, m in r["scenarios"].items()})
        eps.extend(r["episodes"])
        per_seed[r["agent"].get("train_seed")] = {s: a["sr"] for s, a in r["aggregates"]["scenarios"].items()}
        for e in r["episodes"]:
            model = (r.get("partners", {}).get(e["partner_id"]) or {}).get("model", "unknown")
            by_model.setdefault(model, []).append(e)
    agg = stats.aggregate_record(eps, cats)
    models = {m: stats.aggregate(v, carried=False) for m, v in sorted(by_model.items())}
    return Pooled(agg["scenarios"], agg["categories"], agg["overall"], len(group), per_seed, models)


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


def _tables(recs: list[dict]) -> dict:
    """Everything the README and the HTML page show, as rows of already-escaped strings."""
    main = _groups([r for r in recs if r["anchors"] == "oracle"])
    ids = _order(a for a, _ in main)
    pooled = {a: pool(main[(a, "oracle")]) for a in ids}
    learned_ids = [a for a in ids if _is_learned(main[(a, "oracle")])]
    rows = _scenario_rows([r for r in recs if r["anchors"] == "oracle"])
    heads = [esc(a) + (f" ({pooled[a].n_seeds} seeds)" if pooled[a].n_seeds > 1 else "") for a in ids]

    def delta(key):
        script = [a for a in ids if a not in learned_ids]
        if not script or not learned_ids:
            return "--"
        s = key(pooled[script[0]])
        ls = [v for v in (key(pooled[a]) for a in learned_ids) if v is not None]
        d = stats.arch_gain(ls, s) if s else None
        return "--" if d is None else f"{100 * d:+.1f} %"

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

    # SR by partner model: where the agents fail (the same test partners for every row)
    models = sorted({m for a in ids for m in pooled[a].partner_models})
    partner_rows = [[esc(m), str(max(pooled[a].partner_models.get(m, {}).get("n", 0) for a in ids))]
                    + [_sr_cell(pooled[a].partner_models.get(m)) for a in ids] for m in models]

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
    return {"ids": ids, "heads": heads, "pooled": pooled, "rows": rows, "sr": sr, "gamma": gamma, "tilt": tilt,
            "partners": partner_rows, "iqm": iqm_rows, "abl": abl_rows, "abl_sids": abl_sids}


IQM_HEAD = ["Agent", "Seeds", "Scenarios", "IQM SR", "Per seed (SR %)"]
RECORDS_HEAD = ["Record", "Agent", "Train seed", "Anchors", "Episodes", "SR", "Γ (s)",
                "Failures: timeout / collision / balance / other", "Commit", "Behaviour"]


def record_rows(records: list[tuple[str, dict]], kept: list[dict]) -> list[list[str]]:
    """One row per record, the provenance of every pooled figure: ``records`` is ``[(path, record)]``, ``kept``
    the records the tables use (:func:`_dedupe`); any other is marked ``(superseded)``: a newer one of the same
    agent, anchors and training seed replaces it.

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
                     "--" if seed is None else esc(seed), esc(r["anchors"]), str(o["n"]), _sr_cell(o),
                     _ms_cell(o["gamma_mean"], o["gamma_std"]), " / ".join(map(str, causes)), esc(commit),
                     esc((pkg.get("behaviour_digest") or "--")[:12])])
    return rows


def _md_table(head: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def render_markdown(t: dict, rep: Report, plots: list[str]) -> str:
    h = ["Category", "Scenario"] + t["heads"]
    parts = ["# hrc-bench leaderboard", "",
             "Generated by `hrc-bench leaderboard` from the result records in this folder "
             "(schema: [`schema.json`](schema.json); protocol: `docs/EVALUATION.md`). Do not edit by hand.", "",
             f"{len(rep.records)} valid record(s); test-split partners; oracle anchors unless stated.", ""]
    if not t["ids"]:
        parts += ["No valid records with oracle anchors yet.", ""]
    else:
        parts += ["## Success rate (SR %, Wilson 95 % interval) — layout of the paper's Table III", "",
                  _md_table(h + ["Arch. gain Δ"], t["sr"]), "",
                  "Δ = mean SR of the learned agents ÷ robot-script SR − 1. Errors count as failures.", "",
                  "## Completion time Γ (s, mean ± std over successful episodes)", "", _md_table(h, t["gamma"]), "",
                  "## Object tilt rate α̇ (°/s, mean ± std over successful episodes; carried objects only)", "",
                  _md_table(h, t["tilt"]), "",
                  "## Success rate by partner model (SR %, Wilson 95 % interval, all scenarios pooled)", "",
                  _md_table(["Partner model", "Episodes"] + t["heads"], t["partners"]), ""]
    if t["iqm"]:
        parts += ["## IQM over training seeds (SR %, stratified bootstrap 95 % interval)", "",
                  _md_table(IQM_HEAD, t["iqm"]), "",
                  "Per seed: the seed's SR averaged over the common scenarios.", ""]
    if t["abl"]:
        sub = [x for s in t["abl_sids"] for x in (f"{esc(s.split('-')[1])} SR", f"{esc(s.split('-')[1])} Γ (s)")]
        parts += ["## Ablations — layout of the paper's Table IV", "",
                  _md_table(["Variant", "Agent", "Anchors"] + sub, t["abl"]), ""]
    if t["records"]:
        parts += ["## Records", "", "Every valid record, one row each: the tables above pool an agent's training "
                  "seeds, and a newer record of the same agent, anchors and seed replaces an older one.", "",
                  _md_table(RECORDS_HEAD, t["records"]), ""]
    if plots:
        parts += ["## Plots", ""] + [f"![{esc(p)}]({esc(p)})" for p in plots] + [""]
    with_errors = [(p, r) for p, r in rep.records if r["aggregates"]["overall"]["n_error"]]
    if with_errors:
        parts += ["Records with episodes that ended in an error (counted as failures):", ""]
        parts += [f"- `{esc(p)}`: {r['aggregates']['overall']['n_error']} of {r['aggregates']['overall']['n']}"
                  for p, r in with_errors] + [""]
    for w in board_warnings([r for _, r in rep.records], rep.behaviour_digest):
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


def render_html(t: dict, rep: Report, plots: list[str]) -> str:
    h = ["Category", "Scenario"] + t["heads"]
    body = [f"<h1>hrc-bench leaderboard</h1><p>{len(rep.records)} valid record(s); test-split partners; "
            "oracle anchors unless stated.</p>"]
    if t["ids"]:
        body += ["<h2>Success rate (SR %, Wilson 95 % interval)</h2>", _html_table(h + ["Arch. gain Δ"], t["sr"]),
                 "<p>Δ = mean SR of the learned agents ÷ robot-script SR − 1.</p>",
                 "<h2>Completion time Γ (s)</h2>", _html_table(h, t["gamma"]),
                 "<h2>Object tilt rate α̇ (°/s)</h2>", _html_table(h, t["tilt"]),
                 "<h2>Success rate by partner model</h2>",
                 _html_table(["Partner model", "Episodes"] + t["heads"], t["partners"])]
    if t["iqm"]:
        body += ["<h2>IQM over training seeds</h2>", _html_table(IQM_HEAD, t["iqm"])]
    if t["abl"]:
        sub = [x for s in t["abl_sids"] for x in (f"{esc(s.split('-')[1])} SR", f"{esc(s.split('-')[1])} Γ (s)")]
        body += ["<h2>Ablations (Table IV layout)</h2>", _html_table(["Variant", "Agent", "Anchors"] + sub, t["abl"])]
    if t["records"]:
        code = [[re.sub(r"`([^`]*)`", r"<code>\1</code>", c) for c in row] for row in t["records"]]
        body += ["<h2>Records</h2>", _html_table(RECORDS_HEAD, code)]
    if plots:
        body += ["<h2>Plots</h2><div class='plots'>"] + [f"<img src='{esc(p)}' alt='{esc(p)}'>" for p in plots] + ["</div>"]
    for w in board_warnings([r for _, r in rep.records], rep.behaviour_digest):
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
    """SR by category (Wilson error bars), Γ and α̇ by scenario; returns paths relative to ``folder``."""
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
    return written


def _row_label(r: dict) -> str:
    """How a warning names a record: ``agent-id (anchors)``."""
    return r["agent"]["id"] + f" ({r['anchors']})"


def manifest_mismatches(recs: list[dict]) -> list[tuple[str, dict[str, list[str]]]]:
    """Scenarios whose records were not evaluated on the same episodes: ``[(scenario, {digest: [agent ids]})]``.

    Rows of one table are only comparable when their episodes agree: the same (episode, partner, seed, start
    perturbation) list per scenario. The key is computed from the record's own episodes, so the manifest
    index (which depends on which other scenarios ran in the same call) does not matter."""
    import hashlib
    by_sid: dict[str, dict[str, list[str]]] = {}
    for r in recs:
        per: dict[str, list] = {}
        for e in r["episodes"]:
            per.setdefault(e["scenario_id"], []).append(
                [e["episode"], e["partner_id"], e["seed"], [round(float(v), 9) for v in e["start_perturbation"]]])
        for sid, eps in per.items():
            digest = hashlib.sha256(json.dumps(sorted(eps)).encode()).hexdigest()
            by_sid.setdefault(sid, {}).setdefault(digest, []).append(_row_label(r))
    return [(sid, d) for sid, d in sorted(by_sid.items()) if len(d) > 1]


def engine_groups(recs: list[dict]) -> dict[str, list[str]]:
    """``{behaviour digest: [agent (anchors) …]}`` over the records; ``"not recorded"`` for records made before
    records carried ``package.behaviour_digest``. Rows are comparable only within one digest: another digest
    means the engine behaved differently on the canonical rollouts (hrc_bench/evaluation/behaviour.py) — its
    simulation, controller, task, partner or cognition code, or the protocol, was different."""
    out: dict[str, list[str]] = {}
    for r in recs:
        out.setdefault((r.get("package") or {}).get("behaviour_digest") or "not recorded", []).append(_row_label(r))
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
                   if (d := (r.get("package") or {}).get("behaviour_digest")) and d != current})


def board_warnings(recs: list[dict], current: str | None = None) -> list[BoardWarning]:
    """Every reason the board's rows may not be comparable, or not reproducible with the installed engine
    (behaviour digest ``current``), each with the rows it concerns; empty when all rows ran the same
    episodes, engine behaviour and simulation stack. Both renderers and the CLI read this."""
    out = [BoardWarning("records this checkout's engine would not reproduce",
                        f"These rows were made with an engine that behaves differently from the installed one "
                        f"(behaviour digest {str(current)[:12]}; `hrc-bench digest`): re-evaluate them before "
                        "comparing them with new rows:", stale_rows(recs, current)),
           BoardWarning("records evaluated on different episodes",
                   "These rows are not directly comparable (different manifest digests):", _mismatch_lines(recs)),
           BoardWarning("records made with a differently behaving engine",
                   "These rows ran an engine that behaves differently on the canonical rollouts "
                   "(`package.behaviour_digest`: simulation, control, task, partner or cognition code, or the "
                   "protocol; re-evaluate the older rows to compare them):", engine_warnings(recs)),
           BoardWarning("records made with different versions of the simulation stack",
                   "These rows ran on different releases of a package that changes the numbers, not only the API "
                   "(the record's `versions`; install the versions of `constraints.txt` and re-evaluate the "
                   "other rows to compare them):", stack_warnings(recs))]
    return [w for w in out if w.lines]


def render(folder: str | Path = "leaderboard") -> Report:
    """Validate the records under ``folder`` and write ``README.md``, ``index.html`` and ``plots/``."""
    folder = Path(folder)
    rep = collect(folder)
    rep.behaviour_digest = rec_mod.installed_behaviour_digest()
    recs = _dedupe([r for _, r in rep.records])
    t = _tables(recs)
    t["records"] = record_rows(rep.records, kept=recs)
    plots = render_plots(t, folder)
    rep.readme, rep.html = folder / "README.md", folder / "index.html"
    atomic_write_text(rep.readme, render_markdown(t, rep, plots))
    atomic_write_text(rep.html, render_html(t, rep, plots))
    return rep
