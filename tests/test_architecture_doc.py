"""ARCHITECTURE.md against the code: every module, package and name it points at
exists, and every arrow of its "Data flow" block is a call the code makes.

What the document names (in backticks, or as dotted names in the Data flow block):

* a path ending in ``.py`` or ``/`` is a module or package under granshock_cli/
  (``tests/``, ``docs/`` and root files such as ``pyproject.toml`` under the
  repository); a bare ``x.py`` is top-level or in a folder named earlier in the
  same paragraph (the layer table names ``moduli.py`` after ``scenes/``);
* a dotted name whose first part is a top-level granshock_cli module or package
  (``scenes.build``, ``storage.UNITS``) is imported and looked up; one whose first
  part is a submodule of exactly one package (``recorder.SERIES``,
  ``frames.with_walls``) is looked up there;
* a plain name or ``Class.attr`` written after a ``.py`` path in the same sentence
  (``md/bundles.py``: ``Grains``) is looked up in that module;
* templates (``<name>``, ``*``), commands (with spaces) and other libraries'
  names (``scipy.spatial.cKDTree``) are not claims about this code.

What an arrow means: each line of the block is split at ``;`` into statements
and each statement at its arrows; an arrow joins two neighbouring parts that both
name code (a dotted name as above; ``export.gsd | xyz | lammps`` names the
modules ``export.gsd``, ``export.xyz`` and ``export.lammps``). ``A ─► B`` holds if
one function of granshock_cli uses both A and B: B calling A counts, and so does a
driver such as ``sweep.runner.run_sweep`` that calls one and hands its result to
the other (one function, not one module: ``api.py`` uses every stage, each in
its own function); for a module B, using anything in it. A use is a call or a
reference, also through a module-level name (``export.export`` calls the writers
through its ``WRITERS`` dict), found in the source (``ast``) through the module's
imports, wherever they sit (``api.py`` imports in its functions).
"""

from __future__ import annotations

import ast
import importlib
import itertools
import pkgutil
import re
from functools import cache
from pathlib import Path

import pytest

import granshock_cli

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "granshock_cli"
DOC = ROOT / "ARCHITECTURE.md"
ARROW = re.compile(r"\s*(?:─*►|◄─*┘?|─►)\s*")
DOTTED = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)+")
BARE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
PATH = re.compile(r"[A-Za-z0-9_./-]+(?:\.py|/|\.md|\.toml|\.h5)")
TOP = {m.name for m in pkgutil.iter_modules([str(PACKAGE)])}
PACKAGES = sorted(m.name for m in pkgutil.iter_modules([str(PACKAGE)]) if m.ispkg)
OTHER_ROOTS = ("tests/", "docs/", "benchmarks/")


def paragraphs() -> list[tuple[int, str]]:
    """(first line number, text) of each paragraph outside the code blocks."""
    out, start, lines, code = [], None, [], False
    for i, line in enumerate([*DOC.read_text().splitlines(), ""], 1):
        if line.startswith("```"):
            code = not code
        if line.strip() and not code and not line.startswith("```"):
            start = start or i
            lines.append(line)
        elif lines:
            out.append((start, "\n".join(lines)))
            start, lines = None, []
    return out


def flow_lines() -> list[tuple[int, str]]:
    """(line number, text) of the Data flow block."""
    lines = DOC.read_text().splitlines()
    first = next(i for i, line in enumerate(lines) if line.strip() == "## Data flow")
    opening = next(i for i in range(first, len(lines)) if lines[i].startswith("```"))
    closing = next(i for i in range(opening + 1, len(lines)) if lines[i].startswith("```"))
    return [(i + 1, lines[i]) for i in range(opening + 1, closing)]


def resolve(dotted: str, context=None):
    """The object a dotted name denotes (module, function, class, attribute), or a
    LookupError; ``context``: a module to look a non-module name up in."""
    parts = dotted.split(".")
    if parts[0] in TOP:
        prefix = ["granshock_cli"]
    else:
        homes = [p for p in PACKAGES if (PACKAGE / p / f"{parts[0]}.py").exists()]
        if len(homes) == 1:
            prefix = ["granshock_cli", homes[0]]
        elif context is not None:
            return _lookup(context, parts, dotted)
        else:
            raise LookupError(f"{dotted}: not a granshock_cli name")
    names = prefix + parts
    for k in range(len(names), 1, -1):
        try:
            module = importlib.import_module(".".join(names[:k]))
        except ImportError:
            continue
        return _lookup(module, names[k:], dotted)
    raise LookupError(f"{dotted}: no such module")


