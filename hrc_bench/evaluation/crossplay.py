"""The cross-play matrix: each learned G1 beside every learned human, and beside the scripted test partners.

A cross-play record is an evaluation of the ``crossplay`` agent (hrc_bench_agents/crossplay.py): its
``agent.config["crossplay"]`` names the run whose G1 acted and the run whose learned human acted. Per split and
training track, the matrix has one row per G1 source and one column per human source (the diagonal, the same
run on both sides, is self-play), and a last column with the G1 source's own record against the scripted
partners of that split, restricted to the cross-play episodes (matched by ``stats.EPISODE_KEY``: the same
scenarios, starts and seeds). Each cell: SR with its Wilson 95 % interval, episodes as independent (a learned
human is one partner, so there are no partners to resample), and the episode count. Per row, self-play against
the scripted partners on the same episodes: the discordant pairs and the exact McNemar p, Holm-adjusted over
the rows: what self-play training costs, or gains, against partners the G1 never trained with.

Cross-play records are kept out of every other table of the board (:func:`is_crossplay`).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from hrc_bench.evaluation import stats

SCRIPTED = "scripted partners (same episodes)"
NOTE = ("Rows: the run whose learned G1 acted; columns: the run whose learned human acted (the diagonal is "
        "self-play), then the G1's own record with the split's scripted partners on the same episodes (scenario, "
        "start, seed). Cells: SR % [Wilson 95 %, episodes as independent] (episodes). Self-play vs scripted: the "
        "row's self-play and scripted outcomes paired episode by episode; b: won with its own human and lost with "
        "the scripted partner, c the reverse; exact McNemar p, Holm-adjusted over the rows.")


def is_crossplay(rec: dict) -> bool:
    """Whether ``rec`` is a cross-play evaluation (an agent that names its two sources in ``config``)."""
    return isinstance((rec["agent"].get("config") or {}).get("crossplay"), dict)


def source_label(src: dict) -> str:
    """``<agent>-s<train seed>``: how the board names one side of a pair (``config["crossplay"][side]``)."""
    return f"{src['agent']}-s{src['train_seed']}"


@dataclass
class Matrix:
    split: str
    track: str | None
    rows: list[str]                                   #: G1 sources
    cols: list[str]                                   #: human sources
    cells: dict[tuple[str, str], tuple[int, int]] = field(default_factory=dict)   #: (row, col) → (successes, n)
    self_vs_scripted: dict[str, stats.McNemar] = field(default_factory=dict)
    p_holm: dict[str, float] = field(default_factory=dict)


def _scripted(rec: dict, recs: list[dict]) -> dict | None:
    """The G1 source's own record of the same split, anchors and track: its agent and train seed, and its very
    checkpoint where both name a SHA-256 (a board row retrained with another recipe is another G1), or None."""
    src = rec["agent"]["config"]["crossplay"]["g1"]
    for r in recs:
        a = r["agent"]
        shas = (a.get("checkpoint_sha256"), src.get("checkpoint_sha256"))
        if (not is_crossplay(r) and a["name"] == src["agent"] and a.get("train_seed") == src["train_seed"]
                and a.get("track") == rec["agent"].get("track") and r["split"] == rec["split"]
                and r["anchors"] == rec["anchors"] and (None in shas or shas[0] == shas[1])):
            return r
    return None


def matrices(recs: list[dict]) -> list[Matrix]:
    """One :class:`Matrix` per (split, track) that has cross-play records among ``recs`` (deduplicated records
    of one protocol; the rest supply the scripted column)."""
    out = []
    xp = [r for r in recs if is_crossplay(r)]
    for split, track in sorted({(r["split"], r["agent"].get("track")) for r in xp}, key=lambda k: (k[0], str(k[1]))):
        mine = [r for r in xp if r["split"] == split and r["agent"].get("track") == track]
        src = [(r, *(source_label(r["agent"]["config"]["crossplay"][side]) for side in ("g1", "human")))
               for r in mine]
        m = Matrix(split, track, sorted({g for _, g, _ in src}), sorted({h for _, _, h in src}))
        for r, g, h in src:
            y = [stats.succeeded(e) for e in r["episodes"]]
            m.cells[(g, h)] = (int(sum(y)), len(y))
            scripted = _scripted(r, recs)
            if scripted is None:
                continue
            try:
                pairs = stats.pair_within(r["episodes"], scripted["episodes"])
            except ValueError:
                continue                              # the G1's record does not hold these episodes
            s = [stats.succeeded(b) for _, b in pairs]
            m.cells.setdefault((g, SCRIPTED), (int(sum(s)), len(s)))
            if g == h:
                m.self_vs_scripted[g] = stats.mcnemar_exact([stats.succeeded(a) for a, _ in pairs],
                                                            [stats.succeeded(b) for _, b in pairs])
        names = list(m.self_vs_scripted)
        m.p_holm = dict(zip(names, stats.holm([m.self_vs_scripted[n].p for n in names])))
        out.append(m)
    return out


def _cell(v: tuple[int, int] | None) -> str:
    if v is None:
        return "--"
    k, n = v
    lo, hi = stats.wilson_interval(k, n)
    return f"{100 * k / n:.1f} [{100 * lo:.1f}, {100 * hi:.1f}] ({n})"


def title(m: Matrix) -> str:
    return f"Cross-play, split {m.split}, " + (f"track {m.track}" if m.track else "outside any track")


def head(m: Matrix) -> list[str]:
    return ["G1 from \\ human from"] + m.cols + [SCRIPTED, "self-play vs scripted: b / c", "McNemar p (exact)",
                                                 "Holm p"]


def cells(m: Matrix, esc) -> list[list[str]]:
    """The matrix as table cells (escaped with ``esc``); a diagonal cell is marked self-play."""
    rows = []
    for g in m.rows:
        row = [esc(g)] + [esc(_cell(m.cells.get((g, h))) + (" self-play" if g == h and (g, h) in m.cells else ""))
                          for h in m.cols]
        row.append(esc(_cell(m.cells.get((g, SCRIPTED)))))
        mc = m.self_vs_scripted.get(g)
        row += ([f"{mc.b} / {mc.c}", f"{mc.p:.3g}", f"{m.p_holm[g]:.3g}"] if mc else ["--"] * 3)
        rows.append(row)
    return rows
