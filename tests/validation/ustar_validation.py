"""Issue 22: every u_P* estimator on synthetic sweeps that reproduce what 2D data do.

The fig5 grid (tests/unit/analysis/sweep_synthetic.py: 5 delta0 from 1e-5 to
1e-2, 12 u_P, the plan's refusals), 1 % noise on every v_S and 1 % on every
c0 (the level at which template_window's statistical error is fig5's 0.020),
the true u_P* ~ delta0^(5/4) of the template family M(u_P/u_P*; alpha(delta0)).
Families:

* ``chain``: c0 ~ delta0^(1/4), alpha = 2.5 (nothing to find);
* ``2d_plus`` / ``2d_minus``: c0 with the delta0^(1/2) correction at +1.5 / -1.5,
  alpha = 2.5 + 2 delta0^(1/2) (the project's 2D-like synthetic);
* ``fig5_plus`` / ``fig5_minus``: alpha_eff drifting as fig5 measured it
  (2.54 at 1e-5 to 2.82 at 1e-2, linear in log delta0), c0 correction +-1.5.

For each estimator: the mean exponent and its bias from 5/4 (with the error of
the mean), the spread over realisations, the mean quoted error, the coverage
(fraction of realisations with |b - 5/4| <= 2 quoted errors), and the
correlation of every pair of estimators with the spread of their difference
(what the systematic rule needs: the estimators share the points and c0).
``python -m tests.validation.ustar_validation [n_per_family]`` writes
benchmarks/results/ustar_validation.json (about 2 s per realisation).
"""

from __future__ import annotations

import math
import sys

import numpy as np

from benchmarks.common import write
from granshock_cli.analysis.collapse import collapse
from granshock_cli.analysis.ustar_estimators import ESTIMATORS
from tests.unit.analysis.sweep_synthetic import c0_2d, c0_ideal, sweep_table

TRUTH = 1.25


def alpha_fig5(d0):
    """alpha_eff as fig5 measured it: 2.54 at delta0 = 1e-5 to 2.82 at 1e-2."""
    return 2.54 + 0.28 * (np.log10(d0) + 5.0) / 3.0


FAMILIES = {
    "chain": {"c0_of": c0_ideal, "alpha_of": lambda d0: 2.5},
    "2d_plus": {"c0_of": lambda d0: c0_2d(d0, 1.5), "alpha_of": lambda d0: 2.5 + 2 * d0**0.5},
    "2d_minus": {"c0_of": lambda d0: c0_2d(d0, -1.5),
                 "alpha_of": lambda d0: 2.5 + 2 * d0**0.5},
    "fig5_plus": {"c0_of": lambda d0: c0_2d(d0, 1.5), "alpha_of": alpha_fig5},
    "fig5_minus": {"c0_of": lambda d0: c0_2d(d0, -1.5), "alpha_of": alpha_fig5},
}


def summarise(b: np.ndarray, e: np.ndarray) -> dict:
    ok = np.isfinite(b) & np.isfinite(e)
    b, e = b[ok], e[ok]
    n = len(b)
    return {"n": n, "mean": float(b.mean()), "bias": float(b.mean() - TRUTH),
            "bias_err": float(b.std(ddof=1) / math.sqrt(n)), "spread": float(b.std(ddof=1)),
            "mean_err": float(e.mean()),
            "coverage_2sigma": float(np.mean(np.abs(b - TRUTH) <= 2.0 * e))}


def pairs(b: dict, e: dict) -> dict:
    out = {}
    names = list(b)
    for i, p in enumerate(names):
        for q in names[i + 1:]:
            ok = np.isfinite(b[p]) & np.isfinite(b[q])
            d = b[q][ok] - b[p][ok]
            out[f"{p}|{q}"] = {
                "correlation": float(np.corrcoef(b[p][ok], b[q][ok])[0, 1]),
                "difference_spread": float(d.std(ddof=1)),
                "barlow": float(math.sqrt(abs(np.mean(e[p][ok] ** 2) - np.mean(e[q][ok] ** 2)))),
                "quadrature": float(math.sqrt(np.mean(e[p][ok] ** 2) + np.mean(e[q][ok] ** 2)))}
    return out


def run(n: int) -> dict:
    res = {}
    for fam, kw in FAMILIES.items():
        outs = [collapse(sweep_table(np.random.default_rng(1000 + s), **kw), 2.5)
                for s in range(n)]
        b = {k: np.array([o["ustar_estimators"][k]["exponent"] for o in outs]) for k in ESTIMATORS}
        e = {k: np.array([o["ustar_estimators"][k]["exponent_err"] for o in outs])
             for k in ESTIMATORS}
        res[fam] = {"estimators": {k: summarise(b[k], e[k]) for k in ESTIMATORS},
                    "pairs": pairs(b, e),
                    "c0_exponent": float(np.mean([o["c0_exponent"] for o in outs])),
                    "raw": {k: {"b": b[k].tolist(), "err": e[k].tolist()} for k in ESTIMATORS}}
        line = ", ".join(f"{k} {v['bias']:+.3f} (+-{v['bias_err']:.3f}) cov "
                         f"{v['coverage_2sigma']:.2f}" for k, v in res[fam]["estimators"].items())
        print(f"{fam}: {line}", file=sys.stderr, flush=True)
    return res


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 24
    write("ustar_validation", {"truth": TRUTH, "n_per_family": n, "noise": 0.01,
                               "c0_noise": 0.01, "families": run(n)})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
