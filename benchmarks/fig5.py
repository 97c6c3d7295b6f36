"""``make fig5``: the Fig. 5 sweep, timed; its wall time and fits go to
benchmarks/results/fig5.json (the target: under 20 minutes on 2 cores, issue 15;
it was 30 before), with the load average at the start (the machine is shared)."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.common import ROOT, environment, write


def main() -> int:
    out = sys.argv[1] if len(sys.argv) > 1 else "results/sweep_fig5"
    # a sweep resumes what is on disk: timing that would time only the remainder
    resumed = any((Path(out) / "runs").glob("*.h5"))
    start = environment()
    t = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "granshock_cli", "sweep",
                          str(ROOT / "configs/sweep_fig5.yaml"), "-o", out, "--json"],
                         stdout=subprocess.PIPE, text=True)
    el = time.perf_counter() - t
    summary = json.loads(res.stdout) if res.stdout.strip() else {}
    if resumed:
        print(f"fig5 sweep: {el / 60:.1f} min, resumed from {out}: not recorded as the "
              f"benchmark (remove {out} to time a whole sweep)", file=sys.stderr)
        return res.returncode
    write("fig5", {"wall_seconds": el, "wall_minutes": el / 60, "target_minutes": 20,
                   "environment_start": start, "summary": summary})
    print(f"fig5 sweep: {el / 60:.1f} min", file=sys.stderr)
    return res.returncode


if __name__ == "__main__":
    raise SystemExit(main())
