import math

import numpy as np
import pytest
from scipy import stats as st

from hrc_bench.evaluation import stats


def test_arch_gain_from_the_papers_s11_numbers():
    # SPEC.md §7: S11 robot-script 65.4, HAPPO 83.6, HATRPO 87.9, PCGrad 87.7 → Δ = +32.1 %
    assert round(100 * stats.arch_gain([83.6, 87.9, 87.7], 65.4), 1) == 32.1
    # and the overall row: 56.5 / 80.6, 83.0, 83.2 → +45.6 %
    assert round(100 * stats.arch_gain([80.6, 83.0, 83.2], 56.5), 1) == 45.6
    assert stats.arch_gain([], 50.0) is None and stats.arch_gain([80.0], 0.0) is None


@pytest.mark.parametrize("k,n", [(0, 10), (13, 20), (20, 20), (131, 200)])
def test_wilson_interval_matches_scipy_and_the_formula(k, n):
    lo, hi = stats.wilson_interval(k, n)
    ref = st.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert (lo, hi) == pytest.approx((ref.low, ref.high))
    z, p = st.norm.ppf(0.975), k / n
    c = (p + z * z / (2 * n)) / (1 + z * z / n)
    h = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    assert (lo, hi) == pytest.approx((max(0, c - h), min(1, c + h)), abs=1e-9)
    assert stats.wilson_interval(0, 0) is None


def test_gamma_over_successes_and_tilt_rate_only_when_carried():
    eps = [{"scenario_id": "HRC-S11-v0", "success": True, "error": None, "duration_s": 10.0, "tilt_rate_deg_s": None},
           {"scenario_id": "HRC-S11-v0", "success": True, "error": None, "duration_s": 14.0, "tilt_rate_deg_s": None},
           {"scenario_id": "HRC-S11-v0", "success": False, "failure": "timeout", "error": None, "duration_s": 40.0},
           {"scenario_id": "HRC-S21-v0", "success": True, "error": None, "duration_s": 20.0, "tilt_rate_deg_s": 2.0},
           {"scenario_id": "HRC-S21-v0", "success": False, "failure": "drop", "error": None, "duration_s": 3.0,
            "tilt_rate_deg_s": 50.0},
           {"scenario_id": "HRC-S21-v0", "success": False, "error": "agent.act: boom"}]
    agg = stats.aggregate_record(eps, {"HRC-S11-v0": "OSP", "HRC-S21-v0": "SCT"})
    s11, s21 = agg["scenarios"]["HRC-S11-v0"], agg["scenarios"]["HRC-S21-v0"]
    assert (s11["gamma_mean"], s11["gamma_std"]) == (12.0, pytest.approx(math.sqrt(8)))
    assert s11["tilt_rate_mean"] is None and s21["tilt_rate_mean"] == 2.0
    assert s21["sr"] == pytest.approx(1 / 3) and s21["failures"] == {"drop": 1, "error": 1}
    assert agg["overall"]["n"] == 6 and agg["overall"]["tilt_rate_mean"] == 2.0
    assert agg["categories"]["OSP"]["failures"] == {"timeout": 1}


def test_iqm_with_a_stratified_bootstrap_interval():
    rng = np.random.default_rng(1)
    sr = np.clip(rng.normal([[0.5, 0.7, 0.9]], 0.05, size=(5, 3)), 0, 1)
    v, lo, hi = stats.iqm_stratified_ci(sr)
    assert v == pytest.approx(st.trim_mean(sr.ravel(), 0.25))
    assert lo <= v <= hi and hi - lo < 0.2
    assert stats.iqm_stratified_ci(sr) == (v, lo, hi)  # fixed rng
    with pytest.raises(ValueError):
        stats.iqm_stratified_ci(sr[:1])


# ------------------------------------------------------------------------------------------ statistics v2
def _eps(outcomes, partners=("p0", "p1"), scenario="HRC-S11-v0"):
    """Episodes of one scenario: episode e with partner ``partners[e % len]`` and seed 100 + e."""
    return [{"scenario_id": scenario, "episode": e, "partner_id": partners[e % len(partners)], "seed": 100 + e,
             "success": bool(ok), "error": None} for e, ok in enumerate(outcomes)]


