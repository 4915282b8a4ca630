import math

from hrc_bench.evaluation import agreement


def rec(agent_id, wins, seed=None, models=("drifter", "leader"), reference=False):
    """A record holding only what the table reads: episode i has partner model models[i % len(models)] and
    ends as ``wins[i]``."""
    eps = [{"scenario_id": "HRC-S11-v0", "episode": i, "partner_id": f"{models[i % len(models)]}-test-id-{i}",
            "seed": 1000 + i, "partner_model": models[i % len(models)], "success": bool(w), "error": None}
           for i, w in enumerate(wins)]
    return {"agent": {"id": agent_id, "train_seed": seed, "reference": reference}, "episodes": eps}


def cells(a, model):
    return next(r for r in a.rows if r[0] == model)


def test_unanimous_and_differing_episodes_are_counted_per_model_and_overall():
    #           episode:  0  1  2  3  4  5   (even: drifter, odd: leader)
    script = rec("robot-script-v0", [1, 0, 1, 0, 0, 1])
    ppo0 = rec("ppo-v0", [1, 0, 0, 0, 1, 1], seed=0)
    ppo1 = rec("ppo-v0", [1, 0, 1, 1, 0, 1], seed=1)
    priv = rec("privileged-v5", [1, 1, 1, 0, 0, 1], reference=True)
    a = agreement.table([script, ppo0, ppo1], [priv])
    # episode 0: all win; 1: all lose (reference wins); 2, 3, 4: differ; 5: all win
    assert cells(a, "**Overall**")[1:5] == ["6", "2", "1", "3"]
    assert cells(a, "**Overall**")[6] == "1"
    assert cells(a, "drifter")[1:5] == ["3", "1", "0", "2"]        # episodes 0, 2, 4
    assert cells(a, "leader")[1:5] == ["3", "1", "1", "1"]         # episodes 1, 3, 5
    # pairwise discordance: script-ppo0 differ on 2, 4; script-ppo1 on 3; ppo0-ppo1 on 2, 3, 4 -> 6 of 18
    assert math.isclose(float(cells(a, "**Overall**")[5]), 100 * 6 / 18, abs_tol=0.05)
    assert a.policies == ["robot-script-v0", "ppo-v0 seed 0", "ppo-v0 seed 1"] and a.references == ["privileged-v5"]
    assert a.rows[-1][0] == "**Overall**" and not a.left_out


def test_an_error_counts_as_a_loss():
    script, other = rec("robot-script-v0", [1, 1]), rec("ppo-v0", [1, 1], seed=0)
    other["episodes"][1]["error"] = "Traceback: worker crashed"
    assert cells(agreement.table([script, other], []), "**Overall**")[1:5] == ["2", "1", "0", "1"]


def test_records_on_another_manifest_are_left_out_and_named():
    script, ppo = rec("robot-script-v0", [1, 0, 1]), rec("ppo-v0", [0, 0, 1], seed=0)
    short = rec("happo-v0", [1, 0], seed=3)
    priv_other = rec("privileged-v5", [1, 1], reference=True)
    a = agreement.table([script, ppo, short], [priv_other])
    assert a.left_out == ["happo-v0 seed 3", "privileged-v5"]
    assert cells(a, "**Overall**")[1:5] == ["3", "1", "1", "1"] and cells(a, "**Overall**")[6] == "--"
    assert "Left out (another manifest): happo-v0 seed 3, privileged-v5." in agreement.summary(a)


def test_one_contestant_gives_no_table_and_no_plot(tmp_path):
    one = agreement.table([rec("robot-script-v0", [1, 0])], [])
    assert one.rows == [] and agreement.table([], []).rows == []
    assert not agreement.plot(one, tmp_path / "a.png", "t") and not (tmp_path / "a.png").exists()


def test_the_plot_is_written_where_asked(tmp_path):
    a = agreement.table([rec("robot-script-v0", [1, 0, 1]), rec("ppo-v0", [1, 0, 0], seed=0)],
                        [rec("privileged-v5", [1, 1, 1], reference=True)])
    assert a.counts["overall"][:4] == (3, 1, 1, 1)
    assert agreement.plot(a, tmp_path / "a.png", "t") and (tmp_path / "a.png").stat().st_size > 0


def test_record_text_is_escaped():
    a = agreement.table([rec("robot-script-v0", [1]), rec("x<b>-v0", [0], seed=0)], [], esc=lambda s: s.replace("<", "&lt;"))
    assert a.policies == ["robot-script-v0", "x&lt;b>-v0 seed 0"]
