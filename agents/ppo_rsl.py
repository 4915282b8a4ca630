"""Single-agent PPO through rsl-rl-lib's ``OnPolicyRunner`` (the library's runner, PPO and MLP models).

The G1 learns (``learners=("g1",)``); the human is scripted by the env (a train-split partner model in
the default env factory). :class:`RslVecEnv` adapts our :class:`VecMultiAgentEnv` to ``rsl_rl.env.VecEnv``:
observations are a TensorDict with one group ``"policy"`` (the G1's 210 values), used by both actor and
critic (``obs_groups``); the runner never calls reset, so finished sub-envs reset inside ``step`` (SAME_STEP
autoreset) and truncations travel in ``extras["time_outs"]``.

SPEC §5 defaults rsl-rl has no key for, and how they are added: a two-method subclass of rsl-rl's
``PPO`` (:class:`SpecPPO`, named in ``algorithm.class_name``, the library's own extension point) sets
Adam's ``weight_decay`` after construction, re-initialises the MLPs orthogonally (√2 hidden, 0.01 policy
head, 1 value head) and sets a cosine learning rate before each update (rsl-rl knows only "fixed" and
"adaptive"). What stays rsl-rl's own and differs from our other learners: one Adam for actor + critic;
a clipped value loss; no value normalisation; timeouts bootstrapped with V(s_t) (not V of the final
observation); advantages standardised over the whole batch.

Supported rsl-rl-lib: 5.5 – 6.x (both tested, see docs/INSTALL.md). The one difference that reaches this
file is what ``PPO.update()`` returns: a loss dict whose ``"entropy"`` is the mean entropy H in 5.x, a
``(losses, stats)`` pair whose ``"entropy"`` is the entropy *loss* −H in 6.x; :func:`mean_losses` maps
both to the 5.x form.
"""
from __future__ import annotations

import contextlib
import io
import json
import math
from importlib.metadata import version
from pathlib import Path

import torch
from rsl_rl.algorithms import PPO
from rsl_rl.env import VecEnv
from tensordict import TensorDict
from torch import nn

from hrc_bench.env.timing import HostProbe
from hrc_bench_agents.common.config import TrainConfig
from hrc_bench_agents.common.policy_agent import PolicyAgent, with_shipped_checkpoints
from hrc_bench_agents.common.rollout import EpisodeStats, VecMultiAgentEnv, make_vec_env
from hrc_bench_agents.common.trainer import (TBWriter, TrainResult, atomic_save, checkpoint_due, make_checkpoint,
                                             resume_config, seed_everything, set_rng_state)

NAME = "ppo"
LEARNERS = ("g1",)      #: only the G1 learns; the env's partner model drives the human
RSL_RL_MAJOR = int(version("rsl-rl-lib").split(".")[0])


def mean_losses(update_result) -> dict[str, float]:
    """``PPO.update()``'s result → ``{"value", "surrogate", "entropy" (mean H, nats), ...}`` for 5.x and 6.x."""
    if isinstance(update_result, tuple):          # 6.x: (loss_dict, stats_dict), entropy reported as −H
        losses = dict(update_result[0])
        losses["entropy"] = -losses["entropy"]
        return losses
    return dict(update_result)                    # 5.x: loss_dict, entropy reported as H


class RslVecEnv(VecEnv):
    """rsl-rl view of a vector of ParallelEnvs with one learner (``agent``)."""

    def __init__(self, vec: VecMultiAgentEnv, agent: str = "g1", max_episode_length: int = 1000):
        if tuple(vec.agents) != (agent,):
            raise ValueError(f"RslVecEnv needs envs exposing only {agent!r}, got {tuple(vec.agents)}")
        self.vec, self.agent = vec, agent
        self.num_envs, self.num_actions = vec.num_envs, 11
        self.max_episode_length = max_episode_length
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long)
        self.device, self.cfg = "cpu", {}
        self.stats = EpisodeStats(self.num_envs)
        self._obs = vec.reset()

    def _td(self) -> TensorDict:
        return TensorDict({"policy": torch.as_tensor(self._obs[self.agent])}, batch_size=[self.num_envs])

    def get_observations(self) -> TensorDict:
        return self._td()

    def step(self, actions: torch.Tensor):
        step = self.vec.step({self.agent: actions.clamp(-1.0, 1.0).cpu().numpy()})
        self._obs = step.obs
        self.stats.track(step)
        dones = torch.as_tensor(step.terminated | step.truncated)
        self.episode_length_buf += 1
        self.episode_length_buf[dones] = 0
        extras = {"time_outs": torch.as_tensor(step.truncated, dtype=torch.float32)}
        return self._td(), torch.as_tensor(step.rewards), dones.long(), extras


