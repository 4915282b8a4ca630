import json

from _eval_fakes import PARTNERS, BothAgent, FakeEnvFactory  # noqa: F401

from hrc_bench.evaluation.manifest import build_manifest, manifest_digest
from hrc_bench.evaluation.runner import EvalConfig, evaluate


def test_manifest_is_deterministic_and_keyed_by_index():
    a = build_manifest("S11,S21", "test", 6, 123, partners=PARTNERS)
    b = build_manifest(["HRC-S21-v0", "HRC-S11-v0"], "test", 6, 123, partners=PARTNERS)
    assert a == b and manifest_digest(a) == manifest_digest(b)
    assert [s.index for s in a] == list(range(12))
    assert len({s.seed for s in a}) == 12
    assert [s.partner["id"] for s in a[:6]] == [p["id"] for p in PARTNERS] * 2  # cycled
    assert all(abs(x) <= 0.06 for s in a for x in s.start_perturbation)
    assert manifest_digest(build_manifest("S11,S21", "test", 6, 124, partners=PARTNERS)) != manifest_digest(a)


def test_a_scenario_keeps_its_episodes_whatever_else_runs():
    full = {(s.scenario_id, s.episode): s for s in build_manifest("all", "test", 3, 7, partners=PARTNERS)}
    for s in build_manifest("S33", "test", 3, 7, partners=PARTNERS):
        f = full[(s.scenario_id, s.episode)]
        assert (f.seed, f.agent_seed, f.partner, f.start_perturbation) == (s.seed, s.agent_seed, s.partner,
                                                                          s.start_perturbation)


def test_default_partners_come_from_the_split_module(fake_partners):
    assert [s.partner["id"] for s in build_manifest("S11", "test", 3)] == [p["id"] for p in fake_partners]


def _episodes_seen(tmp_path, agent, workers):
    log = tmp_path / f"resets-{agent}.jsonl"
    cfg = EvalConfig(agent=f"_eval_fakes:{agent}", scenarios="S11,S31", episodes=4, workers=workers,
                     out=str(tmp_path / agent))
    res = evaluate(cfg, env_factory=FakeEnvFactory(reset_log=str(log)), partners=PARTNERS, progress=False)
    seen = sorted(tuple(json.dumps(x) for x in json.loads(line)) for line in log.read_text().splitlines())
    return res.record, seen


def test_every_agent_sees_identical_episodes(tmp_path):
    rec_a, seen_a = _episodes_seen(tmp_path, "ZeroAgent", 2)
    rec_b, seen_b = _episodes_seen(tmp_path, "BothAgent", 0)
    assert len(seen_a) == 8 and seen_a == seen_b  # what the env was reset with, agent by agent
    assert rec_a["manifest"]["digest"] == rec_b["manifest"]["digest"]
    key = lambda r: [(e["index"], e["seed"], e["agent_seed"], e["partner_id"], e["start_perturbation"])
                     for e in r["episodes"]]
    assert key(rec_a) == key(rec_b)
