"""One training configuration for every reference learner (SPEC.md §5, paper Table II).

"minibatch 16" is read as **16 minibatches per epoch** (rsl-rl's ``num_mini_batches``): a rollout of
``rollout_steps × num_envs`` transitions is shuffled and cut into 16 equal parts each epoch. The paper
trains in Isaac Lab, whose PPO configs always give this number as a count of minibatches, and a
minibatch of 16 *samples* would mean ~10^8 gradient steps for the paper's 2e9 steps.
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

from hrc_bench.errors import UnknownNameError
from hrc_bench.task.reward import VERSIONS as REWARD_VERSIONS, RewardConfig

def registered_scenarios() -> tuple[str, ...]:
    """Every registered scenario id (entry-point group ``hrc_bench.scenarios``), in name order."""
    from hrc_bench import plugins
    return tuple(plugins.names("scenarios"))


SCENARIOS = registered_scenarios()
"""The default training scenarios: every registered one, read from the registry (never typed out)."""
CRITICS = ("V(s)", "V(s,a)")
BACKENDS = ("local", "ray")


@dataclass
class TrainConfig:
    """Defaults of SPEC.md §5; every field is JSON-serialisable and written into each checkpoint."""

    agent: str = "mappo"                      #: algorithm name (entry point in ``hrc_bench.agents``)
    scenarios: tuple[str, ...] = SCENARIOS    #: scenario ids, cycled over the sub-environments
    learners: tuple[str, ...] = ("g1", "human")  #: agents that learn; the others are scripted by the env
    total_steps: int = 1_000_000              #: environment steps summed over sub-envs (one vector step = num_envs)
    num_envs: int = 8                         #: sub-environments
    workers: int = 0                          #: env workers: processes ("local"; 0 = in this process) or Ray actors
    backend: str = "local"                    #: where the env workers run: "local" processes or "ray" actors
    ray_address: str | None = None            #: backend "ray": ray.init address ("auto", "ray://host:10001"); None = local Ray
    rollout_steps: int = 64                   #: steps per sub-env per iteration (batch = rollout_steps × num_envs)
    epochs: int = 10                          #: optimisation epochs per iteration
    num_minibatches: int = 16                 #: "minibatch 16": minibatches per epoch (see module docstring)
    lr: float = 1e-4                          #: Adam learning rate at step 0
    lr_schedule: str = "cosine"               #: "cosine" (to lr_min at total_steps) or "constant"
    lr_min: float = 0.0                       #: final learning rate of the cosine schedule
    weight_decay: float = 1e-4                #: Adam (L2) weight decay
    max_grad_norm: float = 10.0               #: gradient-norm clip per network
    entropy_coef: float = 0.01                #: entropy bonus
    gamma: float = 0.99                       #: discount
    gae_lambda: float = 0.95                  #: GAE λ
    clip: float = 0.2                         #: PPO ratio clip ε
    value_coef: float = 0.5                   #: weight of the value loss
    hidden: tuple[int, ...] = (256, 256, 128)  #: hidden layers of every MLP (ReLU)
    init_log_std: float = -3.0                #: initial log-std of the Gaussian actors (state-independent; σ ≈ 0.05: σ ≈ 0.2 noise alone loses most protocol-v2 train episodes, docs/TRAINING.md item 5)
    critic: str = "V(s)"                      #: centralized critic: "V(s)" (default) or the paper's "V(s,a)"
    value_norm: bool = True                   #: running mean/std normalisation of value targets
    normalize_advantage: bool = True          #: standardise advantages over the whole batch
    kl_threshold: float = 0.01                #: HATRPO trust region δ (mean KL(old‖new))
    cg_iters: int = 10                        #: HATRPO conjugate-gradient iterations
    cg_damping: float = 0.1                   #: HATRPO Fisher damping
    line_search_steps: int = 10               #: HATRPO backtracking tries
    backtrack_coef: float = 0.8               #: HATRPO step shrink per try
    accept_ratio: float = 0.5                 #: HATRPO: accept if improvement ≥ accept_ratio × expected
    reward_terms: tuple[str, ...] = ("progress", "tilt", "drop")  #: PCGrad's conflicting objectives
    anchors: str = "oracle"                   #: anchor provider of the default env factory
    profile: str = "eval"                     #: fidelity profile of the sub-envs (hrc_bench.env.config.PROFILES)
    reward: str = RewardConfig.version        #: reward version of the sub-envs (hrc_bench/task/reward.py VERSIONS):
    #: "v1" the paper's progress/tilt/drop, "v2" adds heading, success and failure terms, "v3" v1 plus a dense
    #: internal-force cost; a track may tune it
    partner_weights: dict = field(default_factory=dict)  #: train-partner model -> times each of its partners
    #: appears in the task cycle (absent: 1); over-samples hard partners. Needs a scripted partner (ppo).
    partner_protocol: str = "v1"              #: train partners: "v1" (the fixed train list) or "v2" (per-episode
    #: draws of the protocol-v2 train split, seeds disjoint from test-id)
    human_lets_go: bool = False               #: with a learned human: it lets go of the object as the task's train
    #: partner would (that partner's tolerance_n and patience_s, humans/base.py ForceTolerance), so the G1 meets
    #: in training the force limit scripted partners have in evaluation; needs "human" in learners
    scripted_partner_envs: int = 0            #: with a learned human: in sub-envs 0 … k−1 the G1 learner works
    #: beside the task's scripted train partner (its partner model acts, as in evaluation) instead of the learned
    #: human, whose rows there are masked out of its own loss: the partner mix of the human–AI coordination
    #: literature (a population with human models, Carroll et al. 2019's PPO_BC). 0: self-play only
    track: str | None = None                  #: training track (hrc_bench/evaluation/tracks.py): fixes total_steps,
    #: the profile and v2 partners; None: a run outside any track
    seed: int = 0                             #: seeds torch, numpy and the sub-envs
    checkpoint_every: int = 10                #: iterations between checkpoints
    device: str = "cpu"                       #: torch device

    def __post_init__(self):
        if self.critic not in CRITICS:
            raise UnknownNameError("critic", self.critic, CRITICS)
        if self.backend not in BACKENDS:
            raise UnknownNameError("backend", self.backend, BACKENDS)
        if self.backend == "ray" and self.workers < 1:
            raise ValueError(f"backend 'ray' runs the sub-envs in Ray actors: workers must be >= 1, got {self.workers}")
        from hrc_bench.env.config import PROFILES
        if self.profile not in PROFILES:
            raise UnknownNameError("fidelity profile", self.profile, PROFILES)
        if self.reward not in REWARD_VERSIONS:
            raise UnknownNameError("reward version", self.reward, REWARD_VERSIONS)
        if self.partner_protocol not in ("v1", "v2"):
            raise UnknownNameError("train partner protocol", self.partner_protocol, ("v1", "v2"))
        if self.track is not None:
            from hrc_bench.evaluation import tracks
            tracks.get(self.track).check(self.total_steps, self.profile)
            if self.partner_protocol != "v2":
                raise ValueError(f"track {self.track} trains beside the protocol-v2 train partners: "
                                 f"partner_protocol must be 'v2', got {self.partner_protocol!r}")
        if self.lr_schedule not in ("cosine", "constant"):
            raise UnknownNameError("lr schedule", self.lr_schedule, ("cosine", "constant"))
        for name in ("scenarios", "learners", "hidden", "reward_terms"):
            setattr(self, name, tuple(getattr(self, name)))
        self.partner_weights = dict(self.partner_weights)
        for model, w in self.partner_weights.items():
            if not isinstance(w, int) or isinstance(w, bool) or w < 1:
                raise ValueError(f"partner_weights[{model!r}] must be an integer >= 1, got {w!r}")
        if self.human_lets_go and "human" not in self.learners:
            raise ValueError("human_lets_go makes a learned human let go, but the human does not learn "
                             f"(learners {self.learners}); a scripted partner lets go by its own tolerance_n")
        if self.scripted_partner_envs:
            k = self.scripted_partner_envs
            if "human" not in self.learners:
                raise ValueError("scripted_partner_envs pairs the G1 with scripted partners in some sub-envs and "
                                 f"with the learned human in the others, but the human does not learn (learners "
                                 f"{self.learners}): every sub-env has a scripted partner already")
            if not isinstance(k, int) or isinstance(k, bool) or not 0 < k < self.num_envs:
                raise ValueError(f"scripted_partner_envs must be an integer in [1, num_envs - 1 = "
                                 f"{self.num_envs - 1}] (the learned human needs sub-envs of its own), got {k!r}")
        if self.partner_weights and "human" in self.learners:
            raise ValueError("partner_weights need a scripted partner, but the human learns "
                             f"(learners {self.learners}); only the single-agent ppo trains with partner models")

    @property
    def batch_size(self) -> int:
        return self.rollout_steps * self.num_envs

    def to_dict(self) -> dict:
        return json.loads(json.dumps(dataclasses.asdict(self)))

    @classmethod
    def from_dict(cls, d: dict) -> "TrainConfig":
        known = {f.name for f in dataclasses.fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise UnknownNameError("TrainConfig field", sorted(unknown)[0], known)
        return cls(**d)

    def replace(self, **kw) -> "TrainConfig":
        return dataclasses.replace(self, **kw)


def learning_rate(cfg: TrainConfig, step: int) -> float:
    """Learning rate at environment step ``step``: cosine from ``lr`` to ``lr_min`` over ``total_steps``."""
    if cfg.lr_schedule == "constant":
        return cfg.lr
    import math
    frac = min(max(step / max(cfg.total_steps, 1), 0.0), 1.0)
    return cfg.lr_min + 0.5 * (cfg.lr - cfg.lr_min) * (1.0 + math.cos(math.pi * frac))

