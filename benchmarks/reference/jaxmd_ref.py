"""jax-md reference for granshock's packing benchmark (time to a jammed packing).

Builds a fully periodic jammed packing of polydisperse frictionless disks with
jax-md 0.2.29 on the CPU in float64, the way a competent jax-md user would:

* radii uniform in [0.4, 0.6] (mean diameter 1, polydispersity 0.2);
* pair energy U = delta^2.5 / 2.5 with delta = R_i + R_j - r, prefactor exactly
  1 for every pair (granshock's ``contact.prefactor: constant``, eps = 1),
  written as a custom pair function mapped with ``smap.pair_neighbor_list``
  (not soft_sphere, whose law is eps/alpha (delta/sigma)^alpha);
* ``space.periodic_general`` with fractional coordinates, so the box is a
  runtime argument: an affine rescaling changes one array, nothing recompiles;
* ``partition.neighbor_list`` (OrderedSparse format, cell list), updated in the
  jitted loop, rebuilt explicitly after every box rescaling;
* ``minimize.fire_descent`` run inside one ``lax.while_loop`` per chunk
  until max |F| < tolerance: jax-md's parameters for the push-off from random
  positions, dt_max = 1.0 (jax-md: 0.4) after it;
* between minimisations the box is rescaled affinely to hit each target
  pressure P = (1/(2A)) sum_pairs f_ij r_ij (2D virial, f = delta^1.5), with a
  secant step on P^(2/3) against packing fraction (Hertz: P^(2/3) is close to
  linear in phi - phi_J), safeguarded by bisection once bracketed.

A stage (target P_t) is converged when max_i |F_i| < fmax_tol (default 1e-10)
after the last minimisation AND |P / P_t - 1| < p_rtol (default 0.01). The
minimisations that only measure P between rescalings stop earlier, at
max|F| < 1e-3 P_t (see ``pack_jaxmd``).

Wall times exclude compilation: every jitted function is compiled ahead of
time (``jit(...).lower(...).compile()``) before the clock starts and the
compile time is reported on its own; a neighbour-list reallocation that
changes array shapes forces a recompile, which is timed into
``compile_seconds`` and counted, not into the stage times.

Library: ``pack_jaxmd(4096)``. CLI: ``python jaxmd_ref.py -n 4096 --json``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from functools import partial

os.environ.setdefault("JAX_PLATFORMS", "cpu")

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402
from jax_md import minimize, partition, quantity, smap, space  # noqa: E402

R_MIN, R_MAX = 0.4, 0.6
PEC = partition.PartitionErrorCode
# MALFORMED_BOX is left out on purpose: jax-md 0.2.29 sets it whenever a VALID
# box is passed (err.update(MALFORMED_BOX, is_box_valid(box)) lacks a negation),
# so it is always on here and carries no information
_REALLOC_ERRORS = int(PEC.NEIGHBOR_LIST_OVERFLOW | PEC.CELL_LIST_OVERFLOW | PEC.CELL_SIZE_TOO_SMALL)


def hertz_constant_energy(dr, sigma, **unused_kwargs):
    """U = delta^2.5 / 2.5, delta = sigma - dr, sigma = R_i + R_j; eps = 1 for every pair."""
    delta = sigma - dr
    touch = delta > 0
    # d*d*sqrt(d) rather than d**2.5: same value, and XLA's pow (exp of log)
    # made the force evaluation about 2x slower on this CPU. The double where
    # keeps sqrt's infinite slope at d = 0 out of the gradient (0 * inf = NaN)
    safe = jnp.where(touch, delta, 1.0)
    return jnp.where(touch, safe * safe * jnp.sqrt(safe) / 2.5, 0.0)


def hertz_constant_virial(dr, sigma, **unused_kwargs):
    """f_ij r_ij with f = -dU/dr = delta^1.5 (summed over pairs gives the 2D virial)."""
    delta = sigma - dr
    touch = delta > 0
    safe = jnp.where(touch, delta, 1.0)
    return jnp.where(touch, safe * jnp.sqrt(safe) * dr, 0.0)


def _box_from_phi(radius: np.ndarray, phi: float, aspect: float) -> np.ndarray:
    area = np.pi * np.sum(radius**2) / phi
    ly = math.sqrt(area / aspect)
    return np.array([aspect * ly, ly])


class _Packer:
    """The jitted pieces, built once per (N, radii); the box is a runtime argument.

    Two FIRE minimisers share everything but their parameters: ``push`` for the
    first minimisation from random positions (overlaps up to a diameter, the
    stiffest state of the run) and ``main`` for every later one.
    """

    def __init__(self, radius, box0, skin, chunk, fire_push, fire_main, capacity_multiplier):
        self.radius = jnp.asarray(radius)
        sigma = 2.0 * self.radius  # per-particle diameters; smap's mean gives R_i + R_j
        self.displacement, self.shift = space.periodic_general(
            jnp.diag(jnp.asarray(box0)), fractional_coordinates=True
        )
        self.neighbor_fn = partition.neighbor_list(
            self.displacement,
            jnp.diag(jnp.asarray(box0)),
            r_cutoff=2.0 * R_MAX,
            dr_threshold=skin,
            capacity_multiplier=capacity_multiplier,
            fractional_coordinates=True,
            # each pair once, summed by segment_sum: on this CPU a force
            # evaluation costs 88 us (N = 1024) against 730 us with Dense
            format=partition.OrderedSparse,
        )
        # as jax-md's own energies do: the pair functions take distances
        metric = space.canonicalize_displacement_or_metric(self.displacement)
        self.energy_fn = smap.pair_neighbor_list(hertz_constant_energy, metric, sigma=sigma)
        self.virial_fn = smap.pair_neighbor_list(hertz_constant_virial, metric, sigma=sigma)
        self.force_fn = quantity.force(self.energy_fn)
        self.fire = {
            "push": minimize.fire_descent(self.energy_fn, self.shift, **fire_push),
            "main": minimize.fire_descent(self.energy_fn, self.shift, **fire_main),
        }
        self.chunk = int(chunk)
        self._compiled = {}
        self.compile_seconds = 0.0
        self.n_compiles = 0

    # ---- jitted bodies -----------------------------------------------------

    def _init_state(self, which, pos, nbrs, box):
        # after an affine rescaling fractional positions do not move, so the
        # skin test alone would never see the new distances: a reference
        # shifted by half the box (beyond any skin) forces the rebuild
        nbrs = nbrs.set(reference_position=pos + 0.5)
        nbrs = nbrs.update(pos, box=box)
        state = self.fire[which][0](pos, neighbor=nbrs, box=box)
        return state, nbrs

    def _run_chunk(self, which, state, nbrs, box, fmax_tol):
        apply = self.fire[which][1]

        def fmax(s):
            return jnp.max(jnp.sqrt(jnp.sum(s.force**2, axis=1)))

        def cond(carry):
            s, nb, i = carry
            # an overflow, or cells too small after a compression, stops the
            # chunk so the host can reallocate; a NaN force stops it too
            ok = (nb.error.code & _REALLOC_ERRORS) == 0
            f = fmax(s)
            return (i < self.chunk) & (f >= fmax_tol) & ok & jnp.isfinite(f)

        def body(carry):
            s, nb, i = carry
            s = apply(s, neighbor=nb, box=box)
            nb = nb.update(s.position, box=box)
            return s, nb, i + 1

        state, nbrs, n = jax.lax.while_loop(cond, body, (state, nbrs, 0))
        return state, nbrs, n, fmax(state)

    def _measure(self, pos, nbrs, box):
        area = box[0, 0] * box[1, 1]
        pressure = self.virial_fn(pos, neighbor=nbrs, box=box) / (2.0 * area)
        force = self.force_fn(pos, neighbor=nbrs, box=box)
        fmax = jnp.max(jnp.sqrt(jnp.sum(force**2, axis=1)))
        # contacts: count and mean overlap, from the pair list (each pair once)
        real = space.transform(box, pos)
        n = pos.shape[0]
        i, j = nbrs.idx
        valid = (i < n) & (j < n)
        i = jnp.where(valid, i, 0)
        j = jnp.where(valid, j, 0)
        lengths = jnp.diag(box)
        dr = real[i] - real[j]
        dr = dr - lengths * jnp.round(dr / lengths)
        r = jnp.sqrt(jnp.sum(dr**2, axis=-1))
        delta = jnp.where(valid, self.radius[i] + self.radius[j] - r, 0.0)
        touching = delta > 0
        n_contacts = jnp.sum(touching)
        mean_overlap = jnp.sum(jnp.where(touching, delta, 0.0)) / jnp.maximum(n_contacts, 1)
        return pressure, fmax, n_contacts, mean_overlap

    # ---- ahead-of-time compilation ----------------------------------------

    def _get(self, name, fn, *args):
        leaves = jax.tree_util.tree_leaves(args)
        key = (name, tuple((getattr(a, "shape", ()), str(getattr(a, "dtype", ""))) for a in leaves))
        exe = self._compiled.get(key)
        if exe is None:
            t0 = time.perf_counter()
            exe = jax.jit(fn).lower(*args).compile()
            self.compile_seconds += time.perf_counter() - t0
            self.n_compiles += 1
            self._compiled[key] = exe
        return exe

    def compile_all(self, pos, nbrs, box, fmax_tol):
        tol = jnp.asarray(fmax_tol)
        for which in self.fire:
            init = partial(self._init_state, which)
            state = jax.eval_shape(init, pos, nbrs, box)[0]
            self._get(f"init-{which}", init, pos, nbrs, box)
            self._get(f"chunk-{which}", partial(self._run_chunk, which), state, nbrs, box, tol)
        self._get("measure", self._measure, pos, nbrs, box)

    def init_state(self, which, pos, nbrs, box):
        init = partial(self._init_state, which)
        return self._get(f"init-{which}", init, pos, nbrs, box)(pos, nbrs, box)

    def run_chunk(self, which, state, nbrs, box, fmax_tol):
        tol = jnp.asarray(fmax_tol)
        exe = self._get(f"chunk-{which}", partial(self._run_chunk, which), state, nbrs, box, tol)
        return exe(state, nbrs, box, tol)

    def measure(self, pos, nbrs, box):
        return self._get("measure", self._measure, pos, nbrs, box)(pos, nbrs, box)

    def allocate(self, pos, box):
        t0 = time.perf_counter()
        nbrs = self.neighbor_fn.allocate(pos, box=box)
        jax.block_until_ready(nbrs.idx)
        # a new list carries new static data (cell size, capacities) baked into
        # the executables at trace time, so they are all rebuilt
        self._compiled.clear()
        return nbrs, time.perf_counter() - t0


def _minimize(packer, which, pos, nbrs, box, fmax_tol, max_iter, log):
    """FIRE at fixed box until max |F| < fmax_tol; reallocates the neighbour list on overflow.

    Returns (positions, neighbour list, FIRE steps, seconds spent reallocating).
    """
    iters = 0
    realloc_seconds = 0.0
    state, nbrs = packer.init_state(which, pos, nbrs, box)
    while True:
        state, nbrs, n, fmax = packer.run_chunk(which, state, nbrs, box, fmax_tol)
        iters += int(n)
        fmax = float(fmax)
        if int(nbrs.error.code) & _REALLOC_ERRORS:
            # the last chunk ran with an incomplete list from its overflow on:
            # rebuild with room and restart FIRE from where it stood
            nbrs, dt_alloc = packer.allocate(state.position, box)
            realloc_seconds += dt_alloc
            log(f"    neighbour list reallocated (capacity {nbrs.idx.shape[1]})")
            state, nbrs = packer.init_state(which, state.position, nbrs, box)
            continue
        if not math.isfinite(fmax):
            raise RuntimeError(
                f"FIRE diverged (non-finite force after {iters} steps): lower dt_max "
                f"(this minimisation used the {which!r} FIRE parameters)"
            )
        if fmax < fmax_tol:
            return state.position, nbrs, iters, realloc_seconds
        if iters >= max_iter:
            raise RuntimeError(
                f"FIRE did not reach max|F| < {fmax_tol:g} in {max_iter} steps "
                f"(max|F| = {fmax:.3e})"
            )


def pack_jaxmd(
    n_particles: int,
    pressures=(1e-2, 1e-3, 1e-4),
    seed: int = 0,
    fmax_tol: float = 1e-10,
    *,
    p_rtol: float = 0.01,
    fmax_loose_rel: float | None = 1e-3,
    aspect_ratio: float = 1.0,
    phi_start: float = 0.90,
    skin: float = 0.2,
    chunk: int = 20000,
    max_iter: int = 5_000_000,
    max_rescales: int = 40,
    capacity_multiplier: float = 1.5,
    fire_push: dict | None = None,
    fire_main: dict | None = None,
    verbose: bool = False,
) -> dict:
    """Jammed periodic packing by FIRE + affine box rescaling, one stage per target pressure.

    Returns a dict: ``stages`` (one dict per target: target_pressure,
    pressure, pressure_rel_err, max_force, fire_iterations, minimisations,
    rescales, wall_seconds, packing_fraction, mean_overlap, n_contacts,
    converged), ``total_wall_seconds`` (sum of stage times), ``compile_seconds``,
    ``n_compiles``, ``setup_seconds`` (random positions, first allocation),
    ``positions`` (N, 2, real coordinates), ``radii``, ``box`` ([Lx, Ly]),
    ``versions`` and the parameters used. Raises RuntimeError if a stage fails
    to converge within max_rescales rescalings or max_iter FIRE steps.

    fmax_loose_rel: minimisations that only serve to measure the pressure
    between rescalings stop at max|F| < fmax_loose_rel * P_t (a mean contact
    force is about P, so 1e-3 of it), and the stage is finished by a full
    minimisation to fmax_tol once the loose pressure is within p_rtol / 2; None
    minimises every time to fmax_tol. Only the final state of a stage has to
    meet the tolerances, so this changes no result beyond them.

    fire_push / fire_main: keyword arguments of ``minimize.fire_descent`` for
    the first minimisation (from random positions) and for all later ones.
    Defaults: jax-md's own parameters for the push-off, and dt_max = 1.0 (jax-md
    default 0.4) afterwards, chosen by trial (FIRE halves dt itself after an
    uphill step, dt_max only caps it): dt_max = 1.0 took 2.6x fewer FIRE steps
    than 0.4 for N = 1024 (1.6x for N = 4096), while dt_max = 1.5 and 2.0
    diverged from random positions.
    """
    log = (lambda msg: print(msg, file=sys.stderr, flush=True)) if verbose else (lambda msg: None)
    fire_push = dict(fire_push if fire_push is not None else {})
    fire_main = dict(fire_main if fire_main is not None else {"dt_max": 1.0})
    t_setup = time.perf_counter()
    rng = np.random.default_rng(seed)
    radius = rng.uniform(R_MIN, R_MAX, n_particles)
    lengths = _box_from_phi(radius, phi_start, aspect_ratio)
    box = jnp.diag(jnp.asarray(lengths))
    pos = jnp.asarray(rng.uniform(0.0, 1.0, (n_particles, 2)))
    packer = _Packer(radius, lengths, skin, chunk, fire_push, fire_main, capacity_multiplier)
    nbrs, _ = packer.allocate(pos, box)
    setup_seconds = time.perf_counter() - t_setup

    # compile everything the stages need before any clock runs
    packer.compile_all(pos, nbrs, box, fmax_tol)

    phi = phi_start
    stages = []
    points = []  # every measured (phi, P^(2/3)), across stages: the secant's memory
    measured = None  # (pressure, fmax, n_contacts, mean_overlap) at the current phi
    for p_target in pressures:
        log(f"stage P_t={p_target:g}")
        t0 = time.perf_counter()
        excluded = 0.0  # reallocation/compile time inside this stage
        lo = hi = None  # bracket: lo has P < P_t, hi has P > P_t
        iters = minimisations = rescales = 0
        loose_tol = fmax_tol if fmax_loose_rel is None else fmax_loose_rel * p_target
        tight = loose_tol <= fmax_tol
        while True:
            # the state left by the previous stage is already minimised and
            # measured: it goes straight to the rescaling
            if measured is None:
                c0 = packer.compile_seconds
                which = "push" if not points else "main"
                tol = fmax_tol if tight else loose_tol
                pos, nbrs, it, t_alloc = _minimize(
                    packer, which, pos, nbrs, box, tol, max_iter, log
                )
                excluded += t_alloc + (packer.compile_seconds - c0)
                iters += it
                minimisations += 1
                measured = tuple(float(x) for x in packer.measure(pos, nbrs, box))
                points.append((phi, max(measured[0], 0.0) ** (2.0 / 3.0)))
                log(
                    f"  phi={phi:.6f} P={measured[0]:.6e} "
                    f"(rel {measured[0] / p_target - 1.0:+.3e}) max|F|={measured[1]:.2e} "
                    f"FIRE steps {it}"
                )
            pressure, fmax, ncon, mean_ov = measured
            rel = pressure / p_target - 1.0
            if abs(rel) < p_rtol and fmax < fmax_tol:
                break
            if not tight and abs(rel) < 0.5 * p_rtol:
                # close enough on a loose minimum: finish the minimisation at this
                # box; the pressure then moves by far less than the margin
                tight = True
                measured = None
                continue
            if rescales >= max_rescales:
                raise RuntimeError(
                    f"pressure {p_target:g} not reached within {max_rescales} box rescalings"
                )
            if pressure < p_target:
                lo = phi if lo is None else max(lo, phi)
            else:
                hi = phi if hi is None else min(hi, phi)
            phi_new = _next_phi(points, p_target, lo, hi)
            # affine: every length scales by s, areas by s^2, phi by 1/s^2
            box = box * math.sqrt(phi / phi_new)
            phi = phi_new
            rescales += 1
            measured = None
            tight = loose_tol <= fmax_tol
        wall = time.perf_counter() - t0 - excluded
        stages.append(
            {
                "target_pressure": p_target,
                "pressure": pressure,
                "pressure_rel_err": rel,
                "max_force": fmax,
                "fire_iterations": iters,
                "minimisations": minimisations,
                "rescales": rescales,
                "wall_seconds": wall,
                "excluded_seconds": excluded,
                "packing_fraction": float(np.pi * np.sum(radius**2) / float(box[0, 0] * box[1, 1])),
                "mean_overlap": mean_ov,
                "n_contacts": int(ncon),
                "converged": True,
            }
        )
        log(f"  done in {wall:.2f} s, {iters} FIRE steps, {rescales} rescalings")

    real = np.asarray(space.transform(box, pos))
    return {
        "n_particles": n_particles,
        "stages": stages,
        "total_wall_seconds": sum(s["wall_seconds"] for s in stages),
        "compile_seconds": packer.compile_seconds,
        "n_compiles": packer.n_compiles,
        "setup_seconds": setup_seconds,
        "positions": real,
        "radii": radius,
        "box": [float(box[0, 0]), float(box[1, 1])],
        "parameters": {
            "pressures": list(pressures),
            "seed": seed,
            "fmax_tol": fmax_tol,
            "p_rtol": p_rtol,
            "fmax_loose_rel": fmax_loose_rel,
            "aspect_ratio": aspect_ratio,
            "phi_start": phi_start,
            "skin": skin,
            "chunk": chunk,
            "capacity_multiplier": capacity_multiplier,
            "fire_push": fire_push,
            "fire_main": fire_main,
            "neighbor_format": "OrderedSparse",
        },
        "versions": versions(),
    }


def _next_phi(points, p_target, lo, hi):
    """Next packing fraction from a secant on z = P^(2/3) against phi.

    Hertz contacts make z nearly linear in phi above jamming, so the slope of
    the last two measured points (possibly from the previous stage) predicts
    the target well; with one point a slope of 0.6 is used (measured for these
    radii: 0.59 between P = 1e-2 and 4e-3). Once the target is bracketed the
    step stays inside the bracket, else it bisects.
    """
    z_t = p_target ** (2.0 / 3.0)
    phi1, z1 = points[-1]
    slope = 0.6
    for phi0, z0 in reversed(points[:-1]):
        if phi0 != phi1 and z0 > 0 and z1 > 0:
            cand_slope = (z1 - z0) / (phi1 - phi0)
            if cand_slope > 0:
                slope = cand_slope
            break
    cand = phi1 + (z_t - z1) / slope
    if lo is not None and hi is not None and not (lo < cand < hi):
        cand = 0.5 * (lo + hi)
    # at most 10 % in one step: far from jamming the line is poor
    return float(np.clip(cand, phi1 * 0.9, phi1 * 1.1))


def versions() -> dict:
    import importlib.metadata as md

    out = {"python": sys.version.split()[0]}
    for pkg in ("jax", "jaxlib", "jax-md", "numpy"):
        try:
            out[pkg] = md.version(pkg)
        except md.PackageNotFoundError:
            out[pkg] = None
    out["device"] = str(jax.devices()[0])
    return out


def _main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("-n", "--n-particles", type=int, default=4096)
    ap.add_argument("--pressures", type=float, nargs="+", default=[1e-2, 1e-3, 1e-4])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--fmax-tol", type=float, default=1e-10)
    ap.add_argument("--p-rtol", type=float, default=0.01)
    ap.add_argument(
        "--fmax-loose-rel",
        type=float,
        default=1e-3,
        help="loose tolerance of the intermediate minimisations, x P_t; 0 = always fmax-tol",
    )
    ap.add_argument("--aspect-ratio", type=float, default=1.0)
    ap.add_argument("--skin", type=float, default=0.2)
    ap.add_argument(
        "--dt-max", type=float, default=1.0, help="FIRE dt_max after the push-off (1.0)"
    )
    ap.add_argument(
        "--push-dt-max", type=float, default=0.4, help="FIRE dt_max of the push-off (0.4)"
    )
    ap.add_argument("--save", default=None, help="write positions/radii/box to this .npz")
    ap.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    ns = ap.parse_args(argv)
    res = pack_jaxmd(
        ns.n_particles,
        tuple(ns.pressures),
        ns.seed,
        ns.fmax_tol,
        p_rtol=ns.p_rtol,
        fmax_loose_rel=ns.fmax_loose_rel if ns.fmax_loose_rel > 0 else None,
        aspect_ratio=ns.aspect_ratio,
        skin=ns.skin,
        fire_push={"dt_max": ns.push_dt_max},
        fire_main={"dt_max": ns.dt_max},
        verbose=True,
    )
    if ns.save:
        np.savez(ns.save, positions=res["positions"], radii=res["radii"], box=res["box"])
    summary = {k: v for k, v in res.items() if k not in ("positions", "radii")}
    if ns.json:
        print(json.dumps(summary, indent=2))
    else:
        for s in res["stages"]:
            print(
                f"P_t={s['target_pressure']:g}: P={s['pressure']:.4e} max|F|={s['max_force']:.1e} "
                f"{s['fire_iterations']} FIRE steps, {s['rescales']} rescalings, "
                f"{s['wall_seconds']:.2f} s"
            )
        print(
            f"total {res['total_wall_seconds']:.2f} s (+ compile {res['compile_seconds']:.2f} s, "
            f"{res['n_compiles']} executables)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