def _lookup(obj, attrs, dotted):
    for a in attrs:
        fields = getattr(obj, "model_fields", None)  # a pydantic model's fields
        if isinstance(obj, type) and fields is not None and a in fields:
            obj = fields[a]
            continue
        if not hasattr(obj, a):
            raise LookupError(f"{dotted}: {getattr(obj, '__name__', obj)} has no {a}")
        obj = getattr(obj, a)
    return obj


def path_exists(token: str, folders: list[str]) -> bool:
    """Whether the file or folder ``token`` is there (a bare name: in one of ``folders``)."""
    rel = token.rstrip("/")
    if token.startswith(OTHER_ROOTS) or ("/" not in token and not token.endswith(".py")):
        return (ROOT / rel).exists()
    bases = [PACKAGE, *(PACKAGE / f for f in folders), *(ROOT / f for f in folders)]
    return any((b / rel).exists() for b in (bases if "/" not in rel else [PACKAGE]))


def module_of_path(token: str, packages: list[str]):
    """The granshock_cli module a ``.py`` path names (the context of the names after it)."""
    rel = token.rstrip("/")
    if token.startswith(OTHER_ROOTS) or not token.endswith(".py"):
        return None
    for base in ["", *(f"{p}/" for p in packages)]:
        if (PACKAGE / base / rel).exists():
            name = (base + rel)[:-3].replace("/", ".").removesuffix(".__init__")
            return importlib.import_module(f"granshock_cli.{name}")
    return None


@cache
def prose_claims() -> list[tuple[int, str, str | None]]:
    """(line, token, why it is false or None) for every backticked name of the prose."""
    out = []
    for start, text in paragraphs():
        packages, context, end = [], None, 0
        for m in re.finditer(r"`([^`]+)`", text):
            token = m.group(1).strip()
            if re.search(r"\.\s", text[end: m.start()]):
                context = None  # a new sentence: names no longer belong to the module
            end = m.end()
            line = start + text[: m.start()].count("\n")
            name = re.sub(r"\(.*\)$", "", token)  # prefactor(code, r_eff, eps): a call
            if "<" in token or "*" in token or " " in name or "->" in token:
                context = None
                continue
            if PATH.fullmatch(token):
                if token.endswith("/"):
                    packages.append(token[:-1])
                ok = path_exists(token, packages)
                out.append((line, token, None if ok else "no such file or package"))
                context = module_of_path(token, packages) if ok else None
                continue
            if DOTTED.fullmatch(name) or BARE.fullmatch(name):
                out.append((line, token, _claim(name, context)))
                if out[-1][2] == "skip" and "." in name:
                    context = None  # another library's name ends the module's list
            else:
                context = None
    return [c for c in out if c[2] != "skip"]


def _claim(name: str, context) -> str | None:
    """None if ``name`` exists, "skip" if it is no claim about this code, else why not."""
    first = name.split(".")[0]
    ours = "." in name and (first in TOP or any((PACKAGE / p / f"{first}.py").exists()
                                                for p in PACKAGES))
    in_context = context is not None and ("." not in name or first[0].isupper())
    if not ours and not in_context:
        return "skip"  # another library's name, or a word of the recipe's example
    try:
        resolve(name, context if in_context else None)
    except LookupError as exc:
        return str(exc)
    return None


def flow_nodes(part: str) -> list[str]:
    """The code a part of a Data flow statement names (empty if none)."""
    part = part.strip().strip("()")
    words = [w.strip(" ,") for w in part.split("|")]
    head = words[0].split()[0] if words[0].split() else ""
    if not DOTTED.fullmatch(head) or head.split(".")[0] not in TOP:
        return []
    base = head.rsplit(".", 1)[0]
    return [head] + [f"{base}.{w}" for w in words[1:] if BARE.fullmatch(w)]


def flow_arrows() -> list[tuple[int, str, str]]:
    """(line, left, right) for every arrow of the block that joins two parts naming code."""
    out = []
    for line, text in flow_lines():
        for statement in text.split(";"):
            parts = ARROW.split(statement)
            for left, right in itertools.pairwise(parts):
                a, b = flow_nodes(left), flow_nodes(right)
                if a and b:
                    out.extend((line, a[0], x) for x in b)
    return out


