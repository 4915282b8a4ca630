"""Statistics of the benchmark: scipy where scipy has the method, a few documented lines where it does not.

- SR: successes / episodes, with a Wilson score 95 % interval (``scipy.stats.binomtest(k, n)
  .proportion_ci(method="wilson")``). Episodes that ended in an error count as failures.
- Γ (completion time, s) and α̇ (mean |dα/dt| of the object's tilt, °/s): mean ± sample std (ddof=1) over
  the *successful* episodes; a completion time only exists for a completed task, and averaging α̇ over the
  same episodes keeps the two comparable. α̇ is reported for carrying categories (SCT, SLH) only; for OSP
  (a pushed cart) it is None and the tables show "--".
- Failure breakdown: episodes per cause (``hrc_bench.task.metrics.FAILURES`` plus ``"error"``).
- Arch. gain Δ (paper Table III): mean SR of the learned agents ÷ robot-script SR − 1.
- IQM over training seeds: the interquartile mean (``scipy.stats.trim_mean(x, 0.25)``) of all
  (seed, scenario) success rates, with a *stratified* bootstrap interval: ``scipy.stats.bootstrap`` gets one
  sample per scenario (that scenario's per-seed SRs) with ``paired=False``, so it resamples seeds
  independently within each scenario, and the statistic pools the resampled scenarios into one IQM
  (percentile method, 95 %, 2000 resamples, fixed rng) — the stratified bootstrap of Agarwal et al. 2021.

Statistics v2 — comparisons. Every agent plays the same manifest, and outcomes are strongly clustered by
partner, so agents are compared *paired*, episode by episode, and intervals resample partners:

- :func:`pair_episodes` matches two records' episodes by ``EPISODE_KEY``.
- :func:`mcnemar_exact`: exact McNemar test on the discordant pairs (``scipy.stats.binomtest``).
- :func:`partner_bootstrap` / :func:`partner_bootstrap_ci`: two-stage cluster bootstrap (partners, then a
  partner's episodes) of a mean — an SR, or ΔSR = SR_A − SR_B of paired outcomes (:func:`paired_delta_ci`);
  :func:`macro_sr_ci`: the mean of per-partner-model SRs, resampled within each model.
- :func:`holm`: Holm step-down adjustment of a family of p-values.
- :func:`probability_of_improvement`: P(A > B) over training seeds, averaged over scenarios (rliable).
- :func:`seed_level_test`: Student's t over the training seeds' paired ΔSRs (the seed as the unit).
- :func:`mdd_paired`, :func:`mdd_unpaired`: the smallest ΔSR a protocol detects at 80 % power.
- :func:`performance_profile`: the fraction of (seed, scenario) SRs ≥ τ.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np
from scipy import optimize
from scipy import stats as st

CARRIED_CATEGORIES = ("SCT", "SLH")
CONFIDENCE = 0.95


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float] | None:
    """Wilson score interval of a binomial proportion, or None when ``n == 0``."""
    if n <= 0:
        return None
    ci = st.binomtest(int(successes), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def mean_std(values: Iterable[float | None]) -> tuple[float | None, float | None]:
    """Mean and sample std (ddof=1) of the non-None values; std is None below two values."""
    x = np.asarray([v for v in values if v is not None], dtype=float)
    if x.size == 0:
        return None, None
    return float(np.mean(x)), (float(np.std(x, ddof=1)) if x.size > 1 else None)


def failure_breakdown(episodes: Sequence[dict]) -> dict[str, int]:
    """``{cause: count}`` over the failed episodes; errors count as ``"error"``."""
    c: Counter = Counter()
    for e in episodes:
        if e.get("error") is not None:
            c["error"] += 1
        elif not e.get("success"):
            c[e.get("failure") or "unknown"] += 1
    return dict(sorted(c.items()))


def aggregate(episodes: Sequence[dict], carried: bool) -> dict:
    """Aggregates of one group of episodes (one scenario, one category, or all)."""
    n = len(episodes)
    k = sum(bool(e.get("success")) and e.get("error") is None for e in episodes)
    succ = [e for e in episodes if e.get("success") and e.get("error") is None]
    g_mean, g_std = mean_std(e.get("duration_s") for e in succ)
    if carried:
        a_mean, a_std = mean_std(e.get("tilt_rate_deg_s") for e in succ)
    else:
        a_mean = a_std = None
    ci = wilson_interval(k, n)
    return {"n": n, "n_success": k, "n_error": sum(e.get("error") is not None for e in episodes),
            "sr": (k / n) if n else 0.0, "sr_ci95": list(ci) if ci else None,
            "gamma_mean": g_mean, "gamma_std": g_std, "tilt_rate_mean": a_mean, "tilt_rate_std": a_std,
            "failures": failure_breakdown(episodes)}


def aggregate_record(episodes: Sequence[dict], categories: dict[str, str]) -> dict:
    """``{"scenarios": {id: agg}, "categories": {cat: agg}, "overall": agg}``.

    categories: ``{scenario_id: "OSP" | "SCT" | "SLH"}``. A category (and the overall row) pools its
    episodes; α̇ of the overall row pools the carried scenarios only.
    """
    by_s: dict[str, list[dict]] = {}
    for e in episodes:
        by_s.setdefault(e["scenario_id"], []).append(e)
    scen = {s: aggregate(eps, categories.get(s) in CARRIED_CATEGORIES) for s, eps in sorted(by_s.items())}
    cats = {}
    for c in sorted(set(categories.values())):
        eps = [e for s, es in by_s.items() if categories.get(s) == c for e in es]
        if eps:
            cats[c] = aggregate(eps, c in CARRIED_CATEGORIES)
    overall = aggregate(list(episodes), carried=False)
    carried_eps = [e for e in episodes if categories.get(e["scenario_id"]) in CARRIED_CATEGORIES]
    if carried_eps:
        c_agg = aggregate(carried_eps, carried=True)
        overall["tilt_rate_mean"], overall["tilt_rate_std"] = c_agg["tilt_rate_mean"], c_agg["tilt_rate_std"]
    return {"scenarios": scen, "categories": cats, "overall": overall}


def arch_gain(learned_srs: Sequence[float], script_sr: float) -> float | None:
    """Δ = mean(learned SRs) / robot-script SR − 1 (a fraction; ×100 for %). None if undefined."""
    if not learned_srs or not script_sr:
        return None
    return float(np.mean(learned_srs)) / float(script_sr) - 1.0


def iqm(scores) -> float:
    """Interquartile mean (25 % trimmed mean) of all values."""
    return float(st.trim_mean(np.ravel(np.asarray(scores, dtype=float)), 0.25))


def iqm_stratified_ci(sr: np.ndarray, confidence: float = CONFIDENCE, n_resamples: int = 2000,
                      seed: int = 0) -> tuple[float, float, float]:
    """IQM of a (seeds, scenarios) SR matrix and its stratified-bootstrap interval ``(iqm, low, high)``.

    Needs at least two seeds.
    """
    sr = np.asarray(sr, dtype=float)
    if sr.ndim != 2 or sr.shape[0] < 2:
        raise ValueError(f"need a (seeds >= 2, scenarios) matrix, got shape {sr.shape}")
    samples = tuple(sr[:, j] for j in range(sr.shape[1]))

    def statistic(*resampled, axis=-1):
        pooled = np.concatenate([np.asarray(r) for r in resampled], axis=axis)
        return st.trim_mean(pooled, 0.25, axis=axis)

    res = st.bootstrap(samples, statistic, n_resamples=n_resamples, paired=False, vectorized=True, axis=0,
                       confidence_level=confidence, method="percentile", rng=np.random.default_rng(seed))
    return iqm(sr), float(res.confidence_interval.low), float(res.confidence_interval.high)


# ------------------------------------------------------------------------------------ statistics v2: pairing
ALPHA = 0.05
POWER = 0.80
N_RESAMPLES = 2000
#: the fields that identify one manifest episode; two records share a manifest when their keys agree
EPISODE_KEY = ("scenario_id", "episode", "partner_id", "seed")


def succeeded(episode: dict) -> bool:
    """An episode's outcome as SR counts it: a success that did not end in an error."""
    return bool(episode.get("success")) and episode.get("error") is None


