"""Shared pieces of the benchmarks: environment record, repeats, reference engines.

Every figure is a median over interleaved repeats (the machine is shared and
noisy: ratios measured in the same run mean more than absolute times), and is
written with the raw samples to ``benchmarks/results/<name>.json``.
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import platform
import statistics
import subprocess
import sys
from pathlib import Path

from granshock_cli.provenance import cpu_model

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
CACHE = RESULTS / "cache"
REF_DIR = ROOT / "benchmarks" / "reference"
REF_VENV = ROOT / ".venv-ref"
REF_PYTHON = REF_VENV / "bin" / "python"


def environment() -> dict:
    cpu = cpu_model()  # the name with its family, model and stepping
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT,
                             capture_output=True, text=True).stdout.strip()
    except OSError:
        rev = "unknown"
    return {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "cpu": cpu, "cores": os.cpu_count(), "python": platform.python_version(),
        "git_revision": rev, "load_average": os.getloadavg(),
    }


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def write(name: str, data: dict, directory: Path = RESULTS) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{name}.json"
    data = {"environment": environment(), **data}
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=False, default=float))
    os.replace(tmp, path)
    return path


def run_json(cmd: list[str], env: dict | None = None, timeout: float | None = None,
             cwd=None) -> dict:
    """Run a command that prints one JSON document on stdout."""
    res = subprocess.run([str(c) for c in cmd], capture_output=True, text=True,
                         env={**os.environ, **(env or {})}, timeout=timeout,
                         cwd=None if cwd is None else str(cwd))
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed:\n{res.stderr[-3000:]}")
    return json.loads(res.stdout)


def in_tree(tree, module: str, *args) -> dict:
    """``python -m MODULE ARGS`` of source tree ``tree`` (None: this one), its JSON:
    for measuring the code before a change beside the code after it. The tree
    is both the import path and the working directory (``-m`` puts the working
    directory first on the path)."""
    tree = ROOT if tree is None else tree
    return run_json([sys.executable, "-m", module, *args], env={"PYTHONPATH": str(tree)},
                    cwd=tree)


def granshock_worker(*args, threads: int = 1, timeout: float | None = None) -> dict:
    """``python -m benchmarks.worker ARGS`` in a fresh process (clean thread state)."""
    return run_json([sys.executable, "-m", "benchmarks.worker", *args, "--threads", str(threads)],
                    timeout=timeout)


def reference_available() -> bool:
    return REF_PYTHON.exists()


def lammps(*args, timeout: float | None = None) -> dict:
    return run_json([REF_PYTHON, REF_DIR / "lammps_ref.py", *args, "--json"], timeout=timeout)


def jaxmd(*args, timeout: float | None = None) -> dict:
    return run_json([REF_PYTHON, REF_DIR / "jaxmd_ref.py", *args, "--json"], timeout=timeout)


def ensure_packing(name: str, sets: list[str], threads: int = 2) -> Path:
    """A granshock packing built once and kept in benchmarks/results/cache."""
    CACHE.mkdir(parents=True, exist_ok=True)
    path = CACHE / f"{name}.h5"
    if not path.exists():
        cmd = [sys.executable, "-m", "granshock_cli", "pack",
               str(ROOT / "configs/pack_disordered.yaml"), "-o", str(path), "-q", "--json",
               "--threads", str(threads)]
        for s in sets:
            cmd += ["--set", s]
        run_json(cmd)
    return path
