import json
import shutil
from pathlib import Path

import pytest
from _eval_fakes import PARTNERS

from hrc_bench.errors import ResultFileError
from hrc_bench.evaluation import leaderboard, records, stats
from hrc_bench.evaluation.manifest import build_manifest
from hrc_bench.evaluation.runner import EvalConfig

ROOT = Path(__file__).resolve().parents[2]
PAPER_S11 = {"robot-script-v0": 65.4, "happo-v0": 83.6, "hatrpo-v0": 87.9, "pcgrad-v0": 87.7}


def make_record(agent_id, sr_by_scenario, n=1000, anchors="oracle", train_seed=None, fails_with=None):
    """A valid record whose episodes give exactly the requested SR (percent) per scenario; with
    ``fails_with`` every episode with a partner of that model fails instead."""
    cfg = EvalConfig(agent=agent_id.rsplit("-v", 1)[0], scenarios=",".join(sr_by_scenario), episodes=n,
                     anchors=anchors, train_seed=train_seed).resolved()
    manifest = build_manifest(cfg.scenarios, "test", n, partners=PARTNERS)
    eps = []
    for s in manifest:
        ok = s.episode < round(sr_by_scenario[s.scenario_id.split("-")[1]] * n / 100)
        if fails_with is not None:
            ok = not s.partner_id.startswith(fails_with + "-")
        eps.append({"index": s.index, "scenario_id": s.scenario_id, "episode": s.episode, "partner_id": s.partner_id,
                    "seed": s.seed, "agent_seed": s.agent_seed, "start_perturbation": list(s.start_perturbation),
                    "error": None, "success": ok, "failure": None if ok else "timeout", "duration_s": 30.0 + s.episode % 5,
                    "tilt_rate_deg_s": None if s.scenario_id.startswith("HRC-S1") else 2.5, "max_tilt_deg": 4.0,
                    "drop": False, "mean_hand_force_n": 10.0, "peak_hand_force_n": 25.0, "path_deviation_m": 0.1,
                    "final_pos_error_m": 0.1, "final_yaw_error_deg": 3.0, "steps": 60})
    agent = {"name": cfg.agent, "id": agent_id, "controls": ["g1"], "config": {}, "checkpoint": None,
             "checkpoint_sha256": None, "train_seed": train_seed, "learned": not agent_id.startswith("robot-script"),
             "distribution": None}
    rec = records.build_record(cfg, manifest, eps, agent)
    records.validate(rec)
    return rec


def write(folder, name, rec):
    (folder / "results").mkdir(parents=True, exist_ok=True)
    (folder / "results" / name).write_text(json.dumps(rec))


def test_the_schema_is_committed_once_and_the_board_links_it(tmp_path):
    assert sorted(p.relative_to(ROOT).as_posix() for p in ROOT.rglob("schema.json")
                  if ".venv" not in p.parts and "runs" not in p.parts) == ["hrc_bench/evaluation/schema.json"]
    write(tmp_path, "a.json", make_record("robot-script-v0", {"S11": 60}, n=20))
    assert "(../hrc_bench/evaluation/schema.json)" in leaderboard.render(tmp_path).readme.read_text()


def test_table_iii_arch_gain_from_the_papers_s11_numbers(tmp_path):
    for aid, sr in PAPER_S11.items():
        write(tmp_path, f"{aid}.json", make_record(aid, {"S11": sr}))
    rep = leaderboard.render(tmp_path)
    assert not rep.bad and len(rep.records) == 4
    md = rep.readme.read_text()
    row = next(line for line in md.splitlines() if line.startswith("| OSP | S11"))
    assert row.rstrip(" |").endswith("+32.1 %") and "65.4 [" in row
    assert md.index("robot-script-v0") < md.index("happo-v0")  # the baseline column comes first
    assert (tmp_path / "plots" / "sr_by_category.png").exists() and "sr_by_category.png" in rep.html.read_text()


def test_a_bad_record_is_reported_and_the_others_still_render(tmp_path):
    write(tmp_path, "good.json", make_record("robot-script-v0", {"S11": 60.0, "S21": 50.0}, n=20))
    bad = make_record("happo-v0", {"S11": 80.0}, n=20)
    bad["episodes"][0]["success"] = "yes"
    write(tmp_path, "bad-type.json", bad)
    forged = make_record("pcgrad-v0", {"S11": 80.0}, n=20)
    forged["aggregates"]["scenarios"]["HRC-S11-v0"]["n_success"] = 20
    write(tmp_path, "forged.json", forged)
    (tmp_path / "results" / "garbage.json").write_text("{not json")
    with pytest.raises(ResultFileError, match="episodes/0/success"):
        records.validate(bad)
    rep = leaderboard.render(tmp_path)
    reasons = dict(rep.bad)
    assert set(reasons) == {"results/bad-type.json", "results/forged.json", "results/garbage.json"}
    assert "schema violation at episodes/0/success" in reasons["results/bad-type.json"]
    assert "do not match" in reasons["results/forged.json"]
    md = rep.readme.read_text()
    assert "robot-script-v0" in md and "results/bad-type.json" in md and "happo-v0 |" not in md


def test_hostile_agent_name_is_escaped(tmp_path):
    evil = "<script>alert('x')</script>|$\\frac{a}{b}$-v0"
    write(tmp_path, "evil.json", make_record(evil, {"S11": 70.0, "S33": 40.0}, n=20))
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 60.0, "S33": 30.0}, n=20))
    broken = make_record("x-v0", {"S11": 10.0}, n=20)
    broken["agent"]["id"] = "<img src=x onerror=alert(1)>"
    write(tmp_path, "<b>broken<i>.json", broken)
    rep = leaderboard.render(tmp_path)
    for text in (rep.html.read_text(), rep.readme.read_text()):
        assert "<script>" not in text and "<img src=x" not in text and "<b>broken" not in text
        assert "&lt;script&gt;alert(&#x27;x&#x27;)&lt;/script&gt;&#124;" in text
    assert len(rep.bad) == 1 and (tmp_path / "plots" / "gamma.png").exists()


