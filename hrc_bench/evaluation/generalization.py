"""Partner generalization (issue #17, item 4): each agent's SR on the partners it trains with and on the test splits.

A learned agent trains beside protocol v2's ``train`` split (per-episode draws, seeds disjoint from the test
splits; hrc_bench/humans/splits.py); ``test-id`` draws new partners from the same ranges and ``test-ood``
from ranges outside them. An evaluation of a checkpoint on the ``train`` split (``hrc-bench evaluate
--protocol v2 --split train``) therefore says how well it plays with partners like those it met, and the gap
to the test splits how much of that it keeps with new ones.

The splits hold different partners, so a raw gap mixes two things: what the agent lost by meeting new
partners, and how hard each split's draws happen to be. robot-script learns nothing, so its own gap measures
the second alone. For a learned agent the table also gives the **gap beyond robot-script's**: its paired ΔSR
against robot-script on ``train`` minus the same on a test split (each ΔSR over the episodes both played;
the two splits resampled on their own, partners then episodes). Zero means it generalizes as well as a
policy that never saw the train partners.

Records on a training split are shown here only: they never enter a ranking, a paired table or a Holm
family of the board (hrc_bench/evaluation/leaderboard.py ``TRAINING_SPLITS``).
"""
from __future__ import annotations

from hrc_bench.evaluation import stats

TRAIN_SPLIT = "train"
TEST_SPLITS = ("test-id", "test-ood")

HEAD = ["Agent", "Train seeds (train / test-id / test-ood)", "SR train (partner-resampling 95 %)",
        "SR test-id", "SR test-ood", "Gap train − test-id (pp, 95 %)", "Gap train − test-ood (pp, 95 %)",
        "Gap beyond robot-script's, train − test-id (pp, 95 %)",
        "Gap beyond robot-script's, train − test-ood (pp, 95 %)"]

NOTE = ("SR on the protocol-v2 train split (the partners' ranges and split a learned agent trains with, new draws "
        "of its seeds) beside the test splits, seeds pooled per split. A gap compares different partners "
        "(unpaired): each split is resampled on its own (partners, then their episodes) and the interval is that "
        "of the differences. robot-script never trains, so its gap is what the splits' draws differ by; a learned "
        "agent's gap beyond robot-script's is its paired ΔSR against robot-script on train minus that on the test "
        "split (0: it keeps on new partners what it gains on the train partners). A gap is shown only where both "
        "splits' records hold the same scenarios. Descriptive, one interval per cell, no test; training-split "
        "records appear in this table only.")


def _pct(v) -> str:
    return f"{100 * v[0]:.1f} [{100 * v[1]:.1f}, {100 * v[2]:.1f}]"


def _signed(v) -> str:
    return f"{100 * v[0]:+.1f} [{100 * v[1]:+.1f}, {100 * v[2]:+.1f}]"


def _seeds(recs: list[dict], seed_order) -> str:
    if not recs:
        return "--"
    return ", ".join("--" if r["agent"].get("train_seed") is None else str(r["agent"]["train_seed"])
                     for r in sorted(recs, key=seed_order))


def _scenarios(recs: list[dict]) -> set[str]:
    return {sid for r in recs for sid in r["aggregates"]["scenarios"]}


def _paired_differences(recs: list[dict], base: dict) -> tuple[list[float], list[str]] | None:
    """Per paired episode of every record in ``recs`` with the baseline record: agent − baseline outcome, and the
    partner; None when a record does not share the baseline's episodes."""
    d, cl = [], []
    try:
        for r in recs:
            for x, b in stats.pair_episodes(r["episodes"], base["episodes"]):
                d.append(float(stats.succeeded(x)) - float(stats.succeeded(b)))
                cl.append(x["partner_id"])
    except ValueError:
        return None
    return d, cl


def table(recs: list[dict], baseline_id: str | None, order, seed_order, esc=str) -> list[list[str]]:
    """Rows (cells as text) for every agent with an oracle-anchor record on the train split, from the
    deduplicated records of every split (the training split's among them); ``baseline_id``: robot-script's
    agent id (None: no gap beyond it); ``order``, ``seed_order``: the board's orderings of agents and of an
    agent's records; ``esc``: escapes record text."""
    by: dict[tuple[str, str], list[dict]] = {}
    for r in recs:
        if r["anchors"] == "oracle":
            by.setdefault((r["agent"]["id"], r["split"]), []).append(r)
    agents = order({a for a, s in by if s == TRAIN_SPLIT})
    base = {s: by.get((baseline_id, s), []) for s in (TRAIN_SPLIT,) + TEST_SPLITS}   # one record each, deduplicated
    rows = []
    for a in agents:
        groups = {s: by.get((a, s), []) for s in (TRAIN_SPLIT,) + TEST_SPLITS}
        arrays = {s: stats.outcomes(g) for s, g in groups.items() if g}
        cells = [esc(a), " / ".join(_seeds(groups[s], seed_order) for s in (TRAIN_SPLIT,) + TEST_SPLITS)]
        cells += [_pct(stats.partner_bootstrap_ci(*arrays[s])) if s in arrays else "--"
                  for s in (TRAIN_SPLIT,) + TEST_SPLITS]
        comparable = {s: s in arrays and _scenarios(groups[s]) == _scenarios(groups[TRAIN_SPLIT]) for s in TEST_SPLITS}
        cells += [_signed(stats.independent_difference_ci(*arrays[TRAIN_SPLIT], *arrays[s])) if comparable[s] else "--"
                  for s in TEST_SPLITS]
        for s in TEST_SPLITS:
            diffs = None
            if a != baseline_id and base[TRAIN_SPLIT] and base[s] and comparable[s]:
                d_train = _paired_differences(groups[TRAIN_SPLIT], base[TRAIN_SPLIT][0])
                d_test = _paired_differences(groups[s], base[s][0])
                if d_train is not None and d_test is not None:
                    diffs = stats.independent_difference_ci(*d_train, *d_test)
            cells.append("--" if diffs is None else _signed(diffs))
        rows.append(cells)
    return rows
