"""Algebraic multigrid as P^-1 against the float32 LU solve, on one snapshot.

    python -m benchmarks.minimisers.amg_probe SNAPSHOT.npz [TARGET [MAX_ITER]] > OUT.jsonl

For each method of :data:`METHODS` (pyamg's for the amg-* ones, which are
skipped with the reason when pyamg is absent) on P = T^T K T + mu I at the
snapshot's state (:mod:`granshock_cli.scenes.precon`): setup CPU seconds, CPU
ms per application (median of 3 blocks of 10), the residual |b - P M b| / |b|
one application leaves, and the iterations conjugate gradients on P x = b
needs to 1e-8 with it as preconditioner (how far M is from P^-1: 1-2 for
the LU's factors). Then plbfgs with it, from the snapshot to a force residual
of TARGET (default 1e-4; Newton off; MAX_ITER 0: no runs): iterations, evaluations, CPU and the
breakdown, which says whether a cheaper P^-1 costs iterations. One Numba
thread.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from benchmarks.common import environment
from benchmarks.minimisers.snapshots import load
from granshock_cli.md.jit import set_threads
from granshock_cli.scenes import lbfgs, precon

METHODS = ("splu-mmd", "amg-sa", "amg-rs")
PCG_TOL = 1e-8


def pcg_iterations(p, solve, b, max_iter: int = 5000) -> int:
    """Iterations of CG on p x = b preconditioned by ``solve`` to |r| <= PCG_TOL |b|."""
    import scipy.sparse.linalg as sla
    count = [0]

    def tick(_):
        count[0] += 1

    m = sla.LinearOperator(p.shape, matvec=solve, dtype=float)
    _, info = sla.cg(p, b, rtol=PCG_TOL, maxiter=max_iter, M=m, callback=tick)
    return count[0] if info == 0 else -1


def apply_cost(p, method: str, grain_dofs: int) -> dict:
    """Setup, cost and quality of one preconditioner on p."""
    f = precon.factorise(p, method, grain_dofs)
    b = np.random.default_rng(1).normal(size=p.shape[0])
    x = f.solve(b)
    blocks = []
    for _ in range(3):
        t0 = time.process_time()
        for _ in range(10):
            f.solve(b)
        blocks.append(1e2 * (time.process_time() - t0))
    return {"method": method, "setup_s": f.seconds, "apply_ms": float(np.median(blocks)),
            "nnz": f.nnz, "residual_one": float(np.linalg.norm(b - p @ x) / np.linalg.norm(b)),
            "pcg_iterations": pcg_iterations(p, f.solve, b)}


def short_run(path, method: str, target: float, max_iter: int) -> dict:
    """plbfgs with ``method`` as P^-1 from the snapshot to force residual ``target``."""
    snap = load(path)
    prm = lbfgs.Params(precon=method, max_iter=max_iter)
    res = lbfgs.minimize(snap.system, snap.pressure, snap.box_mode, target, snap.stress_tol,
                         prm)
    return {"method": method, "target": target, "converged": res.converged,
            "iterations": res.iterations, "force_evals": res.force_evals,
            "force_residual": res.force_residual, "cpu_s": res.seconds["total"],
            "ms_per_iteration": 1e3 * res.seconds["total"] / max(res.iterations, 1),
            "refreshes": res.refreshes, "resets": res.resets, "seconds": res.seconds}


def available(method: str) -> str | None:
    """Why ``method`` cannot be measured here, or None."""
    if method in precon.AMG_METHODS:
        try:
            import pyamg  # noqa: F401
        except ImportError:
            return "pyamg is not installed"
    return None


def main(argv: list[str]) -> None:
    set_threads(1)
    path = argv[0]
    target = float(argv[1]) if len(argv) > 1 else 1e-4
    max_iter = int(argv[2]) if len(argv) > 2 else 5000
    snap = load(path)
    snap.system.compute_forces()
    p, _, _ = precon.assemble(snap.system, snap.box_mode)
    env = environment()
    print(json.dumps({"snapshot": str(path), "dofs": p.shape[0], "nnz_P": int(p.nnz),
                      "cpu": env["cpu"], "date": env["date"]}), flush=True)
    for method in METHODS:
        why = available(method)
        if why is not None:
            print(json.dumps({"method": method, "skipped": why}), flush=True)
            continue
        print(json.dumps(apply_cost(p, method, 2 * snap.n)), flush=True)
    for method in METHODS if max_iter > 0 else ():
        if available(method) is None:
            print(json.dumps(short_run(path, method, target, max_iter)), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
