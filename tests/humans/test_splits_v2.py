"""Protocol v2 partner splits: ranges declared by the models, read from the registry, drawn per episode."""
from hrc_bench.humans.base import is_interactive
import numpy as np
import pytest

from hrc_bench import plugins
from hrc_bench.errors import UnknownNameError
from hrc_bench.humans import models, splits
from hrc_bench.humans.base import ParamRange


def test_param_range_rejects_overlap_and_bad_bounds():
    with pytest.raises(ValueError, match="overlaps"):
        ParamRange(id=(0.0, 1.0), ood=(0.5, 1.5))
    with pytest.raises(ValueError, match="lo < hi"):
        ParamRange(id=(1.0, 1.0), ood=(2.0, 3.0))
    with pytest.raises(ValueError, match="harder"):
        ParamRange(id=(0.0, 1.0), ood=(1.0, 2.0), harder="up")
    ParamRange(id=(0.0, 1.0), ood=(1.0, 2.0))                     # touching at one end is allowed


def test_strata_run_from_easy_to_hard():
    up, down = ParamRange(id=(0.0, 3.0), ood=(3.0, 4.0)), ParamRange(id=(0.0, 3.0), ood=(3.0, 4.0), harder="low")
    assert [up.interval(stratum=k, strata=3) for k in range(3)] == [(0.0, 1.0), (1.0, 2.0), (2.0, 3.0)]
    assert [down.interval(stratum=k, strata=3) for k in range(3)] == [(2.0, 3.0), (1.0, 2.0), (0.0, 1.0)]
    assert up.interval(ood=True) == (3.0, 4.0)
    rng = np.random.default_rng(0)
    xs = [up.draw(rng, stratum=2, strata=3) for _ in range(200)]
    assert 2.0 <= min(xs) and max(xs) <= 3.0
    pair = ParamRange(id=(1.0, 2.0), ood=(2.0, 3.0), width=0.5).draw(rng)
    assert pair[1] == pytest.approx(pair[0] + 0.5)


def test_every_builtin_model_declares_ranges_that_build_it():
    builtin = {p.name for p in plugins.info("humans") if p.dist == "hrc-bench"
               and not is_interactive(p.name)}   # a person has no ranges
    assert "person" in {p.name for p in plugins.info("humans")} and "person" not in builtin
    assert builtin <= set(splits.v2_models())
    rng = np.random.default_rng(1)
    for name, cls in splits.v2_models().items():
        assert cls.DIFFICULTY in cls.RANGES
        for split in splits.V2_SPLITS:
            for k in range(splits.STRATA):
                params = splits.draw_params(name, split, k, rng)
                m = cls(**params)                                 # the drawn parameters build the model
                assert set(params) == set(cls.RANGES) and m.params is not None


def test_test_ood_draws_from_the_ood_ranges_and_test_id_from_the_id_ranges():
    rng = np.random.default_rng(2)
    for name, cls in splits.v2_models().items():
        for split, attr in (("test-id", "id"), ("train", "id"), ("test-ood", "ood")):
            params = splits.draw_params(name, split, 1, rng)
            for p, v in params.items():
                lo, hi = getattr(cls.RANGES[p], attr)
                x = v[0] if isinstance(v, tuple) else v
                assert lo <= x <= hi, (name, split, p, x)


def test_a_third_party_model_with_ranges_joins_the_splits(monkeypatch, extra_entry_point):
    class Shy(models.Leader):
        name, id = "shy", "shy-v0"
        DIFFICULTY = "speed_scale"
        RANGES = {"speed_scale": ParamRange(id=(0.3, 0.6), ood=(0.1, 0.3), harder="low")}

    import sys
    import types
    mod = types.ModuleType("tests_plugin_partner")
    mod.Shy = Shy
    monkeypatch.setitem(sys.modules, "tests_plugin_partner", mod)
    extra_entry_point("hrc_bench.humans", "shy", "tests_plugin_partner:Shy")
    assert "shy" in splits.v2_models()
    ids = [p["id"] for p in splits.v2_partners("test-id")]
    assert {"shy-test-id-0", "shy-test-id-2"} <= set(ids)
    assert 0.1 <= splits.draw_params("shy", "test-ood", 0, np.random.default_rng(0))["speed_scale"] <= 0.3


def test_unknown_split_names_the_valid_ones():
    with pytest.raises(UnknownNameError, match="test-ood"):
        splits.v2_partners("validation")


