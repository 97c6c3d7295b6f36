"""N = 10^6 end to end (issue 15): pack, then one shock to the far wall.

``python -m benchmarks.bench_large [--n N] [--threads T]`` (``make bench-large``,
N = 10^6 by default) runs each stage as its own ``granshock`` command, the way a
user would, and records for each the wall time and the peak resident memory of
that process (``os.wait4``: the kernel's own count for the child, so nothing is
sampled), with the CPU model, in benchmarks/results/large.json (large_<N>.json
for another N). The packing: a disordered one at delta0 = 1e-3, aspect ratio 4,
the default protocol; the shock: a strong piston (u_P = 10 u_P*) driven until
the front nears the far wall (``integration.duration: auto``). The packing and
the run are kept in benchmarks/results/cache/large_<N>/ (a rerun reuses the
packing and says so; ``--fresh`` builds it again).

``--tile-from N0`` measures the shock at N without packing N grains: N / N0
copies of the N0 packing stacked in y (periodic in y, so exactly force-balanced,
but its disorder repeats every Ly / copies, and the box is N / N0 times taller
for the same length), with c0 from the 1D theory (large_<N>_tiled<N0>.json).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

from benchmarks.common import CACHE, ROOT, run_json, write

CLI = [sys.executable, "-m", "granshock_cli"]

SHOCK = """\
packing: {packing}
piston:
  speed_ratio: {ratio}
integration:
  dt: auto
  duration: auto
"""


def measured(cmd: list[str], env: dict) -> dict:
    """Run ``cmd`` (it prints one JSON document): its wall and CPU time, its peak
    resident memory (``os.wait4``: Linux counts ru_maxrss in kB) and the JSON."""
    t0 = time.perf_counter()
    out_path = CACHE / f".large_stage_{os.getpid()}.out"
    err_path = CACHE / f".large_stage_{os.getpid()}.err"
    with open(out_path, "w") as out, open(err_path, "w") as err:
        proc = subprocess.Popen([str(c) for c in cmd], stdout=out, stderr=err,
                                env={**os.environ, **env})
        _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    code = os.waitstatus_to_exitcode(status)
    text, errors = out_path.read_text(), err_path.read_text()
    out_path.unlink()
    err_path.unlink()
    if code != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed (exit {code}):\n{errors[-3000:]}")
    # the summary's scalars (its profiles and series are the run file's business)
    result = {k: v for k, v in json.loads(text).items() if not isinstance(v, (list, dict))}
    return {"wall_seconds": wall, "peak_rss_mb": usage.ru_maxrss / 1024.0,
            "cpu_seconds": usage.ru_utime + usage.ru_stime, "result": result}


def pack_stage(n: int, threads: int, fresh: bool, log) -> tuple[Path, dict]:
    """The packing of N grains in large_<N>/ (built, or reused), and its stage record."""
    where = CACHE / f"large_{n}"
    where.mkdir(parents=True, exist_ok=True)
    packing = where / "packing.h5"
    env = {"NUMBA_NUM_THREADS": str(threads)}
    if fresh and packing.exists():
        packing.unlink()
    if packing.exists():
        log(f"  reusing the packing {packing} (--fresh builds it again)")
        st = json.loads((where / "pack.json").read_text())
        st["reused"] = True
    else:
        log(f"  pack N = {n} ({threads} threads) ...")
        sets = [f"scene.n_particles={n}", "target.delta0=1e-3", "scene.aspect_ratio=4",
                "scene.seed=1"]
        st = measured([*CLI, "pack", ROOT / "configs/pack_disordered.yaml", "-o", packing,
                       *(a for s in sets for a in ("--set", s)), "--threads", str(threads),
                       "-q", "--json", "--force"], env)
        (where / "pack.json").write_text(json.dumps(st, indent=1))
    log(f"  pack: {st['wall_seconds']:.0f} s wall, peak {st['peak_rss_mb']:.0f} MB, "
        f"{st['result'].get('fire_iterations')} FIRE iterations")
    return packing, st


def run(n: int = 1_000_000, threads: int = 2, ratio: float = 10.0, fresh: bool = False,
        tile_from: int | None = None, log=print) -> dict:
    env = {"NUMBA_NUM_THREADS": str(threads)}
    out: dict = {"n_particles": n, "threads": threads, "delta0": 1e-3, "aspect_ratio": 4.0,
                 "speed_ratio": ratio, "stages": {}}
    if tile_from is None:
        packing, out["stages"]["pack"] = pack_stage(n, threads, fresh, log)
        where = packing.parent
        extra = ""
    else:
        copies = n // tile_from
        if copies * tile_from != n or copies < 2:
            raise SystemExit(f"--tile-from {tile_from} must divide --n {n} at least twice")
        source, out["stages"]["pack"] = pack_stage(tile_from, threads, fresh, log)
        where = CACHE / f"large_{n}_tiled{tile_from}"
        where.mkdir(parents=True, exist_ok=True)
        packing = where / "packing.h5"
        log(f"  {copies} copies of the N = {tile_from} packing stacked in y ...")
        out["stages"]["tile"] = measured([sys.executable, "-m", "benchmarks.worker", "tile",
                                          source, "--copies", str(copies), "-o", packing], env)
        out["tiled_from"] = tile_from
        out["aspect_ratio"] = 4.0 / copies
        # the copies have the tile's c0; measuring it again would run a weak piston
        # through all N grains for a number the tile's own runs give
        extra = "analysis:\n  c0: theory\n"
    cfg = where / "shock.yaml"
    cfg.write_text(SHOCK.format(packing=packing, ratio=ratio) + extra)
    log(f"  shock u_P = {ratio:g} u_P* to the far wall ...")
    plan = run_json([*CLI, "shock", cfg, "-o", where / "run.h5", "--dry-run", "--json"], env)
    st = measured([*CLI, "shock", cfg, "-o", where / "run.h5", "--threads", str(threads),
                   "-q", "--json", "--force"], env)
    st["plan"] = plan
    out["stages"]["shock"] = st
    res = st["result"]
    log(f"  shock: {st['wall_seconds']:.0f} s wall, peak {st['peak_rss_mb']:.0f} MB, "
        f"v_S {res.get('v_S')}, {res.get('particle_steps'):.3g} particle-steps, "
        f"stop: {res.get('stop_reason')}")
    out["total_wall_seconds"] = sum(s["wall_seconds"] for s in out["stages"].values())
    out["peak_rss_mb"] = max(s["peak_rss_mb"] for s in out["stages"].values())
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--ratio", type=float, default=10.0, help="u_P / u_P*")
    ap.add_argument("--fresh", action="store_true", help="build the packing again")
    ap.add_argument("--tile-from", type=int, default=None, metavar="N0",
                    help="pack N0 grains and stack N / N0 copies of that packing in y (an "
                    "exactly force-balanced packing of N grains whose disorder repeats every "
                    "Ly / copies): measures the shock at N without packing N grains")
    a = ap.parse_args(argv)
    data = run(a.n, a.threads, a.ratio, a.fresh, a.tile_from)
    name = "large" if a.n == 1_000_000 else f"large_{a.n}"
    if a.tile_from:
        name += f"_tiled{a.tile_from}"
    path = write(name, data)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
