"""Replays (hrc_bench/evaluation/replay.py): the committed replay reproduces bit for bit, and every kind of bad
input gets its own typed error naming what differs; ``evaluate --replays`` writes replays that replay."""
import gzip
import json
import shutil
from pathlib import Path

import pytest
from _eval_fakes import PARTNERS, FakeEnvFactory

from hrc_bench.cli import main
from hrc_bench.evaluation import replay as R
from hrc_bench.evaluation import records
from hrc_bench.evaluation.runner import EvalConfig, evaluate

#: made by `hrc-bench evaluate --agent robot-script --scenarios S33 --episodes 1 --replays` (15 steps, collision)
COMMITTED = Path(__file__).parents[1] / "data" / "replays" / "00000_HRC-S33-v0_drifter-test-0.json.gz"


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> Path:
    """The committed replay's episode made here, so on this platform: the bit-level checks use it."""
    out = tmp_path_factory.mktemp("fresh") / "run"
    evaluate(EvalConfig(agent="robot-script", scenarios="S33", episodes=1, workers=0, out=str(out), replays=True),
             progress=False)
    return next((out / "replays").glob("*.json.gz"))


def _content(path=COMMITTED) -> dict:
    return json.loads(gzip.decompress(Path(path).read_bytes()))


def _resigned(tmp_path, change, name="changed.json.gz", source=COMMITTED) -> Path:
    """A copy of the committed replay (or ``source``) with ``change(content)`` applied and its sha256 recomputed."""
    c = _content(source)
    change(c)
    c.pop("sha256")
    return R.write(tmp_path / name, c)