def test_a_planted_pause_yields_less_to_the_pull():
    """hesitant's `plant` reaches the body: paused from 0.5 s on, a partner that plants its feet is pulled
    along less than one that yields (the G1 keeps walking the plan)."""
    import hrc_bench
    from hrc_bench.task.observation import DIM, SLICES
    pos = slice(DIM + SLICES["ego_pos"].start, DIM + SLICES["ego_pos"].stop)   # the human's, in state()

    def human_travel(plant):
        env = hrc_bench.parallel_env("HRC-S11-v0", human="hesitant", learners=("g1",),
                                     human_params={"go_s": (0.5, 0.5), "stop_s": (30.0, 30.0), "plant": plant})
        try:
            env.reset(seed=3)
            start = env.state()[pos].copy()                  # the human's base relative to the goal
            for _ in range(6):
                env.step({"g1": np.zeros(11, np.float32)})
            return float(np.linalg.norm(env.state()[pos] - start))
        finally:
            env.close()

    yielding, planted = human_travel(0.0), human_travel(1.0)
    assert planted < yielding - 0.05, (planted, yielding)


def test_a_difficulty_shift_keeps_the_hard_or_easy_part_of_the_range():
    up, down = ParamRange(id=(0.0, 10.0), ood=(10.0, 12.0)), ParamRange(id=(0.0, 10.0), ood=(10.0, 12.0), harder="low")
    assert up.interval(shift=0.0) == (0.0, 10.0) and down.interval(shift=0.0) == (0.0, 10.0)
    assert up.interval(shift=0.4) == pytest.approx((4.0, 10.0))          # harder: high values
    assert down.interval(shift=0.4) == pytest.approx((0.0, 6.0))         # harder: low values
    assert up.interval(shift=-0.5) == pytest.approx((0.0, 5.0))
    assert down.interval(shift=-0.5) == pytest.approx((5.0, 10.0))
    assert up.interval(ood=True, shift=0.5) == pytest.approx((11.0, 12.0))
    # strata cut the shifted range, easiest first
    cuts = [x for k in range(3) for x in down.interval(stratum=k, strata=3, shift=0.4)]
    assert cuts == pytest.approx([4, 6, 2, 4, 0, 2])
    for bad in (1.0, -1.0, 1.5):
        with pytest.raises(ValueError, match="shift"):
            up.interval(shift=bad)


def test_a_range_per_category_and_the_scenarios_shift_set_the_difficulty_draw():
    import dataclasses

    from hrc_bench.scenario import load_scenario
    s11 = load_scenario("HRC-S11-v0")                                 # OSP, no shift of its own

    class Picky(models.Leader):
        DIFFICULTY = "tolerance_n"
        RANGES = {"tolerance_n": ParamRange(id=(0.0, 10.0), ood=(10.0, 12.0), harder="low",
                                            by_category={"OSP": (0.0, 5.0)}),
                  "ramp_s": ParamRange(id=(1.0, 2.0), ood=(2.0, 3.0))}

    assert splits.difficulty_shift(None) == 0.0 == splits.difficulty_shift(s11)
    assert splits.difficulty_shift(dataclasses.replace(s11, partner_shift=0.2)) == pytest.approx(0.2)
    assert splits.difficulty_shift(dataclasses.replace(s11, partner_shift=0.95)) == splits.MAX_SHIFT
    reg = {"picky": Picky}
    plain = splits.draw_params("picky", "test-id", 0, np.random.default_rng(5), reg)
    osp = splits.draw_params("picky", "test-id", 0, np.random.default_rng(5), reg, scenario=s11)
    sct = splits.draw_params("picky", "test-id", 0, np.random.default_rng(5), reg,
                             scenario=dataclasses.replace(s11, category="SCT"))
    assert osp["ramp_s"] == plain["ramp_s"] == sct["ramp_s"]          # the other parameters draw as before
    assert sct == plain                                               # no entry for SCT: the id range
    # stratum 0 is the easiest third: of (0, 10) without a category, of the OSP part (0, 5) with it
    assert 20 / 3 <= plain["tolerance_n"] <= 10.0 and 10 / 3 <= osp["tolerance_n"] <= 5.0
    shifted = splits.draw_params("picky", "test-id", 0, np.random.default_rng(5), reg,
                                 scenario=dataclasses.replace(s11, partner_shift=0.4))
    assert 2.0 <= shifted["tolerance_n"] <= 3.0                       # the hardest 60 % of (0, 5), its easy third
    ood = splits.draw_params("picky", "test-ood", 0, np.random.default_rng(5), reg, scenario=s11)
    assert 10.0 <= ood["tolerance_n"] <= 12.0                         # ood is the same for every category
    with pytest.raises(ValueError, match="partner_shift"):
        dataclasses.replace(s11, partner_shift=1.0)
    with pytest.raises(ValueError, match="a part of id"):
        ParamRange(id=(0.0, 10.0), ood=(10.0, 12.0), by_category={"SLH": (5.0, 11.0)})