def flow_names() -> list[tuple[int, str]]:
    """(line, dotted name) of every granshock_cli name the block writes."""
    out = []
    for line, text in flow_lines():
        for m in DOTTED.finditer(text):
            if m.group(0).split(".")[0] in TOP and not re.search(r"\.(h5|mp4|gif|gsd|xyz|data|"
                                                                  r"parquet|csv|json|md|html)$",
                                                                  m.group(0)):
                out.append((line, m.group(0)))
    return out


@cache
def trees() -> dict[Path, ast.Module]:
    """Every granshock_cli source file, parsed once."""
    return {path: ast.parse(path.read_text()) for path in sorted(PACKAGE.rglob("*.py"))}


def module_name(path: Path) -> str:
    return ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")


@cache
def calls() -> dict[str, set[str]]:
    """Every granshock_cli module -> the fully qualified names it uses (calls, or
    refers to: ``WRITERS = {"gsd": gsd.write}`` is called through the dict)."""
    return {module_name(path): _uses(tree, aliases(path, tree)) for path, tree in trees().items()}


@cache
def function_uses() -> dict[str, set[str]]:
    """Every function (``module:name``; a method or nested function counts in its
    outermost one) -> the names it uses, with what the module-level names it uses
    stand for (``WRITERS[fmt](...)`` uses gsd.write)."""
    out = {}
    for path, tree in trees().items():
        alias = aliases(path, tree)
        constants = {t.id: _uses(node, alias) for node in tree.body
                     if isinstance(node, ast.Assign) for t in node.targets
                     if isinstance(t, ast.Name)}
        for node in tree.body:
            for fn in [node, *getattr(node, "body", [])] if isinstance(node, ast.ClassDef) \
                    else [node]:
                if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    used = _uses(fn, alias)
                    for n in ast.walk(fn):
                        if isinstance(n, ast.Name) and n.id in constants:
                            used |= constants[n.id]
                    out[f"{module_name(path)}:{fn.name}"] = used
    return out


def aliases(path: Path, tree: ast.Module) -> dict[str, str]:
    """A module's local names -> what they stand for (its imports and definitions)."""
    module = module_name(path)
    alias = {}
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                alias[a.asname or a.name.split(".")[0]] = a.name if a.asname else \
                    a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom):
            src = node.module or ""
            if node.level:
                src = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1]
                               + ([src] if src else []))
            for a in node.names:
                alias[a.asname or a.name] = f"{src}.{a.name}"
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            alias.setdefault(node.name, f"{module}.{node.name}")
    return alias


def _uses(tree: ast.AST, alias: dict[str, str]) -> set[str]:
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Name, ast.Attribute)) and isinstance(node.ctx, ast.Load):
            dotted = _dotted(node)
            if dotted and dotted.split(".")[0] in alias:
                head, _, rest = dotted.partition(".")
                found.add(alias[head] + (f".{rest}" if rest else ""))
    return found


def _dotted(node) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        inner = _dotted(node.value)
        return f"{inner}.{node.attr}" if inner else None
    return None


def qualified(name: str) -> str:
    """The module path and name under which the code calls ``name``'s object."""
    obj = resolve(name)
    mod = getattr(obj, "__module__", None)
    if isinstance(obj, type(granshock_cli)):
        return obj.__name__
    return f"{mod}.{obj.__name__}" if mod else f"granshock_cli.{name}"


def called(module_calls: set[str], name: str) -> bool:
    """Whether a module's calls include ``name`` (a function, or anything in a module)."""
    full = f"granshock_cli.{name}"
    targets = {full, qualified(name)}
    if isinstance(resolve(name), type(granshock_cli)):
        return any(c.startswith(tuple(f"{t}." for t in targets)) for c in module_calls)
    return bool(targets & module_calls)


PROSE = [(line, token) for line, token, _ in prose_claims()]
NAMES = flow_names()
ARROWS = flow_arrows()


def test_the_parser_finds_the_documents_claims():
    """The parse is not empty by accident: the names the docstring cites are among them."""
    tokens = {t for _, t in PROSE}
    assert {"experiment/sound.py", "md/bundles.py", "Grains", "storage.write_run",
            "recorder.SERIES"} <= tokens
    assert ("sweep.grid.expand", "sweep.plan.classify") in {(a, b) for _, a, b in ARROWS}
    assert ("export.frames.open_source", "export.lammps") in {(a, b) for _, a, b in ARROWS}
    assert "scenes.build" in {n for _, n in NAMES}


