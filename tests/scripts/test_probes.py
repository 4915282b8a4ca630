"""The item-5 probes' own pieces (scripts/probe_force_observability.py, scripts/probe_exploration_noise.py,
scripts/probe_distillation.py, scripts/probe_pace_match.py)."""
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "scripts"))

import probe_distillation as distill  # noqa: E402
import probe_exploration_noise as noise  # noqa: E402
import probe_force_observability as force  # noqa: E402


def test_ridge_recovers_a_linear_target_on_held_out_rows_and_r2_scores_it():
    rng = np.random.default_rng(0)
    X = rng.standard_normal((400, 6))
    y = X @ np.array([2.0, -1.0, 0.0, 0.5, 0.0, 0.0]) + 0.05 * rng.standard_normal(400)
    p, lam = force.ridge(X[:300], y[:300], X[300:], np.arange(300) // 30)
    assert force.r2(y[300:], p) > 0.99 and lam in (0.1, 1.0, 10.0, 100.0, 1000.0)
    assert force.r2(y[300:], np.full(100, y[300:].mean())) == 0.0       # the mean predicts nothing


def test_ridge_finds_nothing_in_noise():
    rng = np.random.default_rng(1)
    X, y = rng.standard_normal((400, 6)), rng.standard_normal(400)
    p, _ = force.ridge(X[:300], y[:300], X[300:], np.arange(300) // 30)
    assert force.r2(y[300:], p) < 0.1


def test_force_recorder_acts_as_robot_script_and_records_the_privileged_force():
    rec, obs = force.ForceRecorder(), np.arange(210, dtype=np.float32)
    force.TRACE.clear()
    rec.reset(0)
    assert np.all(rec.act({"g1": obs})["g1"] == 0) and force.TRACE == []   # no state yet: nothing recorded
    rec.observe_privileged({"internal_force": -7.5, "partner_intent": None})
    a = rec.act({"g1": obs})["g1"]
    assert a.shape == (11,) and np.all(a == 0)
    assert force.TRACE[-1]["force"] == -7.5 and force.TRACE[-1]["intent"] is None
    assert np.array_equal(force.TRACE[-1]["obs"], obs)


def test_noise_only_is_seeded_per_episode_clipped_and_of_the_given_scale():
    agent = noise.noise_only("0.2")
    agent.reset(5)
    first = [agent.act({})["g1"] for _ in range(3)]
    agent.reset(5)
    assert all(np.array_equal(a, b) for a, b in zip(first, [agent.act({})["g1"] for _ in range(3)]))
    agent.reset(6)
    draws = np.stack([agent.act({})["g1"] for _ in range(2000)])
    assert draws.shape == (2000, 11) and abs(draws.std() - 0.2) < 0.01
    big = noise.NoiseOnly(5.0)
    assert np.abs(np.stack([big.act({})["g1"] for _ in range(50)])).max() <= 1.0


def test_noise_on_one_channel_group_leaves_the_others_at_zero():
    agent = noise.noise_only("0.3@wrists")
    agent.reset(1)
    a = np.stack([agent.act({})["g1"] for _ in range(20)])
    assert np.all(a[:, :5] == 0) and np.all(np.abs(a[:, 5:]).sum(0) > 0)
    base = noise.noise_only("0.3@base")
    base.reset(1)
    b = np.stack([base.act({})["g1"] for _ in range(20)])
    assert np.all(b[:, 3:] == 0) and np.all(np.abs(b[:, :3]).sum(0) > 0)


def test_force_feedback_walks_toward_a_partner_it_pulls_and_away_from_one_it_squeezes():
    import probe_force_feedback as ff
    agent = ff.ForceFeedback(b=100.0, deadband=2.0, v_max=0.2)
    axis = np.array([1.0, 0.0])                            # the human's grasp lies ahead of the G1's
    assert np.allclose(agent.velocity(-12.0, axis), [0.1, 0.0])     # pulled apart: toward the human
    assert np.allclose(agent.velocity(12.0, axis), [-0.1, 0.0])     # squeezed: away from it
    assert np.allclose(agent.velocity(1.5, axis), 0.0)               # within the deadband: nothing
    assert np.allclose(agent.velocity(-500.0, axis), [0.2, 0.0])    # at most v_max
    agent.observe_privileged({"internal_force": -12.0, "grasp_axis": np.array([0.0, 1.0])})
    a = agent.act({})["g1"]
    assert a.shape == (11,) and np.isclose(a[1], 0.1 / 0.20) and np.all(a[[0, *range(2, 11)]] == 0)


def test_slowing_down_keeps_less_of_the_nominal_command_the_harder_the_force_changing_gradually():
    import probe_force_feedback as ff
    agent = ff.force_feedback("0.05@slow")
    assert agent.mode == "slow" and agent.share == 1.0
    assert agent.slow_share(1.0) == 1.0                      # within the deadband
    assert np.isclose(agent.slow_share(12.0), 0.8)            # target 0.5, at most 0.2 per step
    assert np.isclose(agent.slow_share(12.0), 0.6) and np.isclose(agent.slow_share(12.0), 0.5)
    assert np.isclose(agent.slow_share(100.0), 0.3)           # s_min
    agent.reset(0)
    agent.observe_privileged({"internal_force": 12.0, "g1_nominal": np.r_[0.3, 0.0, 0.2, np.zeros(8)]})
    a = agent.act({})["g1"]
    assert np.isclose(a[0], -0.2 * 0.3 / 0.30) and np.isclose(a[2], -0.2 * 0.2 / 0.40) and np.all(a[3:] == 0)


def test_paired_table_counts_wins_causes_and_the_discordant_pairs_against_the_base():
    import probe_drifters
    ep = lambda ok, cause=None, steps=10: {"success": ok, "failure": cause, "steps": steps}  # noqa: E731
    runs = {"a = 0": [ep(True), ep(True), ep(False, "drop")],
            "rule": [ep(True), ep(False, "balance", 4), ep(True, steps=20)]}
    table = probe_drifters.paired_table(runs, "a = 0", steps=True).splitlines()
    assert table[2] == "| a = 0 | 2/3 | 10.0 | drop 1 | — | — |"
    assert table[3].startswith("| rule | 2/3 | 11.3 | balance 1 | 1 / 1 | 1 |")


def test_training_baseline_plays_the_train_tasks_a_track_run_meets_first():
    """The probe's 63 episodes are the first 63 (scenario, partner) tasks of a track run's task cycle."""
    from hrc_bench.evaluation.manifest import build_manifest_v2
    from hrc_bench_agents.cli_train import v2_training_tasks
    from hrc_bench_agents.common.config import SCENARIOS
    specs = sorted(build_manifest_v2("all", "train", 7), key=lambda s: (s.episode, s.scenario_id))
    tasks = v2_training_tasks(tuple(SCENARIOS), ("g1",))
    assert len(specs) == 63 and [(s.scenario_id, s.partner) for s in specs] == tasks[:63]


def test_training_baseline_names_its_valid_conditions():
    import pytest

    import probe_training_baseline as tb
    with pytest.raises(SystemExit, match="valid: eval-perturbed, eval-unperturbed, train-unperturbed"):
        tb.main(["--conditions", "train-perturbed"])


def test_training_baseline_episodes_end_with_an_outcome_whatever_the_worker_count():
    """Each episode is seeded by its spec, so two processes give the same outcomes as one, in spec order."""
    import probe_training_baseline as tb
    from hrc_bench.evaluation.manifest import build_manifest_v2
    specs = build_manifest_v2("S31", "train", 7)[:2]
    eps = tb.play_condition("train-unperturbed", specs, workers=2)
    assert eps == [tb.play_env(s, "train", perturbed=False) for s in specs]
    for e in eps:
        assert e["steps"] > 0 and isinstance(e["success"], bool)
        assert (e["failure"] is None) == e["success"]


def test_the_student_fits_a_smooth_teacher_and_acts_as_its_fit_clipped(tmp_path):
    pytest = __import__("pytest")
    pytest.importorskip("torch")
    rng = np.random.default_rng(0)
    x = rng.normal(3.0, 2.0, (800, 210)).astype(np.float32)    # off-centre inputs: the standardization matters
    w = rng.normal(0, 0.05, (210, 11))
    y = np.tanh((x - 3.0) @ w).astype(np.float32)
    info = distill.fit(x, y, tmp_path / "s.pt", epochs=40)
    assert info["samples"] == 800 and info["held_out_r2"] > 0.8
    student = distill.Student(str(tmp_path / "s.pt"))
    assert student.controls == ("g1",) and student.config["samples"] == 800
    a = student.act({"g1": x[0]})["g1"]
    assert a.shape == (11,) and a.dtype == np.float32 and np.abs(a).max() <= 1.0
    far = student.act({"g1": np.full(210, 1e4, np.float32)})["g1"]
    assert np.abs(far).max() <= 1.0                                  # clipped to the action box


def test_a_student_fitted_on_noise_explains_nothing_held_out(tmp_path):
    __import__("pytest").importorskip("torch")
    rng = np.random.default_rng(1)
    x, y = rng.standard_normal((800, 210)).astype(np.float32), rng.standard_normal((800, 11)).astype(np.float32)
    assert distill.fit(x, y, tmp_path / "n.pt", epochs=20)["held_out_r2"] < 0.1


def test_pace_match_walks_at_the_partners_observed_share_of_the_nominal_pace_with_a_floor():
    import probe_pace_match as pm
    from hrc_bench.task.observation import DIM, SLICES
    agent = pm.pace_match("0.3")
    assert agent.privileged and agent.nominal == "privileged"
    u = np.r_[0.3, 0.0, 0.2, np.zeros(8)]
    o = np.zeros(DIM)
    o[SLICES["ptn_vel"]] = [0.15, 0.0]                            # the partner walks at half the pace
    agent.observe_privileged({"g1_nominal": u})
    a = agent.act({"g1": o})["g1"]
    assert np.isclose(a[0], -0.5 * 0.3 / 0.30) and np.isclose(a[2], -0.5 * 0.2 / 0.40) and np.all(a[3:] == 0)
    o[SLICES["ptn_vel"]] = [0.0, 0.0]                             # it stands: the floor, at most 0.5 per step
    assert np.isclose(agent.pace(o[SLICES["ptn_vel"]], u), 0.3)
    o[SLICES["ptn_vel"]] = [0.0, 0.6]                             # faster than the plan: never above 1
    assert agent.pace(o[SLICES["ptn_vel"]], u) == 0.8 and agent.pace(o[SLICES["ptn_vel"]], u) == 1.0


def test_pace_match_observed_reads_nothing_privileged_and_estimates_the_nominal_from_its_own_motion():
    import probe_pace_match as pm
    from hrc_bench.task.observation import DIM, SLICES
    agent = pm.pace_match("0.3@observed")
    assert not agent.privileged                                   # the evaluation hands it no privileged state
    o = np.zeros(DIM)
    o[SLICES["ego_yaw"]] = np.pi / 2                              # heading 90 degrees left of the goal's
    o[SLICES["ego_vel"]] = [0.0, 0.3]                             # moving along the goal frame's y: straight ahead
    assert np.allclose(agent.observed_nominal(o), [0.3, 0.0, 0.0])
    o[SLICES["ptn_vel"]] = [0.15, 0.0]
    a = agent.act({"g1": o})["g1"]
    assert np.isclose(a[0], -0.5) and abs(a[1]) < 1e-9 and a[2] == 0
    # next step: the same own velocity came with a residual of -0.5 * 0.30 m/s, so u_base was 0.45 m/s ahead
    assert np.allclose(agent.observed_nominal(o), [0.45, 0.0, 0.0])
    with pytest.raises(SystemExit, match="valid: privileged, observed"):
        pm.pace_match("0.3@oracle")
