import hashlib
import subprocess
import sys

SCRIPT = """
import hashlib, numpy as np, hrc_bench
env = hrc_bench.parallel_env("HRC-S22-v0", human="noisy")
obs, _ = env.reset(seed=7)
h = hashlib.sha256()
rng = np.random.default_rng(3)
for _ in range(4):
    for a in ("g1", "human"):
        h.update(obs[a].tobytes())
    acts = {a: rng.uniform(-1, 1, 11).astype(np.float32) for a in env.agents}
    obs, rew, term, trunc, info = env.step(acts)
    h.update(np.float64(rew["g1"]).tobytes())
    if not env.agents:
        break
print(h.hexdigest())
"""


def run():
    return subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, check=True).stdout.split()[-1]


def test_same_seed_is_bit_identical_across_processes():
    assert run() == run()


def test_set_task_plays_the_episodes_a_new_env_would():
    """HRCCore.set_task (used by training's task cycle) gives bit for bit the episode of a new env."""
    import numpy as np
    import pytest

    import hrc_bench
    from hrc_bench.errors import ResetNeededError

    def episode(env, seed, n=3):
        env.reset(seed=seed)
        out = []
        for _ in range(n):
            env.step({"g1": np.full(11, 0.2, np.float32)})
            out.append(env.state().copy())
        return np.array(out)

    fresh = hrc_bench.parallel_env("HRC-S21-v0", human="drifter", learners=("g1",), partner_id="d")
    want = episode(fresh, 4)
    fresh.close()
    env = hrc_bench.parallel_env("HRC-S11-v0", human="leader", learners=("g1",))
    episode(env, 1)
    env.core.set_task("HRC-S21-v0", "drifter", None, "d")
    with pytest.raises(ResetNeededError):
        env.core.step({})
    assert np.array_equal(episode(env, 4), want)
    assert env.describe()["scenario_id"] == "HRC-S21-v0" and env.describe()["partner"]["id"] == "d"
    env.close()


def _episode(env, seed, n=4):
    import numpy as np
    env.reset(seed=seed)
    out = [env.state().copy()]
    for _ in range(n):
        env.step({"g1": np.full(11, 0.2, np.float32)})
        out.append(env.state().copy())
        if not env.agents:
            break
    return out


def test_every_scenario_rebuilt_in_place_plays_the_episode_a_new_env_would(monkeypatch):
    """The same scenario's next reset keeps the G1 loaded (World._rebuild_in_place): still, bit for bit, the
    episode of a new env, after an episode that left contacts and velocities behind."""
    import numpy as np
    import pybullet

    import hrc_bench
    from hrc_bench import plugins
    loads = []
    real = pybullet.loadURDF
    monkeypatch.setattr(pybullet, "loadURDF", lambda *a, **k: loads.append(a[0]) or real(*a, **k))
    for sid in sorted(p.name for p in plugins.info("scenarios") if p.dist == "hrc-bench"):
        fresh = hrc_bench.parallel_env(sid, human="noisy", learners=("g1",))
        want = _episode(fresh, 4)
        fresh.close()
        env = hrc_bench.parallel_env(sid, human="noisy", learners=("g1",))
        _episode(env, 1, n=6)
        before = len(loads)
        got = _episode(env, 4)
        assert len(loads) == before                                # rebuilt in place: the G1 was not reloaded
        assert len(got) == len(want) and all(np.array_equal(a, b) for a, b in zip(got, want)), sid
        env.close()
