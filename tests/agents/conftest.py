import sys
from pathlib import Path

import pytest
import torch

sys.path.insert(0, str(Path(__file__).parent))
torch.set_num_threads(1)

from hrc_bench_agents.common.config import TrainConfig  # noqa: E402


@pytest.fixture
def tiny_cfg():
    """Small, fast settings for the fake env (8 envs × 16 steps = 128 samples per iteration)."""
    def make(**kw):
        base = dict(total_steps=128 * 12, rollout_steps=16, epochs=4, num_minibatches=4, lr=3e-3,
                    lr_schedule="constant", hidden=(64, 64), gamma=0.5, gae_lambda=0.9, init_log_std=-1.0,
                    kl_threshold=0.05, checkpoint_every=5)
        base.update(kw)
        return TrainConfig(**base)
    return make
