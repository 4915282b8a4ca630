import json

import pytest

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


# ------------------------------------------------------------------------------------------- protocol v2
def test_v2_manifest_blocks_cover_every_model_and_partner_three_times():
    from collections import Counter

    from hrc_bench.humans import splits
    man = build_manifest("S11,S33", "test-id", None)
    n_models = len(splits.v2_models())
    per = len(man) // 2
    assert per == n_models * splits.STRATA * 3
    for sid in ("HRC-S11-v0", "HRC-S33-v0"):
        eps = [s for s in man if s.scenario_id == sid]
        for b in range(0, per, n_models):
            assert len({s.partner["model"] for s in eps[b:b + n_models]}) == n_models     # every block
        assert set(Counter(s.partner_id for s in eps).values()) == {3}                    # 3 draws per partner
        assert len({json.dumps(s.partner["params"], sort_keys=True) for s in eps}) == per  # drawn per episode
    assert [s.index for s in man] == list(range(len(man)))


def test_v2_takes_whole_blocks_only():
    with pytest.raises(ValueError, match="whole blocks of 7"):
        build_manifest("S11", "test-id", 10)
    assert len(build_manifest("S11", "test-id", 7)) == 7


def test_v2_train_and_test_id_share_ranges_but_never_seeds():
    train, test = build_manifest("all", "train", None, protocol="v2"), build_manifest("all", "test-id", None)
    assert not {s.seed for s in train} & {s.seed for s in test}
    assert [s.partner["model"] for s in train] == [s.partner["model"] for s in test]
    assert build_manifest("all", "test-id", None) == test                                  # deterministic


def test_v2_scenario_keeps_its_episodes_whatever_else_runs():
    alone = build_manifest("S21", "test-ood", 14)
    both = [s for s in build_manifest("S11,S21", "test-ood", 14) if s.scenario_id == "HRC-S21-v0"]
    assert [(s.seed, s.partner, s.start_perturbation) for s in alone] == \
        [(s.seed, s.partner, s.start_perturbation) for s in both]


def test_protocol_of_split_and_its_errors():
    from hrc_bench.errors import UnknownNameError
    from hrc_bench.evaluation.manifest import protocol_of
    assert protocol_of("test") == "v1" and protocol_of("test-id") == "v2" and protocol_of("train") == "v1"
    assert protocol_of("train", "v2") == "v2"
    with pytest.raises(UnknownNameError, match="test-ood"):
        protocol_of("test", "v2")
    with pytest.raises(UnknownNameError):
        protocol_of("dev")