def test_ablation_table_iv_layout(tmp_path):
    write(tmp_path, "full.json", make_record("pcgrad-v0", {"S33": 78.6}, n=500))
    write(tmp_path, "straight.json", make_record("pcgrad-v0", {"S33": 10.0}, n=100, anchors="straight"))
    write(tmp_path, "noskill.json", make_record("robot-script-v0", {"S33": 0.0}, n=100, anchors="vlm"))
    md = leaderboard.render(tmp_path).readme.read_text()
    sec = md[md.index("Table IV"):]
    assert "| full hierarchy | pcgrad-v0 | oracle | 78.6 [" in sec
    assert "| no cognition (straight-line anchors) | pcgrad-v0 | straight | 10.0 [" in sec
    assert "| no skill layer (a = 0) | robot-script-v0 | vlm | 0.0 [" in sec


def test_iqm_over_training_seeds(tmp_path):
    for seed, s in enumerate([(70, 80), (75, 85), (72, 90)]):
        write(tmp_path, f"happo-{seed}.json", make_record("happo-v0", {"S11": s[0], "S21": s[1]}, n=20, train_seed=seed))
    md = leaderboard.render(tmp_path).readme.read_text()
    assert "| happo-v0 | 3 | 2 |" in md and "happo-v0 (3 seeds)" in md
    assert "| s0 75.0 · s1 80.0 · s2 80.0 |" in md      # each seed's SR over its two scenarios (72 % of 20 → 14)


def test_cli_leaderboard(tmp_path):
    from hrc_bench import cli
    write(tmp_path, "a.json", make_record("robot-script-v0", {"S11": 50.0}, n=10))
    (tmp_path / "results" / "b.json").write_text("[]")
    assert cli.main(["leaderboard", "--dir", str(tmp_path)]) == 0
    assert cli.main(["leaderboard", "--dir", str(tmp_path), "--strict"]) == 1


def test_records_on_different_episodes_are_flagged(tmp_path):
    write(tmp_path, "a.json", make_record("robot-script-v0", {"S11": 60}, n=20))
    write(tmp_path, "b.json", make_record("happo-v0", {"S11": 70}, n=20))
    rep = leaderboard.render(tmp_path)
    assert "different episodes" not in rep.readme.read_text()
    write(tmp_path, "c.json", make_record("pcgrad-v0", {"S11": 80}, n=10))  # another episode count
    rep = leaderboard.render(tmp_path)
    md = rep.readme.read_text()
    assert "records evaluated on different episodes" in md and "pcgrad-v0" in md.split("different episodes")[1]
    assert "different episodes" in rep.html.read_text()


def test_sr_by_partner_model_shows_where_an_agent_fails(tmp_path):
    write(tmp_path, "a.json", make_record("robot-script-v0", {"S11": 0, "S21": 0}, n=12, fails_with="hesitant"))
    write(tmp_path, "b.json", make_record("happo-v0", {"S11": 0, "S21": 0}, n=12, fails_with="noisy"))
    md = leaderboard.render(tmp_path).readme.read_text()
    section = md[md.index("## Success rate by partner model"):].split("\n## ")[0]
    rows = {line.split(" | ")[0].strip("| "): line for line in section.splitlines()[3:] if line.startswith("| ")}
    models = {p["model"] for p in PARTNERS}
    assert set(rows) == models
    for m, line in rows.items():
        cells = [c.strip() for c in line.strip("|").split("|")]
        script, happo = cells[2], cells[3]
        assert script.startswith("0.0 [" if m == "hesitant" else "100.0 [")
        assert happo.startswith("0.0 [" if m == "noisy" else "100.0 [")
    assert int(rows["hesitant"].split("|")[2]) == sum(1 for s in build_manifest("S11,S21", "test", 12, partners=PARTNERS)
                                                      if s.partner_id.startswith("hesitant-"))


def test_the_partner_rows_name_each_episode_count_where_seeds_are_pooled(tmp_path):
    write(tmp_path, "a.json", make_record("robot-script-v0", {"S11": 50}, n=12))
    for seed in (0, 1):
        write(tmp_path, f"h{seed}.json", make_record("happo-v0", {"S11": 50}, n=12, train_seed=seed))
    md = leaderboard.render(tmp_path).readme.read_text()
    section = md[md.index("## Success rate by partner model"):].split("\n## ")[0]
    n = sum(1 for s in build_manifest("S11", "test", 12, partners=PARTNERS) if s.partner_id.startswith("hesitant-"))
    (row,) = [line for line in section.splitlines() if line.startswith("| hesitant |")]
    assert row.split("|")[2].strip() == f"{n} / {2 * n}"      # the script's episodes, then happo's two seeds'


def test_sr_by_partner_model_and_category_splits_the_model_rows(tmp_path, monkeypatch):
    rec = make_record("robot-script-v0", {"S11": 0, "S21": 0}, n=12, fails_with="hesitant")
    for e in rec["episodes"]:                               # on S21 (SCT) the script also fails with noisy
        if e["scenario_id"] == "HRC-S21-v0" and e["partner_id"].startswith("noisy-"):
            e["success"], e["failure"] = False, "timeout"
    write(tmp_path, "a.json", rec)
    monkeypatch.setattr(leaderboard.rec_mod, "load", lambda p: json.loads(Path(p).read_text()))  # aggregates as made
    md = leaderboard.render(tmp_path).readme.read_text()
    rows = {(r[0], r[1]): r for r in _rows(_section(md, "Success rate by partner model × category"))}
    models = {p["model"] for p in PARTNERS}
    assert set(rows) == {(m, c) for m in models for c in ("OSP", "SCT")}
    assert rows[("noisy", "OSP")][3].startswith("100.0 [") and rows[("noisy", "SCT")][3].startswith("0.0 [")
    assert rows[("hesitant", "OSP")][3].startswith("0.0 [")
    assert sum(int(r[2]) for r in rows.values()) == 24      # every episode in exactly one cell


