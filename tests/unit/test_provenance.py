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
    for key in ("git_revision", "created_utc", "host", "cpu", "python", "numpy", "numba",
                "command"):
        assert isinstance(rec[key], str) and rec[key]


ZEN = """processor\t: 0
vendor_id\t: AuthenticAMD
cpu family\t: {family}
model\t\t: {model}
model name\t: AMD EPYC
stepping\t: 1

processor\t: 1
cpu family\t: 99
model name\t: another
"""


def test_two_generations_under_one_name_are_two_cpus():
    """KVM names both 'AMD EPYC': the family and model tell them apart, read from the
    first processor's block."""
    zen5 = provenance.cpu_model(ZEN.format(family=26, model=2))
    assert zen5 == "AMD EPYC (family 26, model 2, stepping 1)"
    assert provenance.cpu_model(ZEN.format(family=25, model=17)) != zen5


def test_a_cpuinfo_without_a_generation_gives_the_name_alone():
    assert provenance.cpu_model("model name\t: Some CPU\n") == "Some CPU"


def test_version_mix_names_each_value_and_its_files():
    same = {"granshock_version": "1.0", "git_revision": "abc", "numba": "0.6", "numpy": "2.0"}
    assert provenance.version_mix({"a.h5": same, "b.h5": dict(same)}) == {}
    assert provenance.describe_mix({}) == ""
    mix = provenance.version_mix({"a.h5": same, "b.h5": {**same, "numba": "0.5"},
                                  "c.h5": {k: v for k, v in same.items() if k != "numpy"}})
    assert mix == {"numba": {"0.5": ["b.h5"], "0.6": ["a.h5", "c.h5"]},
                   "numpy": {"2.0": ["a.h5", "b.h5"], "unrecorded": ["c.h5"]}}
    text = provenance.describe_mix(mix, "runs")
    assert "numba: 0.5 (1 run), 0.6 (2 runs)" in text and "unrecorded (1 run)" in text


def test_a_file_of_this_build_is_not_told_apart():
    here = provenance.versions()
    assert set(here) == set(provenance.VERSION_KEYS)
    assert provenance.against_this("f.h5", here, "why") == ""
    note = provenance.against_this("f.h5", {**here, "numpy": "1.0"}, "why it matters")
    assert note == (f"f.h5 was written by other software versions than this granshock: "
                    f"numpy 1.0 (here {here['numpy']}); why it matters")
    assert "git_revision unrecorded" in provenance.against_this(
        "f.h5", {k: v for k, v in here.items() if k != "git_revision"}, "")
