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
