"""``hrc-bench bench --quick``: every field of the JSON is there and finite (no timing assertions)."""
import json
import math

from hrc_bench.bench import TARGETS, BenchConfig, format_table, run
from hrc_bench.cli import main


def _numbers(x, path=""):
    if isinstance(x, bool) or x is None or isinstance(x, str):
        return
    if isinstance(x, (int, float)):
        yield path, x
    elif isinstance(x, dict):
        for k, v in x.items():
            yield from _numbers(v, f"{path}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            yield from _numbers(v, f"{path}[{i}]")


def test_quick_bench_fills_every_field(tmp_path):
    out = tmp_path / "bench.json"
    res = run(BenchConfig.quick(out=str(out)), log=lambda s: None)
    rec = json.loads(out.read_text())
    assert rec == json.loads(json.dumps(res))
    for key in ("machine", "config", "controller", "env", "evaluation", "training", "memory", "targets"):
        assert key in rec
    sc = rec["env"]["per_scenario"]["HRC-S11-v0"]
    for key in ("raw_step_us", "raw_steps_per_s", "env_step_ms", "physics_steps_per_s", "real_time_factor",
                "ratio_env_to_raw", "breakdown_ms"):
        assert key in sc
    for key in ("qp_build_plus_solve", "controller_tick", "build_qp", "osqp_solve"):
        assert {"median_us", "p99_us"} <= set(rec["controller"][key])
    for w in ("1", "2"):
        assert {"episodes_per_min", "env_steps_per_s"} <= set(rec["evaluation"]["by_workers"][w])
        assert rec["evaluation"]["by_workers"][w]["errors"] == 0
        assert "env_steps_per_s" in rec["training"]["by_workers"][w]
    for key in ("peak_mb", "growth_mb", "growth_mb_per_1000_resets", "import_mb"):
        assert key in rec["memory"]
    assert [t["key"] for t in rec["targets"]] == [t.key for t in TARGETS]
    bad = [(p, v) for p, v in _numbers(rec) if not math.isfinite(v)]
    assert not bad, bad
    _table_agrees_with_the_json(rec)


def _table_agrees_with_the_json(rec):
    """Each target's verdict judges the figure the JSON holds, and the printed table shows that figure."""
    per = rec["env"]["per_scenario"]
    assert rec["env"]["min_real_time_factor"] == min(v["real_time_factor"] for v in per.values())
    assert rec["env"]["max_ratio_env_to_raw"] == max(v["ratio_env_to_raw"] for v in per.values())
    ev = rec["evaluation"]["by_workers"]
    assert math.isclose(rec["evaluation"]["scaling"], ev["2"]["episodes_per_min"] / ev["1"]["episodes_per_min"])
    table = format_table(rec).splitlines()
    for sid, v in per.items():
        assert math.isclose(v["raw_steps_per_s"], 1e6 / v["raw_step_us"]), sid
        assert f"| {sid} | {v['raw_step_us']:.0f} | {v['env_step_ms']:.0f} | {v['physics_steps_per_s']:.0f} | " \
               f"{v['real_time_factor']:.1f} | {v['ratio_env_to_raw']:.2f} |" in table
    for t, v in zip(TARGETS, rec["targets"]):
        figure = rec
        for k in t.key.split("."):
            figure = figure[k]
        assert v["value"] == figure, t.key
        assert v["pass"] == (figure >= t.value if t.op == ">=" else figure <= t.value), t.key
        assert (v["gap_factor"] is None) == v["pass"], t.key
        row = [line for line in table if line.startswith(f"| {t.label} |")]
        assert len(row) == 1 and f"| {figure:.4g} | {'PASS' if v['pass'] else 'MISS'}" in row[0], (t.key, row)


def test_bench_command_is_registered(capsys):
    import pytest
    with pytest.raises(SystemExit) as e:
        main(["bench", "--help"])
    assert e.value.code == 0
    assert "--quick" in capsys.readouterr().out
