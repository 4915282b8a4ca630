"""hrc-bench curve: a run's milestone checkpoints evaluated on a fixed test-id subset, gathered, paired, drawn."""
import json
import sys
from pathlib import Path

from fake_marl_env import env_fns

from hrc_bench_agents import cli_curve, ppo_rsl

sys.path.insert(0, str(Path(__file__).parents[1] / "evaluation"))
from _eval_fakes import FakeEnvFactory  # noqa: E402


def _run(tiny_cfg, tmp_path, monkeypatch):
    from hrc_bench.evaluation import episode
    monkeypatch.setattr(episode, "default_env_factory", FakeEnvFactory())   # 3-step episodes, no physics
    run = tmp_path / "ppo-s0"
    ppo_rsl.train(tiny_cfg(total_steps=128 * 8, checkpoint_every=100, learners=("g1",)), env_fns(8, ("g1",)),
                  out_dir=str(run), progress=False)
    return run


def test_curve_scores_each_milestone_on_the_same_episodes(tiny_cfg, tmp_path, monkeypatch):
    run = _run(tiny_cfg, tmp_path, monkeypatch)
    doc = cli_curve.curve(run, episodes=7, workers=0, baseline=None, progress=False, log=lambda m: None)
    pts = doc["points"]
    assert [p["fraction"] for p in pts] == [0.25, 0.5, 0.75, 1.0]
    assert [p["global_step"] for p in pts] == [256, 512, 768, 1024]
    assert all(p["n"] == 63 and 0 <= p["successes"] <= 63 for p in pts)    # one block of each scenario
    for p in pts:
        rec = json.loads(Path(p["result"]).read_text())
        assert rec["agent"]["checkpoint"] == p["checkpoint"] and rec["split"] == "test-id"
        lo, hi = p["partner_bootstrap"]
        assert lo <= p["sr"] <= hi and p["wilson"][0] <= p["sr"] <= p["wilson"][1]
    keys = [sorted((e["scenario_id"], e["episode"], e["seed"]) for e in json.loads(Path(p["result"]).read_text())
                   ["episodes"]) for p in pts]
    assert all(k == keys[0] for k in keys)                                # the same subset at every point
    assert json.loads((run / "curve" / "curve.json").read_text())["points"] == pts

    # paired with a record holding those episodes: against itself no discordant pair
    again = cli_curve.curve(run, episodes=7, workers=0, baseline=pts[0]["result"], progress=False,
                            log=lambda m: None)
    vs = again["points"][0]["vs_baseline"]
    assert (vs["b"], vs["c"], vs["p"], vs["baseline_sr"]) == (0, 0, 1.0, pts[0]["sr"])
    out = tmp_path / "curves.png"
    cli_curve.plot([again], out)
    assert out.stat().st_size > 5000


def test_a_finished_point_is_scored_from_its_record_once_its_checkpoint_is_gone(tiny_cfg, tmp_path, monkeypatch):
    run = _run(tiny_cfg, tmp_path, monkeypatch)
    first = cli_curve.curve(run, episodes=7, workers=0, baseline=None, progress=False, log=lambda m: None)
    for p in first["points"][:3]:                    # as a parked run leaves them out: 25-75 % scored already
        Path(p["checkpoint"]).unlink()
    (run / "curve" / "iter_000008" / "result.json").unlink()    # 100 %: its checkpoint is kept, its record not
    monkeypatch.chdir(tmp_path.parent)                           # the recorded paths do not depend on the cwd
    _, points, missing = cli_curve.milestones(run)
    assert [p["iteration"] for p in points] == [2, 4, 6, 8] and missing == []
    again = cli_curve.curve(run, episodes=7, workers=0, baseline=first["points"][0]["result"], progress=False,
                            log=lambda m: None)
    strip = ("result", "vs_baseline", "checkpoint")
    assert [{k: v for k, v in p.items() if k not in strip} for p in again["points"]] == \
        [{k: v for k, v in p.items() if k not in strip} for p in first["points"]]
    assert again["points"][0]["vs_baseline"]["b"] == again["points"][0]["vs_baseline"]["c"] == 0
    assert (run / "curve" / "iter_000008" / "result.json").is_file()   # re-made from its episode log
    import pytest
    from hrc_bench.errors import HRCError
    with pytest.raises(HRCError, match="holds 7 episodes per scenario.*--episodes 7"):
        cli_curve.curve(run, episodes=14, workers=0, baseline=None, progress=False, log=lambda m: None)


