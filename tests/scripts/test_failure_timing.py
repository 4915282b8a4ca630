"""scripts/failure_timing.py: failures of one cause counted by the step they ended on."""
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import failure_timing as script  # noqa: E402


def _ep(success, failure, steps):
    return {"success": success, "failure": failure, "steps": steps}


def test_timing_bins_only_the_named_cause_by_its_last_step():
    eps = [_ep(False, "drop", 3), _ep(False, "drop", 5), _ep(False, "drop", 14), _ep(False, "drop", 15),
           _ep(False, "collision", 2), _ep(True, None, 30)]
    t = script.timing(eps, "drop", [5, 15])
    assert t["counts"] == [1, 2, 1] and t["episodes"] == 6
    assert abs(t["sr"] - 100 / 6) < 1e-9
    assert script.timing(eps, "collision", [5, 15])["counts"] == [1, 0, 0]


def test_main_prints_one_line_per_record_and_refuses_decreasing_bins(tmp_path, capsys):
    rec = tmp_path / "a.json"
    rec.write_text(json.dumps({"episodes": [_ep(False, "drop", 2), _ep(True, None, 20)]}))
    assert script.main([str(rec)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 and out[1].startswith("a.json") and out[1].split()[-3:] == ["1", "0", "0"]
    with pytest.raises(SystemExit):
        script.main([str(rec), "--bins", "15,5"])