def test_pair_episodes_matches_by_key_and_refuses_another_manifest():
    a, b = _eps([1, 0, 1]), _eps([0, 0, 1])
    pairs = stats.pair_episodes(list(reversed(a)), b)
    assert [(x["episode"], y["episode"]) for x, y in pairs] == [(0, 0), (1, 1), (2, 2)]
    assert [(x["success"], y["success"]) for x, y in pairs] == [(True, False), (False, False), (True, True)]
    other = _eps([1, 0, 1])
    other[2]["seed"] = 999                                     # another env seed: another episode
    with pytest.raises(ValueError, match=r"1 of 3 episodes of A and 1 of 3 of B have no match"):
        stats.pair_episodes(other, b)
    with pytest.raises(ValueError, match=r"2 of 5 episodes of A"):
        stats.pair_episodes(_eps([1] * 5), b)
    with pytest.raises(ValueError, match="twice"):
        stats.pair_episodes(a + a[:1], b)


def test_exact_mcnemar_against_binomial_probabilities_by_hand():
    # 8 pairs A won, 2 pairs B won, 5 concordant: under H0 the 10 discordant pairs are Binomial(10, 1/2), and
    # the two-sided p sums the outcomes at most as likely as 8 vs 2: {0, 1, 2, 8, 9, 10} → 2·(1 + 10 + 45)/2^10
    a = [1] * 8 + [0] * 2 + [1] * 3 + [0] * 2
    b = [0] * 8 + [1] * 2 + [1] * 3 + [0] * 2
    m = stats.mcnemar_exact(a, b)
    assert (m.n, m.b, m.c) == (15, 8, 2) and m.p == pytest.approx(112 / 1024)
    assert stats.mcnemar_exact(b, a).p == pytest.approx(112 / 1024) and stats.mcnemar_exact(b, a).b == 2
    assert stats.mcnemar_exact([1, 1, 1], [0, 0, 0]).p == pytest.approx(2 / 8)      # 3 vs 0: 2·(1/2)^3
    assert stats.mcnemar_exact([1, 0], [1, 0]) == stats.McNemar(2, 0, 0, 1.0)    # no discordant pair
    with pytest.raises(ValueError):
        stats.mcnemar_exact([1, 0], [1])


def test_paired_outcomes_summarise_pairs_and_cluster_the_interval_by_partner():
    # A wins every episode of partner "p0" that B loses and nothing else differs: b = 3, c = 0
    a = _eps([1, 1, 1, 1, 1, 1], partners=("p0", "p1"))
    b = _eps([0, 1, 0, 1, 0, 1], partners=("p0", "p1"))
    po = stats.paired_outcomes(stats.pair_episodes(a, b))
    assert (po.mc.n, po.mc.b, po.mc.c, po.wins_a, po.wins_b) == (6, 3, 0, 6, 3)
    assert (po.sr_a, po.sr_b) == (1.0, 0.5) and po.mc.p == pytest.approx(2 / 8)
    d, lo, hi = po.delta
    assert d == pytest.approx(0.5) and lo <= d <= hi and lo == 0.0            # a resample of only p1 gives 0
    assert stats.paired_outcomes(stats.pair_episodes(a, b), interval=False).delta is None
    with pytest.raises(ValueError, match="no paired episodes"):
        stats.paired_outcomes([])


def test_holm_on_a_known_list():
    # sorted 0.005, 0.01, 0.03, 0.04 → ×4, ×3, ×2, ×1 = 0.02, 0.03, 0.06, 0.04 → running max 0.02, 0.03, 0.06, 0.06
    raw = [0.01, 0.04, 0.03, 0.005]
    assert stats.holm(raw) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert all(h >= p for h, p in zip(stats.holm(raw), raw))
    assert stats.holm([0.5, 0.9]) == [1.0, 1.0] and stats.holm([0.2]) == [0.2] and stats.holm([]) == []


def test_partner_bootstrap_of_identical_constant_clusters_has_zero_width():
    clusters = np.repeat(np.arange(6), 4)
    assert stats.partner_bootstrap_ci(np.ones(24), clusters) == (1.0, 1.0, 1.0)
    same = [1, 0, 1, 1] * 6                                    # two identical records: every difference is 0
    assert stats.paired_delta_ci(same, same, clusters) == (0.0, 0.0, 0.0)
    assert stats.paired_delta_ci(np.ones(24), np.zeros(24), clusters) == (1.0, 1.0, 1.0)


def test_partner_bootstrap_is_wide_when_outcomes_are_clustered():
    # 10 partners x 10 episodes, every partner all-success or all-failure (ICC = 1): the data hold 10, not 100,
    # independent outcomes, so the interval must be about as wide as one from 10 episodes, not 100.
    y = np.repeat([1, 0, 1, 1, 0, 0, 1, 0, 1, 0], 10)
    clusters = np.repeat(np.arange(10), 10)
    sr, lo, hi = stats.partner_bootstrap_ci(y, clusters)
    w_iid = np.subtract(*stats.wilson_interval(50, 100)[::-1])
    w_10 = np.subtract(*stats.wilson_interval(5, 10)[::-1])
    assert sr == 0.5 and lo < 0.5 < hi
    assert hi - lo > 2 * w_iid and hi - lo == pytest.approx(w_10, rel=0.3)
    assert stats.partner_bootstrap_ci(y, clusters) == (sr, lo, hi)             # fixed rng
    # the same outcomes spread evenly over partners (no clustering) give a narrow interval
    _, lo2, hi2 = stats.partner_bootstrap_ci(np.tile([1, 0], 50), clusters)
    assert hi2 - lo2 < 0.5 * (hi - lo)


