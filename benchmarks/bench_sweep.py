"""Sweep throughput (issue 5): the smoke sweep on 1 and 2 local workers."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time

from benchmarks.common import CACHE, RESULTS, ROOT, write


def run(log=print) -> dict:
    out = {}
    for workers in (1, 2):
        d = CACHE / f"sweep_smoke_w{workers}"
        shutil.rmtree(d, ignore_errors=True)
        t = time.perf_counter()
        res = subprocess.run([sys.executable, "-m", "granshock_cli", "sweep",
                              str(ROOT / "configs/sweep_smoke.yaml"), "-o", str(d),
                              "--workers", str(workers), "-q", "--json"],
                             capture_output=True, text=True)
        el = time.perf_counter() - t
        summ = json.loads(res.stdout)
        out[f"workers={workers}"] = {"seconds": el, "runs": summ["runs"],
                                     "runs_per_minute": 60 * summ["finished"] / el}
        log(f"  smoke sweep, {workers} worker(s): {el:.1f} s")
    out["speedup_2_workers"] = out["workers=1"]["seconds"] / out["workers=2"]["seconds"]
    fig5 = RESULTS / "fig5.json"
    if fig5.exists():
        out["fig5"] = json.loads(fig5.read_text())
    write("sweep", out)
    return out
