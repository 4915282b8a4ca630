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