def test_records_from_a_differently_behaving_engine_are_flagged(tmp_path, capsys):
    a, b = make_record("robot-script-v0", {"S11": 60}, n=20), make_record("happo-v0", {"S11": 70}, n=20)
    assert a["package"]["behaviour_digest"] == records.installed_behaviour_digest()
    b["package"]["engine_digest"] = "1" * 64                   # other source files, same behaviour: no warning
    write(tmp_path, "a.json", a)
    write(tmp_path, "b.json", b)
    old = make_record("ppo-v0", {"S11": 65}, n=20)
    del old["package"]["behaviour_digest"]                     # a record from before digests: not judged
    write(tmp_path, "old.json", old)
    assert "differently behaving engine" not in leaderboard.render(tmp_path).readme.read_text()
    b["package"]["behaviour_digest"] = "0" * 64
    write(tmp_path, "b.json", b)
    rep = leaderboard.render(tmp_path)
    md = rep.readme.read_text()
    warning = md.split("records made with a differently behaving engine")[1]
    assert "engine 000000000000: happo-v0 (oracle)" in warning and "robot-script-v0 (oracle)" in warning
    stale = md.split("records this checkout's engine would not reproduce")[1].split("\n## ")[0]
    assert "happo-v0 (oracle) [000000000000]" in stale and "robot-script" not in stale
    assert "differently behaving engine" in rep.html.read_text()
    from hrc_bench import cli
    assert cli.main(["leaderboard", "--dir", str(tmp_path)]) == 0
    assert "differently behaving engine: engine 000000000000: happo-v0" in capsys.readouterr().err


def test_records_made_with_another_simulation_stack_are_flagged(tmp_path, capsys):
    a, b = make_record("robot-script-v0", {"S11": 60}, n=20), make_record("happo-v0", {"S11": 70}, n=20)
    for r in (a, b):
        r["versions"].update({"pybullet": "3.2.7", "numpy": "2.4.6", "pin": "4.1.0"})
    write(tmp_path, "a.json", a)
    write(tmp_path, "b.json", b)
    old = make_record("ppo-v0", {"S11": 65}, n=20)              # names no stack: not judged
    write(tmp_path, "old.json", old)
    assert "simulation stack" not in leaderboard.render(tmp_path).readme.read_text()
    b["versions"].update({"numpy": "2.5.0", "pin": "4.1.0"})
    write(tmp_path, "b.json", b)
    rep = leaderboard.render(tmp_path)
    section = rep.readme.read_text().split("different versions of the simulation stack")[1].split("\n## ")[0]
    assert "numpy 2.4.6: robot-script-v0 (oracle); 2.5.0: happo-v0 (oracle)" in section
    assert "pybullet" not in section and "pin " not in section and "ppo-v0" not in section.replace("happo-v0", "")
    assert "different versions of the simulation stack" in rep.html.read_text()
    from hrc_bench import cli
    assert cli.main(["leaderboard", "--dir", str(tmp_path)]) == 0
    assert "simulation stack: numpy 2.4.6: robot-script-v0" in capsys.readouterr().err


def test_records_made_on_different_cpus_are_flagged_and_equivalent_digests_are_not(tmp_path, monkeypatch):
    from hrc_bench.evaluation import behaviour
    a, b = make_record("robot-script-v0", {"S11": 60}, n=20), make_record("happo-v0", {"S11": 70}, n=20)
    assert a["package"]["cpu"] == behaviour.cpu_model()
    write(tmp_path, "a.json", a)
    write(tmp_path, "b.json", b)
    assert "different CPUs" not in leaderboard.render(tmp_path).readme.read_text()
    b["package"]["cpu"] = "Another CPU"
    b["package"]["behaviour_digest"] = "e" * 64          # its exact digest there, listed as the reference's equivalent
    write(tmp_path, "b.json", b)
    ref = dict(behaviour.reference(), equivalent={"e" * 64: "measured"})
    monkeypatch.setattr(behaviour, "reference", lambda: ref)
    md = leaderboard.render(tmp_path).readme.read_text()
    section = md.split("records made on different CPUs")[1].split("\n## ")[0]
    assert "Another CPU: happo-v0 (oracle)" in section and f"{behaviour.cpu_model()}: robot-script-v0" in section
    assert "differently behaving engine" not in md and "would not reproduce" not in md


def test_every_env_names_the_simulation_stack_it_ran_on():
    import importlib.metadata as md

    import hrc_bench
    env = hrc_bench.parallel_env("HRC-S11-v0")
    try:
        versions = env.describe()["versions"]
    finally:
        env.close()
    for dist in records.SIMULATION_STACK:
        assert versions[dist] == md.version(dist)


def test_records_table_lists_each_record_with_its_provenance(tmp_path):
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 60}, n=20))
    old = make_record("happo-v0", {"S11": 50}, n=20, train_seed=0)
    old["created"] = "2000-01-01T00:00:00+00:00"
    write(tmp_path, "happo-old.json", old)
    new = make_record("happo-v0", {"S11": 70}, n=20, train_seed=0)
    new["package"]["git_commit"], new["package"]["git_dirty"] = "abcdef01" * 5, True
    write(tmp_path, "happo-new.json", new)
    rep = leaderboard.render(tmp_path)
    section = rep.readme.read_text().split("## Records")[1].split("\n## ")[0]
    rows = [line for line in section.splitlines() if line.startswith("| `")]
    assert [r.split(" | ")[0] for r in rows] == ["| `results/script.json`", "| `results/happo-new.json`",
                                                 "| `results/happo-old.json` (superseded)"]
    cells = [c.strip() for c in rows[1].strip("|").split("|")]
    assert cells[1:7] == ["happo-v0", "0", "--", "oracle", "20", "70.0 [48.1, 85.5]"]
    assert cells[8] == "6 / 0 / 0 / 0" and cells[9] == "abcdef01*"
    assert cells[10] == new["package"]["behaviour_digest"][:12]
    assert "<h2>Records</h2>" in rep.html.read_text() and "<code>results/happo-old.json</code> (superseded)" in rep.html.read_text()


# ------------------------------------------------------------------------------------------ statistics v2
def _section(md, title):
    return md.split(f"## {title}")[1].split("\n## ")[0]


def _rows(section):
    """Data rows of the first Markdown table in ``section`` as lists of stripped cells."""
    lines = [line for line in section.splitlines() if line.startswith("| ")]
    return [[c.strip() for c in line.strip().strip("|").split("|")] for line in lines[1:]]


def test_paired_comparison_finds_ten_more_wins_on_the_same_manifest(tmp_path):
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 50}, n=40))
    write(tmp_path, "happo.json", make_record("happo-v0", {"S11": 75}, n=40))      # wins episodes 20..29 too
    md = leaderboard.render(tmp_path).readme.read_text()
    (row,) = _rows(_section(md, "Paired comparison against robot-script"))
    agent, seeds, n, b, c, delta, p, p_holm, poi, seed_p = row
    assert (agent, n, b, c) == ("happo-v0", "40", "10", "0")
    assert float(p) == pytest.approx(2 * 0.5 ** 10, rel=1e-2) and float(p_holm) == float(p)  # one row: Holm = raw
    assert delta.startswith("+25.0 [") and float(delta.split("[")[1].split(",")[0]) > 0   # the interval excludes 0
    assert "Rows with Holm-adjusted p < 0.05: happo-v0" in md and poi == seed_p == "--"    # one seed: no P(impr.)
    assert "Minimal detectable difference, split test: one seed on the shared manifest (N = 40" in md