def outcomes(records: Sequence[dict]) -> tuple[list[bool], list[str]]:
    """Every episode of ``records``, in order: its outcome (:func:`succeeded`) and its partner id (the cluster the
    partner-resampling intervals resample)."""
    eps = [e for r in records for e in r["episodes"]]
    return [succeeded(e) for e in eps], [e["partner_id"] for e in eps]


def episode_key(e: dict) -> tuple:
    """An episode's identity across records (``EPISODE_KEY``: scenario, episode, partner, seed)."""
    return tuple(e[k] for k in EPISODE_KEY)


def pair_within(a_eps: Sequence[dict], b_eps: Sequence[dict]) -> list[tuple[dict, dict]]:
    """:func:`pair_episodes` of ``a_eps`` with the same episodes of ``b_eps``, which may hold more (a record of
    the full manifest paired with one of a subset); ValueError when ``b_eps`` lacks some of them."""
    keys = {episode_key(e) for e in a_eps}
    return pair_episodes(a_eps, [e for e in b_eps if episode_key(e) in keys])


def _keyed(episodes: Sequence[dict], name: str) -> dict[tuple, dict]:
    out: dict[tuple, dict] = {}
    for e in episodes:
        k = episode_key(e)
        if k in out:
            raise ValueError(f"{name} holds episode {dict(zip(EPISODE_KEY, k))} twice; cannot pair")
        out[k] = e
    return out


