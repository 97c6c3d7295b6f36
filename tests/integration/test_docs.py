"""The documentation: the MkDocs site builds strictly (its reference pages are generated
from the code by docs/hooks.py), every page is in the nav, and the README is a short
guide whose commands name files that exist or that it produced earlier."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCS = ROOT / "docs"

# a token that names a file or folder: a path with a directory or a known suffix
PATHLIKE = re.compile(r"^[\w.\-/]+(/[\w.\-]*|\.(yaml|yml|h5|gsd|xyz|data|json|html|md))$")


def test_site_builds_strictly(tmp_path):
    pytest.importorskip("mkdocs")
    pytest.importorskip("material")
    pytest.importorskip("mkdocstrings_handlers.python")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), os.environ.get("PYTHONPATH", "")]), "NO_MKDOCS_2_WARNING": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
         "-d", str(tmp_path / "site")], cwd=ROOT, env=env, capture_output=True, text=True,
        timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    for page in ("reference/cli", "reference/config", "reference/summary", "reference/api"):
        assert (tmp_path / "site" / page / "index.html").is_file(), page
    cli = (tmp_path / "site" / "reference" / "cli" / "index.html").read_text()
    assert "granshock sweep" in cli and "--set" in cli
    config = (tmp_path / "site" / "reference" / "config" / "index.html").read_text()
    assert "integration.max_energy_error" in config


def _nav_pages(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    if isinstance(node, list):
        return [p for item in node for p in _nav_pages(item)]
    if isinstance(node, dict):
        return [p for v in node.values() for p in _nav_pages(v)]
    return []


def test_every_page_is_in_the_nav():
    nav = _nav_pages(yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"])
    pages = sorted(str(p.relative_to(DOCS)) for p in DOCS.rglob("*.md"))
    assert pages, "no pages in docs/"
    missing = [p for p in pages if p not in nav]
    assert not missing, f"pages not in the nav of mkdocs.yml: {missing}"
    dangling = [p for p in nav if not (DOCS / p).is_file()]
    assert not dangling, f"nav entries without a page: {dangling}"


def test_readme_is_a_short_guide():
    n = len(README.read_text().splitlines())
    assert n < 300, f"README.md has {n} lines; details belong in docs/"


def readme_commands(text: str) -> list[list[str]]:
    """The ``granshock ...`` command lines of the README's sh code blocks, as tokens
    (comments dropped), and the files ``cat > FILE <<EOF`` writes."""
    commands, block = [], None
    for line in text.splitlines():
        if line.startswith("```"):
            block = line[3:].strip() if block is None else None
            continue
        if block not in ("sh", "bash", "console"):
            continue
        if line.strip().startswith("granshock "):
            commands.append(shlex.split(line.split(" #")[0], comments=False))
        elif line.startswith("cat > "):  # a file written by a here-document
            commands.append(["cat", ">", shlex.split(line)[2]])
    return commands


def _paths_of(tokens: list[str]) -> tuple[list[str], list[str]]:
    """(files a command reads, files it writes) among its tokens."""
    reads, writes, i = [], [], 1
    while i < len(tokens):
        tok = tokens[i]
        if tok in ("-o", "--output", ">") and i + 1 < len(tokens):
            writes.append(tokens[i + 1])
            i += 2
            continue
        if tok in ("--set",) and i + 1 < len(tokens):
            value = tokens[i + 1].split("=", 1)[-1]
            if PATHLIKE.match(value) and "/" in value:
                reads.append(value)
            i += 2
            continue
        if "://" not in tok and not tok.startswith("-") and PATHLIKE.match(tok):
            reads.append(tok)
        i += 1
    return reads, writes


def test_readme_commands_name_files_that_exist():
    commands = readme_commands(README.read_text())
    assert len(commands) >= 10, "the README's session should show its commands"
    produced: set[str] = set()
    unknown = []
    for tokens in commands:
        reads, writes = _paths_of(tokens)
        for path in reads:
            if not ((ROOT / path).exists() or path.rstrip("/") in produced):
                unknown.append(f"{' '.join(tokens)}: {path}")
        for path in writes:
            out = path.rstrip("/")
            assert (ROOT / out).parent.is_dir() or str(Path(out).parent) in produced, (
                f"{' '.join(tokens)}: the directory of {path} does not exist")
            produced.add(out)
    assert not unknown, "README commands name files that neither exist nor are produced " \
                        "earlier in the README:\n" + "\n".join(unknown)


def test_no_document_outside_the_repository():
    # spelled so that this file does not match itself
    name, shared = "DESIGN" + ".md", "../" + "shared"
    hits = []
    for path in ROOT.rglob("*"):
        if any(part.startswith(".") or part in ("results", "__pycache__", "site")
               for part in path.relative_to(ROOT).parts):
            continue
        if path.is_file() and path.suffix in (".py", ".md", ".yaml", ".yml", ".toml", ".txt",
                                              ".cfg", ".ini", "") and path.stat().st_size < 2e6:
            text = path.read_text(errors="ignore")
            if name in text or shared in text:
                hits.append(str(path.relative_to(ROOT)))
    assert not hits, f"files that refer to documents outside the repository: {hits}"


def test_configs_named_in_the_docs_exist():
    named = set()
    for page in [README, *DOCS.rglob("*.md")]:
        named |= set(re.findall(r"configs/[\w.\-]+\.yaml", page.read_text()))
    assert named, "the docs name no example config"
    missing = sorted(p for p in named if not (ROOT / p).is_file())
    assert not missing, f"configs named in the docs that do not exist: {missing}"
