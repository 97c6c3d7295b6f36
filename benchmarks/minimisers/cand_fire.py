"""The reference candidates: the protocol's own path from a snapshot, and FIRE alone.

``default`` is what :func:`granshock_cli.scenes.disordered.hit_overlap` does
from the snapshot at the snapshot's pressure: FIRE (through the protocol's
:class:`~granshock_cli.scenes.disordered.Relaxer`, with its stall handling and
restarts) to ROUND_TOL, then :meth:`Relaxer.polish`: Newton to the final
tolerance, FIRE from where Newton stopped if it does not converge to a
minimum. The pressure updates of the overlap hunt are not part of it: every
candidate minimises at one pressure. ``fire`` is the Relaxer's FIRE straight
to the final tolerance. Their ``iterations`` are FIRE iterations plus Newton
steps (a Newton step costs a sparse factorisation and one force evaluation per
line-search try: the harness's count of evaluations says how many).
"""

from __future__ import annotations

from granshock_cli.errors import RunFailure
from granshock_cli.scenes import disordered

from .snapshots import Snapshot, pack_config


def _relaxer(snap: Snapshot) -> disordered.Relaxer:
    cfg = pack_config(snap.n, snap.delta0, snap.seed, snap.dim)
    return disordered.Relaxer(snap.system, cfg, None, None, stall_tol=snap.force_tol)


def _outcome(relax: disordered.Relaxer, path: str, status: str, converged: bool,
             notes: list[str] = ()) -> dict:
    return {
        "notes": "; ".join(notes),  # why Newton handed back to FIRE
        "iterations": relax.iterations + relax.newton_steps,
        "fire_iterations": relax.iterations,
        "newton_steps": relax.newton_steps,
        "force_evals": relax.iterations + relax.newton_steps,  # a lower bound: see run.py
        "converged": converged,
        "status": status if not relax.warnings else status + " (stall accepted)",
        "path": path,
        "restarts": relax.restarts,
    }


def default(snap: Snapshot) -> dict:
    relax = _relaxer(snap)
    # the polish: Newton's (disks), or FIRE's own (spheres: minimize.newton off)
    polish = "newton" if relax.newton else "fire"
    path = polish
    notes: list[str] = []
    try:
        if snap.level != "r1e-5":  # a r1e-5 snapshot is where FIRE hands over
            relax(snap.pressure, max(disordered.ROUND_TOL, snap.force_tol), "round 1")
            path = "fire+" + polish
        relax.polish(snap.pressure, snap.force_tol, "polish", notes.append)
    except RunFailure as err:
        return _outcome(relax, path + "+fire fallback", f"failed: {err}", False, notes)
    if relax.newton_fallbacks:
        path += "+fire fallback"
    return _outcome(relax, path, "converged", True, notes)


def fire(snap: Snapshot) -> dict:
    relax = _relaxer(snap)
    try:
        relax(snap.pressure, snap.force_tol, "fire")
    except RunFailure as err:
        return _outcome(relax, "fire", f"failed: {err}", False)
    return _outcome(relax, "fire", "converged", True)


CANDIDATES = {"default": default, "fire": fire}
