"""scripts/plot_learning_curves.py --table on a landed run's training log (docs/curves/NAME/training)."""
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import plot_learning_curves as script  # noqa: E402


def _landed_log(tmp_path):
    from torch.utils.tensorboard import SummaryWriter
    log = tmp_path / "docs/curves/track100k-pcgrad-mix-s0/training"
    (log / "tb").mkdir(parents=True)
    (log / "config.json").write_text(json.dumps({"agent": "pcgrad", "seed": 3}))
    w = SummaryWriter(str(log / "tb"))
    for i in range(30):                       # the last 20 iterations: scripted 0.5, learned 1.0, all 0.75
        step = 512 * (i + 1)
        for tag, v in (("episode/return", 20.0), ("episode/success_rate", 0.75 if i >= 10 else 0.0),
                       ("episode/success_rate/scripted_partner", 0.5 if i >= 10 else 0.0),
                       ("episode/success_rate/learned_human", 1.0 if i >= 10 else 0.0),
                       ("perf/collect_s", 25.0), ("perf/update_s", 2.0), ("perf/steps_per_s", 19.0),
                       ("perf/host_probe_us", 160.0 + i % 3)):
            w.add_scalar(tag, v, step)
    w.close()
    return log


def test_the_table_alone_writes_no_figure_and_out_asks_for_one(tmp_path, monkeypatch, capsys):
    log = _landed_log(tmp_path)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "docs/img").mkdir(parents=True)
    monkeypatch.setattr(sys, "argv", ["plot_learning_curves.py", str(log), "--table"])
    script.main()
    assert "track100k-pcgrad-mix-s0" in capsys.readouterr().out
    assert not (tmp_path / "docs/img/learning_curves.png").exists()     # a committed figure stays as it is
    monkeypatch.setattr(sys, "argv", ["plot_learning_curves.py", str(log), "--table", "--out", "t.png"])
    script.main()
    assert (tmp_path / "t.png").stat().st_size > 0


def test_the_table_reads_a_landed_training_log_with_success_apart_by_partner(tmp_path):
    log = _landed_log(tmp_path)
    row = script.run_table([str(log)]).splitlines()[-1]
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[:4] == ["track100k-pcgrad-mix-s0", "pcgrad", "3", "15,360"]
    assert cells[5:9] == ["19.0", "25.0", "2.0", "161"]
    assert cells[9] == "75.0 % / 50.0 % / 100.0 %"
