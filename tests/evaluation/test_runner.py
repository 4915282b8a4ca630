import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import cv2
import pytest
from _eval_fakes import EPISODE_STEPS, PARTNERS, FakeEnvFactory

from hrc_bench.evaluation.runner import EvalConfig, evaluate

HERE = Path(__file__).parent


def _run(tmp_path, agent, workers=1, **kw):
    cfg = EvalConfig(agent=f"_eval_fakes:{agent}", scenarios="S11", episodes=4, workers=workers,
                     out=str(tmp_path / agent), **kw)
    return evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)


def _check_marked(res, fragment):
    errs = [e for e in res.record["episodes"] if e["error"]]
    ok = [e for e in res.record["episodes"] if not e["error"]]
    assert errs and ok, "the misbehaving episodes are errors and the others still ran"
    assert all(fragment in e["error"] and e["success"] is False for e in errs)
    assert all(e["agent_seed"] % 2 == 0 for e in errs) and all(e["agent_seed"] % 2 for e in ok)
    assert res.exit_code == 1 and res.errors == len(errs)
    assert res.record["aggregates"]["overall"]["failures"]["error"] == len(errs)
    assert res.path.exists()


def _odd_even_manifest():
    from hrc_bench.evaluation.manifest import build_manifest
    seeds = [s.agent_seed % 2 for s in build_manifest("S11", "test", 4, partners=PARTNERS)]
    assert 0 in seeds and 1 in seeds  # the protocol's seeds give both kinds of episode


def test_crashing_agent_is_an_error_and_the_run_goes_on(tmp_path):
    _odd_even_manifest()
    _check_marked(_run(tmp_path, "CrashingAgent", workers=2), "RuntimeError: boom")


def test_hanging_agent_hits_the_act_watchdog(tmp_path):
    _check_marked(_run(tmp_path, "HangingAgent", act_timeout_s=0.5), "did not return within 0.5 s")


def test_agent_blocking_the_watchdog_is_killed_at_the_episode_deadline(tmp_path):
    _check_marked(_run(tmp_path, "StubbornAgent", act_timeout_s=0.5, episode_timeout_s=2.0), "worker killed")


def test_worker_that_dies_marks_its_episode(tmp_path):
    _check_marked(_run(tmp_path, "DyingAgent"), "worker process died (exit code 3)")


def test_bad_action_is_an_error(tmp_path):
    _check_marked(_run(tmp_path, "NaNAgent", workers=0), "NaN")


def test_cli_exits_non_zero_with_a_summary(tmp_path, monkeypatch, capsys):
    from hrc_bench import cli
    from hrc_bench.evaluation import episode, manifest

    import hrc_bench
    monkeypatch.setattr(hrc_bench, "parallel_env", None, raising=False)  # the real env is not in this tree
    monkeypatch.setattr(episode, "default_env_factory", FakeEnvFactory())
    monkeypatch.setattr(manifest, "load_partners", lambda split: PARTNERS)
    rc = cli.main(["evaluate", "--agent", "_eval_fakes:CrashingAgent", "--scenarios", "S11,S21", "--episodes", "3",
                   "--workers", "0", "--out", str(tmp_path / "o"), "--no-progress"])
    out = capsys.readouterr().out
    assert rc == 1 and "HRC-S21-v0: SR" in out and "boom" in out
    assert cli.main(["evaluate", "--agent", "no-such-agent", "--out", str(tmp_path / "x")]) == 2


def test_record_writes_videos(tmp_path):
    res = _run(tmp_path, "ZeroAgent", workers=0, record=2)
    vids = sorted((tmp_path / "ZeroAgent" / "videos").glob("*.mp4"))
    assert len(vids) == 2 and [e.get("video") is not None for e in res.record["episodes"]] == [True, True, False, False]
    cap = cv2.VideoCapture(str(vids[0]))
    n = 0
    while cap.read()[0]:
        n += 1
    assert n == EPISODE_STEPS + 1