class SpecPPO(PPO):
    """rsl-rl's PPO + Adam weight decay, orthogonal init and a cosine learning rate (SPEC §5)."""

    def __init__(self, actor, critic, storage, *, weight_decay: float = 1e-4, total_iterations: int = 1,
                 lr_min: float = 0.0, cosine: bool = True, **kwargs):
        super().__init__(actor, critic, storage, **kwargs)
        for g in self.optimizer.param_groups:
            g["weight_decay"] = weight_decay
        for model, head_gain in ((self.actor, 0.01), (self.critic, 1.0)):
            linears = [m for m in model.mlp if isinstance(m, nn.Linear)]
            for i, lin in enumerate(linears):
                nn.init.orthogonal_(lin.weight, gain=head_gain if i == len(linears) - 1 else math.sqrt(2))
                nn.init.zeros_(lin.bias)
        self.base_lr, self.lr_min, self.cosine = self.learning_rate, lr_min, cosine
        self.total_iterations, self.iteration = max(total_iterations, 1), 0
        self.after_update = None

    def update(self):
        if self.cosine:
            frac = min(self.iteration / self.total_iterations, 1.0)
            self.learning_rate = self.lr_min + 0.5 * (self.base_lr - self.lr_min) * (1 + math.cos(math.pi * frac))
            for g in self.optimizer.param_groups:
                g["lr"] = self.learning_rate
        losses = super().update()
        self.iteration += 1
        if self.after_update is not None:
            self.after_update(mean_losses(losses))
        return losses


def runner_config(cfg: TrainConfig) -> dict:
    """The OnPolicyRunner train_cfg built from a TrainConfig."""
    iters = math.ceil(cfg.total_steps / cfg.batch_size)
    return {
        "num_steps_per_env": cfg.rollout_steps,
        "save_interval": cfg.checkpoint_every,
        "obs_groups": {"actor": ["policy"], "critic": ["policy"]},
        "logger": "tensorboard",
        "actor": {"class_name": "rsl_rl.models:MLPModel", "hidden_dims": list(cfg.hidden), "activation": "relu",
                  "obs_normalization": False,
                  "distribution_cfg": {"class_name": "rsl_rl.modules.distribution:GaussianDistribution",
                                       "init_std": math.exp(cfg.init_log_std), "std_type": "log"}},
        "critic": {"class_name": "rsl_rl.models:MLPModel", "hidden_dims": list(cfg.hidden), "activation": "relu",
                   "obs_normalization": False},
        "algorithm": {"class_name": "hrc_bench_agents.ppo_rsl:SpecPPO", "num_learning_epochs": cfg.epochs,
                      "num_mini_batches": cfg.num_minibatches, "clip_param": cfg.clip, "gamma": cfg.gamma,
                      "lam": cfg.gae_lambda, "value_loss_coef": cfg.value_coef, "entropy_coef": cfg.entropy_coef,
                      "learning_rate": cfg.lr, "max_grad_norm": cfg.max_grad_norm, "optimizer": "adam",
                      "schedule": "fixed", "weight_decay": cfg.weight_decay, "total_iterations": iters,
                      "lr_min": cfg.lr_min, "cosine": cfg.lr_schedule == "cosine"},
    }


def actor_state_dict(rsl_actor: nn.Module) -> dict:
    """rsl-rl MLPModel actor → our GaussianActor state dict (same MLP layer indices; log-std)."""
    sd = rsl_actor.state_dict()
    out = {k: v.clone() for k, v in sd.items() if k.startswith("mlp.")}
    out["log_std"] = sd["distribution.log_std_param"].clone()
    return out


