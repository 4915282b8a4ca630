"""hrc-bench: a benchmark suite for human–humanoid collaborative transport.

    import gymnasium, hrc_bench
    env = gymnasium.make("HRC-S33-v0", human="follower")      # the G1's view, a scripted partner
    penv = hrc_bench.parallel_env("HRC-S33-v0")               # PettingZoo: agents "g1" and "human"

Importing the package registers the gymnasium ids of every scenario in the ``hrc_bench.scenarios``
entry-point group (and ``gymnasium.make("hrc_bench:HRC-S33-v0")`` imports it for you).
"""
from __future__ import annotations

__version__ = "0.1.0"


def parallel_env(scenario_id: str, **kwargs):
    """A PettingZoo ``ParallelEnv`` of ``scenario_id`` (e.g. ``"HRC-S33-v0"``); kwargs as
    :class:`hrc_bench.env.parallel.HRCParallelEnv` (human, human_params, anchors, learners, render_mode, config)."""
    from hrc_bench.env.parallel import HRCParallelEnv
    return HRCParallelEnv(scenario_id, **kwargs)


def _register_gymnasium() -> None:
    import gymnasium

    from hrc_bench import plugins
    for sid in plugins.names("scenarios"):
        if sid not in gymnasium.registry:
            gymnasium.register(id=sid, entry_point="hrc_bench.env.gym_env:HRCGymEnv", kwargs={"scenario_id": sid},
                               disable_env_checker=True, order_enforce=True)


_register_gymnasium()
