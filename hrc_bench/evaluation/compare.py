"""``hrc-bench compare A B [C …]``: one record against others, paired episode by episode.

The board pairs every learned agent with robot-script; a researcher also asks "did my change help?": a new
checkpoint against the previous one, one recipe against another, a plugin against any row of the board. This
answers it with the board's statistics (evaluation/stats.py) on the episodes the two records share:

* per comparison (A against B): pairs n, SR of each side with its Wilson 95 % interval, the discordant pairs
  b (A won, B lost) and c (A lost, B won), ΔSR = SR_A − SR_B with its paired partner-resampling 95 % interval,
  the exact McNemar p and, when A is compared with several records, Holm's adjustment over them (one family);
* per scenario (``by_scenario``): the same counts, descriptive (no test: 63 pairs detect little).

A may be several records of one agent id, their paths joined by commas (its training seeds): they are pooled as
the board pools seeds, every seed's pairs with B stacked (B's episode reused once per seed), and the comparison
adds P(improvement) over A's seeds (stats.probability_of_improvement, per scenario on the paired episodes) and
a seed-level test, Student's t over the seeds' own ΔSRs (stats.seed_level_test: the seed as the unit).

Records are paired on their shared episodes (:func:`shared_pairs`): the same manifest (split, protocol,
episodes per scenario, base seed), or one record's episodes all among the other's (a curve's 63-episode block
against a full 567-episode record: the 63 are paired); otherwise a typed error says how many episodes have
no match. Two records of
different behaviour digests are paired but flagged, as the board flags them.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

from hrc_bench.errors import ResultFileError
from hrc_bench.evaluation import stats


@dataclass
class Side:
    """One side of a comparison: where it came from, its agent id, training seed and behaviour digest; a pooled
    A (several records) has train_seed None and its records' seeds in ``pooled_seeds``."""
    path: str
    agent: str
    train_seed: int | None
    behaviour_digest: str | None
    pooled_seeds: list[int | None] | None = None


@dataclass
class Counts:
    """Paired counts of one comparison or one scenario. sr_a/sr_b: fractions; b, c: discordant pairs."""
    n: int
    sr_a: float
    sr_b: float
    b: int
    c: int


@dataclass
class Comparison:
    """A against B. wilson_a/_b: 95 % intervals of each SR; delta: (ΔSR, low, high), fractions, paired
    partner-resampling interval; p: exact McNemar; p_holm: over the comparisons of one call;
    same_behaviour: whether the two records' engines behave alike (else the pairing compares engines too);
    poi: P(improvement) of a pooled A's seeds over B, per scenario then averaged (None for one record);
    seed_test: Student's t over a pooled A's per-seed ΔSRs (stats.seed_level_test; None for one record)."""
    a: Side
    b: Side
    overall: Counts
    wilson_a: tuple[float, float]
    wilson_b: tuple[float, float]
    delta: tuple[float, float, float]
    p: float
    p_holm: float
    same_behaviour: bool
    by_scenario: dict[str, Counts] = field(default_factory=dict)
    poi: float | None = None
    seed_test: stats.SeedTest | None = None

    def to_dict(self) -> dict:
        return asdict(self)


def load_record(path: str | Path) -> dict:
    """A record from a run folder of ``hrc-bench evaluate`` or a record file (validated: records.load)."""
    from hrc_bench.evaluation.records import load

    p = Path(path)
    p = p / "result.json" if p.is_dir() else p
    if not p.is_file():
        raise ResultFileError(f"{path}: no record here (a run folder of hrc-bench evaluate or its result.json)")
    return load(p)


def _side(path, rec: dict) -> Side:
    return Side(str(path), rec["agent"]["id"], rec["agent"].get("train_seed"),
                (rec.get("package") or {}).get("behaviour_digest"))


def _counts(po: stats.PairedOutcomes) -> Counts:
    return Counts(po.mc.n, po.sr_a, po.sr_b, po.mc.b, po.mc.c)


def shared_pairs(a_eps: list[dict], b_eps: list[dict]) -> list[tuple[dict, dict]]:
    """A's episodes paired with B's: the same manifest, or one record's episodes all within the other's (a
    63-episode block against a full record); ValueError when neither holds."""
    keys_a, keys_b = ({stats.episode_key(e) for e in eps} for eps in (a_eps, b_eps))
    if keys_a < keys_b:
        return stats.pair_within(a_eps, b_eps)
    if keys_b < keys_a:
        return [(x, y) for y, x in stats.pair_within(b_eps, a_eps)]
    return stats.pair_episodes(a_eps, b_eps)


def _load_a(a_path) -> list[tuple[str, dict]]:
    """A's records: one path, or several of one agent id joined by commas (module docstring)."""
    paths = [p for p in str(a_path).split(",") if p]
    recs = [(p, load_record(p)) for p in paths]
    ids = sorted({r["agent"]["id"] for _, r in recs})
    if len(ids) > 1:
        raise ResultFileError(f"{a_path}: a pooled A needs records of one agent id (its training seeds), got {ids}")
    return recs


def _pairs(a_path, a_rec: dict, bp, b_rec: dict) -> list[tuple[dict, dict]]:
    try:
        return shared_pairs(a_rec["episodes"], b_rec["episodes"])
    except ValueError as exc:
        raise ResultFileError(f"{a_path} against {bp}: {exc}") from exc


