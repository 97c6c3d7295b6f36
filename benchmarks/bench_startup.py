"""Start-up: what a command pays before and after its physics.

    python -m benchmarks.run startup [--baseline TREE]

Medians of interleaved repeats, each a fresh process run as the console script
runs (``python -m granshock_cli``, the same ``main``):

* ``version_seconds``: ``granshock --version`` (target 0.2 s);
* ``help_seconds``: ``granshock --help`` (target 0.2 s);
* ``tiny_run_seconds``: a tiny cached run as a whole command (a chain of 50
  grains, its packing and c0 in the cache, the Numba cache warm; target 0.6 s),
  and ``tiny_run_loop_seconds``, its run loop's own ``wall_seconds``;
* ``tiny_run_cold_seconds``: the same command after the operating system's file
  cache was dropped (``/proc/sys/vm/drop_caches``, root only; None elsewhere):
  every module and cached kernel is read from disk again;
* ``shock_overhead_seconds``: a small disordered run's command wall time (N =
  300, the stored test packing) less its run loop: imports, the Numba cache
  loads, reading, planning, analysis and writing;
* ``warm_overhead_seconds``: the same run's overhead in a process that has run
  it once already, which is what a sweep worker pays per run.

With ``GRANSHOCK_BASELINE`` (or --baseline) naming another checkout, the same
figures are measured there in the same repeats, so the ratio is visible on
any machine.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.common import ROOT, median, write

REPEATS = 7
PACKING = ROOT / "tests" / "data" / "jammed_300.h5"
TARGETS = {"version_seconds": 0.2, "help_seconds": 0.2, "tiny_run_seconds": 0.6}
CHAIN = "scene:\n  kind: chain\n  n_particles: 50\npiston:\n  speed_ratio: 5\n"

WARM = """
import json, sys, time
from granshock_cli import api
out = []
for k in range(2):
    t = time.perf_counter()
    s = api.shock(sys.argv[1], output=f"{sys.argv[2]}.{k}.h5")
    out.append(time.perf_counter() - t - s["wall_seconds"])
print(json.dumps({"cold": out[0], "warm": out[1]}))
"""


def _timed(args, cwd, cache: Path) -> tuple[float, str]:
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "PYTHONPATH": str(cwd),
           "GRANSHOCK_CACHE": str(cache)}
    t = time.perf_counter()
    res = subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True,
                         text=True)
    el = time.perf_counter() - t
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, args))} failed in {cwd}:\n{res.stderr[-2000:]}")
    return el, res.stdout


def drop_file_cache() -> bool:
    """Empty the OS page cache (root on Linux); False where that is not allowed."""
    try:
        subprocess.run(["sync"], check=True)
        Path("/proc/sys/vm/drop_caches").write_text("3\n")
        return True
    except OSError:
        return False


def _sample(tree: Path, tmp: Path, k: int) -> dict:
    cache = tmp / f"cache-{tree.name}"
    cli = ["-m", "granshock_cli"]
    ver, _ = _timed([*cli, "--version"], tree, cache)
    hlp, _ = _timed([*cli, "--help"], tree, cache)
    # a new output every time: the baseline tree may have no --force
    def chain(tag):
        return [*cli, "shock", str(tmp / "chain.yaml"), "-o",
                str(tmp / f"{tree.name}-c{k}{tag}.h5"), "-q", "--json"]

    tiny, stdout = _timed(chain("w"), tree, cache)
    loop = json.loads(stdout)["wall_seconds"]
    cold = None
    if drop_file_cache():
        cold, _ = _timed(chain("c"), tree, cache)
    out = tmp / f"{tree.name}-{k}.h5"
    wall, stdout = _timed([*cli, "shock", str(tmp / "tiny.yaml"), "-o", str(out), "-q",
                           "--json"], tree, cache)
    run = json.loads(stdout)["wall_seconds"]
    _, warm = _timed(["-c", WARM, str(tmp / "tiny.yaml"), str(tmp / f"{tree.name}-w{k}")],
                     tree, cache)
    warm = json.loads(warm)
    return {"version_seconds": ver, "help_seconds": hlp, "tiny_run_seconds": tiny,
            "tiny_run_loop_seconds": loop, "tiny_run_cold_seconds": cold,
            "shock_seconds": wall, "shock_overhead_seconds": wall - run,
            "warm_overhead_seconds": warm["warm"]}


def _median(values):
    values = [v for v in values if v is not None]
    return median(values) if values else None


def run(log=print, baseline: str | None = None) -> dict:
    baseline = baseline or os.environ.get("GRANSHOCK_BASELINE")
    trees = {"granshock": ROOT}
    if baseline:
        trees["baseline"] = Path(baseline).resolve()
    samples = {name: [] for name in trees}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        (tmp / "tiny.yaml").write_text(f"packing: {PACKING}\npiston:\n  speed_ratio: 10\n")
        (tmp / "chain.yaml").write_text(CHAIN)
        for tree in trees.values():  # compile, warm the Numba caches, fill the packing cache
            _sample(tree, tmp, -1)
        for k in range(REPEATS):
            for name, tree in trees.items():
                samples[name].append(_sample(tree, tmp, k))
    keys = list(samples["granshock"][0])
    med = {name: {key: _median([s[key] for s in ss]) for key in keys}
           for name, ss in samples.items()}
    result = {"repeats": REPEATS, "trees": {k: str(v) for k, v in trees.items()},
              "median": med, "samples": samples, "targets_seconds": TARGETS}
    for name, m in med.items():
        cold = m["tiny_run_cold_seconds"]
        log(f"{name}: --version {m['version_seconds']:.2f} s, --help {m['help_seconds']:.2f} "
            f"s, tiny cached run {m['tiny_run_seconds']:.2f} s (its loop "
            f"{m['tiny_run_loop_seconds']:.2f} s; cold file cache "
            f"{'n/a' if cold is None else f'{cold:.2f}'} s), shock overhead "
            f"{m['shock_overhead_seconds']:.2f} s (warm, per sweep run: "
            f"{m['warm_overhead_seconds']:.2f} s)")
    write("startup", result)
    return result


if __name__ == "__main__":
    arg = sys.argv[1] if len(sys.argv) > 1 else None
    run(baseline=arg)