def test_resume_refuses_a_different_run(tmp_path):
    from hrc_bench.errors import ResultFileError
    _run(tmp_path, "ZeroAgent", workers=0)
    cfg = EvalConfig(agent="_eval_fakes:BothAgent", scenarios="S11", episodes=4, workers=0,
                     out=str(tmp_path / "ZeroAgent"))
    with pytest.raises(ResultFileError, match="differs in agent"):
        evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)


KILLABLE = textwrap.dedent("""
    import sys
    from _eval_fakes import PARTNERS, FakeEnvFactory
    from hrc_bench.evaluation.runner import EvalConfig, evaluate
    cfg = EvalConfig(agent="_eval_fakes:ZeroAgent", scenarios="S11,S21", episodes=6, workers=1, out=sys.argv[1])
    evaluate(cfg, env_factory=FakeEnvFactory(step_sleep=float(sys.argv[2])), partners=PARTNERS, progress=False)
""")


def test_a_killed_run_resumes_without_redoing_episodes(tmp_path):
    out = tmp_path / "run"
    log = out / "episodes.jsonl"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen([sys.executable, "-c", KILLABLE, str(out), "0.1"], env=env, start_new_session=True)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not log.exists() or len(log.read_text().splitlines()) < 3):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = [json.loads(x)["index"] for x in log.read_text().splitlines()]
    assert 3 <= len(before) < 12 and not (out / "result.json").exists()
    with open(log, "a") as f:
        f.write('{"index": 11, "trunc')  # a line cut short by the kill
    cfg = EvalConfig(agent="_eval_fakes:ZeroAgent", scenarios="S11,S21", episodes=6, workers=0, out=str(out))
    res = evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
    after = [json.loads(x)["index"] for x in log.read_text().splitlines()]
    assert after[:len(before)] == before
    assert sorted(after) == list(range(12)), "every index exactly once: none redone, none missing"
    assert res.skipped == len(before) and res.ran == 12 - len(before) and res.record["complete"]


def test_shipped_checkpoint_is_the_default_and_is_recorded(tmp_path, monkeypatch, capsys):
    import hashlib

    import _eval_fakes
    (tmp_path / "s0.ckpt").write_bytes(b"seed zero")
    (tmp_path / "s2.ckpt").write_bytes(b"seed two")
    monkeypatch.setattr(_eval_fakes.ShippedAgent, "shipped_dir", tmp_path)

    res = _run(tmp_path, "ShippedAgent", workers=0)
    agent = res.record["agent"]
    assert agent["checkpoint"] == str(tmp_path / "s0.ckpt") and agent["train_seed"] == 0
    assert agent["checkpoint_sha256"] == hashlib.sha256(b"seed zero").hexdigest()

    cfg = EvalConfig(agent="_eval_fakes:ShippedAgent", scenarios="S11", episodes=4, workers=0,
                     out=str(tmp_path / "seed2"), train_seed=2)
    agent = evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False).record["agent"]
    assert agent["checkpoint"] == str(tmp_path / "s2.ckpt") and agent["train_seed"] == 2

    capsys.readouterr()
    cfg = EvalConfig(agent="_eval_fakes:ShippedAgent", scenarios="S11", episodes=4, workers=0,
                     out=str(tmp_path / "seed1"), train_seed=1)   # none ships for seed 1
    agent = evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False).record["agent"]
    assert agent["checkpoint"] is None and agent["config"]["untrained"]
    assert "untrained" in capsys.readouterr().err


def test_record_names_the_checkout_of_the_run_start_and_its_engine(tmp_path, monkeypatch):
    from hrc_bench.evaluation import records
    tree = {"state": ("a" * 40, False)}
    monkeypatch.setattr(records, "git_commit", lambda: tree["state"])
    fake = FakeEnvFactory()

    def factory(*args, **kwargs):                  # the tree is edited while the episodes run
        tree["state"] = ("b" * 40, True)
        return fake(*args, **kwargs)

    cfg = EvalConfig(agent="_eval_fakes:ZeroAgent", scenarios="S11", episodes=2, workers=0, out=str(tmp_path / "g"))
    pkg = evaluate(cfg, env_factory=factory, partners=PARTNERS, progress=False).record["package"]
    assert (pkg["git_commit"], pkg["git_dirty"]) == ("a" * 40, False)
    assert pkg["engine_digest"] == records.installed_engine_digest()


