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


# The per-grain table (md/grain_table.py) is read and written by its column names.
GRAIN_TABLE = "granshock_cli.md.grain_table"
GRAIN_TABLE_WIDTH = 7


def _positional(fn: ast.FunctionDef) -> list[str]:
    return [a.arg for a in (*fn.args.posonlyargs, *fn.args.args)]


def _called_name(call: ast.Call) -> str | None:
    f = call.func
    return f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else None


def _allocates_table(call: ast.Call, width_names: set[str]) -> bool:
    """np.empty / zeros / ones ((..., 7)) or (..., WIDTH) with WIDTH the table's."""
    if _called_name(call) not in ("empty", "zeros", "ones") or not call.args:
        return False
    shape = call.args[0]
    if not isinstance(shape, ast.Tuple) or not shape.elts:
        return False
    last = shape.elts[-1]
    return ((isinstance(last, ast.Constant) and last.value == GRAIN_TABLE_WIDTH)
            or (isinstance(last, ast.Name) and last.id in width_names))


def _table_roots(fn: ast.FunctionDef, width_names: set[str]) -> set[str]:
    """Names in ``fn`` bound to a table: the first of what a ``.grain_observables()``
    method returns, or a new array of the table's width."""
    names = set()
    for node in ast.walk(fn):
        if not (isinstance(node, ast.Assign) and isinstance(node.value, ast.Call)):
            continue
        call, target = node.value, node.targets[0]
        if isinstance(call.func, ast.Attribute) and call.func.attr == "grain_observables":
            if isinstance(target, ast.Tuple) and isinstance(target.elts[0], ast.Name):
                names.add(target.elts[0].id)
        elif _allocates_table(call, width_names) and isinstance(target, ast.Name):
            names.add(target.id)
    return names


def _is_bare_index(node: ast.expr) -> bool:
    """An int literal, or a slice with one for a bound."""
    if isinstance(node, ast.UnaryOp):
        node = node.operand
    if isinstance(node, ast.Constant):
        return isinstance(node.value, int) and not isinstance(node.value, bool)
    if isinstance(node, ast.Slice):
        return any(b is not None and _is_bare_index(b) for b in (node.lower, node.upper))
    return False


def _propagate(funcs: list[tuple[Path, ast.FunctionDef]], roots: dict[int, set[str]]) -> None:
    """A table passed to a function of the package names its parameter a table too
    (by position or keyword, matched by the callee's name), to a fixed point."""
    by_name: dict[str, list[ast.FunctionDef]] = {}
    for _, fn in funcs:
        by_name.setdefault(fn.name, []).append(fn)
    changed = True
    while changed:
        changed = False
        for _, fn in funcs:
            for call in (n for n in ast.walk(fn) if isinstance(n, ast.Call)):
                for callee in by_name.get(_called_name(call), []):
                    params = _positional(callee)
                    shift = int(isinstance(call.func, ast.Attribute) and params[:1] == ["self"])
                    bound = [(params[i + shift], a) for i, a in enumerate(call.args)
                             if i + shift < len(params)]
                    bound += [(k.arg, k.value) for k in call.keywords if k.arg in params]
                    for param, arg in bound:
                        if (isinstance(arg, ast.Name) and arg.id in roots[id(fn)]
                                and param not in roots[id(callee)]):
                            roots[id(callee)].add(param)
                            changed = True


def bare_grain_columns(paths: list[Path], root: Path) -> list[str]:
    """Subscripts of a per-grain table whose column is a bare number ("path:line code")."""
    funcs, width_of = [], {}
    for path in paths:
        tree = ast.parse(path.read_text())
        width_of[path] = {a.asname or a.name for n in ast.walk(tree)
                          if isinstance(n, ast.ImportFrom) and n.module == GRAIN_TABLE
                          for a in n.names if a.name == "WIDTH"}
        funcs += [(path, n) for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]
    roots = {id(fn): _table_roots(fn, width_of[path]) for path, fn in funcs}
    _propagate(funcs, roots)
    found = set()
    for path, fn in funcs:
        for node in ast.walk(fn):
            if (isinstance(node, ast.Subscript) and isinstance(node.value, ast.Name)
                    and node.value.id in roots[id(fn)] and isinstance(node.slice, ast.Tuple)
                    and _is_bare_index(node.slice.elts[-1])):
                found.add(f"{path.relative_to(root)}:{node.lineno} {ast.unparse(node)}")
    return sorted(found)


def test_the_grain_table_is_read_by_column_names():
    paths = [p for p in sources() if p != PACKAGE / "md" / "grain_table.py"]
    assert bare_grain_columns(paths, PACKAGE) == []


def test_the_column_check_sees_a_bare_column(tmp_path):
    """The forms the package used before the names: a method's table sliced or
    indexed, a kernel writing into the table it was handed, a helper it passes it
    to; the named forms and other arrays' columns pass."""
    src = tmp_path / "m.py"
    src.write_text(
        "def scene(system, bulk):\n"
        "    table, totals = system.grain_observables()\n"
        "    walls = table[:, 5]\n"
        "    w = table[bulk, 1:4].sum(axis=0)\n"
        "    ok = table[:, G_WALL_CONTACTS] + table[:, G_VIRIAL] + system.pos[:, 0]\n"
        "    return profiles(system.pos, grain=table)\n"
        "def profiles(pos, grain):\n"
        "    return grain[:, 4] + pos[:, 0]\n"
        "def observables(self):\n"
        "    out = np.empty((self.n, 7))\n"
        "    kernel(self.line(), out)\n"
        "def kernel(line, out):\n"
        "    for i in range(3):\n"
        "        out[i, 0] += 1.0\n"
        "        helper(i, out)\n"
        "def helper(i, table):\n"
        "    table[i, -1] = table[i, G_OVERLAP]\n"
        "def other(out):\n"
        "    out[:, 1] = 0.0\n")
    lines = [s.split()[0] for s in bare_grain_columns([src], tmp_path)]
    assert lines == ["m.py:14", "m.py:17", "m.py:3", "m.py:4", "m.py:8"]


# The md modules whose functions take at most 8 positional parameters.
NARROW = ("forces.py", "neighbors.py", "integrate.py", "fire.py", "chain.py", "parts.py",
          "enthalpy.py")


def wide_functions(path: Path) -> list[str]:
    """The module-level functions of ``path`` with more than 8 positional parameters."""
    tree = ast.parse(path.read_text())
    return [f"{path.name} {n.name} ({len(_positional(n))})" for n in tree.body
            if isinstance(n, ast.FunctionDef) and len(_positional(n)) > 8]


def test_force_list_and_integrator_kernels_take_at_most_8_positional_parameters():
    """Longer argument lists go into bundles (md/bundles.py, neighbors.CellGrid,
    Scan, Rows) or tuples of scalars (issue 24): a long positional list is where
    two arguments of one type get swapped unseen."""
    wide = [f for name in NARROW for f in wide_functions(PACKAGE / "md" / name)]
    assert wide == []


def test_the_parameter_check_sees_a_wide_function(tmp_path):
    """Nine positional parameters are refused, eight (and keyword-only ones) pass."""
    src = tmp_path / "m.py"
    src.write_text("def wide(a, b, c, d, e, f, g, h, i):\n    pass\n"
                   "def narrow(a, b, c, d, e, f, g, h, *, i=0):\n    pass\n")
    assert wide_functions(src) == ["m.py wide (9)"]