def pair_episodes(a_eps: Sequence[dict], b_eps: Sequence[dict]) -> list[tuple[dict, dict]]:
    """``[(episode of A, the same episode of B)]``, matched by ``EPISODE_KEY``, in key order.

    Raises ValueError when the two do not share a manifest: it names how many episodes of each side have no
    partner on the other (and one example), or a key that appears twice on one side.
    """
    a, b = _keyed(a_eps, "A"), _keyed(b_eps, "B")
    only_a, only_b = sorted(set(a) - set(b)), sorted(set(b) - set(a))
    if only_a or only_b:
        ex = dict(zip(EPISODE_KEY, (only_a or only_b)[0]))
        raise ValueError(f"the two records do not share a manifest: {len(only_a)} of {len(a)} episodes of A and "
                         f"{len(only_b)} of {len(b)} of B have no match (e.g. {ex})")
    return [(a[k], b[k]) for k in sorted(a)]


@dataclass(frozen=True)
class McNemar:
    """Exact McNemar test of paired binary outcomes.

    n: pairs; b: pairs A won and B lost; c: pairs A lost and B won; p: two-sided exact p-value.
    """
    n: int
    b: int
    c: int
    p: float


def mcnemar_exact(a: Sequence[bool], b: Sequence[bool]) -> McNemar:
    """Exact McNemar test: under H0 (equal SRs) each of the ``b + c`` discordant pairs goes either way with
    probability 1/2, so ``p = binomtest(b, b + c, 0.5)`` two-sided; p = 1 without discordant pairs.

    a, b: outcomes of A and B on the same episodes, shape (n,). Concordant pairs carry no information on the
    difference. The test treats the pairs as independent.
    """
    x, y = np.asarray(a, dtype=bool), np.asarray(b, dtype=bool)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"need two outcome vectors of one length, got shapes {x.shape} and {y.shape}")
    n10, n01 = int(np.sum(x & ~y)), int(np.sum(~x & y))
    p = 1.0 if n10 + n01 == 0 else float(st.binomtest(n10, n10 + n01, 0.5).pvalue)
    return McNemar(int(x.size), n10, n01, p)


@dataclass(frozen=True)
class PairedOutcomes:
    """A and B on the same episodes. mc: exact McNemar; wins_a, wins_b: successes of each; delta: (ΔSR, low,
    high), fractions, with its paired partner-resampling interval (:func:`paired_delta_ci`), or None when not
    asked for."""
    mc: McNemar
    wins_a: int
    wins_b: int
    delta: tuple[float, float, float] | None

    @property
    def sr_a(self) -> float:
        return self.wins_a / self.mc.n

    @property
    def sr_b(self) -> float:
        return self.wins_b / self.mc.n


