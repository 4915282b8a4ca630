"""``hrc-bench train``: train a reference agent (entry point ``hrc_bench.commands: train``).

COMMAND = (add_arguments, run): the engine's CLI adds a ``train`` sub-parser, calls ``add_arguments`` on it
and ``run(args)`` when it is chosen. The default sub-envs (:func:`default_env_fns`) cycle, episode by
episode, through every scenario and every train-split partner (:class:`TaskCycleEnv`).
"""
from __future__ import annotations

import argparse
import functools
import importlib
import sys
import time
import types

import numpy as np

from hrc_bench.task.reward import VERSIONS as REWARD_VERSIONS, RewardConfig
from hrc_bench_agents.common.config import BACKENDS, SCENARIOS, TrainConfig


def algorithms() -> dict[str, str]:
    """``{agent name: module}`` of every trainable agent: the entry points of ``hrc_bench.agents`` whose
    module has a ``train(cfg, env_fns, out_dir, resume, progress)`` function. A new algorithm is one file
    (with ``train``, ``load`` and, if only the G1 learns, ``LEARNERS = ("g1",)``) plus one entry point."""
    from hrc_bench import plugins
    out = {}
    for name, ep in sorted(plugins.entry_points("agents").items()):
        module = ep.value.split(":", 1)[0]
        try:
            if callable(getattr(importlib.import_module(module), "train", None)):
                out[name] = module
        except Exception:          # a broken plugin is reported by `hrc-bench list`, not here
            continue
    return out


def learners_of(module) -> tuple[str, ...]:
    """Which agents an algorithm trains: its module's ``LEARNERS`` (default: both, the MARL setting)."""
    return tuple(getattr(module, "LEARNERS", ("g1", "human")))


def env_overrides(profile: str = "eval", reward: str = RewardConfig.version) -> dict | None:
    """The EnvConfig overrides of a training env: its fidelity ``profile`` and ``reward`` version (None when
    both are the env's defaults, so that a default env is built exactly as for evaluation)."""
    out = {} if profile == "eval" else {"profile": profile}
    if reward != RewardConfig.version:
        out["reward"] = {"version": reward}
    return out or None


def make_env(scenario: str, partner: dict, anchors: str, learners: tuple[str, ...], profile: str = "eval",
             reward: str = RewardConfig.version, config: dict | None = None):
    """One env of one scenario and train partner, of fidelity ``profile`` and reward version ``reward``
    (module-level so that it pickles for any start method); ``config``: further EnvConfig overrides (a
    diagnostic's, e.g. ``{"wbc": {"wbc_rate": 40.0}}``; a profile's own fields win over them)."""
    import hrc_bench
    overrides = {**(env_overrides(profile, reward) or {}), **(config or {})} or None
    return hrc_bench.parallel_env(scenario, human=partner["model"], human_params=partner.get("params"),
                                  anchors=anchors, learners=tuple(learners), partner_id=partner.get("id"),
                                  config=overrides)