def test_a_seed_that_differs_while_its_pooled_seeds_do_not_is_named_as_one_checkpoint(tmp_path):
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 50}, n=40))
    write(tmp_path, "h0.json", make_record("happo-v0", {"S11": 80}, n=40, train_seed=0))    # 12 more wins
    write(tmp_path, "h1.json", make_record("happo-v0", {"S11": 35}, n=40, train_seed=1))    # 6 fewer
    md = leaderboard.render(tmp_path).readme.read_text()
    rows = {(r[0], r[1]): r for r in _rows(_section(md, "Paired comparison against robot-script"))}
    assert float(rows[("happo-v0", "0")][7]) < 0.05 <= float(rows[("happo-v0 (pooled)", "0, 1")][7])
    assert "Rows with Holm-adjusted p < 0.05: happo-v0 seeds 0 (test)" in md
    assert "happo-v0 (test) with its seeds 0, 1 pooled is not shown different" in md and "one checkpoint" in md


def test_every_pair_of_an_agents_seeds_is_compared_on_the_episodes_both_played(tmp_path):
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 50}, n=40))
    for seed, sr in enumerate((80, 35, 35)):             # seed 0 wins episodes 0..31, seeds 1 and 2 episodes 0..13
        write(tmp_path, f"h{seed}.json", make_record("happo-v0", {"S11": sr}, n=40, train_seed=seed))
    write(tmp_path, "ppo.json", make_record("ppo-v0", {"S11": 60}, n=40, train_seed=0))     # one seed: no pair
    rep = leaderboard.render(tmp_path)
    rows = _rows(_section(rep.readme.read_text(), "Seed against seed"))
    assert [r[:4] for r in rows] == [["test", "happo-v0", "0 / 1", "40"], ["test", "happo-v0", "0 / 2", "40"],
                                     ["test", "happo-v0", "1 / 2", "40"]]
    split, agent, seeds, n, sr_a, sr_b, b, c, delta, p = rows[0]
    assert (sr_a.split()[0], sr_b.split()[0], b, c) == ("80.0", "35.0", "18", "0")
    assert delta.startswith("+45.0 [") and float(p) == pytest.approx(2 * 0.5 ** 18, rel=1e-2)
    assert rows[2][6:8] == ["0", "0"] and rows[2][9] == "1.000"          # two seeds alike: p 1
    assert "Seed against seed" in rep.html.read_text()


def test_identical_records_give_p_one_and_a_degenerate_interval(tmp_path):
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 60, "S21": 40}, n=20))
    for seed in (0, 1):
        write(tmp_path, f"ppo-{seed}.json", make_record("ppo-v0", {"S11": 60, "S21": 40}, n=20, train_seed=seed))
    md = leaderboard.render(tmp_path).readme.read_text()
    rows = _rows(_section(md, "Paired comparison against robot-script"))
    assert [r[:3] for r in rows] == [["ppo-v0 (pooled)", "0, 1", "80"], ["ppo-v0", "0", "40"], ["ppo-v0", "1", "40"]]
    for r in rows:
        assert r[3:8] == ["0", "0", "+0.0 [+0.0, +0.0]", "1.000", "1.000"]
    assert rows[0][8] == "0.50" and "No row differs from the baseline" in md
    assert rows[0][9] == "-- (seeds alike, 1 df)" and rows[1][9] == "--"
    assert "paired (McNemar, normal approximation) at the observed discordance ψ = (b + c)/n = 0.000: not reached" in md


def test_holm_column_is_never_below_the_raw_p_column(tmp_path):
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 40, "S21": 50}, n=40))
    for seed, srs in enumerate([(70, 60), (45, 50), (40, 75)]):
        write(tmp_path, f"happo-{seed}.json", make_record("happo-v0", dict(zip(("S11", "S21"), srs)), n=40,
                                                          train_seed=seed))
    write(tmp_path, "mappo.json", make_record("mappo-v0", {"S11": 30, "S21": 50}, n=40, train_seed=0))
    rows = _rows(_section(leaderboard.render(tmp_path).readme.read_text(), "Paired comparison against robot-script"))
    assert len(rows) == 5                                       # happo pooled + 3 seeds, mappo's one seed
    raw, adj = [float(r[6]) for r in rows], [float(r[7]) for r in rows]
    assert all(h >= p for h, p in zip(adj, raw)) and any(h > p for h, p in zip(adj, raw))
    assert adj == pytest.approx(stats.holm(raw), abs=2e-3)
    pooled = rows[0]
    assert pooled[0] == "happo-v0 (pooled)" and pooled[2] == "240" and 0.5 < float(pooled[8]) <= 1.0
    # the seeds' own ΔSRs (+20.0, +2.5, +12.5 pp here) with the seed as the unit: t over 2 df, far from p < 0.05
    deltas = [float(r[5].split(" [")[0]) / 100 for r in rows[1:4]]
    t = stats.seed_level_test(deltas)
    assert pooled[9] == f"{t.p:.3f} (t {t.t:.2f}, 2 df)" and float(pooled[7]) < 0.05 < t.p
    assert rows[4][5].startswith("-5.0 [")                     # mappo lost episodes 12..15 of S11: 4 of 80


def test_records_without_shared_episodes_are_named_not_paired(tmp_path):
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 60}, n=20))
    write(tmp_path, "happo.json", make_record("happo-v0", {"S11": 70}, n=20))
    write(tmp_path, "pcgrad.json", make_record("pcgrad-v0", {"S11": 80}, n=10))      # another episode count
    md = leaderboard.render(tmp_path).readme.read_text()
    sec = _section(md, "Paired comparison against robot-script")
    assert [r[0] for r in _rows(sec)] == ["happo-v0"]
    assert "pcgrad-v0, training seed None, split test: no paired comparison with robot-script-v0" in sec
    assert "0 of 10 episodes of A and 10 of 20 of B have no match" in sec   # its 10 are the first 10 of 20


