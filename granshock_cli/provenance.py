"""What every output file records about how it was made."""

from __future__ import annotations

import datetime as _dt
import functools
import os
import platform
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np

from granshock_cli import __version__


@functools.lru_cache(maxsize=1)
def git_revision() -> str:
    """Commit of the source tree this package runs from ('+dirty' if modified);
    ``$GRANSHOCK_GIT_REVISION`` wins (an installed copy has no .git)."""
    env = os.environ.get("GRANSHOCK_GIT_REVISION")
    if env:
        return env
    return revision_of(Path(__file__).resolve().parent)


def revision_of(here: Path) -> str:
    """Commit of the git work tree holding ``here`` ('+dirty' if tracked files are
    modified), 'unknown' outside a work tree or without git."""
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5
        )
        if rev.returncode != 0:
            return "unknown"
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here, capture_output=True, text=True, timeout=5,
        )
        return rev.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def cpu_model(cpuinfo: str | None = None) -> str:
    """This CPU's name and generation, e.g. ``AMD EPYC (family 26, model 2, stepping 1)``.

    The name alone does not tell CPUs apart under a hypervisor: KVM showed the
    one name ``AMD EPYC`` for two generations whose calibrated 3D step differed
    2.6x (benchmarks/NOTES.md), so a calibration (and a benchmark's record)
    carries the family, model and stepping of ``/proc/cpuinfo`` as well.
    ``cpuinfo``: its text (tests).
    """
    if cpuinfo is None:
        try:
            cpuinfo = Path("/proc/cpuinfo").read_text()
        except OSError:
            cpuinfo = ""
    fields: dict[str, str] = {}
    for line in cpuinfo.splitlines():
        if not line.strip():
            if fields:
                break  # the first processor's block is enough
            continue
        key, _, value = line.partition(":")
        fields.setdefault(key.strip(), value.strip())
    name = fields.get("model name") or platform.processor() or platform.machine()
    generation = [f"{label} {fields[key]}" for key, label in
                  (("cpu family", "family"), ("model", "model"), ("stepping", "stepping"))
                  if fields.get(key)]
    return f"{name} ({', '.join(generation)})" if generation else name


def record(threads: int | None = None) -> dict:
    """Provenance attributes (plain strings and numbers)."""
    return {
        "granshock_version": __version__,
        "git_revision": git_revision(),
        "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "host": platform.node(),
        "cpu": cpu_model(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "threads": int(threads if threads is not None else numba.get_num_threads()),
        "command": " ".join(sys.argv),
    }


# What makes two files' numbers comparable bit for bit: the code and the two
# libraries whose arithmetic it runs on (Numba's compiled kernels, NumPy's sums).
VERSION_KEYS = ("granshock_version", "git_revision", "numba", "numpy")


def version_mix(records: dict[str, dict]) -> dict[str, dict[str, list[str]]]:
    """Which of :data:`VERSION_KEYS` differ between files.

    ``records`` maps a file's name to its provenance attributes (missing keys
    count as 'unrecorded'). Returns, for every key with more than one value,
    each value and the names of the files that have it; {} when they agree.
    """
    mix = {}
    for key in VERSION_KEYS:
        seen: dict[str, list[str]] = {}
        for name, rec in records.items():
            seen.setdefault(str(rec.get(key, "unrecorded")), []).append(name)
        if len(seen) > 1:
            mix[key] = dict(sorted(seen.items()))
    return mix


def versions() -> dict[str, str]:
    """This process's :data:`VERSION_KEYS`, as text (what a file records)."""
    rec = record(1)
    return {k: str(rec[k]) for k in VERSION_KEYS}


def recorded_versions(attrs) -> dict[str, str]:
    """The :data:`VERSION_KEYS` a file's attributes hold, as text (missing ones left out)."""
    return {k: str(attrs[k]) for k in VERSION_KEYS if k in attrs}


def against_this(name: str, recorded: dict, what: str) -> str:
    """'' when the file ``name`` was written by this code and these libraries, else
    a warning that names each difference and what mixing them means (``what``)."""
    here = versions()
    diff = [f"{k} {recorded.get(k, 'unrecorded')} (here {here[k]})" for k in VERSION_KEYS
            if str(recorded.get(k, "unrecorded")) != here[k]]
    if not diff:
        return ""
    return (f"{name} was written by other software versions than this granshock: "
            f"{', '.join(diff)}; {what}")


def describe_mix(mix: dict[str, dict[str, list[str]]], what: str = "files") -> str:
    """One sentence on a :func:`version_mix` ('' when there is none)."""
    if not mix:
        return ""
    parts = []
    for key, values in mix.items():
        parts.append(f"{key}: " + ", ".join(
            f"{v} ({len(names)} {what if len(names) != 1 else what.rstrip('s')})"
            for v, names in values.items()))
    return (f"the {what} come from different software versions ({'; '.join(parts)}): their "
            "numbers may differ by more than rounding, and a resumed or extended sweep mixes "
            "builds of the code")