class TaskCycleEnv:
    """A PettingZoo ParallelEnv that moves to the next (scenario, partner) task at every reset.

    ``tasks`` is the list of (scenario id, partner dict); the env's k-th episode runs task
    ``(offset + k * stride) mod len(tasks)``. With sub-env i given ``offset=i, stride=N`` the N sub-envs
    together take the tasks in order, 0, 1, 2, …, so every scenario and every partner is trained on,
    whatever N is. A task change switches the env's scenario and partner in place (``HRCCore.set_task``; the
    reset rebuilds the world as for any reset) instead of building a new env (0.35–0.9 s).

    With ``human_lets_go`` (a learned human only) the learner's human lets go of the object as the task's
    partner model would: that model's ``ForceTolerance`` (its drawn ``tolerance_n`` and ``patience_s``,
    humans/base.py), reset with it at every reset, judges each policy period's internal force (the env's
    ``privileged_state``, what a scripted partner feels), and once it lets go every later step asks
    ``human_grip=False``, one step after the period that exceeded the limit, as a scripted partner's next act
    does. It ignores a role-switch partner's role (the learned human has none).

    With ``scripted_human`` (a learned human only; ``TrainConfig.scripted_partner_envs``) the task's partner
    model drives the human, as in evaluation, while the env still exposes the human to the learner: its
    observation is the one the partner model acts from, its action is taken and not applied, and it gets the
    team's reward and the G1's done flags (the learner masks those rows out of the human's loss:
    ``RolloutBuffer.acted``). ``human_lets_go`` then does nothing: the partner lets go by itself.
    """

    metadata = {"name": "hrc_bench_task_cycle_v0"}

    def __init__(self, tasks: list, offset: int, stride: int, anchors: str, learners: tuple[str, ...],
                 profile: str = "eval", reward: str = RewardConfig.version, human_lets_go: bool = False,
                 scripted_human: bool = False):
        if not tasks:
            raise ValueError("TaskCycleEnv needs at least one (scenario, partner) task")
        if (human_lets_go or scripted_human) and "human" not in learners:
            raise ValueError(f"{'human_lets_go' if human_lets_go else 'scripted_human'} needs a learned human "
                             "(learners without 'human': the scripted partner acts and lets go by itself)")
        self.tasks, self.offset, self.stride = list(tasks), int(offset), max(int(stride), 1)
        self.anchors, self.learners, self.profile, self.reward = anchors, tuple(learners), profile, reward
        self.scripted_human = bool(scripted_human)
        self.human_lets_go = bool(human_lets_go) and not self.scripted_human
        self.episode = 0                      # episodes started
        self.task = None                      # the current task index
        self.env = self._build(self._task_index(0))
        self.possible_agents = list(self.env.possible_agents) + (["human"] if self.scripted_human else [])

    def _task_index(self, k: int) -> int:
        return (self.offset + k * self.stride) % len(self.tasks)

    def _build(self, index: int):
        scenario, partner = self.tasks[index]
        self.task = index
        acting = tuple(a for a in self.learners if a != "human") if self.scripted_human else self.learners
        return make_env(scenario, partner, self.anchors, acting, self.profile, self.reward)

    def _switch(self, index: int) -> None:
        """Move to task ``index`` in the same env (``HRCCore.set_task``: the same episodes as a new env,
        without building one), or build a new env where the env offers no such switch."""
        core = getattr(self.env, "core", None)
        if core is None or not hasattr(core, "set_task"):
            self.env.close()
            self.env = self._build(index)
            return
        scenario, partner = self.tasks[index]
        core.set_task(scenario, partner["model"], partner.get("params"), partner.get("id"))
        self.task = index

    @property
    def agents(self):
        return list(self.env.agents) + (["human"] if self.scripted_human and self.env.agents else [])

    def _with_human(self, out: tuple) -> tuple:
        """A scripted-human step's or reset's dicts with the human's entries added: its observation from the
        env (what its partner model acts from), the G1's reward, done flags and info."""
        obs, *rest = out
        obs = dict(obs, human=np.asarray(self.env.core.obs["human"], dtype=np.float32).copy())
        return (obs, *(dict(d, human=d["g1"]) for d in rest))

    def observation_space(self, agent):
        return self.env.observation_space(agent)

    def action_space(self, agent):
        return self.env.action_space(agent)

    def reset(self, seed=None, options=None):
        index = self._task_index(self.episode)
        if index != self.task:
            self._switch(index)
        self.episode += 1
        out = self.env.reset(seed=seed, options=options)
        return self._with_human(out) if self.scripted_human else out

    def step(self, actions):
        if self.scripted_human:       # the partner model acts for the human; the learner's human action is not applied
            return self._with_human(self.env.step({a: v for a, v in actions.items() if a != "human"}))
        if not self.human_lets_go:
            return self.env.step(actions)
        tolerance = getattr(self.env.core.partner, "tolerance", None)   # a model without one never lets go
        out = self.env.step(actions, human_grip=False if tolerance is not None and tolerance.let_go else None)
        state = self.env.privileged_state()
        if state is not None and tolerance is not None:      # reset with the partner at every env reset
            tolerance.feel(types.SimpleNamespace(dt=self.env.core.world.dt_policy,
                                                 internal_force=state["internal_force"]))
        return out

    def describe(self) -> dict:
        return self.env.describe()

    def close(self):
        self.env.close()


