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

Protocol v2 (splits ``train``, ``test-id``, ``test-ood``; ``protocol="v2"``). The partners are every
registered model that declares ranges (hrc_bench/humans/splits.py), each in ``STRATA`` difficulty strata.
Episode ``e`` of scenario ``S`` draws from ``SeedSequence(base_seed, spawn_key=(crc32(split), crc32(S), e))``
its env seed, agent seed, start perturbation and the partner's parameters, so train and test-id share
ranges but never seeds. Episodes come in blocks of B = number of models: block ``b`` gives model ``m``
(name order) its stratum ``(b + m) % STRATA``, so each block covers every model and, over ``STRATA``
blocks, every stratum of each; the default 63 = B · STRATA · 3 episodes per scenario (B = 7) play every
test partner (model × stratum) 3 times, 567 episodes over nine scenarios. ``episodes_per_scenario`` must be
whole blocks (a multiple of B).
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
PROTOCOLS = {"v1": ("train", "test"), "v2": ("train", "test-id", "test-ood")}
"""The partner splits of each protocol version (v1: fixed partner lists; v2: per-episode draws)."""
DRAWS_PER_PARTNER = 3
"""Protocol v2: episodes of each (model, stratum) partner per scenario in the default manifest."""


def protocol_of(split: str, protocol: str | None = None) -> str:
    """The protocol a split belongs to: ``protocol`` if given (checked), else v2 for the v2-only splits
    (test-id, test-ood) and v1 for ``train``/``test``."""
    from hrc_bench.errors import UnknownNameError
    if protocol is not None:
        if protocol not in PROTOCOLS:
            raise UnknownNameError("protocol", protocol, list(PROTOCOLS))
        if split not in PROTOCOLS[protocol]:
            raise UnknownNameError(f"partner split of protocol {protocol}", split, PROTOCOLS[protocol])
        return protocol
    for version in ("v1", "v2"):
        if split in PROTOCOLS[version]:
            return version
    raise UnknownNameError("partner split", split, sorted({s for v in PROTOCOLS.values() for s in v}))


def default_episodes(split: str, protocol: str | None = None) -> int:
    """Episodes per scenario of the standard protocol for ``split``: 20 (v1) or B · STRATA · 3 (v2)."""
    if protocol_of(split, protocol) == "v1":
        return DEFAULT_EPISODES_PER_SCENARIO
    from hrc_bench.humans import splits
    return len(splits.v2_models()) * splits.STRATA * DRAWS_PER_PARTNER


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


def build_manifest_v2(scenarios: str | list[str] | tuple[str, ...] = "all", split: str = "test-id",
                      episodes_per_scenario: int | None = None, base_seed: int = DEFAULT_BASE_SEED,
                      partners: list[dict] | None = None) -> list[EpisodeSpec]:
    """The protocol-v2 manifest (module docstring): whole blocks of one episode per partner model.

    partners: ``[{"id", "model", "stratum"}]`` (default ``splits.v2_partners(split)``): the models and
    strata to draw from. Raises ValueError when ``episodes_per_scenario`` is not a multiple of the block.
    """
    from hrc_bench.humans import splits

    registry = splits.v2_models()
    plist = splits.v2_partners(split) if partners is None else [dict(p) for p in partners]
    models = sorted({p["model"] for p in plist})
    if not models:
        raise ValueError(f"protocol v2 has no partner models for split {split!r} (none declares RANGES)")
    strata = sorted({int(p["stratum"]) for p in plist})
    n_b = len(models)
    n = episodes_per_scenario if episodes_per_scenario is not None else n_b * len(strata) * DRAWS_PER_PARTNER
    if n < n_b or n % n_b:
        raise ValueError(f"protocol v2 takes whole blocks of {n_b} episodes (one per partner model: "
                         f"{', '.join(models)}); got {n} episodes per scenario, use e.g. {n_b} or "
                         f"{n_b * len(strata) * DRAWS_PER_PARTNER}")
    by_key = {(p["model"], int(p["stratum"])): p for p in plist}
    lo = np.asarray(PERTURBATION_BOUNDS)
    out: list[EpisodeSpec] = []
    from hrc_bench.scenario import load_scenario

    for i, sid in enumerate(resolve_scenarios(scenarios)):
        spec = load_scenario(sid)
        for e in range(n):
            b, m = divmod(e, n_b)
            model = models[m]
            stratum = strata[(b + m) % len(strata)]
            p = by_key.get((model, stratum))
            if p is None:
                raise ValueError(f"protocol v2 partners lack model {model!r} stratum {stratum}")
            ss = np.random.SeedSequence(int(base_seed), spawn_key=(zlib.crc32(split.encode()),
                                                                  zlib.crc32(sid.encode()), e))
            env_seed, agent_seed = (int(x) for x in ss.generate_state(2, dtype=np.uint32))
            pert_ss, param_ss = ss.spawn(2)
            pert = np.random.default_rng(pert_ss).uniform(-lo, lo)
            params = splits.draw_params(model, split, stratum, np.random.default_rng(param_ss), registry,
                                        scenario=spec)
            out.append(EpisodeSpec(index=i * n + e, scenario_id=sid, episode=e,
                                   partner={"id": p["id"], "model": model, "stratum": stratum, "params": params},
                                   seed=env_seed, agent_seed=agent_seed,
                                   start_perturbation=tuple(round(float(x), 6) for x in pert)))
    return out


def build_manifest(scenarios: str | list[str] | tuple[str, ...] = "all", split: str = "test",
                   episodes_per_scenario: int | None = DEFAULT_EPISODES_PER_SCENARIO,
                   base_seed: int = DEFAULT_BASE_SEED, partners: list[dict] | None = None,
                   protocol: str | None = None) -> list[EpisodeSpec]:
    """The episode manifest, a list whose i-th element has ``index == i``.

    Args:
        scenarios: ``"all"``, a comma-separated string or a list of ids / short codes (``S11``).
        split: partner split (``"test"`` for the leaderboard).
        episodes_per_scenario: episodes of each scenario (default 20).
        base_seed: root entropy of the SeedSequence.
        partners: the split's partner list; by default ``hrc_bench.humans.splits.partners(split)``.
        protocol: ``"v1"`` or ``"v2"``; by default the split's (:func:`protocol_of`). v2 goes to
            :func:`build_manifest_v2`.
    """
    if protocol_of(split, protocol) == "v2":
        return build_manifest_v2(scenarios, split, episodes_per_scenario, base_seed, partners)
    if episodes_per_scenario is None:
        episodes_per_scenario = DEFAULT_EPISODES_PER_SCENARIO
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
