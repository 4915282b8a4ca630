"""env/sensing.py: what the agents' views carry besides the ray distances."""
import numpy as np

import hrc_bench
from hrc_bench.cognition.egomap import ray_hits


def test_views_mark_the_rays_that_hit_the_partner():
    """Each agent's rays may see the walls and its partner; the view marks the partner's hits (``ray_own``):
    any it marks lie on the partner's body, and every hit it does not mark lies on one of S21's walls."""
    env = hrc_bench.parallel_env("HRC-S21-v0", human="follower")
    try:
        env.reset(seed=0)
        core = env.core
        snap = core.sensing.read(core.spec, core.world.obj.state())
        for a, other in (("g1", "human"), ("human", "g1")):
            v = snap.views[a]
            assert v.ray_own.shape == (36,) and v.ray_own.dtype == bool
            ends, hit, own = ray_hits(v, own_hits="sensed")
            assert not (own & ~hit).any()
            partner = np.asarray(snap.states[other].base_xy)
            assert (np.hypot(*(ends[own] - partner).T) < 0.45).all(), a
            walls = ends[hit & ~own]
            assert len(walls) and (np.abs(walls[:, 0] - 2.5) < 0.1).all(), a   # S21's two walls stand at x = 2.5
    finally:
        env.close()
