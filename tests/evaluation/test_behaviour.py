"""The behaviour digest reads what the engine does: a pure refactor keeps it, a changed parameter or a
changed line of task code changes it, and it is deterministic and cached by what decides it."""
from hrc_bench.humans.base import is_interactive
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from hrc_bench.evaluation import behaviour, records

ROOT = Path(__file__).resolve().parents[2]
ONE = ["HRC-S11-v0"]          # one scenario, two steps: the directions are the same as for the full set


def digest(**kw):
    return behaviour.behaviour_digest(scenarios=ONE, steps=2, cache=False, **kw)


@pytest.fixture(scope="module")
def base():
    return digest()


def test_same_engine_same_digest(base):
    assert len(base) == 64 and base == digest()


def test_a_changed_physics_parameter_changes_it(base):
    assert digest(config={"physics": {"gravity": 9.7}}) != base
    assert digest(config={"g1_grasp_stiffness": 2100.0}) != base


def _digests_of_copy(tmp_path, edit) -> tuple[str, str]:
    """(engine file digest, behaviour digest) of a copy of hrc_bench with ``edit(copy_root)`` applied."""
    root = tmp_path / "src"
    shutil.copytree(ROOT / "hrc_bench", root / "hrc_bench", ignore=shutil.ignore_patterns("__pycache__"))
    edit(root / "hrc_bench")
    code = ("import json; from hrc_bench.evaluation import behaviour, records; import hrc_bench; "
            "assert hrc_bench.__file__.startswith(%r); "
            "print(json.dumps([records.installed_engine_digest(), "
            "behaviour.behaviour_digest(scenarios=%r, steps=2, cache=False)]))" % (str(root), ONE))
    env = dict(os.environ, PYTHONPATH=str(root))
    out = subprocess.run([sys.executable, "-c", code], cwd=root, env=env, capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    return tuple(json.loads(out.stdout.strip().splitlines()[-1]))


def test_a_pure_refactor_keeps_it_though_the_file_digest_moves(base, tmp_path):
    def refactor(pkg):   # the same reward, computed through a renamed helper
        f = pkg / "task" / "reward.py"
        text = f.read_text()
        assert "return float(sum(terms.values())), terms" in text
        f.write_text(text.replace("return float(sum(terms.values())), terms",
                                  "return _total(terms), terms") + "\n\ndef _total(terms):\n"
                     "    return float(sum(terms.values()))\n")
    engine, behaved = _digests_of_copy(tmp_path, refactor)
    assert engine != records.installed_engine_digest()
    assert behaved == base


def test_a_changed_line_of_task_code_changes_it(base, tmp_path):
    def change(pkg):     # progress worth 11 per metre instead of 10
        f = pkg / "task" / "reward.py"
        text = f.read_text()
        assert "alpha: float = 10.0" in text
        f.write_text(text.replace("alpha: float = 10.0", "alpha: float = 11.0"))
    assert _digests_of_copy(tmp_path, change)[1] != base


def test_cache_is_keyed_by_what_decides_it(tmp_path, monkeypatch, base):
    monkeypatch.setenv("HRC_BENCH_CACHE", str(tmp_path))
    first = behaviour.behaviour_digest(scenarios=ONE, steps=2)
    assert first == base
    files = list((tmp_path / "behaviour").glob("*.json"))
    assert len(files) == 1
    files[0].write_text(json.dumps({"digest": "f" * 64}))          # the cache is what is read back ...
    assert behaviour.behaviour_digest(scenarios=ONE, steps=2) == "f" * 64
    assert behaviour.cache_key(ONE, 2) != behaviour.cache_key(ONE, 3)       # ... under a key of the settings
    assert behaviour.cache_key(ONE, 2) != behaviour.cache_key(ONE, 2, {"physics": {"gravity": 9.7}})
    files[0].write_text("{not json")                                  # a damaged entry is recomputed
    assert behaviour.behaviour_digest(scenarios=ONE, steps=2) == base


def test_canonical_cases_come_from_the_registry():
    from hrc_bench import plugins
    cases = behaviour.canonical_cases()
    assert [s for s, _ in cases] == sorted(p.name for p in plugins.info("scenarios") if p.dist == "hrc-bench")
    models = {m for _, m in cases}
    # the scripted models only: an interactive one (person-v0, a person at the keyboard) is left out
    scripted = {p.name for p in plugins.info("humans") if p.dist == "hrc-bench"
                and not is_interactive(p.name)}
    assert models <= scripted and len(models) == min(len(cases), len(scripted))


def test_records_carry_the_behaviour_digest_and_protocol():
    from hrc_bench.evaluation.runner import EvalConfig
    from hrc_bench.evaluation.manifest import build_manifest
    cfg = EvalConfig(agent="robot-script", scenarios="S11", episodes=1).resolved()
    man = build_manifest(cfg.scenarios, "test", 1)
    rec = records.build_record(cfg, man, [], {"name": "robot-script", "id": "robot-script-v0", "controls": ["g1"],
                                              "config": {}, "checkpoint": None})
    assert rec["package"]["behaviour_digest"] == behaviour.installed_behaviour_digest()
    assert rec["package"]["protocol"] == behaviour.PROTOCOL_VERSION


# ----------------------------------------------------------------------------- across machines (reference)
def _perturbed(rollouts, tight, loose):
    """A copy with every float of the first TOLERANCE steps moved by ``tight`` and of the later ones by ``loose``."""
    out = json.loads(json.dumps(rollouts))
    for case in out["cases"]:
        for k, step in enumerate(case["trace"]):
            d = tight if k <= behaviour.TOLERANCE["steps"] else loose

            def move(x):
                if isinstance(x, dict):
                    return {key: move(v) for key, v in x.items()}
                if isinstance(x, list):
                    return [move(v) for v in x]
                return x + d if isinstance(x, float) else x
            case["trace"][k] = move(step)
    return out


def test_the_reference_is_committed_and_this_engine_matches_it():
    ref = behaviour.reference()
    assert ref is not None and ref["digest"] == behaviour.digest_of(ref["rollouts"])
    assert behaviour.installed_behaviour_digest() == ref["digest"]


def test_the_tolerance_takes_rounding_noise_and_chaos_but_not_a_changed_flag():
    ref = behaviour.reference()["rollouts"]
    ok, worst, _ = behaviour.deviation(_perturbed(ref, 3e-6, 0.5), ref)    # what another CPU does (measured)
    assert ok and worst < 0.1
    assert not behaviour.deviation(_perturbed(ref, 5e-3, 0.0), ref)[0]     # a change from the first steps on
    flipped = json.loads(json.dumps(ref))
    last = flipped["cases"][0]["trace"][-1]
    last["terminated"] = not last["terminated"]                            # a different outcome late
    assert not behaviour.deviation(flipped, ref)[0]
    assert not behaviour.deviation({**ref, "protocol": "v0"}, ref)[0]


def test_a_one_percent_change_of_the_grasp_is_far_beyond_the_tolerance():
    base = behaviour.canonical_rollouts(ONE)
    ok, worst, where = behaviour.deviation(behaviour.canonical_rollouts(ONE, config={"g1_grasp_stiffness": 2020.0}), base)
    assert not ok and worst > 10, where                                   # measured: 84 × the tolerance


@pytest.mark.skipif(__import__("platform").machine() != "x86_64", reason="OpenBLAS core types are x86 kernels")
def test_another_blas_kernel_changes_the_bits_but_keeps_the_digest():
    """``OPENBLAS_CORETYPE`` makes this CPU run another CPU's BLAS kernels: the exact rollouts differ, the
    behaviour digest is the reference's."""
    code = ("import json; from hrc_bench.evaluation import behaviour as b; r = b.canonical_rollouts(); "
            "print(json.dumps([b.digest_of(r), b.identify(r)[0]]))")
    env = dict(os.environ, OPENBLAS_CORETYPE="Nehalem")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    exact, identified = json.loads(out.stdout.strip().splitlines()[-1])
    ref = behaviour.reference()
    assert identified == ref["digest"]
    assert exact != ref["digest"] or behaviour.cpu_model() != ref["made_on"]["cpu"]


def test_equivalent_digests_count_as_the_reference(monkeypatch):
    ref = dict(behaviour.reference(), equivalent={"e" * 64: "measured"})
    monkeypatch.setattr(behaviour, "reference", lambda: ref)
    assert behaviour.same_behaviour("e" * 64, ref["digest"]) and behaviour.canonical_digest("e" * 64) == ref["digest"]
    assert not behaviour.same_behaviour("e" * 64, "f" * 64) and not behaviour.same_behaviour(None, None)
