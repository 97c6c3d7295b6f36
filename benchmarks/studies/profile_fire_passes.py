"""Where a FIRE iteration's time goes: each pass of it alone, K times (issue 23, item 3).

On bench_md's N = 10^4 packing (as benchmarks/bench_fire_step.py), one
thread, thread CPU time per pass in microseconds, medians of 5 interleaved
repeats: a whole FIRE iteration and a whole Verlet step; FIRE's move (the
velocity mix, the step cap, the box rescaling and the list check); its row
pass (pair forces into slots, with the virial and contact statistics); its
column pass (the gather, with the sums F.v, |F|^2, |v|^2, max |F_i|^2); the
Verlet step's one-thread scatter pass (forces.scatter_chunk) without and with
the statistics, for comparison; FIRE's reductions and convergence test
(_gather, _check). A one-sweep rows-and-columns pass was measured too and
dropped (benchmarks/NOTES.md; its numbers in results/fire_passes.json).

    python -m benchmarks.studies.profile_fire_passes [K]
"""

import json
import sys
import time

import numba
import numpy as np

from benchmarks.bench_md import PACK_SETS
from benchmarks.common import ensure_packing, write
from granshock_cli.md import fire as F
from granshock_cli.md.bundles import Walls, law_terms
from granshock_cli.md.forces import (
    clear_forces,
    scatter_chunk,
)
from granshock_cli.md.geometry import period
from granshock_cli.md.integrate import Piston, VelocityVerlet
from granshock_cli.md.jit import CHUNK, kernel, set_threads
from granshock_cli.md.law_scales import time_unit
from granshock_cli.md.system import System
from granshock_cli.storage import read_packing


def _k_move(g, pl, k_rep, flags, ly):
    n = g.radius.shape[0]
    nch = (n + CHUNK - 1) // CHUNK
    for _ in range(k_rep):
        for ch in numba.prange(nch):
            lo = ch * CHUNK
            flags[ch] = F._move(lo, min(n, lo + CHUNK), g, pl.ref_pos, (0.0, 1.0, 0.0, False),
                                (1.0, 1.0), (0.05, 1.0), period(ly))


def _k_rows(g, pl, k_rep, lx, ly, law, acc):
    n = g.radius.shape[0]
    nch = (n + CHUNK - 1) // CHUNK
    for _ in range(k_rep):
        for ch in numba.prange(nch):
            F._rows(ch * CHUNK, min(n, (ch + 1) * CHUNK), g, pl, (lx, ly, None), law, acc[ch])


def _k_cols(g, pl, k_rep, red, ly):
    n = g.radius.shape[0]
    nch = (n + CHUNK - 1) // CHUNK
    for _ in range(k_rep):
        for ch in numba.prange(nch):
            F._columns(ch * CHUNK, min(n, (ch + 1) * CHUNK), g, pl, red[ch], period(ly))


def _k_scatter(g, pl, k_rep, lx, ly, law, acc, stats):
    n = g.radius.shape[0]
    nch = (n + CHUNK - 1) // CHUNK
    w = Walls(x_lo=0.0, x_hi=lx, u_lo=0.0, ly=ly)
    for _ in range(k_rep):
        clear_forces(n, g, period(ly))
        for ch in range(nch):
            lo = ch * CHUNK
            if stats:
                scatter_chunk((lo, min(n, lo + CHUNK), n), g, pl, w, law, True, acc[ch])
            else:
                scatter_chunk((lo, min(n, lo + CHUNK), n), g, pl, w, law, False, acc[ch])


def _k_gather(st, acc, red, k_rep, prm):
    for _ in range(k_rep):
        nc, fs = F._gather(st, acc, red, acc.shape[0])
        F._check(st, prm, nc, fs)


KERNELS = {name: kernel(fn).serial for name, fn in [
    ("move", _k_move), ("rows", _k_rows), ("cols", _k_cols),
    ("scatter", _k_scatter), ("gather", _k_gather)]}


def run(k_rep: int = 500, repeats: int = 5) -> dict:
    set_threads(1)
    path = ensure_packing("disordered_10k", PACK_SETS)
    p = read_packing(path)
    pressure = float(p.diagnostics["pressure"])

    def fresh():
        return System(p.pos.copy(), np.zeros_like(p.pos), p.radius, p.mass, p.box, p.law,
                      skin=0.1)

    s = fresh()
    s.ensure_list()
    ms = fresh()
    vv = VelocityVerlet(ms, 0.01, piston=Piston(p.box.x_lo, 1e-3))
    vv.prime()
    fs = fresh()
    g, pl, law = s.grains(), s.pair_list(gather=True), law_terms(s.law)
    nch = (s.n + CHUNK - 1) // CHUNK
    red = np.zeros(nch, dtype=F.REDUCTION)
    flags = np.zeros(nch, dtype=np.int64)
    lx, ly = s.box.x_hi, s.box.ly
    state = np.zeros(1, dtype=F.STATE)
    state[0]["lx"], state[0]["ly"], state[0]["best"] = lx, ly, np.inf
    prm = F.Controls(dt_max=1.0, dt_min=0.01, f_inc=1.1, f_dec=0.5, alpha_start=0.25,
                     f_alpha=0.99, n_delay=20, n_neg_max=2000, max_step=0.05, force_tol=0.0,
                     pressure_tol=0.0, p_target=pressure, box_mode=1, cell=100.0,
                     max_iter=10**9, max_strain=1e-3, stall_window=0, stall_factor=0.5,
                     stall_near=10.0)
    fprm = F.FireParams(force_tol=0.0, pressure_tol=0.0, max_iter=k_rep, stall_window=0,
                        max_restarts=0)
    unit = time_unit(p.law, float(p.diagnostics["delta0"]))
    k = KERNELS
    calls = {
        "fire_iteration": lambda: F.minimize(fs, fprm, unit, pressure, report_every=k_rep + 1),
        "md_step": lambda: vv.run(k_rep),
        "move": lambda: k["move"](g, pl, k_rep, flags, ly),
        "rows(2pass)": lambda: k["rows"](g, pl, k_rep, lx, ly, law.normal, s.acc),
        "cols+sums(2pass)": lambda: k["cols"](g, pl, k_rep, red, ly),
        "scatter_stats": lambda: k["scatter"](g, pl, k_rep, lx, ly, law, s.acc, True),
        "scatter_nostats": lambda: k["scatter"](g, pl, k_rep, lx, ly, law, s.acc, False),
        "gather+check": lambda: k["gather"](state[0], s.acc, red, k_rep, prm),
    }
    for c in calls.values():  # compile and warm
        c()
    res = {name: [] for name in calls}
    for _ in range(repeats):
        for name, c in calls.items():
            t = time.thread_time()
            c()
            res[name].append((time.thread_time() - t) / k_rep * 1e6)
    out = {"scene": "bench_md's packing, N = 1e4, one thread; thread CPU microseconds per pass",
           "k_rep": k_rep, "repeats": repeats, "samples_us": res,
           "median_us": {name: float(np.median(v)) for name, v in res.items()}}
    write("fire_passes", out)
    return out


if __name__ == "__main__":
    print(json.dumps(run(int(sys.argv[1]) if len(sys.argv) > 1 else 500)["median_us"], indent=1))