def test_the_committed_replay_reproduces_bit_for_bit_where_it_was_made_and_its_outcome_elsewhere(capsys):
    assert main(["replay", str(COMMITTED)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("replay OK") and "15 steps, failure 'collision' at 7.5 s" in out
    same = _content()["platform"] == R.platform_of()
    assert ("match bit for bit" in out) == same and ("another platform" in out) == (not same)


def test_on_another_platform_the_outcome_must_still_match(tmp_path, monkeypatch):
    here = R.platform_of()
    monkeypatch.setattr(R, "platform_of", lambda: {**here, "cpu": "another CPU"})
    report = R.replay(COMMITTED)                       # the same outcome: OK, bit differences tolerated
    assert report.ok and report.other_platform
    path = _resigned(tmp_path, lambda c: c["outcome"].update(failure="timeout"))
    with pytest.raises(R.ReplayMismatch) as err:
        R.replay(path)
    assert "outcome.failure: recorded 'timeout', replayed 'collision'" in err.value.differences


def test_a_truncated_replay_is_unusable(tmp_path, capsys):
    cut = tmp_path / "cut.json.gz"
    cut.write_bytes(COMMITTED.read_bytes()[: COMMITTED.stat().st_size // 2])
    with pytest.raises(R.ReplayFileError, match="truncated"):
        R.read(cut)
    assert main(["replay", str(cut)]) == 2
    assert "truncated" in capsys.readouterr().err


def test_not_a_replay_and_a_missing_file_are_unusable(tmp_path):
    junk = tmp_path / "junk.json.gz"
    junk.write_bytes(b"not gzip at all")
    with pytest.raises(R.ReplayFileError, match="not a gzip'd replay"):
        R.read(junk)
    junk.write_bytes(gzip.compress(b'{"format": "something-else/3"}'))
    with pytest.raises(R.ReplayFileError, match="valid: 'hrc-bench-replay/1'"):
        R.read(junk)
    with pytest.raises(R.ReplayFileError, match="cannot read"):
        R.read(tmp_path / "absent.json.gz")


def test_an_edited_action_breaks_the_sha256(tmp_path, capsys):
    c = _content()
    c["actions"]["human"][3][0] = -c["actions"]["human"][3][0] or 0.5     # flipped, the sha256 left as it was
    edited = tmp_path / "edited.json.gz"
    edited.write_bytes(gzip.compress(json.dumps(c).encode()))
    with pytest.raises(R.ReplayAlteredError, match="altered"):
        R.read(edited)
    assert main(["replay", str(edited)]) == 2
    assert "does not match its sha256" in capsys.readouterr().err


def test_a_flipped_action_re_signed_plays_another_episode_and_says_where(tmp_path, fresh):
    def flip(c):
        c["actions"]["human"][3][0] = -c["actions"]["human"][3][0] or 0.5
    path = _resigned(tmp_path, flip, source=fresh)
    with pytest.raises(R.ReplayMismatch) as err:
        R.replay(path)
    diffs = err.value.differences
    assert diffs[0] == "trace: the state first differs after step 4 of 15"
    pose = [d for d in diffs if d.startswith("final_state.object.x: recorded ")]
    assert pose and "replayed" in pose[0]       # the field, both values (and their float.hex)
    assert err.value.exit_code == 1


def test_a_replay_made_under_another_behaviour_digest_names_both(tmp_path, capsys):
    other = "0" * 64
    with pytest.raises(R.ReplayAlteredError):    # changed in place: the sha256 catches it first
        c = _content()
        c["behaviour_digest"] = other
        p = tmp_path / "d.json.gz"
        p.write_bytes(gzip.compress(json.dumps(c).encode()))
        R.read(p)
    path = _resigned(tmp_path, lambda c: c.update(behaviour_digest=other))
    assert main(["replay", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"made under behaviour digest {other}" in err
    assert f"this engine's is {records.installed_behaviour_digest()}" in err


@pytest.mark.parametrize("change, fragment", [
    (lambda c: c["actions"]["g1"][2].pop(), "action of 'g1' at step 2"),
    (lambda c: c["actions"]["human"][5].__setitem__(0, 3.0), "action of 'human' at step 5"),
    (lambda c: c["actions"]["human"].pop(), "actions.human has 14 steps, the trace 15"),
    (lambda c: c["human_yield"].__setitem__(0, -1), "human_yield at step 0"),
    (lambda c: c.pop("final_state"), "lacks final_state"),
])
def test_malformed_steps_are_unusable_input(tmp_path, change, fragment):
    with pytest.raises(R.ReplayFileError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        R.read(_resigned(tmp_path, change))


def test_a_changed_outcome_is_a_mismatch_naming_the_field(tmp_path, fresh):
    """On the platform that made it, one changed metric is the one difference."""
    path = _resigned(tmp_path, lambda c: c["outcome"]["metrics"].update(duration_s=8.0), source=fresh)
    with pytest.raises(R.ReplayMismatch) as err:
        R.replay(path)
    assert err.value.differences == ["outcome.metrics.duration_s: recorded 8.0 (0x1.0000000000000p+3), "
                                     "replayed 7.5 (0x1.e000000000000p+2)"]


def test_differences_are_bit_for_bit():
    assert R.differences({"a": [1.0, 0.0]}, {"a": [1.0, -0.0]}) == ["a[1]: recorded 0.0 (0x0.0p+0), "
                                                                   "replayed -0.0 (-0x0.0p+0)"]
    assert R.differences({"a": "nan"}, R.exact({"a": float("nan")})) == []
    assert R.differences({"a": 1}, {"a": 1.0}) == ["a: recorded 1, replayed 1.0"]


def test_evaluate_replays_writes_replays_that_replay_and_change_no_outcome(tmp_path):
    out = tmp_path / "run"
    base = dict(agent="robot-script", scenarios="S33", episodes=1, workers=0, out=str(out))
    plain = evaluate(EvalConfig(**base), progress=False)           # a run made without replays …
    assert not (out / "replays").exists()
    again = evaluate(EvalConfig(**base, replays=True), progress=False)   # … resumed with them: played again
    assert again.ran == 1
    files = list((out / "replays").glob("*.json.gz"))
    assert [f.name for f in files] == [COMMITTED.name]
    made, committed = _content(files[0]), _content()
    if committed["platform"] == R.platform_of():
        for c in (made, committed):                                # where and by which install it was made
            c.pop("platform"), c.pop("sha256"), c.pop("hrc_bench")
        assert made == committed                                   # the same episode, the same actions and end
    else:                                                          # another CPU: the same episode and outcome
        assert made["episode"] == committed["episode"]
        assert {k: made["outcome"][k] for k in ("success", "failure", "steps")} == \
               {k: committed["outcome"][k] for k in ("success", "failure", "steps")}
    assert again.record["episodes"][0]["duration_s"] == plain.record["episodes"][0]["duration_s"]
    metrics = [k for k in again.record["episodes"][0] if k not in ("wall_s", "decision_ms_mean", "decision_ms_max")]
    assert {k: again.record["episodes"][0][k] for k in metrics} == {k: plain.record["episodes"][0][k] for k in metrics}
    log = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert log[-1]["replay"] == str(files[0])
    assert evaluate(EvalConfig(**base, replays=True), progress=False).ran == 0   # resumed: nothing to do
    assert R.replay(files[0]).ok


def test_replays_with_an_env_that_cannot_report_its_actions(tmp_path, fake_partners):
    cfg = EvalConfig(agent="_eval_fakes:ZeroAgent", scenarios="S11", episodes=2, workers=0,
                     out=str(tmp_path / "fake"), replays=True)
    res = evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
    assert res.exit_code == 0 and not (tmp_path / "fake" / "replays").exists()
    log = [json.loads(line) for line in (tmp_path / "fake" / "episodes.jsonl").read_text().splitlines()]
    assert all("has no applied_actions()" in e["replay_error"] for e in log)
    assert evaluate(cfg, env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False).ran == 0


def test_replay_renders_a_video(tmp_path):
    import cv2

    video = tmp_path / "ep.mp4"
    shutil.copy(COMMITTED, tmp_path / "ep.json.gz")
    report = R.replay(tmp_path / "ep.json.gz", video=video)
    cap = cv2.VideoCapture(str(video))
    assert report.ok and report.video == str(video) and int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == 16
