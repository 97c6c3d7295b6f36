"""Candidates of issue 23: preconditioned L-BFGS with P^-1 applied by one V-cycle
of algebraic multigrid in place of the float32 LU solve: pyamg's smoothed
aggregation ("amg-precon", precon method "amg-sa" of
:mod:`granshock_cli.scenes.precon`) or classical Ruge-Stueben ("amg-precon-rs",
"amg-rs": a tenth of SA's setup at N = 10^4, the same cost per cycle).

pyamg is not a granshock dependency (other solvers come in only once a
benchmark shows they win): without it the candidate is listed in ``SKIPPED``
with the reason, and the harness says so instead of running it. Its
per-application cost and quality against the LU solve are measured by
:mod:`benchmarks.minimisers.amg_probe`.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable

from .cand_lbfgs import NEWTON_AT, _candidate

NAMES = ("amg-precon", "amg-precon-rs")

if importlib.util.find_spec("pyamg") is None:
    CANDIDATES: dict[str, Callable] = {}
    SKIPPED = dict.fromkeys(
        NAMES, "pyamg is not installed (pip install pyamg; not a granshock dependency)")
else:
    CANDIDATES = {
        "amg-precon": _candidate(method="lbfgs", precon="amg-sa", newton_at=NEWTON_AT),
        "amg-precon-rs": _candidate(method="lbfgs", precon="amg-rs", newton_at=NEWTON_AT),
    }
    SKIPPED = {}
