"""hrc-bench compare: one record against others on their shared episodes, with the board's paired statistics."""
import json

import pytest
from test_leaderboard import make_record

from hrc_bench import cli
from hrc_bench.errors import ResultFileError
from hrc_bench.evaluation import stats
from hrc_bench.evaluation.compare import compare, format_comparisons


def _write(path, rec):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(rec))
    return path


def test_two_more_wins_on_the_same_episodes_are_counted_per_scenario_and_tested(tmp_path):
    a = _write(tmp_path / "a.json", make_record("robot-script-v0", {"S11": 60, "S21": 50}, n=20))
    b = _write(tmp_path / "b.json", make_record("happo-v0", {"S11": 70, "S21": 50}, n=20, train_seed=1))
    (c,) = compare(a, [b])
    o = c.overall
    assert (o.n, o.b, o.c, o.sr_a, o.sr_b) == (40, 0, 2, 22 / 40, 24 / 40)
    assert c.p == pytest.approx(0.5) and c.p_holm == c.p         # binomtest(0, 2): one comparison, no adjustment
    d, lo, hi = c.delta
    assert d == pytest.approx(-0.05) and lo <= d <= hi <= 0       # A never wins a pair: the interval stays ≤ 0
    assert c.wilson_a[0] < o.sr_a < c.wilson_a[1]
    assert (c.by_scenario["HRC-S11-v0"].b, c.by_scenario["HRC-S11-v0"].c) == (0, 2)
    assert (c.by_scenario["HRC-S21-v0"].b, c.by_scenario["HRC-S21-v0"].c) == (0, 0)
    assert (c.b.agent, c.b.train_seed, c.same_behaviour) == ("happo-v0", 1, True)


def test_several_records_share_one_holm_family(tmp_path):
    a = _write(tmp_path / "a.json", make_record("happo-v0", {"S11": 90}, n=40))
    bs = [_write(tmp_path / f"b{k}.json", make_record("ippo-v0", {"S11": sr}, n=40)) for k, sr in enumerate((10, 80))]
    far, near = compare(a, bs, by_scenario=False)
    assert far.overall.b == 32 and near.overall.b == 4 and far.by_scenario == {}
    assert far.p < near.p and far.p_holm == pytest.approx(2 * far.p) and near.p_holm >= near.p


def test_a_block_is_paired_within_a_full_record_either_way(tmp_path):
    full = _write(tmp_path / "full.json", make_record("robot-script-v0", {"S11": 50}, n=20))
    block = _write(tmp_path / "block.json", make_record("happo-v0", {"S11": 100}, n=10))   # episodes 0-9
    (c,) = compare(block, [full])
    assert (c.overall.n, c.overall.b, c.overall.c) == (10, 0, 0)          # the script wins episodes 0-9 too
    (r,) = compare(full, [block])
    assert (r.overall.n, r.overall.sr_a, r.overall.sr_b) == (10, 1.0, 1.0)


def test_records_of_other_episodes_a_missing_record_and_no_b_are_typed_errors(tmp_path):
    a = _write(tmp_path / "a.json", make_record("happo-v0", {"S11": 50}, n=20))
    other = _write(tmp_path / "o.json", make_record("ippo-v0", {"S21": 50}, n=10))
    with pytest.raises(ResultFileError, match="do not share a manifest: 20 of 20 episodes of A"):
        compare(a, [other])
    with pytest.raises(ResultFileError, match="no record here"):
        compare(a, [tmp_path / "nowhere"])
    with pytest.raises(ResultFileError, match="at least one record B"):
        compare(a, [])


def test_a_run_folder_stands_for_its_record_and_the_cli_prints_text_or_json(tmp_path, capsys):
    run = tmp_path / "runs" / "eval"
    _write(run / "result.json", make_record("happo-v0", {"S11": 50}, n=20))
    b = _write(tmp_path / "b.json", make_record("robot-script-v0", {"S11": 40}, n=20))
    assert cli.main(["compare", str(run), str(b)]) == 0
    out = capsys.readouterr().out
    assert "happo-v0 vs robot-script-v0: 20 paired episodes" in out and "b/c 2/0" in out
    assert "HRC-S11-v0: 20 pairs, SR 50.0 vs 40.0 %" in out
    assert cli.main(["compare", str(run), str(b), "--json"]) == 0
    (doc,) = json.loads(capsys.readouterr().out)
    assert doc["overall"]["b"] == 2 and doc["a"]["path"] == str(run)
    assert cli.main(["compare", str(run), str(tmp_path / "nope.json")]) != 0
    capsys.readouterr()
    assert cli.main(["compare", str(run), str(run / "result.json")]) == 0     # one agent id twice: paths shown
    assert f"happo-v0 ({run}) vs happo-v0 ({run / 'result.json'})" in capsys.readouterr().out


def test_a_comma_joined_a_pools_its_seeds_as_the_board_does(tmp_path):
    base = _write(tmp_path / "script.json", make_record("robot-script-v0", {"S11": 50, "S21": 50}, n=20))
    s1 = _write(tmp_path / "s1.json", make_record("happo-v0", {"S11": 70, "S21": 50}, n=20, train_seed=1))
    s2 = _write(tmp_path / "s2.json", make_record("happo-v0", {"S11": 60, "S21": 40}, n=20, train_seed=2))
    (one1,), (one2,) = compare(s1, [base]), compare(s2, [base])
    (c,) = compare(f"{s1},{s2}", [base])
    o = c.overall
    assert o.n == 80 and (o.b, o.c) == (one1.overall.b + one2.overall.b, one1.overall.c + one2.overall.c)
    assert o.sr_b == 0.5 and o.sr_a == pytest.approx((24 + 20) / 80)    # the script's episodes reused per seed
    assert c.a.train_seed is None and c.a.pooled_seeds == [1, 2]
    # P(improvement): S11 both seeds above the script (1.0), S21 one level (0.5) and one below (0): (1 + 0.25)/2
    assert c.poi == pytest.approx(0.625) and one1.poi is None
    # the seed as the unit: seed 1 +10 pp, seed 2 -0 pp (S11 +10, S21 -10 of 20 each) → t over 1 df
    assert [round(one.delta[0], 3) for one in (one1, one2)] == [0.1, 0.0]
    assert c.seed_test.df == 1 and c.seed_test.mean == pytest.approx(0.05) and one1.seed_test is None
    assert c.seed_test.p == pytest.approx(stats.seed_level_test([0.1, 0.0]).p) and "seed-level t" in \
        format_comparisons([c])
    assert c.by_scenario["HRC-S11-v0"].n == 40
    assert cli.main(["compare", f"{s1},{s2}", str(base)]) == 0
    assert c.same_behaviour
    other = make_record("happo-v0", {"S11": 60, "S21": 40}, n=20, train_seed=3)
    other["package"]["behaviour_digest"] = "0" * 64                        # a seed from another engine
    (mixed,) = compare(f"{s1},{_write(tmp_path / 's3.json', other)}", [base])
    assert not mixed.same_behaviour and mixed.a.behaviour_digest is None


def test_a_pooled_a_of_two_agents_is_a_typed_error(tmp_path):
    a = _write(tmp_path / "a.json", make_record("happo-v0", {"S11": 50}, n=20, train_seed=1))
    b = _write(tmp_path / "b.json", make_record("ippo-v0", {"S11": 50}, n=20, train_seed=1))
    with pytest.raises(ResultFileError, match=r"one agent id .*'happo-v0', 'ippo-v0'"):
        compare(f"{a},{b}", [a])