def paired_outcomes(pairs: Sequence[tuple[dict, dict]], interval: bool = True) -> PairedOutcomes:
    """The paired summary of episode pairs ``(A's episode, B's episode)`` (from :func:`pair_episodes` or
    :func:`pair_within`): McNemar, both SRs and, with ``interval``, ΔSR's interval clustered by A's partner
    id. ValueError on no pairs."""
    if not pairs:
        raise ValueError("no paired episodes")
    a = [succeeded(x) for x, _ in pairs]
    b = [succeeded(y) for _, y in pairs]
    delta = paired_delta_ci(a, b, [x["partner_id"] for x, _ in pairs]) if interval else None
    return PairedOutcomes(mcnemar_exact(a, b), sum(a), sum(b), delta)


def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm step-down adjusted p-values, in the input order (family-wise error control, any dependence).

    With the m p-values sorted, p_(1) ≤ … ≤ p_(m): adj_(i) = max_{j ≤ i} min(1, (m − j + 1)·p_(j)). Reject
    H_(i) at level α when adj_(i) ≤ α.
    """
    p = np.asarray(pvalues, dtype=float)
    if p.size == 0:
        return []
    order = np.argsort(p, kind="stable")
    adj = np.minimum(1.0, np.maximum.accumulate((p.size - np.arange(p.size)) * p[order]))
    out = np.empty_like(adj)
    out[order] = adj
    return [float(v) for v in out]


# ------------------------------------------------------------------------ statistics v2: cluster bootstrap
def partner_bootstrap(values: Sequence[float], clusters: Sequence, n_resamples: int = N_RESAMPLES,
                      rng: np.random.Generator | None = None) -> np.ndarray:
    """Two-stage cluster bootstrap distribution of the mean of ``values``, shape (n_resamples,).

    Each resample draws as many clusters as there are, with replacement (stage 1), and, within each drawn
    cluster, as many of its values as it holds, with replacement (stage 2); the statistic is the mean over
    every value drawn. values: per-episode numbers (an outcome 0/1, or a paired difference −1/0/1);
    clusters: per-episode cluster labels (the partner id). Resampling both stages adds the within-cluster
    variation on top of the between-cluster one, so the spread is, if anything, slightly too wide
    (Davison & Hinkley 1997, §3.8) — never the too-narrow spread of resampling episodes as if independent.
    """
    x = np.asarray(values, dtype=float)
    labels = np.asarray(clusters)
    if x.ndim != 1 or x.size == 0 or labels.shape != x.shape:
        raise ValueError(f"need (n > 0,) values with one cluster label each, got {x.shape} and {labels.shape}")
    rng = np.random.default_rng(0) if rng is None else rng
    _, inv = np.unique(labels, return_inverse=True)
    sizes = np.bincount(inv)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    by_cluster = x[np.argsort(inv, kind="stable")]            # values grouped cluster by cluster
    pick = rng.integers(sizes.size, size=(n_resamples, sizes.size))           # stage 1: clusters
    m = sizes[pick]                                                           # (R, k) sizes of the picks
    within = np.floor(rng.random((n_resamples, sizes.size, sizes.max())) * m[..., None]).astype(int)
    valid = np.arange(sizes.max()) < m[..., None]                            # stage 2: m draws per pick
    drawn = by_cluster[np.where(valid, starts[pick][..., None] + within, 0)]
    return np.where(valid, drawn, 0.0).sum(axis=(1, 2)) / m.sum(axis=1)


def _percentile(dist: np.ndarray, confidence: float) -> tuple[float, float]:
    lo, hi = np.quantile(dist, [(1 - confidence) / 2, (1 + confidence) / 2])
    return float(lo), float(hi)


def partner_bootstrap_ci(values: Sequence[float], clusters: Sequence, confidence: float = CONFIDENCE,
                         n_resamples: int = N_RESAMPLES, seed: int = 0) -> tuple[float, float, float]:
    """``(mean, low, high)``: the mean of ``values`` and its percentile interval from
    :func:`partner_bootstrap` (fixed rng ``seed``). For outcomes 0/1 this is the partner-resampling interval
    of an SR."""
    dist = partner_bootstrap(values, clusters, n_resamples, np.random.default_rng(seed))
    return (float(np.mean(np.asarray(values, dtype=float))),) + _percentile(dist, confidence)


def paired_delta_ci(a: Sequence[bool], b: Sequence[bool], clusters: Sequence, confidence: float = CONFIDENCE,
                    n_resamples: int = N_RESAMPLES, seed: int = 0) -> tuple[float, float, float]:
    """``(ΔSR, low, high)`` with ΔSR = SR_A − SR_B over paired episodes (a fraction), its interval from the
    two-stage partner bootstrap of the per-pair differences (a pair is resampled whole, so the pairing is
    kept). a, b: outcomes of A and B on the same episodes; clusters: each pair's partner id."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    return partner_bootstrap_ci(d, clusters, confidence, n_resamples, seed)