def test_no_robot_script_record_means_no_paired_comparison(tmp_path):
    write(tmp_path, "happo.json", make_record("happo-v0", {"S11": 70}, n=20))
    md = leaderboard.render(tmp_path).readme.read_text()
    sec = _section(md, "Paired comparison against robot-script")
    assert "no robot-script record with oracle anchors" in sec and "No learned agent shares episodes" in sec


def test_overall_sr_with_partner_clustering(tmp_path):
    # every episode with a "hesitant" partner fails, every other succeeds: SR 2/3, macro over 3 models 2/3
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 0, "S21": 0}, n=30, fails_with="hesitant"))
    md = leaderboard.render(tmp_path).readme.read_text()
    (row,) = _rows(_section(md, "Overall SR with partner clustering"))
    assert row[:3] == ["robot-script-v0", "60", "3"]
    wilson, partner, macro = row[3], row[4], row[5]
    assert wilson.startswith("66.7 [") and partner.startswith("66.7 [") and macro == "66.7 [66.7, 66.7] (3 models)"
    width = lambda cell: (lambda lo, hi: float(hi) - float(lo))(*cell.split("[")[1].split("]")[0].split(","))
    assert width(partner) > 2 * width(wilson)                  # 3 partners, all-or-nothing: far from 60 independent draws
    assert (tmp_path / "plots" / "performance_profile.png").exists()


def test_two_evaluation_splits_side_by_side_with_their_gap(tmp_path, monkeypatch):
    # the schema admits "train" and "test" only today; the board must not depend on the names
    monkeypatch.setattr(leaderboard.rec_mod, "load", lambda p: json.loads(Path(p).read_text()))
    for split, n, script, happo in (("test-id", 20, 60, 80), ("test-ood", 10, 50, 60)):
        for aid, sr in (("robot-script-v0", script), ("happo-v0", happo)):
            r = make_record(aid, {"S11": sr}, n=n)
            r["split"] = split
            write(tmp_path, f"{aid}-{split}.json", r)
    train = make_record("happo-v0", {"S11": 99}, n=20)
    train["split"] = "train"
    write(tmp_path, "happo-train.json", train)
    rep = leaderboard.render(tmp_path)
    assert [p for p, _ in rep.bad] == ["results/happo-train.json"] and "training split" in rep.bad[0][1]
    md = rep.readme.read_text()
    assert "partner splits `test-id`, `test-ood`: the Table III–IV layouts show `test-id`" in md
    s11 = next(line for line in md.splitlines() if line.startswith("| OSP | S11"))
    assert [c.strip()[:5] for c in s11.strip("|").split("|")[2:4]] == ["60.0 ", "80.0 "]  # Table III: test-id only
    overall = _section(md, "Overall SR with partner clustering")
    head = [line for line in overall.splitlines() if line.startswith("| ")][0]
    assert "test-id: SR (partner-resampling 95 %)" in head and "test-ood: Episodes" in head
    assert "Gap test-id − test-ood (pp, 95 %)" in head
    rows = {r[0]: r for r in _rows(overall)}
    assert rows["happo-v0"][-1].startswith("+20.0 [") and rows["robot-script-v0"][-1].startswith("+10.0 [")
    paired = _rows(_section(md, "Paired comparison against robot-script"))
    assert [(r[0], r[1], r[3]) for r in paired] == [("test-id", "happo-v0", "20"), ("test-ood", "happo-v0", "10")]
    assert "split test-id: one seed on the shared manifest (N = 20" in md and "split test-ood" in md
    assert "different episodes" not in md                      # another split's manifest is not a mismatch


def test_older_protocol_rows_are_archived_once_a_newer_protocol_has_records(tmp_path, monkeypatch):
    monkeypatch.setattr(leaderboard.rec_mod, "load", lambda p: json.loads(Path(p).read_text()))
    write(tmp_path, "robot-script-v1.json", make_record("robot-script-v0", {"S11": 90}, n=20))
    write(tmp_path, "happo-v1.json", make_record("happo-v0", {"S11": 95}, n=20))
    md = leaderboard.render(tmp_path).readme.read_text()
    assert "Archived" not in md and "happo-v0" in _section(md, "Success rate (SR %")   # only v1: shown as is
    r = make_record("robot-script-v0", {"S11": 55}, n=20)
    r["split"] = "test-id"
    write(tmp_path, "robot-script-v2.json", r)
    md = leaderboard.render(tmp_path).readme.read_text()
    table = _section(md, "Success rate (SR %")
    assert "55.0" in table and "90.0" not in table and "happo-v0" not in table   # v2 rows only
    archived = _section(md, "Archived: protocol v1")
    assert {r[0].split("`")[1] for r in _rows(archived)} == {"results/robot-script-v1.json", "results/happo-v1.json"}
    assert "results/robot-script-v1.json" not in _section(md, "Records")
    assert "Paired comparison" in md and "happo-v0" not in _section(md, "Paired comparison against robot-script")


def test_team_table_pools_the_episodes_and_marks_old_records(tmp_path):
    new = make_record("happo-v0", {"S11": 50}, n=4)
    for k, e in enumerate(new["episodes"]):
        e.update(concurrent_motion=0.5 + 0.1 * k, idle_g1=0.1, idle_human=0.2, lead_lag_s=[0.5, 0.0, 1.0, 0.5][k],
                 object_jerk_rms=2.0, hand_force_p95_n=30.0, hand_force_peak_n=[40.0, 90.0, 50.0, 60.0][k],
                 time_over_limit_s=0.0)
    write(tmp_path, "new.json", new)
    write(tmp_path, "old.json", make_record("robot-script-v0", {"S11": 50}, n=4))
    md = leaderboard.render(tmp_path).readme.read_text()
    section = md.split("## Team: fluency and human safety")[1].split("\n## ")[0]
    rows = {line.split(" | ")[0].strip("| "): [c.strip() for c in line.strip("|").split("|")]
            for line in section.splitlines() if line.startswith("| ")}
    assert rows["Concurrent motion (share of time both move)"][1:] == ["--", "0.65 (n=4)"]   # script, happo
    assert rows["Human hand force, peak (N)"][2] == "90.0 (n=4)"
    assert rows["Leader–follower delay (s; &gt; 0: the human leads)"][2] == "0.50 (n=4)"