def test_a_privileged_agent_is_told_its_partner_and_marked_a_reference(tmp_path):
    from _eval_fakes import PeekingAgent
    PeekingAgent.SEEN.clear()
    res = _run(tmp_path, "PeekingAgent", workers=0)
    played = [e["partner_id"] for e in res.record["episodes"]]
    assert sorted(p["id"] for p in PeekingAgent.SEEN) == sorted(played)   # one call per episode, its partner
    assert res.record["agent"]["privileged"] and res.record["agent"]["reference"]
    plain = _run(tmp_path / "z", "ZeroAgent", workers=0)
    assert not plain.record["agent"]["privileged"] and not plain.record["agent"]["reference"]


def test_a_privileged_agent_reads_the_privileged_state_before_every_action(tmp_path):
    from _eval_fakes import EPISODE_STEPS, StateReadingAgent
    StateReadingAgent.STATES.clear()
    res = _run(tmp_path, "StateReadingAgent", workers=0)
    calls = StateReadingAgent.STATES
    n = len(res.record["episodes"]) * EPISODE_STEPS
    assert [c[0] for c in calls] == ["state", "act"] * n                    # each act() right after its state
    assert [c[1] for c in calls[::2]][:EPISODE_STEPS] == [0.0, 0.5, 1.0]    # the state before that step


def test_an_env_without_privileged_state_is_a_clear_error_for_an_agent_that_reads_it(tmp_path):
    from _eval_fakes import FakeEnv

    class Bare(FakeEnv):
        privileged_state = property(lambda self: (_ for _ in ()).throw(AttributeError("privileged_state")))

    cfg = EvalConfig(agent="_eval_fakes:StateReadingAgent", scenarios="S11", episodes=2, workers=0,
                     out=str(tmp_path / "bare"))
    factory = lambda spec, **kw: Bare(spec.scenario_id, spec.partner, kw["learners"], kw["anchors"])  # noqa: E731
    res = evaluate(cfg, env_factory=factory, partners=PARTNERS, progress=False)
    errs = [e["error"] for e in res.record["episodes"]]
    assert all(e and "privileged_state()" in e and "Bare" in e for e in errs)


