"""The minimum a candidate reached, measured by the harness, and how far it is
from another (the default candidate's on the same snapshot).

The state is kept as a small npz (positions, radii, box) so that a candidate
added later is compared with the default's minimum without rerunning it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from granshock_cli.md.system import System
from granshock_cli.scenes import newton
from granshock_cli.scenes.packing import diagnose

# Relative slack on the tolerances when the harness re-measures a state: the
# residual is recomputed with another reduction order than the candidate's own
# test, which can differ in the last bits.
TOL_SLACK = 1e-6


def measure(system: System, pressure: float, box_mode: str, force_tol: float,
            stress_tol: float) -> dict:
    """delta0, contacts, rattlers, enthalpy, stresses and residuals of ``system``."""
    diag = diagnose(system)
    table, _ = system.grain_observables()
    energy = float(table[:, 0].sum())  # column 0: each grain's share of the elastic energy
    box = system.box
    normal = [diag["sigma_xx"], diag["sigma_yy"]] + ([diag["sigma_zz"]] if box.lz else [])
    err = newton.stress_error(normal, pressure, box_mode)
    residual = diag["force_residual"]
    out = {
        "delta0": diag["delta0"],
        "n_contacts": diag["n_contacts"] + diag["n_wall_contacts"],
        "n_rattlers": diag["n_rattlers"],
        "z_no_rattlers": diag["contact_number_no_rattlers"],
        "energy": energy,
        "enthalpy": energy + pressure * box.volume,
        "pressure": diag["pressure"],
        "sigma_xx": diag["sigma_xx"],
        "sigma_yy": diag["sigma_yy"],
        "force_residual": residual,
        "stress_error": err,
        "lx": float(box.lx),
        "ly": float(box.ly),
        "tolerances_met": bool(residual <= force_tol * (1 + TOL_SLACK)
                               and err <= stress_tol * (1 + TOL_SLACK)),
    }
    if box.lz is not None:
        out.update(sigma_zz=diag["sigma_zz"], lz=float(box.lz))
    return out


def save_state(path: Path, system: System) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp.npz")
    lz = np.nan if system.box.lz is None else system.box.lz
    np.savez(tmp, pos=system.pos, radius=system.radius, lx=system.box.lx, ly=system.box.ly,
             lz=lz)
    tmp.replace(path)


def load_state(path: Path) -> dict:
    z = np.load(path)
    out = {k: z[k] for k in ("pos", "radius", "lx", "ly")}
    out["lz"] = z.get("lz", np.nan)  # states saved before spheres: disks
    return out


def _by_radius(state: dict) -> np.ndarray:
    """Positions in the order of the radii: a candidate may renumber the grains,
    and the radii (uniform random floats) name them."""
    return state["pos"][np.argsort(state["radius"], kind="stable")]


def position_difference(state: dict, ref: dict) -> float:
    """Median over grains of |r - r_ref| [d] after removing the uniform y (and z)
    translation (the exact zero modes: the walls fix x, y and z are periodic)."""
    if not np.array_equal(np.sort(state["radius"]), np.sort(ref["radius"])):
        raise ValueError("not the same grains")
    d = _by_radius(state) - _by_radius(ref)
    for axis, key in ((1, "ly"), (2, "lz")):
        if axis < d.shape[1]:
            length = float(ref[key])
            d[:, axis] -= length * np.round(d[:, axis] / length)
            d[:, axis] -= np.median(d[:, axis])
    return float(np.median(np.sqrt((d**2).sum(axis=1))))


def differences(m: dict, ref: dict, state: dict, ref_state: dict) -> dict:
    """The minimum ``m`` against ``ref`` (both from :func:`measure`)."""
    return {
        "delta0_rel": abs(m["delta0"] / ref["delta0"] - 1.0) if ref["delta0"] else np.inf,
        "d_contacts": m["n_contacts"] - ref["n_contacts"],
        "d_rattlers": m["n_rattlers"] - ref["n_rattlers"],
        "enthalpy_rel": (m["enthalpy"] - ref["enthalpy"]) / abs(ref["enthalpy"]),
        "median_position_diff": position_difference(state, ref_state),
    }