def test_curve_skips_milestones_not_reached(tiny_cfg, tmp_path, monkeypatch):
    run = _run(tiny_cfg, tmp_path, monkeypatch)
    for it in (6, 8):                       # as if the run had stopped after iteration 4
        (run / "checkpoints" / f"iter_{it:06d}.pt").unlink()
    said = []
    _, points, missing = cli_curve.milestones(run)
    assert [p["iteration"] for p in points] == [2, 4] and missing == [0.75, 1.0]
    cli_curve.curve(run, episodes=7, workers=0, baseline=None, progress=False, log=said.append)
    assert any("not reached yet: 75 %, 100 %" in m for m in said)


def test_curve_refuses_a_folder_that_is_not_a_run(tmp_path):
    import pytest
    from hrc_bench.errors import HRCError
    with pytest.raises(HRCError, match="not a training run folder"):
        cli_curve.milestones(tmp_path)


def test_a_gathered_curve_is_read_not_evaluated_and_drawn(tiny_cfg, tmp_path, monkeypatch, capsys):
    import pytest
    from hrc_bench import cli
    from hrc_bench.errors import HRCError
    run = _run(tiny_cfg, tmp_path, monkeypatch)
    doc = cli_curve.curve(run, episodes=7, workers=0, baseline=None, progress=False, log=lambda m: None)
    kept = tmp_path / "docs" / "curves" / "track-ppo-s0"            # as committed: curve.json and the records
    kept.mkdir(parents=True)
    (kept / "curve.json").write_text((run / "curve" / "curve.json").read_text())
    assert cli_curve.gathered(kept) == doc == cli_curve.gathered(kept / "curve.json")
    assert cli_curve.gathered(run) is None                         # a run folder is evaluated, not read
    out = tmp_path / "fig.png"
    assert cli.main(["curve", str(kept), "--plot", str(out), "--no-progress"]) == 0
    assert out.stat().st_size > 5000 and f"SR {100 * doc['points'][0]['sr']:.1f} %" in capsys.readouterr().out
    capsys.readouterr()
    assert cli.main(["curve", str(kept), "--trend", "--no-progress"]) == 2    # --trend needs the points' records
    assert "no record of the point" in capsys.readouterr().err
    for p in doc["points"]:                                          # gathered as scripts/land_run.sh does
        (kept / f"iter_{p['iteration']:06d}.json").write_text(Path(p["result"]).read_text())
    capsys.readouterr()
    assert cli.main(["curve", str(kept), "--trend", "--no-progress"]) == 0
    assert "ppo trend over 1 run(s)" in capsys.readouterr().out
    assert cli.main(["curve", str(run / "curve" / "curve.json"), "--trend", "--no-progress"]) == 0  # in its run
    assert "ppo trend over 1 run(s)" in capsys.readouterr().out
    (kept / "curve.json").write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(HRCError, match="not a hrc-bench-curve/1 document"):
        cli_curve.gathered(kept)


def _eps(wins, n=40):
    """n episodes of one block (5 partners, 8 episodes each): the first ``wins`` succeed."""
    return [{"scenario_id": "HRC-S11-v0", "episode": i, "partner_id": f"p{i % 5}", "seed": i, "success": i < wins,
             "error": None} for i in range(n)]


def test_the_trend_is_the_common_slope_per_doubling_with_one_intercept_per_run():
    import pytest
    from hrc_bench.errors import HRCError
    # run A 20 → 24 → 28 wins of 40 over 1k, 2k, 4k steps; run B at another level, the same +4 wins per doubling
    a = [(1000, _eps(20)), (2000, _eps(24)), (4000, _eps(28))]
    b = [(1000, _eps(8)), (2000, _eps(12)), (4000, _eps(16))]
    t = cli_curve.trend([a, b])
    assert t["slope"] == pytest.approx(0.10) and (t["runs"], t["points"], t["episodes"]) == (2, 6, 40)
    assert 0 <= t["ci"][0] < 0.10 < t["ci"][1] and t["steps"] == (1000, 4000)
    flat = cli_curve.trend([[(1000, _eps(20)), (8000, _eps(20))]])
    assert flat["slope"] == 0 and flat["ci"] == (0, 0)                 # the same episodes won: no trend at all
    down = cli_curve.trend([[(1000, _eps(30)), (2000, _eps(20))]])
    assert down["slope"] == pytest.approx(-0.25) and down["ci"][1] < 0
    assert "-25.0 pp per doubling" in cli_curve.trend_line("ppo", down)
    with pytest.raises(HRCError, match="two or more step counts"):
        cli_curve.trend([[(1000, _eps(20))], [(1000, _eps(30))]])