def test_amend_plays_only_the_episodes_a_changed_manifest_changed(tmp_path):
    """A recalibrated partner (new drawn parameters) changes some manifest entries: a plain resume refuses
    the folder and names --amend; with amend=True the unchanged episodes are kept from the log and only
    the changed ones are played, and the lock records the manifest it was amended from."""
    from hrc_bench.errors import ResultFileError
    cfg = EvalConfig(agent="_eval_fakes:ZeroAgent", scenarios="S11", episodes=3, workers=0, out=str(tmp_path / "r"))
    first = evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
    assert first.ran == 3
    changed = [dict(p, params={"pause": 0.9}) if p["model"] == "hesitant" else p for p in PARTNERS]
    with pytest.raises(ResultFileError, match="--amend"):
        evaluate(cfg, env_factory=FakeEnvFactory(), partners=changed, progress=False)
    import dataclasses
    again = evaluate(dataclasses.replace(cfg, amend=True), env_factory=FakeEnvFactory(), partners=changed,
                     progress=False)
    assert (again.ran, again.skipped) == (1, 2)              # one episode per partner: hesitant's changed
    from hrc_bench.evaluation.log import EpisodeLog
    logged = EpisodeLog(tmp_path / "r" / "episodes.jsonl").read()
    assert [e["env_describe"]["partner"]["params"] for e in logged.values()
            if e["partner_id"].startswith("hesitant")] == [{"pause": 0.9}]
    lock = json.loads((tmp_path / "r" / "run.json").read_text())
    assert lock["amended_from"] == [first.record["manifest"]["digest"]]
    assert lock["manifest_digest"] == again.record["manifest"]["digest"] != first.record["manifest"]["digest"]
    assert evaluate(dataclasses.replace(cfg, amend=True), env_factory=FakeEnvFactory(), partners=changed,
                    progress=False).ran == 0                 # amended once, it resumes like any run
    # an entry of the earlier manifest logged after the new one (a second writer) does not stand for it
    stale = next(e for e in EpisodeLog(tmp_path / "r" / "episodes.jsonl").history()[1]
                 if e["env_describe"]["partner"]["params"] == {"pause": 0.5})
    stale = dict(stale, duration_s=999.0)                    # marked, to tell it apart in the record
    EpisodeLog(tmp_path / "r" / "episodes.jsonl").append(stale)
    final = evaluate(cfg, env_factory=FakeEnvFactory(), partners=changed, progress=False)
    assert final.ran == 0 and final.record["manifest"]["digest"] == again.record["manifest"]["digest"]
    assert EpisodeLog(tmp_path / "r" / "episodes.jsonl").read()[1] == stale       # the last line is stale …
    hes = [e for e in final.record["episodes"] if e["partner_id"].startswith("hesitant")]
    assert len(hes) == 1 and hes[0]["duration_s"] != 999.0   # … and the record holds the matching one


def test_spec_matches_compares_seeds_perturbation_and_drawn_parameters():
    from hrc_bench.evaluation.manifest import EpisodeSpec
    from hrc_bench.evaluation.runner import spec_matches
    spec = EpisodeSpec(index=3, scenario_id="HRC-S11-v0", episode=3, seed=11, agent_seed=12,
                       partner={"id": "leader-test-id-0", "model": "leader", "params": {"ramp_s": 1.5}},
                       start_perturbation=(0.01, -0.02, 0.003))
    entry = {"scenario_id": "HRC-S11-v0", "episode": 3, "seed": 11, "agent_seed": 12, "error": None,
             "partner_id": "leader-test-id-0", "start_perturbation": [0.01, -0.02, 0.003],
             "env_describe": {"partner": {"params": {"ramp_s": 1.5, "gain": 0.8}}}}   # defaults beside the draw
    assert spec_matches(entry, spec)
    for key, value in (("seed", 13), ("agent_seed", 1), ("episode", 4), ("error", "boom"),
                       ("start_perturbation", [0.01, -0.02, 0.004]), ("env_describe", {})):
        assert not spec_matches({**entry, key: value}, spec), key
    other = {**entry, "env_describe": {"partner": {"params": {"ramp_s": 1.6}}}}
    assert not spec_matches(other, spec)
    seeded = {k: v for k, v in entry.items() if k != "env_describe"}      # a record's entry: its drawn params
    assert spec_matches({**seeded, "partner_params": {"ramp_s": 1.5}}, spec)
    assert not spec_matches({**seeded, "partner_params": {"ramp_s": 1.6}}, spec)


def test_a_record_names_its_training_track():
    """agent.track: 'none' for an agent that does not learn, its checkpoint's track for a learned one, None
    for a learned agent trained outside any track."""
    from types import SimpleNamespace

    from hrc_bench.evaluation import records, tracks
    cfg = EvalConfig(agent="_eval_fakes:ZeroAgent")

    def info(learned, config):
        return records.agent_info(cfg, SimpleNamespace(id="x-v0", controls=("g1",), learned=learned, config=config))

    assert info(False, {})["track"] == tracks.UNTRAINED
    assert info(True, {"train_config": {"track": "100k", "total_steps": 100_000}})["track"] == "100k"
    assert info(True, {"train_config": {"track": None}})["track"] is None
    assert info(True, {})["track"] is None
    assert tracks.get("1M").env_steps == 1_000_000


