"""Sweep throughput (issue 5) and the dry run's prediction (issue 12): the smoke
sweep on 1 and 2 local workers, each first planned with --dry-run (its predicted
wall time), then run; the ratio of measured to predicted is the check (target:
within a factor 1.5)."""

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
        plan = json.loads(subprocess.run(
            [sys.executable, "-m", "granshock_cli", "sweep", str(ROOT / "configs/sweep_smoke.yaml"),
             "-o", str(d), "--workers", str(workers), "--dry-run", "--json", "-q"],
            capture_output=True, text=True, check=True).stdout)
        t = time.perf_counter()
        res = subprocess.run([sys.executable, "-m", "granshock_cli", "sweep",
                              str(ROOT / "configs/sweep_smoke.yaml"), "-o", str(d),
                              "--workers", str(workers), "-q", "--json"],
                             capture_output=True, text=True)
        el = time.perf_counter() - t
        summ = json.loads(res.stdout)
        out[f"workers={workers}"] = {
            "seconds": el, "runs": summ["runs"], "runs_per_minute": 60 * summ["finished"] / el,
            "predicted_seconds": plan["predicted_wall_seconds"],
            "measured_over_predicted": el / plan["predicted_wall_seconds"],
            "prediction": plan["prediction"]}
        log(f"  smoke sweep, {workers} worker(s): {el:.1f} s (dry run predicted "
            f"{plan['predicted_wall_seconds']:.1f} s)")
    out["speedup_2_workers"] = out["workers=1"]["seconds"] / out["workers=2"]["seconds"]
    fig5 = RESULTS / "fig5.json"
    if fig5.exists():
        out["fig5"] = json.loads(fig5.read_text())
    write("sweep", out)
    return out
