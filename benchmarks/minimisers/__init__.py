"""The minimiser benchmark of issue 23: candidate minimisers measured on saved
states of the packing protocol (:mod:`benchmarks.minimisers.snapshots`).

The candidate contract
----------------------
Every module ``benchmarks/minimisers/cand_*.py`` exposes

    CANDIDATES: dict[str, Callable[[Snapshot], dict]]

(names unique across modules), and may expose

    SKIPPED: dict[str, str]

naming candidates it cannot offer here with the reason (a library the project
does not depend on is absent, e.g. pyamg for cand_amg): the harness logs the
reason and records it in the run's ``skipped`` list. A candidate takes a freshly loaded
:class:`~benchmarks.minimisers.snapshots.Snapshot` and minimises
``snapshot.system`` IN PLACE: the enthalpy U + P Lx Ly at
``snapshot.pressure``, the box a degree of freedom as ``snapshot.box_mode``
says, the left wall at x = 0, all the way to the protocol's final tolerances
(max |F_i| <= ``snapshot.force_tol`` x the mean contact force, and the stress
within ``snapshot.stress_tol`` of P). It may renumber the grains
(``System.reorder``): the harness matches grains by radius. It returns a dict
with at least

    iterations  int   its own iteration count (FIRE iterations, Newton steps, ...)
    force_evals int   the evaluations it counted itself (reported, not trusted)
    converged   bool  whether it believes it reached the tolerances
    status      str   why it stopped
    path        str   what it did, e.g. "fire+newton" or "fire fallback"

and, if it evaluates forces in a kernel of its own (neither
``System.compute_forces`` nor ``granshock_cli.md.fire.minimize``),
``own_force_evals``: those evaluations, which the harness adds to its count.
Anything else in the dict is recorded as it is (numbers and strings).

The harness (:mod:`benchmarks.minimisers.run`) counts force evaluations the
same way for every candidate, times CPU seconds on one Numba thread, measures
the minimum reached itself (:mod:`benchmarks.minimisers.minimum`), never
taking the candidate's word for it, and compares it with the ``"default"``
candidate's minimum on the same snapshot (:mod:`benchmarks.minimisers.report`).
"""