def test_a_reference_row_is_labelled_paired_and_kept_out_of_the_arch_gain(tmp_path):
    script = make_record("robot-script-v0", {"S11": 60}, n=20)
    ref = make_record("privileged-v0", {"S11": 90}, n=20)
    ref["agent"].update(learned=False, privileged=True, reference=True)
    write(tmp_path, "s.json", script)
    write(tmp_path, "r.json", ref)
    md = leaderboard.render(tmp_path).readme.read_text()
    table = md.split("## Success rate (SR %")[1].split("\n## ")[0]
    assert "privileged-v0 (reference)" in table
    overall = next(line for line in table.splitlines() if line.startswith("| **Overall**"))
    assert overall.rstrip(" |").endswith("--")                  # no learned contestant: no Arch. gain
    paired = md.split("## Paired comparison against robot-script")[1].split("\n## ")[0]
    assert "privileged-v0" in paired                            # the headroom, tested like any row


def test_the_board_links_a_scenarios_failure_replay_and_its_video(tmp_path):
    board, replays = tmp_path / "board", tmp_path / "replays"
    write(board, "a.json", make_record("robot-script-v0", {"S11": 60, "S33": 50}, n=20))
    replays.mkdir()
    committed = ROOT / "tests" / "data" / "replays" / "00000_HRC-S33-v0_drifter-test-0.json.gz"
    shutil.copy(committed, replays / leaderboard.FAILURE_REPLAY.format(scenario="HRC-S33-v0"))
    (replays / "HRC-S33-v0-failure.mp4").write_bytes(b"")
    (replays / "HRC-S11-v0-failure.json.gz").write_bytes(b"cut")          # one that does not read
    rep = leaderboard.render(board, replays=replays)
    md, page = rep.readme.read_text(), rep.html.read_text()
    section = md.split("## Typical failures (replays)")[1].split("## ")[0].splitlines()
    row = next(line for line in section if line.startswith("| SLH | S33"))
    assert "drifter-test-0" in row and "collision at 7.5 s" in row
    assert "[replay](../replays/HRC-S33-v0-failure.json.gz)" in row and "[mp4](../replays/HRC-S33-v0-failure.mp4)" in row
    assert "unreadable replay" in next(line for line in section if line.startswith("| OSP | S11 "))
    assert "<a href='../replays/HRC-S33-v0-failure.json.gz'>replay</a>" in page
    assert "Typical failures" not in leaderboard.render(board).readme.read_text()   # no folder, no section


def test_each_training_track_has_its_own_table_and_budgets_never_mix(tmp_path):
    """Learned rows of the 100k and 1M tracks appear each in their own section beside the rows that do not
    learn, never in the main table or in another track's; an untracked learned row stays in the main one."""
    script = make_record("robot-script-v0", {"S11": 50}, n=40)
    tracked = {}
    for agent, track, sr in (("happo-v0", "100k", 60), ("mappo-v0", "1M", 70), ("ippo-v0", None, 55)):
        r = make_record(agent, {"S11": sr}, n=40, train_seed=0)
        r["agent"]["track"] = track
        tracked[agent] = r
    write(tmp_path, "script.json", script)
    for agent, r in tracked.items():
        write(tmp_path, f"{agent}.json", r)
    groups = leaderboard.track_groups([script, *tracked.values()])
    assert list(groups) == [None, "100k", "1M"]                          # the defined order of the tracks
    assert [r["agent"]["id"] for r in groups[None]] == ["robot-script-v0", "ippo-v0"]
    assert [r["agent"]["id"] for r in groups["100k"]] == ["robot-script-v0", "happo-v0"]
    assert [r["agent"]["id"] for r in groups["1M"]] == ["robot-script-v0", "mappo-v0"]
    leaderboard.render(tmp_path)
    md = (tmp_path / "README.md").read_text()
    main, rest = md.split("## Track 100k", 1)
    sec_100k, sec_1m = rest.split("## Track 1M", 1)
    first_table = main.split("## Success rate (SR %", 1)[1].split("\n\n", 2)[1]
    assert "ippo-v0" in first_table and "happo-v0" not in first_table and "mappo-v0" not in first_table
    assert "100,000 env steps" in md.split("\n", 1)[1] and "1,000,000 env steps" in sec_100k + sec_1m
    assert "happo-v0" in sec_100k.split("### ")[0] and "mappo-v0" not in sec_100k
    assert "mappo-v0" in sec_1m.split("### ")[0] and "happo-v0" not in sec_1m.split("### ")[0]
    html = (tmp_path / "index.html").read_text()
    assert "Track 100k" in html and "Track 1M" in html
    rows = {line.split(" | ")[1]: [c.strip() for c in line.strip("|").split("|")]
            for line in md.split("## Records")[1].split("\n## ")[0].splitlines() if line.startswith("| `")}
    assert [rows[a][3] for a in ("robot-script-v0", "happo-v0", "mappo-v0", "ippo-v0")] == ["--", "100k", "1M", "--"]


def test_a_tracks_section_shows_its_rows_by_partner_model(tmp_path):
    """Where a track's learned agent gains or loses on the same partners as the baseline: the track's own
    partner-model table, with the track's rows only."""
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 0, "S21": 0}, n=12, fails_with="hesitant"))
    for agent, track, fails in (("happo-v0", "100k", "noisy"), ("mappo-v0", None, "hesitant")):
        r = make_record(agent, {"S11": 0, "S21": 0}, n=12, train_seed=0, fails_with=fails)
        r["agent"]["track"] = track
        write(tmp_path, f"{agent}.json", r)
    rep = leaderboard.render(tmp_path)
    md = rep.readme.read_text()
    sec = md.split("## Track 100k", 1)[1].split("\n## ")[0]
    table = sec.split(f"### {leaderboard.PARTNERS_TITLE}", 1)[1].strip().split("\n\n")[0].splitlines()
    head = [c.strip() for c in table[0].strip("|").split("|")]
    assert head == ["Partner model", "Episodes", "robot-script-v0", "happo-v0"]        # no untracked mappo
    rows = {line.split(" | ")[0].strip("| "): [c.strip() for c in line.strip("|").split("|")] for line in table[2:]}
    assert set(rows) == {p["model"] for p in PARTNERS}
    assert rows["noisy"][3].startswith("0.0 [") and rows["noisy"][2].startswith("100.0 [")
    assert rows["hesitant"][3].startswith("100.0 [") and rows["hesitant"][2].startswith("0.0 [")
    assert rep.html.read_text().count(leaderboard.PARTNERS_TITLE) == 1        # the track's (the main one's is short)


