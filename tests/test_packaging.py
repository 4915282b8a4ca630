import configparser
import pathlib
import subprocess
import sys

from hrc_bench import plugins

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_every_package_folder_is_listed_in_setup_cfg():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    listed = set(cfg["options"]["packages"].split())
    mapping = {"hrc_bench": "hrc_bench", "envs": "hrc_bench_envs", "agents": "hrc_bench_agents"}
    found = set()
    for folder, name in mapping.items():
        for init in (ROOT / folder).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT / folder).parts
            found.add(".".join((name,) + rel))
    assert found <= listed, f"packages missing from setup.cfg: {sorted(found - listed)}"


def test_builtin_plugins_load_through_entry_points():
    report = plugins.check_all()
    for group, items in report.items():
        assert items, f"no plugins registered in {group}"
        for name, err in items.items():
            assert err is None, f"{group}:{name} failed: {err}"
    builtin = _builtin_entry_points()
    assert len(builtin["scenarios"]) == 9
    for group, names in builtin.items():  # at least the built-ins: an installed third-party plugin may add more
        assert set(names) <= set(plugins.names(group)), f"{group}: built-ins not registered: {set(names) - set(plugins.names(group))}"


def _builtin_entry_points() -> dict[str, list[str]]:
    """The names setup.cfg registers in each plugin group (the built-ins)."""
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    eps = cfg["options.entry_points"]
    return {short: [line.split("=")[0].strip() for line in eps[group].strip().splitlines()]
            for short, group in plugins.GROUPS.items()}


def test_cli_list_names_each_group():
    out = subprocess.run([sys.executable, "-m", "hrc_bench.cli", "list"], capture_output=True, text=True, check=True)
    for group in plugins.GROUPS.values():
        assert group in out.stdout
    assert "HRC-S33-v0" in out.stdout and "follower" in out.stdout


def test_broken_plugin_is_reported_and_others_keep_working(extra_entry_point):
    extra_entry_point("hrc_bench.humans", "broken", "no_such_module_xyz:Thing")
    report = plugins.check_all()
    assert "no_such_module_xyz" in report["humans"]["broken"]
    assert report["humans"]["follower"] is None


def test_committed_checkpoints_are_package_data():
    """A non-editable install must carry agents/checkpoints/*.pt, or `evaluate --agent happo` loses them."""
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    data = cfg["options.package_data"]["hrc_bench_agents"]
    assert "checkpoints/*.pt" in data and "checkpoints/*.json" in data


def test_cli_output_into_a_closed_pipe_is_quiet():
    proc = subprocess.Popen([sys.executable, "-m", "hrc_bench.cli", "list"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE)
    proc.stdout.close()        # the reader is gone before the first write, like `hrc-bench list | true`
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 0 and "Traceback" not in err, err


def test_the_schema_and_the_behaviour_reference_are_package_data():
    """A non-editable install must carry them, or records fail validation and every digest is its own."""
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    data = [x.strip() for x in cfg["options.package_data"]["hrc_bench.evaluation"].split(",")]
    assert {"schema.json", "behaviour_reference.json.gz"} <= set(data)
    assert all((ROOT / "hrc_bench" / "evaluation" / name).exists() for name in data)
