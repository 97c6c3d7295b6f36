"""ABC-FIRE as a candidate minimiser (issue 23, item 2): FireParams.abc.

``abcfire`` is the protocol's Relaxer (its stall handling and restarts) with
ABC-FIRE straight to the snapshot's final tolerance; ``abcfire+newton`` is
ABC-FIRE to ROUND_TOL, then the polish of :meth:`Relaxer.polish` (Newton to the
final tolerance, plain FIRE from where Newton stopped if it does not converge
to a minimum), the protocol's own path with ABC-FIRE in FIRE's place.

``python -m benchmarks.minimisers.run --only abcfire abcfire+newton`` measures
them against the default on the saved states (the first measurement, made
before the harness took candidates, is benchmarks/results/abcfire_*.json).
"""

from __future__ import annotations

from dataclasses import replace

from granshock_cli.errors import RunFailure
from granshock_cli.scenes import disordered

from .snapshots import Snapshot, pack_config


def _relaxer(snap: Snapshot, abc: bool) -> disordered.Relaxer:
    cfg = pack_config(snap.n, snap.delta0, snap.seed, snap.dim)
    relax = disordered.Relaxer(snap.system, cfg, None, None, stall_tol=snap.force_tol)
    relax.params = replace(relax.params, abc=abc)
    return relax


def _outcome(relax: disordered.Relaxer, path: str, status: str, converged: bool) -> dict:
    return {
        "iterations": relax.iterations + relax.newton_steps,
        "fire_iterations": relax.iterations,
        "newton_steps": relax.newton_steps,
        # one per FIRE iteration and one per Newton step: a lower bound (Newton's
        # line search evaluates more), as the reference candidates count them
        "force_evals": relax.iterations + relax.newton_steps,
        "converged": converged,
        "status": status if not relax.warnings else status + " (stall accepted)",
        "path": path,
        "restarts": relax.restarts,
    }


def _fire_to_final(snap: Snapshot, abc: bool, path: str) -> dict:
    relax = _relaxer(snap, abc)
    try:
        relax(snap.pressure, snap.force_tol, path)
    except RunFailure as err:
        return _outcome(relax, path, f"failed: {err}", False)
    return _outcome(relax, path, "converged", True)


def _then_newton(snap: Snapshot, abc: bool, path: str) -> dict:
    relax = _relaxer(snap, abc)
    try:
        polish = "newton" if relax.newton else "fire"  # spheres: minimize.newton off
        if snap.level != "r1e-5":  # a r1e-5 snapshot is where FIRE hands over
            relax(snap.pressure, max(disordered.ROUND_TOL, snap.force_tol), "round 1")
            path += "+" + polish
        else:
            path = polish
        relax.params = replace(relax.params, abc=False)  # the fallback is the protocol's FIRE
        relax.polish(snap.pressure, snap.force_tol, "polish", lambda msg: None)
    except RunFailure as err:
        return _outcome(relax, path + "+fire fallback", f"failed: {err}", False)
    if relax.newton_fallbacks:
        path += "+fire fallback"
    return _outcome(relax, path, "converged", True)


def abcfire(snap: Snapshot) -> dict:
    return _fire_to_final(snap, True, "abcfire")


def abcfire_newton(snap: Snapshot) -> dict:
    return _then_newton(snap, True, "abcfire")


CANDIDATES = {"abcfire": abcfire, "abcfire+newton": abcfire_newton}
