"""``hrc-bench train``: train a reference agent (entry point ``hrc_bench.commands: train``).

COMMAND = (add_arguments, run): the engine's CLI adds a ``train`` sub-parser, calls ``add_arguments`` on it
and ``run(args)`` when it is chosen. The default env factory builds
``hrc_bench.parallel_env(scenario, human=<train-split partner>, anchors=cfg.anchors, learners=...)``,
with scenarios and train-split partners cycled over the sub-envs.
"""
from __future__ import annotations

import argparse
import functools
import importlib
import sys
import time

from hrc_bench_agents.common.config import SCENARIOS, TrainConfig

ALGORITHMS = {"ppo": "ppo_rsl", "ippo": "ippo", "mappo": "mappo", "happo": "happo", "hatrpo": "hatrpo",
              "pcgrad": "pcgrad"}


def make_env(scenario: str, partner: dict, anchors: str, learners: tuple[str, ...]):
    """One sub-env (module-level so that it pickles for any multiprocessing start method)."""
    import hrc_bench
    return hrc_bench.parallel_env(scenario, human=partner["model"], human_params=partner.get("params"),
                                  anchors=anchors, learners=tuple(learners))


def default_env_fns(cfg: TrainConfig) -> list:
    """``cfg.num_envs`` factories: sub-env i runs scenario i mod S with train-split partner i mod P."""
    from hrc_bench.humans.splits import partners
    train_partners = partners("train")
    return [functools.partial(make_env, cfg.scenarios[i % len(cfg.scenarios)],
                              train_partners[i % len(train_partners)], cfg.anchors, tuple(cfg.learners))
            for i in range(cfg.num_envs)]


def algorithm_module(name: str):
    if name not in ALGORITHMS:
        from hrc_bench.errors import UnknownNameError
        raise UnknownNameError("agent", name, ALGORITHMS)
    return importlib.import_module(f"hrc_bench_agents.{ALGORITHMS[name]}")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    d = TrainConfig()
    parser.add_argument("--agent", required=True, choices=sorted(ALGORITHMS), help="algorithm to train")
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), metavar="ID",
                        help="scenario ids, cycled over the sub-envs (default: all nine)")
    parser.add_argument("--steps", type=int, required=True, help="total environment steps (all sub-envs)")
    parser.add_argument("--envs", type=int, default=d.num_envs, help="number of sub-envs")
    parser.add_argument("--workers", type=int, default=2, help="worker processes for the sub-envs (0: inline)")
    parser.add_argument("--seed", type=int, default=d.seed)
    parser.add_argument("--out", default=None, help="output folder (default: runs/<agent>-<time>)")
    parser.add_argument("--resume", default=None, metavar="PATH", help="checkpoint to continue from")
    parser.add_argument("--critic", default=d.critic, choices=["V(s)", "V(s,a)"], help="centralized critic")
    parser.add_argument("--rollout-steps", type=int, default=d.rollout_steps, help="steps per sub-env per iteration")
    parser.add_argument("--checkpoint-every", type=int, default=d.checkpoint_every, help="iterations")
    parser.add_argument("--anchors", default=d.anchors, help="anchor provider of the envs")
    parser.add_argument("--init-log-std", type=float, default=d.init_log_std,
                        help="initial log-std of the actors (a residual policy on a working nominal "
                             "controller explores best close to it)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def config_from_args(args) -> TrainConfig:
    learners = ("g1",) if args.agent == "ppo" else ("g1", "human")
    return TrainConfig(agent=args.agent, scenarios=tuple(args.scenarios), learners=learners,
                       total_steps=args.steps, num_envs=args.envs, workers=args.workers, seed=args.seed,
                       critic=args.critic, rollout_steps=args.rollout_steps,
                       checkpoint_every=args.checkpoint_every, anchors=args.anchors,
                       init_log_std=args.init_log_std)


def run(args) -> int:
    import torch
    torch.set_num_threads(1)
    cfg = config_from_args(args)
    module = algorithm_module(args.agent)
    out = args.out or f"runs/{args.agent}-{time.strftime('%Y%m%d-%H%M%S')}"
    if args.resume:     # the sub-envs must match the checkpoint's learners and scenarios
        from hrc_bench_agents.common.trainer import resume_config
        env_cfg, _ = resume_config(cfg, args.resume, args.agent)
        env_cfg = env_cfg.replace(num_envs=cfg.num_envs)
    else:
        env_cfg = cfg
    result = module.train(cfg, default_env_fns(env_cfg), out_dir=out, resume=args.resume,
                          progress=not args.no_progress)
    print(f"{args.agent}: {result.global_step} steps, {result.iteration} iterations; checkpoint {result.checkpoint}",
          file=sys.stderr)
    return 0


COMMAND = (add_arguments, run)
