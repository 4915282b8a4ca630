"""How much the policy decides: on one split's shared episodes, how many end alike for every contestant.

A benchmark ranks policies only through the episodes they end differently. Protocol v1's board had 135 of
its 180 episodes end the same for all 19 policies (drifters lost by all, hesitant and fatigued partners won
by all): the partner model decided them. This table counts, per partner model and overall, over the
episodes every contestant record of a board section played (same manifest: ``stats.EPISODE_KEY``):

- **all win / all lose**: episodes every contestant record (each training seed is one policy) won / lost;
- **differ**: the rest, the episodes on which the policy made a difference somewhere on the board;
- **mean pairwise discordance**: the share of episodes on which two contestant records differ, averaged over
  all pairs of records. The unanimous counts shrink as records are added; this share does not depend on how
  many there are, so it compares boards of different sizes;
- **lost by all, won by a reference**: of the episodes every contestant lost, those a reference row (the
  privileged reference, which may read the partner's state) won: headroom no contestant reaches yet.

Descriptive, no test. Records on other manifests than the section's first contestant's (robot-script's
where there is one) are left out and named.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from itertools import combinations

from hrc_bench.evaluation import stats

HEAD = ["Partner model", "Episodes", "All win", "All lose", "Differ", "Mean pairwise discordance (%)",
        "Lost by all, won by a reference"]

NOTE = ("Over the episodes every contestant record of this section played (each training seed is one policy; "
        "reference rows are not contestants). All win / all lose: episodes every contestant record won / lost, "
        "decided by the partner draw as far as this board can tell; differ: the rest. Mean pairwise discordance: "
        "the share of episodes on which two contestant records differ, averaged over every pair of records (it "
        "does not shrink as records are added, the unanimous counts do). Lost by all, won by a reference: "
        "headroom no contestant reaches yet. Descriptive, no test.")


@dataclass
class Agreement:
    """The table's content: ``rows`` (cells as text, the overall row last), ``policies`` (the contestant records'
    labels, in board order), ``references`` (the reference records' labels), ``left_out`` (labels of records on
    another manifest), ``episodes`` (episodes in the table)."""
    rows: list[list[str]] = field(default_factory=list)
    policies: list[str] = field(default_factory=list)
    references: list[str] = field(default_factory=list)
    left_out: list[str] = field(default_factory=list)
    episodes: int = 0
    counts: dict = field(default_factory=dict)
    """``{partner model (and "overall"): (episodes, all win, all lose, differ, mean pairwise discordance as a
    share, lost by all and won by a reference)}``, the numbers behind ``rows``."""


def label(r: dict) -> str:
    """A record's name in the table's notes: agent id, and its training seed where it has one."""
    s = r["agent"].get("train_seed")
    return r["agent"]["id"] + ("" if s is None else f" seed {s}")


def _outcomes(r: dict) -> dict[tuple, bool]:
    return {stats.episode_key(e): stats.succeeded(e) for e in r["episodes"]}


def _model(r: dict, e: dict) -> str:
    return e.get("partner_model") or (r.get("partners", {}).get(e["partner_id"]) or {}).get("model", "unknown")


def _count(keys: list[tuple], won: list[dict[tuple, bool]], ref: list[dict[tuple, bool]]) -> list[int | float]:
    """[episodes, all win, all lose, differ, mean pairwise discordance (share), lost by all & won by a reference]."""
    n = len(keys)
    all_win = sum(all(w[k] for w in won) for k in keys)
    lost = [k for k in keys if not any(w[k] for w in won)]
    pairs = list(combinations(won, 2))
    disc = (sum(sum(a[k] != b[k] for k in keys) for a, b in pairs) / (len(pairs) * n)) if pairs and n else float("nan")
    headroom = sum(any(r.get(k, False) for r in ref) for k in lost)
    return [n, all_win, len(lost), n - all_win - len(lost), disc, headroom]


def table(contestants: list[dict], references: list[dict], esc=str) -> Agreement:
    """The agreement table of one board section: ``contestants`` and ``references`` are its records of one
    split (deduplicated, oracle anchors), contestants in board order (robot-script first); ``esc`` escapes
    record text. Empty (no rows) with fewer than two contestant records on one manifest."""
    out = Agreement()
    if not contestants:
        return out
    outcome = {id(r): _outcomes(r) for r in contestants + references}     # once per record
    base = set(outcome[id(contestants[0])])
    same = [r for r in contestants if set(outcome[id(r)]) == base]
    refs = [r for r in references if base <= set(outcome[id(r)])]
    kept = {id(r) for r in same + refs}
    out.left_out = [esc(label(r)) for r in contestants + references if id(r) not in kept]
    if len(same) < 2:
        return out
    won, ref = [outcome[id(r)] for r in same], [outcome[id(r)] for r in refs]
    models = {stats.episode_key(e): _model(same[0], e) for e in same[0]["episodes"]}
    keys = sorted(base)
    fmt = lambda name, c: [esc(name), str(c[0]), str(c[1]), str(c[2]), str(c[3]),
                           "--" if c[4] != c[4] else f"{100 * c[4]:.1f}", str(c[5]) if refs else "--"]
    for m in sorted(set(models.values())):
        out.counts[m] = tuple(_count([k for k in keys if models[k] == m], won, ref))
        out.rows.append(fmt(m, out.counts[m]))
    out.counts["overall"] = tuple(_count(keys, won, ref))
    out.rows.append(fmt("**Overall**", out.counts["overall"]))
    out.policies, out.references, out.episodes = [esc(label(r)) for r in same], [esc(label(r)) for r in refs], len(keys)
    return out


def summary(a: Agreement) -> str:
    """One sentence under the table: how many records, which references, and what was left out."""
    s = (f"{len(a.policies)} contestant records on {a.episodes} shared episodes ({', '.join(a.policies)})"
         + (f"; reference: {', '.join(a.references)}" if a.references else "; no reference record") + ".")
    return s + (f" Left out (another manifest): {', '.join(a.left_out)}." if a.left_out else "")


def plot(a: Agreement, path, title: str) -> bool:
    """A horizontal stacked bar per partner model (and overall), in shares of its episodes: every contestant
    record won, they differ, every record lost (the part of it a reference won hatched); written to ``path``
    (PNG). False (nothing written) when the table is empty."""
    if not a.counts:
        return False
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = [m for m in a.counts if m != "overall"] + ["overall"]
    c = {m: a.counts[m] for m in names}
    share = lambda i: [100 * c[m][i] / c[m][0] for m in names]
    won, lost, differ = share(1), share(2), share(3)
    ref = [100 * c[m][5] / c[m][0] for m in names]
    y = range(len(names))[::-1]
    with plt.rc_context({"text.parse_math": False, "text.usetex": False}):
        fig, ax = plt.subplots(figsize=(7, 0.45 * len(names) + 1.2), dpi=100)
        ax.barh(y, won, color="#4c9a5b", label="every contestant record won")
        ax.barh(y, differ, left=won, color="#bbbbbb", label="records differ")
        left = [w + d for w, d in zip(won, differ)]
        ax.barh(y, lost, left=left, color="#c0504d", label="every record lost")
        if a.references:
            ax.barh(y, ref, left=left, color="none", edgecolor="#5a1a18", hatch="//", linewidth=0,
                    label="... of which a reference won")
        ax.set_yticks(list(y), [f"{m} (n={c[m][0]})" for m in names])
        ax.set_xlabel("share of the shared episodes (%)")
        ax.set_xlim(0, 100)
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.12), ncol=2, frameon=False)
        fig.tight_layout()
        tmp = path.with_name(f".{path.name}.tmp.png")
        fig.savefig(tmp)
        plt.close(fig)
        tmp.replace(path)
    return True