def weighted_partners(partners: list[dict], weights: dict[str, int] | None) -> list[dict]:
    """``partners`` with each partner of model m listed ``weights[m]`` times (absent: once), the repeats
    spread out: round r lists, in order, every partner whose weight exceeds r. Unknown models raise."""
    weights = dict(weights or {})
    models = sorted({p["model"] for p in partners})
    for m in weights:
        if m not in models:
            from hrc_bench.errors import UnknownNameError
            raise UnknownNameError("partner model in partner_weights", m, models)
    rounds = max(weights.values(), default=1)
    return [p for r in range(rounds) for p in partners if weights.get(p["model"], 1) > r]


def training_tasks(scenarios, partners: list[dict], learners: tuple[str, ...],
                   weights: dict[str, int] | None = None, keep_partners: bool = False) -> list:
    """Scenario-major list of (scenario, partner) tasks: consecutive tasks change the scenario, and the
    partner moves on after each round of scenarios; ``weights`` repeats the partners of some models
    (:func:`weighted_partners`). When the human learns too, no scripted partner ever acts, so the tasks
    are the scenarios alone (one placeholder partner, no needless env rebuilds), unless ``keep_partners``
    (``TrainConfig.human_lets_go``: the learned human lets go as each task's partner would)."""
    partners = weighted_partners(partners, weights)
    if "human" in learners and not keep_partners:
        partners = partners[:1]
    return [(scenarios[k % len(scenarios)], partners[(k // len(scenarios)) % len(partners)])
            for k in range(len(scenarios) * len(partners))]


V2_TRAIN_EPISODES = 630
"""Protocol-v2 train tasks per scenario (ten 63-episode manifests' worth of partner draws)."""


def v2_training_tasks(scenarios, learners: tuple[str, ...], weights: dict[str, int] | None = None,
                      episodes: int = V2_TRAIN_EPISODES, keep_partners: bool = False) -> list:
    """(scenario, partner) tasks from the protocol-v2 ``train`` manifest: every registered partner model,
    its parameters drawn per task as for evaluation (hrc_bench/humans/splits.py) with the train split's
    seeds, which no test split shares; ordered episode-major, so consecutive tasks change the scenario.
    ``weights`` repeats the tasks of some models; with a learned human the scenarios alone, unless
    ``keep_partners`` (as :func:`training_tasks`)."""
    from hrc_bench.evaluation.manifest import build_manifest_v2
    specs = sorted(build_manifest_v2(list(scenarios), "train", episodes), key=lambda s: (s.episode, s.scenario_id))
    if "human" in learners and not keep_partners:  # no scripted partner acts: one placeholder per scenario
        return [(sid, dict(specs[0].partner)) for sid in scenarios]
    weights = weights or {}
    return [(s.scenario_id, dict(s.partner)) for s in specs for _ in range(int(weights.get(s.partner["model"], 1)))]


def default_env_fns(cfg: TrainConfig) -> list:
    """``cfg.num_envs`` factories of :class:`TaskCycleEnv` over every scenario of ``cfg.scenarios`` and
    every train partner (``cfg.partner_protocol``: v1's train list, or v2's per-episode train draws,
    :func:`v2_training_tasks`): sub-env i takes tasks i, i + N, i + 2N, … With ``cfg.scripted_partner_envs`` = k
    (a learned human), sub-envs 0 … k−1 cycle over every train partner the same way (scripted: the partner model
    drives the human) and sub-envs k … N−1 over the self-play tasks."""
    def tasks(keep: bool) -> list:
        if cfg.partner_protocol == "v2":
            return v2_training_tasks(tuple(cfg.scenarios), tuple(cfg.learners), cfg.partner_weights,
                                     keep_partners=keep)
        from hrc_bench.humans.splits import partners
        return training_tasks(tuple(cfg.scenarios), partners("train"), tuple(cfg.learners), cfg.partner_weights,
                              keep_partners=keep)

    def group(task_list: list, envs: range, scripted: bool) -> list:
        return [functools.partial(TaskCycleEnv, task_list, i - envs.start, len(envs), cfg.anchors,
                                  tuple(cfg.learners), cfg.profile, cfg.reward,
                                  human_lets_go=cfg.human_lets_go, scripted_human=scripted)
                for i in envs]

    k = cfg.scripted_partner_envs     # sub-envs 0 … k-1 beside the scripted train partners, the rest self-play
    return (group(tasks(True), range(k), True) if k else []) + \
        group(tasks(cfg.human_lets_go), range(k, cfg.num_envs), False)


def algorithm_module(name: str):
    """The module of trainable agent ``name``; UnknownNameError naming the trainable ones otherwise."""
    table = algorithms()
    if name not in table:
        from hrc_bench.errors import UnknownNameError
        raise UnknownNameError("trainable agent", name, sorted(table))
    return importlib.import_module(table[name])


def add_arguments(parser: argparse.ArgumentParser) -> None:
    d = TrainConfig()
    trainable = sorted(algorithms())   # empty without torch: `run` then says what to install
    parser.add_argument("--agent", required=True, choices=trainable or None,
                        help="algorithm to train" if trainable else "algorithm to train (none: torch is missing)")
    parser.add_argument("--scenarios", nargs="+", default=list(SCENARIOS), metavar="ID",
                        help="scenario ids, cycled over the sub-envs (default: all nine)")
    parser.add_argument("--steps", type=int, default=None,
                        help="total environment steps (all sub-envs); with --track, the track's budget")
    parser.add_argument("--track", default=None, metavar="NAME",
                        help="train on a fixed-budget track (100k, 1M; docs/TRAINING.md): its steps, its first "
                             "profile unless --profile, the protocol-v2 train partners")
    parser.add_argument("--partners", default=None, choices=("v1", "v2"),
                        help="train partners: v1's fixed train list (default) or protocol v2's per-episode "
                             "train draws (default with --track)")
    parser.add_argument("--envs", type=int, default=d.num_envs, help="number of sub-envs")
    parser.add_argument("--workers", type=int, default=2,
                        help="env workers holding the sub-envs: processes, or Ray actors with --backend ray "
                             "(0: in the trainer's process, local only)")
    parser.add_argument("--backend", default=d.backend, choices=BACKENDS,
                        help="local: worker processes on this machine; ray: Ray actors (docs/TRAINING.md)")
    parser.add_argument("--ray-address", default=None, metavar="ADDR",
                        help="--backend ray: the cluster to join (auto, host:6379, ray://host:10001); "
                             "default: start a local Ray")
    parser.add_argument("--seed", type=int, default=d.seed)
    parser.add_argument("--out", default=None, help="output folder (default: runs/<agent>-<time>)")
    parser.add_argument("--resume", default=None, metavar="PATH", help="checkpoint to continue from")
    parser.add_argument("--critic", default=d.critic, choices=["V(s)", "V(s,a)"], help="centralized critic")
    parser.add_argument("--rollout-steps", type=int, default=d.rollout_steps, help="steps per sub-env per iteration")
    parser.add_argument("--checkpoint-every", type=int, default=d.checkpoint_every, help="iterations")
    parser.add_argument("--anchors", default=d.anchors, help="anchor provider of the envs")
    parser.add_argument("--profile", default=None, help="fidelity profile of the envs (PROFILES in hrc_bench/env/config.py): "
                        "eval by default, the track's first profile with --track (docs/TRAINING.md); speeds "
                        "and fidelity gaps in docs/BENCHMARKS.md")
    parser.add_argument("--reward", default=d.reward, choices=REWARD_VERSIONS,
                        help="reward version of the envs: v1 (the paper's progress, tilt and drop terms), v2 "
                             "(adds heading, success and failure terms) or v3 (v1 plus a dense cost of the "
                             "internal force a partner lets go under; hrc_bench/task/reward.py)")
    parser.add_argument("--init-log-std", type=float, default=d.init_log_std,
                        help="initial log-std of the actors (a residual policy on a working nominal "
                             "controller explores best close to it)")
    parser.add_argument("--partner-weights", type=parse_partner_weights, default={}, metavar="MODEL=N,...",
                        help="list each train partner of MODEL N times in the task cycle, e.g. drifter=3 "
                             "(ppo only: the MARL agents train beside a learned human)")
    parser.add_argument("--human-lets-go", action="store_true",
                        help="MARL agents: the learned human lets go of the object as each task's train partner "
                             "would (its tolerance_n for patience_s), as scripted partners do in evaluation")
    parser.add_argument("--scripted-partner-envs", type=int, default=d.scripted_partner_envs, metavar="K",
                        help="MARL agents: in K of the sub-envs the G1 learns beside the scripted train partners "
                             "(the human's rows there are masked out of its loss), in the others beside the "
                             "learned human (default 0: self-play only)")
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def parse_partner_weights(text: str) -> dict[str, int]:
    """``"drifter=3,follower=2"`` -> ``{"drifter": 3, "follower": 2}``."""
    out = {}
    for item in filter(None, (t.strip() for t in text.split(","))):
        model, eq, n = item.partition("=")
        if not eq or not n.strip().isdigit() or int(n) < 1:
            raise argparse.ArgumentTypeError(f"{item!r} is not MODEL=N with N an integer >= 1 (e.g. drifter=3)")
        out[model.strip()] = int(n)
    return out


def config_from_args(args) -> TrainConfig:
    """The run's TrainConfig; ``--track`` fills in the steps, profile and partners it fixes (a given
    ``--steps`` must equal the track's budget: TrainConfig checks it)."""
    learners = learners_of(algorithm_module(args.agent))
    track = getattr(args, "track", None)
    steps, profile, partners = args.steps, getattr(args, "profile", None), getattr(args, "partners", None)
    if track is not None:
        from hrc_bench.evaluation import tracks
        t = tracks.get(track)
        steps = t.env_steps if steps is None else steps
        profile, partners = profile or t.profiles[0], partners or "v2"
    if steps is None:
        raise SystemExit("hrc-bench train: give --steps N or --track NAME (100k, 1M)")
    return TrainConfig(agent=args.agent, scenarios=tuple(args.scenarios), learners=learners,
                       total_steps=steps, num_envs=args.envs, workers=args.workers, backend=args.backend,
                       ray_address=args.ray_address, seed=args.seed,
                       critic=args.critic, rollout_steps=args.rollout_steps,
                       checkpoint_every=args.checkpoint_every, anchors=args.anchors,
                       profile=profile or TrainConfig.profile, init_log_std=args.init_log_std,
                       reward=getattr(args, "reward", TrainConfig.reward),
                       partner_weights=dict(args.partner_weights), partner_protocol=partners or "v1", track=track,
                       human_lets_go=getattr(args, "human_lets_go", False),
                       scripted_partner_envs=getattr(args, "scripted_partner_envs", 0))


def run(args) -> int:
    try:
        import torch
    except ModuleNotFoundError as exc:   # an engine-only install (docs/INSTALL.md)
        from hrc_bench.errors import PluginLoadError
        raise PluginLoadError(f"needs torch and rsl-rl-lib, the extra 'agents' "
                              f"(pip install 'hrc-bench[agents]'): {exc}") from exc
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