def test_cognition_track_pairs_each_provider_with_the_same_agents_oracle_episodes(tmp_path):
    """Full-manifest rows pair every episode; a record of some scenarios pairs those scenarios' oracle episodes
    and names them; the anchor metrics are counted where the episodes carry them, `--` where they do not."""
    write(tmp_path, "oracle.json", make_record("robot-script-v0", {"S11": 50, "S21": 50}, n=20))
    vis = make_record("robot-script-v0", {"S11": 50, "S21": 25}, n=20, anchors="vision-v1")   # loses S21 5..9
    for e in vis["episodes"]:
        e.update(planning_failure=e["scenario_id"] == "HRC-S21-v0" and e["episode"] in (10, 11),
                 anchor_fallbacks=1, replans=1, anchor_clearance_m=0.2)
    records.validate(vis)
    write(tmp_path, "vision.json", vis)
    write(tmp_path, "straight.json", make_record("robot-script-v0", {"S21": 0}, n=20, anchors="straight"))
    md = leaderboard.render(tmp_path).readme.read_text()
    rows = {r[2]: r for r in _rows(_section(md, "Cognition track"))}
    assert set(rows) == {"vision-v1", "straight"}
    split, agent, anchors, where, n, sr, sr_o, cats, delta, b, c, p, p_holm, pf, fb, clear = rows["vision-v1"]
    assert (agent, where, n, b, c, pf, fb, clear) == ("robot-script-v0", "all 2", "40", "0", "5", "2", "40 of 160", "0.20")
    assert sr.startswith("37.5 [") and sr_o == "50.0" and cats == "OSP 50.0 / 50.0 · SCT 25.0 / 50.0"
    assert delta.startswith("-12.5 [") and float(p) == pytest.approx(2 * 0.5 ** 5, rel=1e-2)
    assert float(p_holm) >= float(p)
    s = rows["straight"]
    assert s[3:5] == ["S21", "20"] and s[9:11] == ["0", "10"] and s[13:] == ["--", "--", "--"]
    del vis["package"]["anchor_audit"]        # a record labelled by the audit's first rule says so
    write(tmp_path, "vision.json", vis)
    rows = {r[2]: r for r in _rows(_section(leaderboard.render(tmp_path).readme.read_text(), "Cognition track"))}
    assert rows["vision-v1"][13] == "2 (audit 1)"


def _crossplay(g1, human, sr, n=40):
    """A cross-play record of the G1 of run ``g1`` beside the learned human of run ``human`` (``agent-sN``)."""
    rec = make_record(f"xp-{g1}-{human}-v0", {"S11": sr}, n=n)
    src = {side: {"agent": run.rsplit("-s", 1)[0], "train_seed": int(run.rsplit("-s", 1)[1]), "track": None}
           for side, run in (("g1", g1), ("human", human))}
    rec["agent"]["config"] = {"crossplay": src, "train_config": {"track": None}}
    return rec


def test_crossplay_matrix_sets_self_play_beside_other_humans_and_the_scripted_partners(tmp_path):
    """Rows are G1 sources, columns human sources and the G1's own scripted-partner record on the same episodes;
    self-play is paired with that record; cross-play records appear in no other table of the board."""
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 50}, n=40))
    write(tmp_path, "happo.json", make_record("happo-v0", {"S11": 50}, n=40, train_seed=0))
    other_budget = make_record("happo-v0", {"S11": 0}, n=40, train_seed=0)
    other_budget["agent"]["track"] = "100k"                  # the same agent and seed on another track: not its column
    write(tmp_path, "happo-100k.json", other_budget)
    write(tmp_path, "xp1.json", _crossplay("happo-s0", "happo-s0", 75))     # wins episodes 20-29 as well
    write(tmp_path, "xp2.json", _crossplay("happo-s0", "ippo-s1", 25))
    write(tmp_path, "xp3.json", _crossplay("ippo-s1", "happo-s0", 10))      # no scripted record of ippo-s1
    leaderboard.render(tmp_path)
    md = (tmp_path / "README.md").read_text()
    sec = _section(md, "Cross-play, split test, outside any track")
    rows = {r[0]: r for r in _rows(sec)}
    assert set(rows) == {"happo-s0", "ippo-s1"}
    head = [c.strip() for c in sec.split("\n")[2].strip("|").split("|")]
    assert head[1:3] == ["happo-s0", "ippo-s1"] and head[3].startswith("scripted partners")
    assert rows["happo-s0"][1].startswith("75.0 [") and rows["happo-s0"][1].endswith("(40) self-play")
    assert rows["happo-s0"][2].startswith("25.0 [") and rows["happo-s0"][3].startswith("50.0 [")
    assert rows["happo-s0"][4] == "10 / 0" and float(rows["happo-s0"][5]) == pytest.approx(2 ** -9, rel=1e-2)
    assert rows["ippo-s1"][1].startswith("10.0 [") and rows["ippo-s1"][2:] == ["--"] * 5
    before = md.split("## Cross-play")[0].split("## Records")[0]
    assert "xp-" not in before                                  # kept out of the SR, paired and v2 tables
    assert "xp-happo-s0-ippo-s1-v0" in _section(md, "Records")  # listed with its provenance, not superseded
    assert "(superseded)" not in _section(md, "Records")
    assert "Cross-play, split test" in (tmp_path / "index.html").read_text()


def test_a_row_retrained_with_another_checkpoint_is_not_the_old_g1s_scripted_column(tmp_path):
    """The scripted column is the G1's own record: the same agent and seed, and the same checkpoint where both
    name one. A board row replaced by another recipe's run (another SHA-256) leaves the old cells without it."""
    row = make_record("happo-v0", {"S11": 50}, n=40, train_seed=0)
    new, stale = "a" * 64, "b" * 64
    row["agent"]["checkpoint_sha256"] = new
    write(tmp_path, "happo.json", row)
    old = _crossplay("happo-s0", "happo-s0", 75)
    old["agent"]["config"]["crossplay"]["g1"]["checkpoint_sha256"] = stale
    write(tmp_path, "xp-old.json", old)
    rep = leaderboard.render(tmp_path)
    assert rep.bad == []
    rows = {r[0]: r for r in _rows(_section(rep.readme.read_text(), "Cross-play"))}
    assert rows["happo-s0"][2:] == ["--"] * 4                  # no scripted record of that G1, no test
    old["agent"]["config"]["crossplay"]["g1"]["checkpoint_sha256"] = new
    write(tmp_path, "xp-old.json", old)
    rows = {r[0]: r for r in _rows(_section(leaderboard.render(tmp_path).readme.read_text(), "Cross-play"))}
    assert rows["happo-s0"][2].startswith("50.0 [") and rows["happo-s0"][3] == "10 / 0"


