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


def record(threads: int | None = None) -> dict:
    """Provenance attributes (plain strings and numbers)."""
    return {
        "granshock_version": __version__,
        "git_revision": git_revision(),
        "created_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "host": platform.node(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "threads": int(threads if threads is not None else numba.get_num_threads()),
        "command": " ".join(sys.argv),
    }
