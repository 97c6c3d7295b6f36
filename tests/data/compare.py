"""Compare a rebuilt packing with a stored one to physics tolerances.

A stored packing was built on some machine; rebuilding it on another CPU gives
the same minimum to rounding, not the same bits: the Newton polish of the
packing protocol factorises the Hessian with SuperLU on top of OpenBLAS, and
OpenBLAS picks its kernels per CPU at run time (DYNAMIC_ARCH), each kernel
adding in its own order. Measured on tests/data/jammed_300.h5 (built on an
Intel Xeon, SkylakeX kernels) rebuilt on an AMD EPYC: 564 of 600 coordinates
differ, by up to 1.7e-9 d with the Haswell kernels and 2.0e-9 d with the
Sandybridge ones (the issue reported up to 1.1e-8 d); delta0 and the pressure
to 5e-14 and 4e-13 relative, the elastic moduli to 1.3e-9, every count equal.
See docs/reproducibility.md.

So the comparison asks the questions that matter physically, each to a
tolerance far above that rounding and far below what a real change of the
result would move:

- positions within POS_TOL_DELTA0 x delta0 of the stored ones (delta0 is the
  mean overlap, an absolute length): 1e-4 delta0 = 1e-7 d in the fixture, 50x
  the measured rounding (10x the 1.1e-8 d of the issue), while another minimum
  moves grains by a fraction of delta0 or more;
- the same force network (the same pairs in contact and the same grains on
  the walls, rattlers aside) and the same rattlers, which identify the minimum;
  the rattlers' own contacts, at overlaps of rounding size, may open or close,
  and the counts that include them (n_contacts, n_wall_contacts,
  contact_number) may differ by those, and so may mean_contact_force, which
  divides by them (measured on a Zen 5 EPYC: one rattler contact more, 567
  against 566, at a force of rounding size, moved it by 1/567 = 1.8e-3);
- the state variables the protocol targets (delta0, pressure, stresses, box)
  to STATE_RTOL = 1e-9 relative, 10^3-10^4 x the measured rounding;
- the elastic moduli and every other derived number to DERIVED_RTOL = 1e-6: a
  linear solve on the Hessian amplifies the rounding (measured 1.3e-9 on the
  shear modulus, a ~50x cancellation between its affine and non-affine parts),
  while one contact more or less changes a modulus by ~1 / n_contacts ~ 2e-3;
- numbers that are zero up to rounding (the force residual, sigma_xy, the
  stress anisotropy, the moduli solve's residual) against the protocol's bound,
  not against the stored rounding noise (they differ by 25 % to 600 %);
- counts (contacts, rattlers, Newton fallbacks, ...) equal; the iteration counts
  of the minimisers, which say how the minimum was reached and not what it is,
  within a few (measured equal).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from granshock_cli.scenes.packing import Packing, find_rattlers

POS_TOL_DELTA0 = 1e-4
STATE_RTOL = 1e-9
DERIVED_RTOL = 1e-6
# radii and masses are drawn by the seeded generator and closed forms, never
# solved for: equal to a few ulp (libm and SIMD paths), a different draw is O(0.1)
DRAWN_RTOL = 1e-14

STATE = ("delta0", "pressure", "sigma_xx", "sigma_yy", "wall_pressure_left",
         "wall_pressure_right", "mean_contact_force", "lx", "ly", "packing_fraction",
         "overlap_max", "overlap_min", "overlap_std", "max_overlap_any", "density_bulk",
         "density_bulk_all", "moduli_strain")
NOT_COMPARED = {"wall_seconds"}
# (iterations, allowed difference relative, absolute)
ITERATIONS = {"fire_iterations": (1e-2, 2), "newton_steps": (0.0, 2)}


def rounding_bounds(stored: Packing) -> dict[str, float]:
    """Bounds on the diagnostics that are zero up to rounding: the protocol's own
    tolerances (minimize.force_tol, minimize.stress_tol) where it has one."""
    m = stored.config["minimize"] if isinstance(stored.config, dict) else {}
    force_tol = float(m.get("force_tol", 1e-9))
    stress_tol = float(m.get("stress_tol", 1e-4))
    d = stored.diagnostics
    return {
        "force_residual": force_tol,
        "max_net_force": force_tol * d["mean_contact_force"],
        "stress_anisotropy": stress_tol,
        "sigma_xy": STATE_RTOL * d["pressure"],
        # the residual of a well-posed sparse solve in float64: ~1e-15 measured
        "moduli_solve_residual": 1e-12,
    }


class Network(NamedTuple):
    pairs: set[tuple[int, int]]  # grain pairs in contact, neither a rattler
    walls: np.ndarray  # (N,) bool: non-rattlers touching a wall
    rattlers: np.ndarray  # (N,) bool
    margin: float  # smallest |overlap or gap| of a non-rattler pair or wall contact
    loose_pairs: int  # rattler contacts within LOOSE of touching: they may flip
    loose_walls: int


def contact_network(p: Packing, loose: float) -> Network:
    """The force network from the naive O(N^2) distances (minimum image in y).

    Rattlers carry no force: they rest against their cage at overlaps of
    rounding size (tests/data/jammed_300.h5: 4e-11, -6e-9 and -4e-10 d), so
    their contacts open and close with the CPU's rounding. The network of the
    other grains is the minimum; ``margin`` says how far it is from changing.
    """
    dd = p.pos[:, None] - p.pos[None]
    dd[..., 1] -= p.box.ly * np.round(dd[..., 1] / p.box.ly)
    s = p.radius[:, None] + p.radius[None] - np.hypot(dd[..., 0], dd[..., 1])
    iu = np.triu_indices(p.n, 1)
    sp = s[iu]
    touch = sp > 0
    gap_wall = np.minimum(p.pos[:, 0] - p.box.x_lo, p.box.x_hi - p.pos[:, 0]) - p.radius
    on_wall = gap_wall < 0
    i, j = iu[0][touch], iu[1][touch]
    rattler = find_rattlers(p.n, i, j, on_wall.astype(np.int64))
    keep = ~(rattler[iu[0]] | rattler[iu[1]])
    net = touch & keep
    margin = min(np.abs(sp[keep]).min(), np.abs(gap_wall[~rattler]).min())
    pairs = set(zip(iu[0][net].tolist(), iu[1][net].tolist(), strict=True))
    return Network(pairs, on_wall & ~rattler, rattler, float(margin),
                   int((~keep & (np.abs(sp) < loose)).sum()),
                   int((rattler & (np.abs(gap_wall) < loose)).sum()))


def _close(a: float, b: float, rtol: float) -> bool:
    return abs(a - b) <= rtol * max(abs(a), abs(b))


def packing_differences(fresh: Packing, stored: Packing) -> list[str]:
    """What differs beyond the tolerances above (empty: the same packing)."""
    out = []
    if fresh.n != stored.n or fresh.config_hash != stored.config_hash:
        return [f"another packing: n {fresh.n} vs {stored.n}, config hash "
                f"{fresh.config_hash} vs {stored.config_hash}"]
    for name in ("kind", "law", "skin", "mass_model", "config"):  # from the config alone
        if getattr(fresh, name) != getattr(stored, name):
            out.append(f"{name}: {getattr(fresh, name)!r} vs {getattr(stored, name)!r}")
    for name in ("radius", "mass"):
        a, b = getattr(fresh, name), getattr(stored, name)
        if not np.allclose(a, b, rtol=DRAWN_RTOL, atol=0.0):
            out.append(f"{name}: up to {np.max(np.abs(a / b - 1)):.3g} relative")
    for name in ("x_lo", "x_hi", "ly"):
        a, b = getattr(fresh.box, name), getattr(stored.box, name)
        if not _close(a, b, STATE_RTOL):
            out.append(f"box.{name}: {a!r} vs {b!r}")
    delta0 = stored.diagnostics["delta0"]
    d = fresh.pos - stored.pos
    d[:, 1] -= stored.box.ly * np.round(d[:, 1] / stored.box.ly)  # a grain across y = 0
    moved = np.hypot(d[:, 0], d[:, 1]).max()
    if not moved <= POS_TOL_DELTA0 * delta0:
        out.append(f"positions: up to {moved:.3g} = {moved / delta0:.3g} delta0 apart "
                   f"(tolerance {POS_TOL_DELTA0:g} delta0)")
    # two grains each within the position tolerance move apart by up to twice it
    loose = 2 * POS_TOL_DELTA0 * delta0
    a, b = contact_network(fresh, loose), contact_network(stored, loose)
    if a.pairs != b.pairs or not np.array_equal(a.walls, b.walls):
        out.append(f"force network: {len(a.pairs ^ b.pairs)} pairs and "
                   f"{int((a.walls != b.walls).sum())} wall contacts differ")
    if not np.array_equal(a.rattlers, b.rattlers):
        out.append(f"rattlers: {int((a.rattlers != b.rattlers).sum())} differ")
    # counts that include the rattlers' contacts may differ by the loose ones
    slack = {"n_contacts": b.loose_pairs, "n_wall_contacts": b.loose_walls,
             "contact_number": (2 * b.loose_pairs + b.loose_walls) / stored.n}
    # the mean force divides the (unchanged) force sum by those counts: each loose
    # contact, carrying a force of rounding size, moves it by about 1 / n_all
    ds = stored.diagnostics
    loose_all = b.loose_pairs + b.loose_walls
    n_all = ds["n_contacts"] + ds["n_wall_contacts"]
    slack["mean_contact_force"] = (abs(ds["mean_contact_force"]) * loose_all
                                   / max(n_all - loose_all, 1))
    out += diagnostics_differences(fresh.diagnostics, stored.diagnostics,
                                   rounding_bounds(stored), slack)
    return out


def diagnostics_differences(fresh: dict, stored: dict, bounds: dict[str, float],
                            slack: dict[str, float]) -> list[str]:
    out = []
    if set(fresh) != set(stored):
        out.append(f"diagnostics keys: {sorted(set(fresh) ^ set(stored))}")
    for k in sorted(set(fresh) & set(stored) - NOT_COMPARED):
        a, b = fresh[k], stored[k]
        if k in bounds:
            ok = abs(a) <= bounds[k]
        elif k in slack:
            ok = abs(a - b) <= slack[k] + STATE_RTOL * abs(b)
        elif k in ITERATIONS:
            rel, absolute = ITERATIONS[k]
            ok = abs(a - b) <= max(absolute, rel * abs(b))
        elif isinstance(b, float) and not isinstance(b, bool):
            ok = _close(a, b, STATE_RTOL if k in STATE else DERIVED_RTOL)
        else:  # counts, flags, warnings
            ok = a == b
        if not ok:
            out.append(f"diagnostics[{k!r}]: {a!r} vs stored {b!r}")
    return out
