"""hrc-bench submit: the one path onto the board, under the one naming rule."""
import json
from pathlib import Path

import pytest
from test_leaderboard import make_record

from hrc_bench import cli
from hrc_bench.errors import ResultFileError
from hrc_bench.evaluation import records
from hrc_bench.evaluation.submit import record_name, submit

ROOT = Path(__file__).resolve().parents[2]


def clean(rec):
    rec["package"]["git_dirty"] = False
    return rec


def run_dir(tmp_path, rec, name="run"):
    d = tmp_path / name
    d.mkdir()
    (d / "result.json").write_text(json.dumps(rec))
    return d


def test_every_committed_record_is_named_by_the_rule():
    for path in sorted((ROOT / "leaderboard" / "results").glob("*.json")):
        assert path.name == record_name(records.load(path)), path.name


def test_name_rule():
    rec = make_record("happo-v0", {"S11": 60}, n=2, train_seed=2)
    assert record_name(rec) == "happo-v0__oracle__seed2__S11.json"
    rec["split"] = "test-id"
    assert record_name(rec) == "happo-v0__oracle__test-id__seed2__S11.json"
    rec["agent"]["track"] = "100k"            # a track's record never takes an untracked one's file
    assert record_name(rec) == "happo-v0__oracle__test-id__track100k__seed2__S11.json"


def test_submit_adds_then_is_a_noop_then_replaces_with_a_newer_record(tmp_path, capsys):
    board = tmp_path / "board"
    rec = clean(make_record("robot-script-v0", {"S11": 50}, n=4))
    dest, what = submit(run_dir(tmp_path, rec), board)
    assert what == "added" and dest == board / "robot-script-v0__oracle__S11.json"
    assert records.load(dest) == rec
    assert submit(run_dir(tmp_path, rec, "again"), board)[1].startswith("unchanged")
    newer = dict(rec, created="2999-01-01T00:00:00+00:00")
    assert submit(run_dir(tmp_path, newer, "newer"), board)[1].startswith("replaced")
    with pytest.raises(ResultFileError, match="as new or newer"):
        submit(run_dir(tmp_path, rec, "older"), board)
    assert cli.main(["submit", str(tmp_path / "newer"), "--dir", str(board)]) == 0
    assert "unchanged" in capsys.readouterr().out


@pytest.mark.parametrize("spoil, reason", [
    (lambda r: r.update(complete=False, episodes=r["episodes"][:1]), "schema|aggregates|incomplete"),
    (lambda r: r["package"].update(git_dirty=True), "dirty"),
    (lambda r: r.update(split="train"), "training split"),
    (lambda r: r.pop("agent"), "schema"),
])
def test_submit_refuses_what_the_board_must_not_hold(tmp_path, spoil, reason):
    rec = clean(make_record("robot-script-v0", {"S11": 50}, n=4))
    spoil(rec)
    with pytest.raises(ResultFileError, match=reason):
        submit(run_dir(tmp_path, rec), tmp_path / "board")
    assert not (tmp_path / "board").exists()
    assert cli.main(["submit", str(tmp_path / "run"), "--dir", str(tmp_path / "board")]) == 2


def test_submit_names_a_missing_run(tmp_path):
    with pytest.raises(ResultFileError, match="no result.json"):
        submit(tmp_path / "nothing", tmp_path / "board")


def test_a_protocol_v2_train_record_is_taken_for_the_generalization_table(tmp_path):
    rec = clean(make_record("happo-v0", {"S11": 50}, n=4, train_seed=0))
    rec["split"], rec["config"]["protocol"] = "train", "v2"
    dest, what = submit(run_dir(tmp_path, rec), tmp_path / "board")
    assert what == "added" and dest.name == "happo-v0__oracle__train__seed0__S11.json"
