"""Start-up overhead: what a command pays before and after its physics.

    python -m benchmarks.run startup [--baseline TREE]

Three figures, medians of interleaved repeats, each in a fresh process:

* ``import_seconds``: ``import granshock_cli.cli`` (what every command pays);
* ``version_seconds``: ``granshock --version`` end to end;
* ``shock_overhead_seconds``: a small run's command wall time (N = 300, the
  stored test packing) less the run loop's own ``wall_seconds``: imports, the
  Numba cache loads, reading, planning, analysis and writing;
* ``warm_overhead_seconds``: the same run's overhead in a process that has run
  it once already, which is what a sweep worker pays per run (workers are
  reused across runs).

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

REPEATS = 5
PACKING = ROOT / "tests" / "data" / "jammed_300.h5"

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


def _timed(cmd, cwd) -> tuple[float, str]:
    env = {**os.environ, "NUMBA_NUM_THREADS": "1", "PYTHONPATH": str(cwd)}
    t = time.perf_counter()
    res = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    el = time.perf_counter() - t
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed in {cwd}:\n{res.stderr[-2000:]}")
    return el, res.stdout


def _sample(tree: Path, tmp: Path, k: int) -> dict:
    py = sys.executable
    cfg = tmp / "tiny.yaml"
    imp, _ = _timed([py, "-c", "import granshock_cli.cli"], tree)
    ver, _ = _timed([py, "-c", "import sys; from granshock_cli.cli import main; "
                     "sys.argv = ['granshock', '--version']; main()"], tree)
    out = tmp / f"{tree.name}-{k}.h5"
    wall, stdout = _timed([py, "-c", "import sys; from granshock_cli.cli import main; "
                           "sys.argv[0] = 'granshock'; main()", "shock", str(cfg), "-o",
                           str(out), "-q", "--json"], tree)
    run = json.loads(stdout)["wall_seconds"]
    _, warm = _timed([py, "-c", WARM, str(cfg), str(tmp / f"{tree.name}-w{k}")], tree)
    warm = json.loads(warm)
    return {"import_seconds": imp, "version_seconds": ver, "shock_seconds": wall,
            "shock_overhead_seconds": wall - run, "warm_overhead_seconds": warm["warm"]}


def run(log=print, baseline: str | None = None) -> dict:
    baseline = baseline or os.environ.get("GRANSHOCK_BASELINE")
    trees = {"granshock": ROOT}
    if baseline:
        trees["baseline"] = Path(baseline).resolve()
    samples = {name: [] for name in trees}
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        (tmp / "tiny.yaml").write_text(f"packing: {PACKING}\npiston:\n  speed_ratio: 10\n")
        for tree in trees.values():  # compile and warm the Numba caches once
            _sample(tree, tmp, -1)
        for k in range(REPEATS):
            for name, tree in trees.items():
                samples[name].append(_sample(tree, tmp, k))
    keys = list(samples["granshock"][0])
    med = {name: {key: median([s[key] for s in ss]) for key in keys}
           for name, ss in samples.items()}
    result = {"repeats": REPEATS, "trees": {k: str(v) for k, v in trees.items()},
              "median": med, "samples": samples, "target_overhead_seconds": 0.5}
    for name, m in med.items():
        log(f"{name}: import {m['import_seconds']:.2f} s, --version {m['version_seconds']:.2f} "
            f"s, shock overhead {m['shock_overhead_seconds']:.2f} s (warm, per sweep run: "
            f"{m['warm_overhead_seconds']:.2f} s)")
    write("startup", result)
    return result


if __name__ == "__main__":
    arg = sys.argv[1] if len(sys.argv) > 1 else None
    run(baseline=arg)