def macro_sr_ci(outcomes: Sequence[bool], clusters: Sequence, models: Sequence, confidence: float = CONFIDENCE,
                n_resamples: int = N_RESAMPLES, seed: int = 0) -> tuple[float, float, float, int]:
    """``(macro SR, low, high, models)``: the mean over partner models of each model's SR — every model
    weighs the same, whatever its episode count — with a stratified interval: within each model its partners
    (clusters) and their episodes are resampled (:func:`partner_bootstrap`), and the resampled model SRs are
    averaged. outcomes, clusters (partner ids) and models (each episode's partner model) are per episode."""
    y, c, mdl = np.asarray(outcomes, dtype=float), np.asarray(clusters), np.asarray(models)
    rng = np.random.default_rng(seed)
    names = sorted(set(mdl.tolist()))
    point = float(np.mean([y[mdl == m].mean() for m in names]))
    dist = np.mean([partner_bootstrap(y[mdl == m], c[mdl == m], n_resamples, rng) for m in names], axis=0)
    return (point,) + _percentile(dist, confidence) + (len(names),)


def independent_difference_ci(values_1: Sequence[float], clusters_1: Sequence, values_2: Sequence[float],
                              clusters_2: Sequence, confidence: float = CONFIDENCE,
                              n_resamples: int = N_RESAMPLES, seed: int = 0) -> tuple[float, float, float]:
    """``(mean_1 − mean_2, low, high)`` for two *unpaired* samples (e.g. one agent on two partner splits):
    each side is resampled by :func:`partner_bootstrap` on its own, and the interval is the percentile
    interval of the differences."""
    rng = np.random.default_rng(seed)
    d = partner_bootstrap(values_1, clusters_1, n_resamples, rng) - partner_bootstrap(values_2, clusters_2,
                                                                                      n_resamples, rng)
    point = float(np.mean(np.asarray(values_1, dtype=float)) - np.mean(np.asarray(values_2, dtype=float)))
    return (point,) + _percentile(d, confidence)


# ------------------------------------------------------------------- statistics v2: seeds, power, profiles
def probability_of_improvement(scores_a, scores_b) -> float:
    """P(A > B) of Agarwal et al. 2021 (rliable): for each scenario j, the Mann-Whitney U statistic of A's
    runs against B's (``scipy.stats.mannwhitneyu``: pairs with A > B, ties counting 1/2) divided by
    n_A·n_B, so P(A_j > B_j) ∈ [0, 1]; then the mean over scenarios. 0.5 = no improvement either way.

    scores_a: (runs_A, scenarios), scores_b: (runs_B, scenarios) — e.g. SR per training seed and scenario,
    the columns in the same scenario order.
    """
    a, b = np.asarray(scores_a, dtype=float), np.asarray(scores_b, dtype=float)
    if a.ndim != 2 or b.ndim != 2 or a.shape[1] != b.shape[1] or 0 in a.shape + b.shape:
        raise ValueError(f"need (runs, scenarios) matrices with the same scenarios, got {a.shape} and {b.shape}")
    per = [st.mannwhitneyu(a[:, j], b[:, j]).statistic / (a.shape[0] * b.shape[0]) for j in range(a.shape[1])]
    return float(np.mean(per))


