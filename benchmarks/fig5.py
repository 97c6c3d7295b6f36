"""``make fig5`` and ``make fig5-3d``: a master-curve sweep, timed; its wall time
and fits go to benchmarks/results/NAME.json with the load average at the start
(the machine is shared).

    python -m benchmarks.fig5 OUT [--config FILE] [--name NAME]
                                  [--target-minutes M] [--set KEY=VALUE ...]

Defaults: configs/sweep_fig5.yaml as ``fig5`` with the 20-minute target of
issue 15 (it was 30 before). ``make fig5-3d`` passes configs/sweep_3d.yaml and
issue 25's 90 minutes. ``--set`` is handed to ``granshock sweep`` (a reduced
sweep, e.g. scene.n_particles=4000, records which overrides it ran with).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.common import ROOT, environment, write


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.fig5")
    ap.add_argument("out", nargs="?", default="results/sweep_fig5")
    ap.add_argument("--config", default=str(ROOT / "configs/sweep_fig5.yaml"))
    ap.add_argument("--name", default="fig5")
    ap.add_argument("--target-minutes", type=float, default=20.0)
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args(argv)
    out = args.out
    # a sweep resumes what is on disk: timing that would time only the remainder
    resumed = any((Path(out) / "runs").glob("*.h5"))
    start = environment()
    cmd = [sys.executable, "-m", "granshock_cli", "sweep", args.config, "-o", out, "--json"]
    for o in args.overrides:
        cmd += ["--set", o]
    t = time.perf_counter()
    res = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
    el = time.perf_counter() - t
    summary = json.loads(res.stdout) if res.stdout.strip() else {}
    if resumed:
        print(f"{args.name} sweep: {el / 60:.1f} min, resumed from {out}: not recorded as "
              f"the benchmark (remove {out} to time a whole sweep)", file=sys.stderr)
        return res.returncode
    config = Path(args.config).resolve()
    write(args.name, {"config": str(config.relative_to(ROOT) if config.is_relative_to(ROOT)
                                    else config),
                      "overrides": args.overrides, "wall_seconds": el,
                      "wall_minutes": el / 60, "target_minutes": args.target_minutes,
                      "environment_start": start, "summary": summary})
    print(f"{args.name} sweep: {el / 60:.1f} min", file=sys.stderr)
    return res.returncode


if __name__ == "__main__":
    raise SystemExit(main())
