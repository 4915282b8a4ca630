"""--backend ray against a local Ray instance (the fixture ``local_ray`` of tests/conftest.py; skipped when
Ray is not installed: pip install 'hrc-bench[ray]')."""
from _eval_fakes import PARTNERS, FakeEnvFactory

from hrc_bench.evaluation.runner import EvalConfig, evaluate


def test_ray_backend_matches_local_and_marks_errors(local_ray, tmp_path):
    common = dict(scenarios="S11,S21", episodes=3)
    loc = evaluate(EvalConfig(agent="_eval_fakes:CrashingAgent", workers=0, out=str(tmp_path / "l"), **common),
                   env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
    ray_res = evaluate(EvalConfig(agent="_eval_fakes:CrashingAgent", workers=1, backend="ray",
                                  out=str(tmp_path / "r"), **common),
                       env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
    strip = lambda r: [{k: v for k, v in e.items() if k not in ("wall_s", "decision_ms_mean", "decision_ms_max")}
                       for e in r.record["episodes"]]
    assert strip(loc) == strip(ray_res)
    assert ray_res.errors == loc.errors > 0 and ray_res.exit_code == 1
    assert ray_res.record["config"]["backend"] == "ray"


def test_ray_worker_that_dies_or_hangs_is_replaced(local_ray, tmp_path):
    # the dying agent's limit is generous so that Ray noticing the death is what ends its episodes, even on
    # a loaded machine (on 2 busy cores that took more than 8 s once); the stubborn one hangs for 60 s, so its
    # limit acts, and it is well above a healthy episode on the replacement actor (8 s was not, once, with an
    # evaluation of 2 workers beside the test suite: every episode of the run was killed)
    for agent, fragment, limit in (("DyingAgent", "ray worker failed", 120.0),
                                   ("StubbornAgent", "ray worker killed", 20.0)):
        res = evaluate(EvalConfig(agent=f"_eval_fakes:{agent}", scenarios="S11", episodes=4, workers=1,
                                  backend="ray", act_timeout_s=0.5, episode_timeout_s=limit, out=str(tmp_path / agent)),
                       env_factory=FakeEnvFactory(), partners=PARTNERS, progress=False)
        errs = [e for e in res.record["episodes"] if e["error"]]
        assert errs and all(fragment in e["error"] for e in errs), [e["error"] for e in errs]
        assert len(errs) < 4 and res.record["complete"]