def train(cfg: TrainConfig, env_fns, out_dir=None, resume=None, progress=True) -> TrainResult:
    """Train the G1 alone with rsl-rl's OnPolicyRunner on ``env_fns`` (envs exposing only "g1")."""
    from rsl_rl.runners import OnPolicyRunner

    cfg, ckpt = resume_config(cfg.replace(agent=NAME, learners=("g1",), num_envs=len(env_fns)), resume, NAME)
    seed_everything(cfg.seed)
    out = Path(out_dir) if out_dir is not None else None
    result = TrainResult()
    vec = make_vec_env(env_fns, cfg, seed=cfg.seed)
    env = RslVecEnv(vec)
    log = None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        log = open(out / "rsl_rl.log", "a")
        (out / "config.json").write_text(json.dumps(cfg.to_dict(), indent=2))
    bar, writer = None, TBWriter(out)   # our per-iteration figures (training SR) beside rsl-rl's own tags
    probe = HostProbe()                 # the host's speed, as in the shared trainer
    try:
        with contextlib.redirect_stdout(log or io.StringIO()):   # rsl-rl prints its reports
            runner = OnPolicyRunner(env, runner_config(cfg), log_dir=str(out / "tb") if out else None, device="cpu")
        alg: SpecPPO = runner.alg
        if ckpt is not None:
            alg.load(ckpt["algorithm"]["rsl_rl"], None, True)
            result.iteration, result.global_step = ckpt["iteration"], ckpt["global_step"]
            runner.current_learning_iteration = alg.iteration = result.iteration
            set_rng_state(ckpt["rng"])
        if progress:
            from tqdm import tqdm
            bar = tqdm(total=cfg.total_steps, initial=min(result.global_step, cfg.total_steps), unit="step",
                       desc=NAME, dynamic_ncols=True)

        def save():
            state = make_checkpoint(NAME, cfg, {"g1": actor_state_dict(alg.get_policy())},
                                    {"rsl_rl": alg.save()}, result.iteration, result.global_step)
            path = out / "checkpoints" / f"iter_{result.iteration:06d}.pt"
            atomic_save(state, path)
            atomic_save(state, out / "checkpoint_last.pt")
            result.checkpoint = str(path)

        def after_update(losses):
            result.iteration += 1
            result.global_step += cfg.batch_size
            info = {f"g1/{k}": v for k, v in losses.items()}
            info["g1/policy_loss"] = losses["surrogate"] - cfg.entropy_coef * losses["entropy"]
            info.update(env.stats.pop())
            info.update({"train/lr": alg.learning_rate, "train/iteration": result.iteration,
                         "perf/host_probe_us": probe.measure()})
            result.history.append(dict(info, global_step=result.global_step))
            writer.log(info, result.global_step)
            if bar is not None:
                bar.update(min(cfg.batch_size, cfg.total_steps - bar.n))
            if out is not None and checkpoint_due(cfg, result.iteration, result.global_step):
                save()

        alg.after_update = after_update
        remaining = math.ceil(max(cfg.total_steps - result.global_step, 0) / cfg.batch_size)
        if remaining:
            with contextlib.redirect_stdout(log or io.StringIO()):   # rsl-rl prints its reports
                runner.learn(num_learning_iterations=remaining)
        if out is not None and (result.checkpoint is None or not result.checkpoint.endswith(
                f"iter_{result.iteration:06d}.pt")):
            save()
    finally:
        if bar is not None:
            bar.close()
        if log is not None:
            log.close()
        probe.close()
        writer.close()
        vec.close()
    return result


@with_shipped_checkpoints(NAME)
def load(checkpoint: str | None = None, **kwargs) -> PolicyAgent:
    """Agent factory (entry point ``hrc_bench.agents: ppo``); controls ("g1",)."""
    kwargs.setdefault("controls", ("g1",))
    return PolicyAgent.from_checkpoint(NAME, checkpoint, **kwargs)