def test_a_second_evaluation_into_a_folder_being_written_is_refused(tmp_path):
    """Two evaluations resuming into one folder at once would interleave their logs: the second is refused
    with the first one's pid, and the folder is free again once the first has ended (or failed)."""
    import fcntl
    from hrc_bench.errors import ResultFileError
    out = tmp_path / "busy"
    out.mkdir()
    with open(out / ".writer", "a+") as held:
        fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
        held.write("4242")
        held.flush()
        cfg = EvalConfig(agent="_eval_fakes:ZeroAgent", scenarios="S11", episodes=2, workers=0, out=str(out))
        with pytest.raises(ResultFileError, match="another evaluation.*pid 4242"):
            evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
    assert evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False).ran == 2
    bad = EvalConfig(agent="_eval_fakes:BothAgent", scenarios="S11", episodes=2, workers=0, out=str(out))
    with pytest.raises(ResultFileError, match="differs in agent"):
        evaluate(bad, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
    assert evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False).ran == 0  # freed on error


def test_a_record_seeds_an_amend_that_plays_only_what_changed(tmp_path):
    """Run folders are not committed, records are: --from-record turns an empty folder into the record's run,
    so --amend plays only the episodes a recalibrated manifest changed and keeps the others from the record;
    the lock says where it came from, and the same command again resumes it. A record of another agent,
    another behaviour digest or another CPU cannot seed a run, and a folder of another run is not overwritten."""
    import dataclasses

    from hrc_bench.errors import ResultFileError
    cfg = EvalConfig(agent="_eval_fakes:ZeroAgent", scenarios="S11", episodes=3, workers=0, out=str(tmp_path / "a"))
    first = evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
    changed = [dict(p, params={"pause": 0.9}) if p["model"] == "hesitant" else p for p in PARTNERS]
    seeded = dataclasses.replace(cfg, out=str(tmp_path / "b"), amend=True, from_record=str(first.path))
    again = evaluate(seeded, env_factory=FakeEnvFactory(), partners=changed, progress=False)
    assert (again.ran, again.skipped) == (1, 2)
    kept = {e["index"]: e for e in first.record["episodes"]}
    for e in again.record["episodes"]:
        if e["partner_id"].startswith("hesitant"):
            assert e["partner_params"] == {"pause": 0.9}
        else:                                                  # the record's own entries, carried over
            assert {k: v for k, v in e.items() if k != "partner_params"} == \
                   {k: v for k, v in kept[e["index"]].items() if k != "partner_params"}
    assert again.record["scenarios"] == first.record["scenarios"]
    lock = json.loads((tmp_path / "b" / "run.json").read_text())
    assert lock["amended_from"] == [first.record["manifest"]["digest"]]
    assert lock["seeded_from"]["record"] == str(first.path)
    assert evaluate(seeded, env_factory=FakeEnvFactory(), partners=changed, progress=False).ran == 0  # resumes
    with pytest.raises(ResultFileError, match="already holds a run"):     # a folder of another run is kept
        evaluate(dataclasses.replace(seeded, out=str(tmp_path / "a")), env_factory=FakeEnvFactory(),
                 partners=changed, progress=False)
    for field, value in (("behaviour_digest", "0" * 64), ("cpu", "another CPU")):
        rec = json.loads(first.path.read_text())
        rec["package"][field] = value
        bad = tmp_path / f"bad-{field}.json"
        bad.write_text(json.dumps(rec))
        with pytest.raises(ResultFileError, match=f"its {field} is .*bit for bit"):
            evaluate(dataclasses.replace(seeded, out=str(tmp_path / field), from_record=str(bad)),
                     env_factory=FakeEnvFactory(), partners=changed, progress=False)
    other = dataclasses.replace(seeded, agent="_eval_fakes:CrashingAgent", out=str(tmp_path / "c"))
    with pytest.raises(ResultFileError, match="its agent_id"):
        evaluate(other, env_factory=FakeEnvFactory(), partners=changed, progress=False)