@dataclass
class SeedTest:
    """A test across training seeds: mean and sample std (ddof=1) of the seeds' paired ΔSRs, Student's t with
    ``df`` = seeds − 1 and its two-sided p (nan when the seeds' ΔSRs do not vary)."""
    mean: float
    std: float
    t: float
    df: int
    p: float


def seed_level_test(deltas: Sequence[float]) -> SeedTest:
    """One-sample t-test of per-seed paired ΔSRs against 0 (``scipy.stats.ttest_1samp``): the training seed is
    the unit, so its spread is the error term — what a McNemar test of stacked seeds leaves out (it treats the
    episodes as the unit). It ignores the noise the shared episodes put into every seed alike. With few seeds
    it is weak: three seeds need |t| > 9.9 for p < 0.01. ValueError with fewer than two seeds."""
    d = np.asarray(deltas, dtype=float)
    if d.ndim != 1 or d.size < 2:
        raise ValueError(f"a seed-level test needs the ΔSR of two or more seeds, got {d.size}")
    sd = float(d.std(ddof=1))
    res = st.ttest_1samp(d, 0.0) if sd > 0 else None
    return SeedTest(float(d.mean()), sd, float(res.statistic) if res else float("nan"), d.size - 1,
                    float(res.pvalue) if res else float("nan"))


def _z(alpha: float, power: float) -> tuple[float, float]:
    return float(st.norm.ppf(1 - alpha / 2)), float(st.norm.ppf(power))


def mdd_paired(n: int, discordance: float, alpha: float = ALPHA, power: float = POWER) -> float | None:
    """Smallest |ΔSR| (a fraction) that ``n`` paired episodes detect with the given power, two-sided α, by
    McNemar's test, at discordance rate ψ = (b + c)/n; None when no |ΔSR| ≤ ψ reaches the power.

    Normal approximation (Connor 1987, Biometrics 43:207): n = (z_{1−α/2}·√ψ + z_{power}·√(ψ − Δ²))² / Δ²,
    solved for Δ (``scipy.optimize.brentq``; the right side falls monotonically in Δ ∈ (0, ψ]).
    """
    psi = float(discordance)
    if n <= 0 or not 0 < psi <= 1:
        return None
    za, zb = _z(alpha, power)
    f = lambda d: d * np.sqrt(n) - (za * np.sqrt(psi) + zb * np.sqrt(max(psi - d * d, 0.0)))
    return float(optimize.brentq(f, 1e-12, psi)) if f(psi) >= 0 else None


def mdd_unpaired(n: int, sr: float, alpha: float = ALPHA, power: float = POWER) -> float | None:
    """Smallest |ΔSR| (a fraction) that two *independent* samples of ``n`` episodes each detect with the given
    power, two-sided α, around a mean SR ``sr`` (p_1,2 = sr ∓ Δ/2) — the comparison per-agent Wilson intervals
    invite. Test: the two-proportion score (pooled z) test, the two-sample form of the score test whose
    inversion is the Wilson interval; normal approximation (Fleiss, Statistical Methods for Rates and
    Proportions, §4.2): n = (z_{1−α/2}·√(2p̄q̄) + z_{power}·√(p_1q_1 + p_2q_2))² / Δ², solved for Δ.
    None when no Δ with both proportions in [0, 1] reaches the power.
    """
    p = float(sr)
    top = 2 * min(p, 1 - p)
    if n <= 0 or top <= 0:
        return None
    za, zb = _z(alpha, power)
    f = lambda d: d * np.sqrt(n) - (za * np.sqrt(2 * p * (1 - p))
                                    + zb * np.sqrt(max(2 * p * (1 - p) - d * d / 2, 0.0)))
    return float(optimize.brentq(f, 1e-12, top)) if f(top) >= 0 else None


def performance_profile(scores, taus) -> np.ndarray:
    """Fraction of the scores (e.g. every (seed, scenario) SR) that are ≥ τ, for each τ in ``taus``; shape
    ``(len(taus),)``, non-increasing in τ (the score distribution of Agarwal et al. 2021)."""
    x = np.ravel(np.asarray(scores, dtype=float))
    if x.size == 0:
        raise ValueError("need at least one score")
    return np.mean(x[None, :] >= np.asarray(taus, dtype=float)[:, None], axis=1)
