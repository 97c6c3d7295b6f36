"""The force residual float64 positions allow (issue 23, item 4), measured.

    python -m benchmarks.studies.float_floor N:DELTA0 [N:DELTA0 ...]

From each saved state of :mod:`benchmarks.minimisers.snapshots` (level r1e-5,
seed 1) Newton's method runs with a zero tolerance until no step lowers the
residual: the residual it stops at is the floor rounding sets. It is printed
against :func:`granshock_cli.scenes.packing.float64_residual_floor` (the
estimate the protocol raises ``minimize.force_tol`` to twice of), and against
the forces' change when every coordinate moves by one ulp. The numbers and the
decision they support are in benchmarks/NOTES.md.
"""

from __future__ import annotations

import sys

import numpy as np

from benchmarks.minimisers.snapshots import load, path_of
from granshock_cli.scenes import disordered, newton
from granshock_cli.scenes.packing import contact_pairs, float64_residual_floor


def measure(n: int, delta0: float) -> dict:
    snap = load(path_of(n, delta0, 1, "r1e-5"))
    s = snap.system
    res = newton.relax(s, snap.pressure, snap.box_mode, 0.0, 0.0, max_steps=60)
    delta = disordered.mean_network_overlap(s)
    f0 = s.force.copy()
    fmean = contact_pairs(s)[3].mean()
    rng = np.random.default_rng(0)
    s.pos += rng.integers(-1, 2, s.pos.shape) * np.spacing(s.pos)
    s.compute_forces(stats=False)
    return {"n": n, "delta0": delta, "extent": max(s.box.x_hi, s.box.ly),
            "newton_floor": res.force_residual, "newton_steps": res.steps,
            "estimate": float64_residual_floor(s, delta),
            "one_ulp": float(np.hypot(*(s.force - f0).T).max() / fmean)}


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        n_, d_ = arg.split(":")
        r = measure(int(n_), float(d_))
        print(f"N = {r['n']}, delta0 = {r['delta0']:.3g}, L = {r['extent']:.1f} d: Newton stops "
              f"at {r['newton_floor']:.3g} ({r['newton_steps']} steps), estimate "
              f"{r['estimate']:.3g}, one ulp of every coordinate moves forces by "
              f"{r['one_ulp']:.3g} <f>")
