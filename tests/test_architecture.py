"""The rules of the house (ARCHITECTURE.md), checked: the layers, the CLI on top,
and functions short enough to read."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "granshock_cli"
MAX_LINES = 80
# A Numba kernel may be longer when splitting it would cost speed; the comment
# right above its ``def`` says so, starting with this marker.
LONG_KERNEL = re.compile(r"#\s*long kernel:")


def sources():
    return sorted(PACKAGE.rglob("*.py"))


def test_layers_contract_is_kept():
    exe = Path(sys.executable).with_name("lint-imports")
    res = subprocess.run([str(exe)], capture_output=True, text=True, cwd=PACKAGE.parent)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-2000:]
    assert "1 kept, 0 broken" in res.stdout


def test_only_the_cli_imports_the_cli():
    offenders = []
    for path in sources():
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] == "cli" or rel.name == "__main__.py":
            continue
        if re.search(r"granshock_cli\.cli\b", path.read_text()):
            offenders.append(str(rel))
    assert offenders == []


def long_functions(path: Path) -> list[str]:
    lines = path.read_text().splitlines()
    tree = ast.parse("\n".join(lines))
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        first = min([node.lineno, *(d.lineno for d in node.decorator_list)])
        length = node.end_lineno - node.lineno + 1
        above = lines[first - 2] if first >= 2 else ""
        if length > MAX_LINES and not LONG_KERNEL.search(above):
            out.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {node.name} ({length} lines)")
    return out


def test_no_function_is_longer_than_80_lines():
    found = [f for path in sources() for f in long_functions(path)]
    assert found == []


def test_the_length_check_sees_a_long_function(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_LINES))
    src = tmp_path / "m.py"
    src.write_text(f"def f():\n{body}\n\n\n# long kernel: measured faster whole\n"
                   f"def g():\n{body}\n")
    global PACKAGE
    saved, PACKAGE = PACKAGE, tmp_path
    try:
        assert [s.split()[1] for s in long_functions(src)] == ["f"]
    finally:
        PACKAGE = saved


def test_the_cli_imports_no_scipy_solver_until_one_is_used():
    """scipy's sparse, optimize, interpolate and integrate packages cost every command
    ~0.6 s of start-up; they are imported where an analysis or a packing uses them
    (issue 15). A fresh interpreter that imports the CLI must not have them, and
    one that builds the Hessian must (so the check can say no)."""
    code = ("import sys, granshock_cli.cli; "
            "print(sorted(m for m in ('scipy.sparse', 'scipy.optimize', 'scipy.interpolate', "
            "'scipy.integrate') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"
    code = ("import sys, granshock_cli.cli; from granshock_cli.scenes import moduli; "
            "from tests.conftest import random_system; moduli.hessian(random_system(50)); "
            "print('scipy.sparse' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=PACKAGE.parent).stdout.strip()
    assert out == "True"
