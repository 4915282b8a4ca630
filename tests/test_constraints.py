"""constraints.txt pins the tested stack: every requirement, inside the package's own ranges; the README's
set-up and .ci/run install with it; scripts/stack.py reads and compares pins as documented."""
import configparser
import importlib.util
import pathlib

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = pathlib.Path(__file__).resolve().parents[1]


def _stack():
    spec = importlib.util.spec_from_file_location("stack", ROOT / "scripts" / "stack.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _requirements() -> list[Requirement]:
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    lines = cfg["options"]["install_requires"].splitlines() + cfg["options.extras_require"]["test"].splitlines()
    return [Requirement(x) for x in (line.split("#")[0].strip() for line in lines) if x]


def test_every_requirement_is_pinned_inside_its_range():
    pins = _stack().read_pins((ROOT / "constraints.txt").read_text())
    reqs = _requirements()
    assert len(reqs) >= 15
    for req in reqs:
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is not pinned in constraints.txt"
        assert req.specifier.contains(pins[name], prereleases=True), \
            f"constraints.txt pins {req.name}=={pins[name]} outside setup.cfg's {req.specifier}"


def test_constraints_pin_exact_versions_and_not_the_package_itself():
    text = (ROOT / "constraints.txt").read_text()
    body = [line for line in text.splitlines() if line.strip() and not line.startswith("#")]
    pins = _stack().read_pins(text)
    assert len(pins) == len(body), "every non-comment line is one name==version pin"
    assert "hrc-bench" not in pins
    assert pins["torch"] == "2.13.0"          # no local label: the CPU build on disk satisfies it


def test_readme_setup_and_ci_install_with_the_constraints():
    readme = (ROOT / "README.md").read_text()
    setup = next(line for line in readme.splitlines() if line.startswith("python3 -m venv"))
    assert "pip install torch==2.13.0" in setup and 'pip install -c constraints.txt -e ".[test]"' in setup
    assert setup.index("torch==2.13.0") < setup.index("-c constraints.txt")
    ci = (ROOT / ".ci" / "run").read_text()
    assert 'pip install -q -c constraints.txt -e ".[test]"' in ci


def test_stack_compare_reports_moved_new_and_gone():
    stack = _stack()
    old = stack.read_pins("# head\nnumpy==2.4.6\ntorch==2.13.0\nRSL_rl.lib==5.5.1\nsix==1.16.0\n")
    new = stack.read_pins("numpy==2.5.0\ntorch==2.13.0+cpu\nrsl-rl-lib==6.1.0\nidna==3.10\n-e git+x#egg=y\n")
    moved, added, gone = stack.compare(old, new)
    assert moved == [("numpy", "2.4.6", "2.5.0"), ("rsl-rl-lib", "5.5.1", "6.1.0")]
    assert added == [("idna", "3.10")] and gone == [("six", "1.16.0")]
