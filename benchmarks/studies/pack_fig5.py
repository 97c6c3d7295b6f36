"""Time and FIRE iterations of the fifteen packings of ``configs/sweep_fig5.yaml``.

    python -m benchmarks.studies.pack_fig5 OUT.json [--set key=value ...] [--only I ...]

Builds the sweep's packings (5 delta0 x 3 seeds at N = 10^4) one at a time in
this process, on one thread, and writes one row per packing to OUT.json after
each (so a long measurement can be read while it runs): wall seconds, FIRE
iterations, the status (converged, or the failure's message) and the FIRE
warning and restarts where the packer has them. ``--set`` applies to every
packing's config (e.g. ``minimize.push_off_skin=0.5``); ``--stall-window 0``
switches the stall detector off (the protocol as it was before it). The
measurement behind the push-off skin default and FireParams.stall_window (issue
13) is benchmarks/results/pack_fig5.json.

``--progress-every K`` also reads FIRE's best residual every K iterations (a
kernel return: no change to the iterations) and reports, per minimisation,
the longest run of iterations the best residual took to fall by 2x and by 10x
(``slowest_halving``, ``slowest_tenfold``): the measurement behind
``FireParams.stall_window``.
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import time
from pathlib import Path

import numpy as np

from benchmarks.common import environment
from granshock_cli import config as cfgmod
from granshock_cli.errors import RunFailure
from granshock_cli.md.jit import set_threads
from granshock_cli.scenes import build, disordered

_PLAIN = disordered.minimize

ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "configs" / "sweep_fig5.yaml"


def pack_configs(overrides: list[str]) -> list[dict]:
    """The sweep's pack configs as raw data, delta0-major, seeds inner."""
    sweep = cfgmod.read_yaml(SWEEP)
    lo, hi, n = sweep["axes"]["target.delta0"]["log"]
    out = []
    for delta0 in np.geomspace(lo, hi, n):
        for seed in sweep["seeds"]:
            raw = {"scene": {**sweep["base"]["scene"], "seed": int(seed)},
                   "target": {"delta0": float(delta0)}}
            out.append(cfgmod.apply_overrides(raw, overrides))
    return out


def slowest(trace: list[tuple[int, float]], end: int, factor: float) -> int:
    """Longest stretch of iterations, from any traced point, until the best residual
    fell below ``factor`` x its value there (or the minimisation ended at ``end``)."""
    worst = 0
    for k, (it, best) in enumerate(trace):
        later = [j for j, b in trace[k + 1:] if b <= factor * best]
        worst = max(worst, (later[0] if later else end) - it)
    return worst


def progress_recorder(every: int):
    """A wrapper of fire.minimize that traces (iteration, best excess) every ``every``
    iterations, and the list of per-minimisation traces it fills."""
    traces = []
    plain = disordered.minimize

    def traced(system, params, dt_unit, target_pressure=None, box_mode="independent",
               progress=None, report_every=5000):
        trace = []

        def hook(it, res):
            trace.append((it, res.best_excess))
            if progress is not None and it % report_every == 0:
                progress(it, res)

        res = plain(system, params, dt_unit, target_pressure, box_mode, hook, every)
        traces.append({"iterations": res.iterations, "trace": trace, "status": res.status,
                       "restarts": res.restarts, "excess": res.excess})
        return res

    return traced, traces


def summarise(traces: list[dict]) -> list[dict]:
    """Per minimisation: iterations, status, the slowest halving and tenfold fall of
    the best residual, and the trace itself (iteration, best excess)."""
    return [{"iterations": t["iterations"], "status": t["status"], "restarts": t["restarts"],
             "excess": t["excess"],
             "slowest_halving": slowest(t["trace"], t["iterations"], 0.5),
             "slowest_tenfold": slowest(t["trace"], t["iterations"], 0.1),
             "trace": t["trace"]} for t in traces]


def measure(raw: dict, progress_every: int = 0) -> dict:
    cfg = cfgmod.validate(cfgmod.PackConfig, raw, "pack_fig5")
    row = {"delta0": cfg.target.delta0, "seed": cfg.scene.seed}
    traces = None
    if progress_every:
        disordered.minimize, traces = progress_recorder(progress_every)
    t = time.perf_counter()
    cpu = time.process_time()
    try:
        p = build(cfg)
        d = p.diagnostics
        row.update(status="converged", fire_iterations=d["fire_iterations"],
                   force_residual=d["force_residual"], fire_restarts=d.get("fire_restarts"),
                   fire_warning=d.get("fire_warning"))
    except RunFailure as exc:
        row.update(status="failed", error=str(exc))
    row["seconds"] = time.perf_counter() - t
    row["cpu_seconds"] = time.process_time() - cpu
    if traces is not None:
        disordered.minimize = _PLAIN
        row["minimisations"] = summarise(traces)
    return row


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("output")
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--only", type=int, action="append", default=None,
                    help="indices (0-14) of the packings to build")
    ap.add_argument("--progress-every", type=int, default=0)
    ap.add_argument("--stall-window", type=int, default=None,
                    help="FireParams.stall_window for every minimisation (0: no detector)")
    ns = ap.parse_args()
    set_threads(1)
    if ns.stall_window is not None:
        disordered.FireParams = functools.partial(disordered.FireParams,
                                                  stall_window=ns.stall_window)
    # compile (or load) the kernels first: the first packing would carry it
    warm = pack_configs(ns.overrides)[0]
    warm["scene"]["n_particles"] = 200
    build(cfgmod.validate(cfgmod.PackConfig, warm, "warm-up"))
    rows = []
    out = Path(ns.output)
    for k, raw in enumerate(pack_configs(ns.overrides)):
        if ns.only is not None and k not in ns.only:
            continue
        row = {"index": k, **measure(raw, ns.progress_every)}
        rows.append(row)
        print(json.dumps({k: v for k, v in row.items() if k != "minimisations"}), flush=True)
        tmp = out.with_suffix(".tmp")
        tmp.write_text(json.dumps({"environment": environment(), "overrides": ns.overrides,
                                   "stall_window": ns.stall_window, "rows": rows}, indent=1))
        os.replace(tmp, out)


if __name__ == "__main__":
    main()
