"""The cost of one iteration: preconditioned L-BFGS against FIRE on one snapshot.

    python -m benchmarks.minimisers.lbfgs_profile SNAPSHOT.npz [FIRE_ITERS [LBFGS_ITERS]]

Runs FIRE (the protocol's parameters) and plbfgs for a bounded number of
iterations each, alternately twice, from fresh loads on one Numba thread, and
prints CPU ms per iteration, the L-BFGS breakdown by part (evaluate: the
energy-and-forces passes; solve: P^-1 in the two-loop recursion; direction:
the two-loop recursion with the solve; assemble and factorise: the refreshes
of P) and the size of P's factors. A bounded run says what an iteration costs
where the full minimisation would take too long to repeat.
"""

from __future__ import annotations

import json
import sys
import time

from benchmarks.common import environment
from benchmarks.minimisers.snapshots import load, pack_config
from granshock_cli.md import fire
from granshock_cli.md.jit import set_threads
from granshock_cli.md.law_scales import time_unit
from granshock_cli.scenes import lbfgs, precon
from granshock_cli.scenes.law import overlap_guess


def fire_cost(path, iters: int) -> float:
    snap = load(path)
    cfg = pack_config(snap.n, snap.delta0, snap.seed, snap.dim)
    law = snap.system.law
    mz = cfg.minimize
    prm = fire.FireParams(force_tol=snap.force_tol, pressure_tol=snap.stress_tol,
                          max_iter=iters, dt_max=mz.dt_max, stall_window=0)
    t0 = time.process_time()
    res = fire.minimize(snap.system, prm,
                        time_unit(law, overlap_guess(law, snap.pressure)),
                        snap.pressure, box_mode=snap.box_mode)
    return (time.process_time() - t0) / max(res.iterations, 1)


def lbfgs_cost(path, iters: int) -> dict:
    snap = load(path)
    prm = lbfgs.Params(max_iter=iters)
    res = lbfgs.minimize(snap.system, snap.pressure, snap.box_mode, snap.force_tol,
                         snap.stress_tol, prm)
    return {"ms_per_iteration": 1e3 * res.seconds["total"] / max(res.iterations, 1),
            "iterations": res.iterations, "evals_per_iteration": res.force_evals
            / max(res.iterations, 1), "seconds": res.seconds, "refreshes": res.refreshes}


def factor_size(path) -> dict:
    snap = load(path)
    snap.system.compute_forces()
    p, _, _ = precon.assemble(snap.system, snap.box_mode)
    out = {"dofs": p.shape[0], "nnz_P": int(p.nnz)}
    for method in ("splu-mmd", "splu-mmd-scipy", "ilu"):
        f = precon.factorise(p, method)
        b = p @ (p.diagonal() * 0 + 1.0)
        f.solve(b)
        t0 = time.process_time()
        for _ in range(10):
            f.solve(b)
        out[method] = {"nnz_factors": f.nnz, "factor_s": f.seconds,
                       "solve_ms": 1e2 * (time.process_time() - t0)}
    return out


if __name__ == "__main__":
    set_threads(1)
    path = sys.argv[1]
    n_fire = int(sys.argv[2]) if len(sys.argv) > 2 else 3000
    n_lb = int(sys.argv[3]) if len(sys.argv) > 3 else 300
    rows = []
    for rep in range(2):
        f_ms = 1e3 * fire_cost(path, n_fire)
        lb = lbfgs_cost(path, n_lb)
        rows.append({"rep": rep, "fire_ms_per_iteration": f_ms, "plbfgs": lb,
                     "ratio": lb["ms_per_iteration"] / f_ms})
        print(json.dumps(rows[-1]), flush=True)
    print(json.dumps({"snapshot": path, "cpu_model": environment()["cpu"],
                      "factors": factor_size(path)}))
