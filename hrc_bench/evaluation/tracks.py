"""Fixed-budget training tracks: what a learned row on the board was allowed to train with.

Like the sample-efficiency benchmarks of the field (Atari-100k, DMC-500k), a track fixes the training
budget so that algorithms are compared at the same cost, and the board never ranks a 1M-step agent beside
a 100k-step one (docs/TRAINING.md, "Tracks").

- **A step** is one policy step of one environment: one ``env.step`` of one sub-env, 0.5 s of simulated time,
  in which the G1's policy acts once (and, for the MARL agents, the learned human too: their steps are the
  same steps, not counted again). A vectorised step over N sub-envs is N steps. ``TrainConfig.total_steps``
  counts exactly these.
- **Partners**: the protocol-v2 ``train`` split (per-episode draws from the id ranges, seeds disjoint from
  test-id; hrc_bench/humans/splits.py), on every registered scenario. A MARL agent trains beside its own
  learned human instead and meets the scripted partners only when evaluated.
- **Profile**: the first of ``Track.profiles`` by default, any of them by choice (docs/BENCHMARKS.md gives their
  speeds and fidelity gaps); evaluation is always ``eval``.
- **May be tuned**: the algorithm's hyperparameters, networks, reward version and partner weighting; the
  budget counts the steps of the run that made the checkpoint (tuning runs are not counted, as in
  Atari-100k), and every checkpoint of a track is evaluated on the full test-id and test-ood manifests.

A record's ``agent.track`` is the track the checkpoint was trained on (read from its training config), or
:data:`UNTRAINED` for an agent that does not learn (robot-script, the privileged reference: shown in every
track's table as baselines), or None for a learned agent trained outside any track.
"""
from __future__ import annotations

from dataclasses import dataclass

UNTRAINED = "none"
"""``agent.track`` of an agent that does not learn."""


@dataclass(frozen=True)
class Track:
    """A training budget: ``env_steps`` policy steps (module docstring), with the fixed conditions above."""

    name: str
    env_steps: int
    #: profiles a run may train in, the first the default: ``train-v2``, whose gap on protocol v2 was not shown
    #: (docs/TRAINING.md, "Why ppo does not beat robot-script", 4), unlike ``train``'s
    profiles: tuple[str, ...] = ("train-v2", "train", "eval")
    partner_split: str = "train"                     #: protocol-v2 split of the scripted partners
    description: str = ""

    def check(self, total_steps: int, profile: str) -> None:
        """Raise ValueError unless a run of ``total_steps`` in ``profile`` belongs to this track."""
        if int(total_steps) != self.env_steps:
            raise ValueError(f"track {self.name} trains for exactly {self.env_steps} env steps, got {total_steps}")
        if profile not in self.profiles:
            raise ValueError(f"track {self.name} trains in profile {' or '.join(self.profiles)}, got {profile!r}")


TRACKS: dict[str, Track] = {t.name: t for t in (
    Track("100k", 100_000, description="100k policy steps (~14 h of simulated time): sample efficiency"),
    Track("1M", 1_000_000, description="1M policy steps (~5.8 days of simulated time)"),
)}
"""The tracks by name; a record's ``agent.track`` is one of these, :data:`UNTRAINED` or None."""


def get(name: str) -> Track:
    """The track ``name``; UnknownNameError naming the tracks otherwise."""
    if name not in TRACKS:
        from hrc_bench.errors import UnknownNameError
        raise UnknownNameError("training track", name, list(TRACKS))
    return TRACKS[name]


def of_agent(learned: bool, config: dict | None) -> str | None:
    """``agent.track`` for a record: :data:`UNTRAINED` for an agent that does not learn, else the
    ``track`` of its checkpoint's training config (``config["train_config"]["track"]``), else None."""
    if not learned:
        return UNTRAINED
    train = (config or {}).get("train_config") or {}
    track = train.get("track")
    return str(track) if track else None


def trained_on(agent: dict) -> str | None:
    """The track a record's ``agent`` block was trained on, or None: outside any track, or an agent that
    does not learn (:data:`UNTRAINED`)."""
    track = agent.get("track")
    return None if track in (None, UNTRAINED) else str(track)
