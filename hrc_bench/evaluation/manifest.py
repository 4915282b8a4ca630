"""The fixed evaluation protocol: an episode manifest keyed by episode index.

Every agent evaluated with the same ``(scenarios, split, episodes_per_scenario, base_seed)`` sees exactly the
same episodes — scenario, test-split partner, environment seed, agent seed and start perturbation — whatever
it does, because nothing in the manifest depends on the agent or on any earlier episode.

Keying. Episode ``e`` (0-based) of scenario ``S`` draws its numbers from
``numpy.random.SeedSequence(base_seed, spawn_key=(crc32(S), e))``; so the episodes of one scenario do not
change when other scenarios are added to or removed from the run (``--scenarios S11`` evaluates the same
S11 episodes as ``--scenarios all``). Partners are cycled: episode ``e`` gets ``partners[e % len(partners)]``,
so with the default 20 episodes each test partner plays equally often when the split holds 1, 2, 4, 5, 10 or
20 partners. The manifest index is scenario-major: ``index = i * episodes_per_scenario + e`` for the i-th
scenario of the (sorted) scenario list.

Defaults (see ``docs/EVALUATION.md``): 20 episodes per scenario, 9 scenarios → 180 episodes, base seed
``DEFAULT_BASE_SEED``, test-split partners, start perturbation uniform in ±5 cm, ±5 cm, ±3°.
"""
from __future__ import annotations

import hashlib
import json
import math
import zlib
from dataclasses import asdict, dataclass

import numpy as np

DEFAULT_EPISODES_PER_SCENARIO = 20
"""Episodes per scenario of the standard protocol; 9 scenarios × 20 = 180 episodes."""
DEFAULT_BASE_SEED = 20260101
"""Root entropy of the standard protocol's SeedSequence."""
PERTURBATION_BOUNDS = (0.05, 0.05, math.radians(3.0))
"""Half-widths of the uniform start perturbation ``(dx [m], dy [m], dyaw [rad])``."""


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode of the protocol (plain, JSON-serialisable data).

    index: position in the manifest. scenario_id: e.g. ``"HRC-S11-v0"``. episode: 0-based number within
    the scenario. partner: ``{"model", "params", "id"}`` from ``hrc_bench.humans.splits``. seed: the env's
    ``reset(seed=...)``. agent_seed: the agent's ``reset(seed)``. start_perturbation: ``(dx [m], dy [m],
    dyaw [rad])`` passed as ``reset(options={"start_perturbation": ...})``.
    """

    index: int
    scenario_id: str
    episode: int
    partner: dict
    seed: int
    agent_seed: int
    start_perturbation: tuple[float, float, float]

    @property
    def partner_id(self) -> str:
        return str(self.partner.get("id", self.partner.get("model", "?")))

    @property
    def env_key(self) -> tuple:
        """Episodes with the same key can share one env instance (same scenario and partner)."""
        return (self.scenario_id, self.partner_id, json.dumps(self.partner.get("params", {}), sort_keys=True))

    def to_dict(self) -> dict:
        d = asdict(self)
        d["start_perturbation"] = list(self.start_perturbation)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "EpisodeSpec":
        return cls(index=int(d["index"]), scenario_id=d["scenario_id"], episode=int(d["episode"]),
                   partner=dict(d["partner"]), seed=int(d["seed"]), agent_seed=int(d["agent_seed"]),
                   start_perturbation=tuple(float(x) for x in d["start_perturbation"]))


def resolve_scenarios(scenarios: str | list[str] | tuple[str, ...] = "all") -> tuple[str, ...]:
    """``"all"``, ``"S11,S12"``, ``"HRC-S11-v0"`` or a list of those → sorted tuple of registered ids.

    Raises:
        UnknownNameError: a name that matches no registered scenario.
    """
    from hrc_bench import plugins
    from hrc_bench.errors import UnknownNameError

    registered = plugins.names("scenarios")
    if isinstance(scenarios, str):
        if scenarios.strip() == "all":
            return tuple(registered)
        scenarios = [s for s in scenarios.split(",") if s.strip()]
    out = []
    for s in scenarios:
        s = s.strip()
        if s in registered:
            out.append(s)
            continue
        short = [r for r in registered if r.split("-")[1] == s]
        if not short:
            raise UnknownNameError("scenario id", s, registered + ["all"])
        out.append(max(short, key=lambda r: int(r.rsplit("-v", 1)[1])))  # the newest registered version
    return tuple(sorted(set(out)))


def load_partners(split: str = "test") -> list[dict]:
    """The partners of a split, from ``hrc_bench.humans.splits.partners(split)`` (imported lazily)."""
    try:
        from hrc_bench.humans import splits  # provided by the env package
    except ImportError as exc:
        from hrc_bench.errors import HRCError

        raise HRCError("partner splits are not available (hrc_bench.humans.splits failed to import: "
                       f"{exc}); install the env package or pass partners=") from exc
    return [dict(p) for p in splits.partners(split)]


def build_manifest(scenarios: str | list[str] | tuple[str, ...] = "all", split: str = "test",
                   episodes_per_scenario: int = DEFAULT_EPISODES_PER_SCENARIO,
                   base_seed: int = DEFAULT_BASE_SEED, partners: list[dict] | None = None) -> list[EpisodeSpec]:
    """The episode manifest, a list whose i-th element has ``index == i``.

    Args:
        scenarios: ``"all"``, a comma-separated string or a list of ids / short codes (``S11``).
        split: partner split (``"test"`` for the leaderboard).
        episodes_per_scenario: episodes of each scenario (default 20).
        base_seed: root entropy of the SeedSequence.
        partners: the split's partner list; by default ``hrc_bench.humans.splits.partners(split)``.
    """
    if episodes_per_scenario < 1:
        raise ValueError(f"episodes_per_scenario must be >= 1, got {episodes_per_scenario}")
    ids = resolve_scenarios(scenarios)
    plist = load_partners(split) if partners is None else [dict(p) for p in partners]
    if not plist:
        raise ValueError(f"partner split {split!r} is empty")
    lo = np.asarray(PERTURBATION_BOUNDS)
    out: list[EpisodeSpec] = []
    for i, sid in enumerate(ids):
        key = zlib.crc32(sid.encode())
        for e in range(episodes_per_scenario):
            ss = np.random.SeedSequence(int(base_seed), spawn_key=(key, e))
            env_seed, agent_seed = (int(x) for x in ss.generate_state(2, dtype=np.uint32))
            pert = np.random.default_rng(ss.spawn(1)[0]).uniform(-lo, lo)
            out.append(EpisodeSpec(index=i * episodes_per_scenario + e, scenario_id=sid, episode=e,
                                   partner=plist[e % len(plist)], seed=env_seed, agent_seed=agent_seed,
                                   start_perturbation=tuple(round(float(x), 6) for x in pert)))
    return out


def manifest_digest(manifest: list[EpisodeSpec]) -> str:
    """SHA-256 of the manifest's canonical JSON; two runs with equal digests played identical episodes."""
    blob = json.dumps([s.to_dict() for s in manifest], sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()
