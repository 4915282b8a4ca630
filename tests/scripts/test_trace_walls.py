"""scripts/trace_walls.py on the committed S33 collision replay: it names the body that met the wall."""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))

import trace_walls as script  # noqa: E402

COMMITTED = ROOT / "tests" / "data" / "replays" / "00000_HRC-S33-v0_drifter-test-0.json.gz"


def test_the_collision_replay_shows_a_wall_force_above_the_limit_on_its_last_step(capsys):
    from hrc_bench.env.config import EnvConfig
    from hrc_bench.evaluation import replay as rp
    limit = EnvConfig().collision_force_n                       # the replay's env: the default config
    log: list = []
    report = rp.replay(COMMITTED, env_factory=script.traced_factory(log))
    assert report.ok or report.other_platform
    assert len(log) == 15                                        # one entry per policy step the episode played
    walls, poses = log[-1]
    assert set(walls) == {"object", "g1", "human"} and set(poses) == {"object", "g1", "human"}
    assert max(walls.values()) > limit  # what made it a collision
    assert all(max(w.values()) <= limit for w, _ in log[:-1])
    assert script.main([str(COMMITTED)]) in (0, 1)
    out = capsys.readouterr().out
    assert "collision after 15 steps; first wall contact > 1 N at step 14" in out and "step  15" in out


def test_summary_prints_one_line_per_episode_with_its_first_contact_and_peak(capsys):
    from hrc_bench.env.config import EnvConfig
    assert script.main(["--summary", str(COMMITTED)]) in (0, 1)
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip()]
    assert len(lines) == 1
    line = lines[0]
    assert line.startswith(COMMITTED.name) and "collision  15 steps" in line and "first contact  14" in line
    peak = float(line.split("peak")[1].split("N")[0])
    assert peak > EnvConfig().collision_force_n and "(object)" in line   # the board, as in the step trace