@pytest.mark.parametrize(("line", "token"), PROSE)
def test_every_path_and_name_of_the_prose_exists(line, token):
    why = {(ln, t): w for ln, t, w in prose_claims()}[(line, token)]
    assert why is None, f"ARCHITECTURE.md line {line}: `{token}`: {why}"


@pytest.mark.parametrize(("line", "name"), NAMES)
def test_every_name_of_the_data_flow_exists(line, name):
    resolve(name)


@pytest.mark.parametrize(("line", "left", "right"), ARROWS)
def test_every_arrow_of_the_data_flow_is_a_call(line, left, right):
    callers = [f for f, found in function_uses().items()
               if called(found, left) and called(found, right)]
    assert callers, f"ARCHITECTURE.md line {line}: no function uses both {left} and {right}"


@cache
def absolute_imports() -> dict[str, set[str]]:
    """Every granshock_cli source file (path under it) -> the top-level names it imports."""
    out = {}
    for path, tree in trees().items():
        found = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                found |= {a.name.split(".")[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                found.add(node.module.split(".")[0])
        out[path.relative_to(PACKAGE).as_posix()] = found
    return out


def third_party_importers(library: str) -> set[str]:
    """The granshock_cli modules (paths under it) that import ``library`` itself."""
    return {path for path, names in absolute_imports().items() if library in names}


@pytest.mark.parametrize(("library", "homes"), [
    ("h5py", ("storage.py",)), ("gsd", ("export/", "ingest/")), ("matplotlib", ("report/",)),
    ("PIL", ("report/",)),
])
def test_the_only_importer_of_a_library_is_the_one_named(library, homes):
    """The layer table: storage.py the only h5py importer, export/ and ingest/ the only
    gsd ones, report/ the only matplotlib and Pillow one."""
    found = third_party_importers(library)
    assert found
    assert [f for f in found if not any(f == h or (h.endswith("/") and f.startswith(h))
                                        for h in homes)] == []


def test_md_jit_is_the_one_place_numba_compiles():
    """Other habits: kernels are compiled through md/jit.py, the one place for Numba flags."""
    users = {m for m, found in calls().items()
             if {"numba.njit", "numba.jit", "numba.vectorize"} & found}
    assert users == {"granshock_cli.md.jit"}


def test_theory_takes_the_prefactor_rule_from_md_material():
    users = {m for m, found in calls().items() if "granshock_cli.md.material.prefactor" in found
             or any(f.startswith("granshock_cli.md.material.") for f in found)}
    assert any(m.startswith("granshock_cli.theory") for m in users)


def uses_module(module: str, target: str) -> bool:
    return any(f == target or f.startswith(f"{target}.") for f in calls()[module])


@pytest.mark.parametrize("module", ["granshock_cli.api", "granshock_cli.sweep.tasks"])
def test_the_run_paths_go_through_the_pipeline(module):
    """"the Python API (api.py) and the sweep's worker tasks (sweep/tasks.py) all go
    through experiment/pipeline.py"."""
    assert uses_module(module, "granshock_cli.experiment.pipeline")


def test_the_c0_runs_call_the_pipelines_two_steps():
    """"The weak-piston c0 runs (experiment/sound.py) cannot [go through pipeline]: they
    call the two steps pipeline.shock is made of, experiment.shock.simulate and
    experiment.shock.analyze_file"."""
    sound = calls()["granshock_cli.experiment.sound"]
    assert "granshock_cli.experiment.shock.simulate" in sound
    assert "granshock_cli.experiment.shock.analyze_file" in sound
    assert not uses_module("granshock_cli.experiment.sound", "granshock_cli.experiment.pipeline")
    pipeline = calls()["granshock_cli.experiment.pipeline"]
    assert {"granshock_cli.experiment.shock.simulate",
            "granshock_cli.experiment.shock.analyze_file"} <= set(pipeline)


def test_every_command_module_calls_the_api():
    """Layer 9: one thin typer module per command: parse, call api, print. The command
    modules are those whose function cli/__init__.py registers with ``app.command``."""
    registered = {f.rsplit(".", 1)[0] for f in calls()["granshock_cli.cli"]
                  if f.startswith("granshock_cli.cli.") and f.count(".") == 3}
    commands = {m for m in registered if m.rsplit(".", 1)[1] not in ("common", "helpstyle")}
    assert len(commands) == 9  # pack shock analyze sweep report export config info import
    assert [m for m in sorted(commands) if not uses_module(m, "granshock_cli.api")] == []