def test_a_crossplay_block_is_no_manifest_mismatch_with_full_records_but_is_one_among_cells(tmp_path):
    """Cross-play cells run one block of the manifest (the G1's full record holds more episodes): that is not
    warned about; two cells on different episodes are."""
    write(tmp_path, "happo.json", make_record("happo-v0", {"S11": 50}, n=40, train_seed=0))
    write(tmp_path, "xp1.json", _crossplay("happo-s0", "happo-s0", 75, n=20))
    assert "different episodes" not in leaderboard.render(tmp_path).readme.read_text()
    write(tmp_path, "xp2.json", _crossplay("happo-s0", "ippo-s1", 25, n=10))
    md = leaderboard.render(tmp_path).readme.read_text()
    lines = md.split("records evaluated on different episodes")[1]
    assert "xp-happo-s0-ippo-s1-v0" in lines and "happo-v0" not in lines.split("\n## ")[0]


def test_train_split_records_of_protocol_v2_fill_the_generalization_table_only(tmp_path, monkeypatch):
    monkeypatch.setattr(leaderboard.rec_mod, "load", lambda p: json.loads(Path(p).read_text()))
    # robot-script: 60 / 50 / 40 % on train / test-id / test-ood; happo: 90 / 70 / 40 %
    for split, script, happo in (("train", 60, 90), ("test-id", 50, 70), ("test-ood", 40, 40)):
        for aid, sr in (("robot-script-v0", script), ("happo-v0", happo)):
            r = make_record(aid, {"S11": sr}, n=20, train_seed=None if aid.startswith("robot") else 0)
            r["split"], r["config"]["protocol"] = split, "v2"
            write(tmp_path, f"{aid}-{split}.json", r)
    rep = leaderboard.render(tmp_path)
    assert rep.bad == []
    md = rep.readme.read_text()
    gen = {r[0]: r for r in _rows(_section(md, "Partner generalization"))}
    assert set(gen) == {"robot-script-v0", "happo-v0"}
    h = gen["happo-v0"]
    assert h[1] == "0 / 0 / 0" and [c[:5] for c in h[2:5]] == ["90.0 ", "70.0 ", "40.0 "]
    assert h[5].startswith("+20.0 [") and h[6].startswith("+50.0 [")            # train − test-id, train − test-ood
    # beyond robot-script's gap: (90 − 60) − (70 − 50) = +10, (90 − 60) − (40 − 40) = +30
    assert h[7].startswith("+10.0 [") and h[8].startswith("+30.0 [")
    s = gen["robot-script-v0"]
    assert s[5].startswith("+10.0 [") and s[6].startswith("+20.0 [") and s[7] == s[8] == "--"
    # the train records enter no ranking, pairing or Holm family
    assert "`test-id`, `test-ood`: the Table III–IV layouts show `test-id`" in md and "`train`" not in md.split("\n")[4]
    paired = _rows(_section(md, "Paired comparison against robot-script"))
    assert {r[0] for r in paired} == {"test-id", "test-ood"}
    overall = _section(md, "Overall SR with partner clustering")
    assert "train:" not in overall and "Gap test-id − train" not in overall
    assert {r[0]: r[3][:5] for r in _rows(overall)}["happo-v0"] == "70.0 "       # test-id's SR, not train's
    s11 = next(line for line in md.splitlines() if line.startswith("| OSP | S11"))
    assert [c.strip()[:5] for c in s11.strip("|").split("|")[2:4]] == ["50.0 ", "70.0 "]   # Table III: test-id
    assert "results/happo-v0-train.json" in _section(md, "Records")
    assert "Partner generalization" in (tmp_path / "index.html").read_text()
    other = make_record("happo-v0", {"S11": 90, "S21": 90}, n=20, train_seed=0)    # not the test records' scenarios
    other["split"], other["config"]["protocol"] = "train", "v2"
    write(tmp_path, "happo-v0-train.json", other)
    h = {r[0]: r for r in _rows(_section(leaderboard.render(tmp_path).readme.read_text(), "Partner generalization"))}
    assert h["happo-v0"][2].startswith("90.0 [") and h["happo-v0"][5:] == ["--"] * 4


def test_a_protocol_v1_train_record_is_still_refused(tmp_path):
    r = make_record("happo-v0", {"S11": 50}, n=4)
    r["split"] = "train"
    write(tmp_path, "happo-train.json", r)
    rep = leaderboard.render(tmp_path)
    assert [p for p, _ in rep.bad] == ["results/happo-train.json"] and "protocol v1's training split" in rep.bad[0][1]


def test_the_board_counts_the_episodes_every_contestant_ends_alike(tmp_path):
    write(tmp_path, "script.json", make_record("robot-script-v0", {"S11": 60}, n=10))      # wins episodes 0-5
    write(tmp_path, "ppo0.json", make_record("ppo-v0", {"S11": 40}, n=10, train_seed=0))   # wins 0-3
    write(tmp_path, "ppo1.json", make_record("ppo-v0", {"S11": 50}, n=10, train_seed=1))   # wins 0-4
    rep = leaderboard.render(tmp_path)
    md = rep.readme.read_text()
    section = md.split("## How much the policy decides")[1]
    overall = next(line for line in section.splitlines() if line.startswith("| **Overall**"))
    # 10 episodes: 0-3 won by all, 6-9 lost by all, 4-5 differ; pairs differ on 2, 1 and 1 of 10 -> 13.3 %
    assert overall.split(" | ")[1:6] == ["10", "4", "4", "2", "13.3"]
    assert "3 contestant records on 10 shared episodes (robot-script-v0, ppo-v0 seed 0, ppo-v0 seed 1)" in section
    assert "How much the policy decides" in rep.html.read_text()
    assert (tmp_path / "plots" / "agreement.png").stat().st_size > 0 and "plots/agreement.png" in md
