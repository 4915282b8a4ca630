"""No module reads another object's private fields (issue #15): outside ``self``/``cls``, an attribute
named ``_x`` is read only where it belongs to a third-party object and the reason is written down."""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("hrc_bench", "agents")
#: (file, attribute): private attributes of third-party objects read on purpose, each documented there
ALLOWED = {("hrc_bench/control/qp.py", "_solver"),   # OSQP's compiled solver (FIELD-NOTES; the fast path)
           ("hrc_bench/cli.py", "_run")}              # argparse Namespace: our own set_defaults(_run=...)


def private_reads(path: Path) -> list[tuple[int, str]]:
    out = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
            owner = node.value
            if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
                continue
            out.append((node.lineno, node.attr))
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "getattr" and len(node.args) >= 2:
            name = node.args[1]
            if isinstance(name, ast.Constant) and isinstance(name.value, str) and name.value.startswith("_") \
                    and not name.value.startswith("__"):
                owner = node.args[0]
                if not (isinstance(owner, ast.Name) and owner.id in ("self", "cls")):
                    out.append((node.lineno, name.value))
    return out


def test_no_module_reads_another_objects_private_fields():
    found = []
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            rel = path.relative_to(ROOT).as_posix()
            found += [f"{rel}:{line} .{attr}" for line, attr in private_reads(path) if (rel, attr) not in ALLOWED]
    assert not found, "private fields read from outside their class:\n" + "\n".join(found)


def test_the_check_sees_a_private_read(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def f(core):\n    return core._snap, self_like._x, getattr(core, '_obs')\n"
                 "class A:\n    def g(self):\n        return self._ok\n")
    assert [a for _, a in private_reads(f)] == ["_snap", "_x", "_obs"]
