"""What every file records about how it was made."""

from __future__ import annotations

import subprocess

import pytest

from granshock_cli import __version__, provenance


def git(cwd, *args):
    subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True,
                   env={"GIT_AUTHOR_NAME": "t", "GIT_AUTHOR_EMAIL": "t@t", "HOME": str(cwd),
                        "GIT_COMMITTER_NAME": "t", "GIT_COMMITTER_EMAIL": "t@t",
                        "PATH": "/usr/bin:/bin"})


def test_revision_of_a_work_tree_clean_and_dirty(tmp_path):
    git(tmp_path, "init", "-q")
    (tmp_path / "a.txt").write_text("one")
    git(tmp_path, "add", "a.txt")
    git(tmp_path, "commit", "-qm", "first")
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True,
                          text=True).stdout.strip()
    assert provenance.revision_of(tmp_path) == head
    (tmp_path / "a.txt").write_text("two")  # a tracked file modified
    assert provenance.revision_of(tmp_path) == head + "+dirty"
    (tmp_path / "a.txt").write_text("one")
    (tmp_path / "new.txt").write_text("untracked files do not make a tree dirty")
    assert provenance.revision_of(tmp_path) == head


def test_revision_outside_a_work_tree_is_unknown(tmp_path):
    assert provenance.revision_of(tmp_path) == "unknown"


def test_environment_revision_wins(monkeypatch):
    provenance.git_revision.cache_clear()
    monkeypatch.setenv("GRANSHOCK_GIT_REVISION", "abc123")
    try:
        assert provenance.git_revision() == "abc123"
    finally:
        provenance.git_revision.cache_clear()


@pytest.mark.parametrize("threads", [1, 2])
def test_record_holds_versions_and_the_thread_count(threads):
    rec = provenance.record(threads)
    assert rec["granshock_version"] == __version__
    assert rec["threads"] == threads
    for key in ("git_revision", "created_utc", "host", "python", "numpy", "numba", "command"):
        assert isinstance(rec[key], str) and rec[key]
