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


def _log(path):
    """A made-up traced log: one (wall_force, poses) entry per (x, y) of the G1, the object fixed."""
    return [({"object": 0.0}, {"g1": xy, "object": (1.0, 1.0)}) for xy in path]


def test_offsets_groups_pairs_by_outcome_and_averages_only_pairs_that_lasted_that_long():
    a1, b1 = _log([(0.0, 0.0), (0.1, 0.03), (0.2, 0.06)]), _log([(0.0, 0.0), (0.1, 0.0), (0.2, 0.0)])
    a2, b2 = _log([(0.0, 0.01), (0.1, 0.05)]), _log([(0.0, 0.0), (0.1, 0.01), (0.3, 0.0)])
    out = script.offsets([("collision", "success", a1, b1), ("collision", "success", a2, b2),
                          ("success", "success", b1, b1)], steps=[2, 3])
    cs = out[("collision", "success")]
    assert cs["n"] == 2
    n, mdx, mdy, lo, hi = cs[2]["g1"]
    assert n == 2 and abs(mdx) < 1e-12 and abs(mdy - 0.035) < 1e-12 and abs(lo - 0.03) < 1e-12 and abs(hi - 0.04) < 1e-12
    assert cs[3]["g1"][0] == 1 and abs(cs[3]["g1"][2] - 0.06) < 1e-12      # a2 ended after two steps
    assert cs[2]["object"][1:] == (0.0, 0.0, 0.0, 0.0)
    assert out[("success", "success")][3]["g1"][1:] == (0.0, 0.0, 0.0, 0.0)


def test_versus_pairs_replays_by_file_name(capsys, tmp_path):
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / COMMITTED.name).write_bytes(COMMITTED.read_bytes())
    assert script.main([str(COMMITTED), "--versus", str(tmp_path / "b"), "--steps", "14,15,16"]) in (0, 1)
    out = capsys.readouterr().out
    assert "== A collision, B collision: 1 pairs" in out
    assert "step  14" in out and "step  15" in out and "step  16" not in out      # the episode has 15 steps
    assert "g1 dx  +0.0 dy  +0.0" in out