def test_macro_average_weighs_every_partner_model_the_same():
    y = [1, 1] + [0] * 8                                       # model a: 2 episodes, all won; b: 8, all lost
    models = ["a"] * 2 + ["b"] * 8
    clusters = ["a0", "a1"] + [f"b{i % 4}" for i in range(8)]
    assert stats.macro_sr_ci(y, clusters, models) == (0.5, 0.5, 0.5, 2)      # pooled SR would be 0.2
    y2 = [1, 0] + [0] * 8
    macro, lo, hi, k = stats.macro_sr_ci(y2, clusters, models)
    assert macro == pytest.approx(0.25) and k == 2 and 0.0 <= lo < 0.25 < hi <= 0.5


def test_probability_of_improvement():
    a = [[0.9, 0.8], [0.7, 0.9], [0.8, 0.7]]                   # 3 seeds x 2 scenarios
    b = [[0.1, 0.2], [0.3, 0.1]]
    assert stats.probability_of_improvement(a, b) == 1.0
    assert stats.probability_of_improvement(b, a) == 0.0
    assert stats.probability_of_improvement(a, a) == 0.5
    # by hand: scenario 1, A = {0.5, 0.7} vs B = {0.5, 0.6}: pairs tie (1/2), lose, win, win → 2.5/4;
    # scenario 2: A always above → 1; mean 0.8125
    assert stats.probability_of_improvement([[0.5, 0.9], [0.7, 0.8]], [[0.5, 0.1], [0.6, 0.2]]) == 0.8125
    assert stats.probability_of_improvement([[0.6], [0.4], [0.9]], [[0.5]]) == pytest.approx(2 / 3)  # 1 baseline run
    with pytest.raises(ValueError):
        stats.probability_of_improvement(a, [[0.1, 0.2, 0.3]])


def test_minimal_detectable_difference_solves_the_sample_size_formulas():
    za, zb = st.norm.ppf(0.975), st.norm.ppf(0.8)
    n, psi = 180, 0.12
    d = stats.mdd_paired(n, psi)
    assert (za * math.sqrt(psi) + zb * math.sqrt(psi - d * d)) ** 2 / d ** 2 == pytest.approx(n)  # Connor 1987
    p = 0.79
    u = stats.mdd_unpaired(n, p)
    p1, p2 = p - u / 2, p + u / 2
    assert ((za * math.sqrt(2 * p * (1 - p)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))) ** 2 / u ** 2
            == pytest.approx(n))
    assert d < u                                               # pairing buys resolution when discordance is low
    assert stats.mdd_paired(4 * n, psi) < d and stats.mdd_paired(n, psi / 2) < d
    assert stats.mdd_paired(5, 0.1) is None and stats.mdd_paired(n, 0.0) is None
    assert stats.mdd_unpaired(n, 1.0) is None


def test_performance_profile():
    taus = [0.0, 0.5, 0.75, 1.0]
    prof = stats.performance_profile([[0.5, 1.0], [0.75, 0.25]], taus)
    assert prof.tolist() == [1.0, 0.75, 0.5, 0.25]
    assert np.all(np.diff(stats.performance_profile(np.random.default_rng(0).random(50), np.linspace(0, 1, 21))) <= 0)


def test_the_seed_level_test_takes_the_seed_as_the_unit():
    t = stats.seed_level_test([0.053, -0.005, 0.009])            # happo's three seeds on 100k test-id
    assert (t.df, round(t.mean, 3)) == (2, 0.019) and t.std == pytest.approx(0.0303, abs=1e-4)
    assert t.t == pytest.approx(t.mean / (t.std / 3 ** 0.5)) and 0.3 < t.p < 0.5
    big = stats.seed_level_test([0.10, 0.11, 0.09, 0.10, 0.12])   # five seeds, all +10 pp or so: shown
    assert big.p < 1e-4 and big.df == 4
    alike = stats.seed_level_test([0.05, 0.05])
    assert alike.std == 0 and alike.p != alike.p                 # no spread: no test (nan), not p = 0
    with pytest.raises(ValueError, match="two or more seeds"):
        stats.seed_level_test([0.05])