def _scenario_srs(pairs: list[tuple[dict, dict]], sids: list[str], side: int) -> list[float]:
    return [float(sum(stats.succeeded(pr[side]) for pr in pairs if pr[0]["scenario_id"] == s))
            / sum(1 for pr in pairs if pr[0]["scenario_id"] == s) for s in sids]


def compare(a_path, b_paths, by_scenario: bool = True) -> list[Comparison]:
    """Record ``a_path`` (or a comma-joined list of one agent's records, pooled) against each of ``b_paths``
    (module docstring); ResultFileError when a record is unreadable, a pooled A mixes agent ids, or two records
    do not share a manifest."""
    from hrc_bench.evaluation.behaviour import same_behaviour

    if not b_paths:
        raise ResultFileError("compare needs a record A and at least one record B to pair it with")
    a_recs = _load_a(a_path)
    pooled = len(a_recs) > 1
    sa = _side(a_path, a_recs[0][1])
    if pooled:
        sa.train_seed, sa.pooled_seeds = None, [r["agent"].get("train_seed") for _, r in a_recs]
        if not all(same_behaviour(sa.behaviour_digest, _side(p, r).behaviour_digest) for p, r in a_recs[1:]):
            sa.behaviour_digest = None      # A's seeds come from differently behaving engines: flagged below
    out = []
    for bp in b_paths:
        b_rec = load_record(bp)
        per_seed = [_pairs(p, r, bp, b_rec) for p, r in a_recs]
        pairs = [pr for ps in per_seed for pr in ps]
        po = stats.paired_outcomes(pairs)
        sb = _side(bp, b_rec)
        sids = sorted({x["scenario_id"] for x, _ in pairs})
        per = {}
        if by_scenario:
            for sid in sids:
                per[sid] = _counts(stats.paired_outcomes([pr for pr in pairs if pr[0]["scenario_id"] == sid],
                                                         interval=False))
        poi = seed_test = None
        if pooled:
            if any({x["scenario_id"] for x, _ in ps} != set(sids) for ps in per_seed):
                raise ResultFileError(f"{a_path} against {bp}: the pooled records do not cover the same scenarios")
            poi = stats.probability_of_improvement([_scenario_srs(ps, sids, 0) for ps in per_seed],
                                                   [_scenario_srs(per_seed[0], sids, 1)])
            seed_test = stats.seed_level_test([(o := stats.paired_outcomes(ps, interval=False)).sr_a - o.sr_b
                                               for ps in per_seed])
        out.append(Comparison(
            sa, sb, _counts(po), stats.wilson_interval(po.wins_a, po.mc.n), stats.wilson_interval(po.wins_b, po.mc.n),
            po.delta, po.mc.p, float("nan"), same_behaviour(sa.behaviour_digest, sb.behaviour_digest), per, poi,
            seed_test))
    for c, adj in zip(out, stats.holm([c.p for c in out])):
        c.p_holm = adj
    return out


def _name(s: Side) -> str:
    if s.pooled_seeds is not None:
        return s.agent + " seeds " + ", ".join("--" if x is None else str(x) for x in s.pooled_seeds) + " (pooled)"
    return s.agent + ("" if s.train_seed is None else f" seed {s.train_seed}")


def format_comparisons(comps: list[Comparison]) -> str:
    """The comparisons as text: one line each, then each one's per-scenario counts."""
    lines = []
    for c in comps:
        o = c.overall
        d, lo, hi = (100 * v for v in c.delta)
        na, nb = _name(c.a), _name(c.b)
        if na == nb:                      # two runs of one agent id and seed (two recipes): name the records
            na, nb = f"{na} ({c.a.path})", f"{nb} ({c.b.path})"
        lines.append(
            f"{na} vs {nb}: {o.n} paired episodes; "
            f"SR {100 * o.sr_a:.1f} % [{100 * c.wilson_a[0]:.1f}, {100 * c.wilson_a[1]:.1f}] vs "
            f"{100 * o.sr_b:.1f} % [{100 * c.wilson_b[0]:.1f}, {100 * c.wilson_b[1]:.1f}]; b/c {o.b}/{o.c}; "
            f"ΔSR {d:+.1f} pp [{lo:+.1f}, {hi:+.1f}] (paired, partner-resampling 95 %); "
            f"McNemar p {c.p:.3g}" + (f", Holm p {c.p_holm:.3g} over {len(comps)}" if len(comps) > 1 else "")
            + ("" if c.poi is None else f"; P(improvement) {c.poi:.2f} over {len(c.a.pooled_seeds)} seeds")
            + ("" if c.seed_test is None else f"; seed-level t {c.seed_test.t:.2f}, p {c.seed_test.p:.3g} "
               f"({c.seed_test.df} df; the seed as the unit)"))
        if not c.same_behaviour:
            lines.append(f"  warning: the records' behaviour digests differ ({(c.a.behaviour_digest or '--')[:12]} "
                         f"vs {(c.b.behaviour_digest or '--')[:12]}): the pairs compare engines as well as agents")
        for sid, s in c.by_scenario.items():
            lines.append(f"  {sid}: {s.n} pairs, SR {100 * s.sr_a:.1f} vs {100 * s.sr_b:.1f} %, b/c {s.b}/{s.c}")
    return "\n".join(lines)
