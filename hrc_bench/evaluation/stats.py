"""Statistics of the benchmark, from library implementations (scipy.stats), never hand-rolled.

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
"""
from __future__ import annotations

from collections import Counter
from typing import Iterable, Sequence

import numpy as np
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
