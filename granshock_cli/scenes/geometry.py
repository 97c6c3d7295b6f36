"""The box a pack config gives, before anything is built, and the heights it cannot have.

What the refusals need to know about a packing before FIRE runs:

* :func:`expected_box`: the length and periodic height of the packing's box, in
  closed form for the crystals and the chain (their lattices), and at the
  jammed packing fraction :data:`PHI_JAMMED` (:data:`PHI_JAMMED_3D` for
  spheres) for a disordered packing (its
  final box is known only after FIRE; the fraction varies by ~1 % over
  delta0 = 1e-6-1e-2, so Lx by ~0.5 %);
* :func:`height_refusal`: a periodic height below twice the neighbour cutoff
  2 R_max + skin makes a pair meet through two images, which the neighbour
  list refuses (``md.neighbors.make_grid``) as a ValueError deep inside FIRE
  or the diagnostics. It is checked here first, on the smallest height the
  protocol passes through: a disordered packing starts over-compressed at
  ``minimize.phi_initial`` and only grows, the lattices are built at their
  final height.
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli.config import PackConfig
from granshock_cli.md.neighbors import max_cutoff
from granshock_cli.scenes.crystal import (
    CHAIN_PERIOD,
    RADIUS,
    crystal_overlap_from_pressure,
    fcc_box,
    fcc_layers,
    fcc_overlap_from_pressure,
    lattice_size,
    spacing,
)
from granshock_cli.scenes.disordered import initial_state
from granshock_cli.scenes.law import law_from, overlap_guess

PHI_JAMMED = 0.843  # packing fraction of the protocol's packings at delta0 ~ 1e-6-2e-3
PHI_JAMMED_3D = 0.64  # the same for spheres: measured 0.637 at N = 300 and delta0 = 1e-3


def target_overlap(cfg: PackConfig) -> float:
    """The mean overlap the packing will have [d]: target.delta0, or the overlap a
    target pressure gives (the crystal's closed form; the disordered guess)."""
    t = cfg.target
    if t.pressure is None:
        return float(t.delta0)
    law = law_from(cfg)
    if cfg.scene.kind == "disordered":
        return float(overlap_guess(law, t.pressure, cfg.scene.dimension))
    if cfg.scene.kind == "fcc":
        return float(fcc_overlap_from_pressure(law, t.pressure))
    return float(crystal_overlap_from_pressure(law, t.pressure, cfg.scene.kind == "hexagonal"))


def expected_box(cfg: PackConfig) -> tuple[float, float]:
    """(Lx, Ly) [d] of the packing ``cfg`` builds (in 3D Lz = Ly): the lattice's for a
    crystal or a chain (to the wall overlap, ~delta0), an estimate for a disordered
    packing."""
    sc = cfg.scene
    a = spacing(target_overlap(cfg))
    if sc.kind == "chain":
        return (sc.n_particles - 1) * a + 2.0 * RADIUS, CHAIN_PERIOD
    if sc.kind == "hexagonal":
        nx, ny = lattice_size(cfg, a)
        return (nx - 1) * a * math.sqrt(3.0) / 2.0 + 2.0 * RADIUS, ny * a
    if sc.kind == "fcc":
        return fcc_box(law_from(cfg), *fcc_layers(sc.n_particles, sc.aspect_ratio),
                       target_overlap(cfg))
    p = sc.polydispersity
    if sc.dimension == 3:
        mean_r3 = (1.0 + p * p) / 8.0  # <R^3> of radii uniform in [(1-p), (1+p)] / 2
        ly = (sc.n_particles * 4.0 / 3.0 * math.pi * mean_r3 / PHI_JAMMED_3D
              / sc.aspect_ratio) ** (1.0 / 3.0)
        return sc.aspect_ratio * ly, ly
    mean_r2 = 0.25 * (1.0 + p * p / 3.0)  # <R^2> of radii uniform in [(1-p), (1+p)] / 2
    area = sc.n_particles * math.pi * mean_r2 / PHI_JAMMED
    lx = math.sqrt(area * sc.aspect_ratio)
    return lx, area / lx


def neighbour_cutoff(cfg: PackConfig) -> float:
    """2 R_max + skin [d], the neighbour list's cutoff for this scene's largest grain."""
    r_max = 0.5 * (1.0 + cfg.scene.polydispersity)
    return max_cutoff(np.array([r_max]), cfg.neighbors.skin)


def smallest_n(cfg: PackConfig, height: float) -> int:
    """The smallest grain count whose starting box, at this aspect ratio, is at least
    ``height`` [d] high. Ly ~ sqrt(N / aspect_ratio) gives the estimate; the drawn
    radii (their total area) move it by a fraction of a percent, so it is checked.
    Spheres: Ly ~ (N / aspect_ratio)^(1/3)."""
    sc = cfg.scene
    n = math.ceil(sc.n_particles * (height / initial_state(cfg).box.ly) ** sc.dimension)
    while True:
        grown = cfg.model_copy(update={"scene": sc.model_copy(update={"n_particles": n})})
        if initial_state(grown).box.ly >= height:
            return n
        n += max(1, n // 200)


def height_refusal(cfg: PackConfig) -> str | None:
    """Why the scene's periodic height is too small for the neighbour list (or None)."""
    sc = cfg.scene
    twice = 2.0 * neighbour_cutoff(cfg)
    skin = cfg.neighbors.skin
    if sc.kind == "chain":
        if twice <= CHAIN_PERIOD:
            return None
        return (f"neighbors.skin = {skin:g}: a chain's periodic height is {CHAIN_PERIOD:g} d, "
                f"below twice the neighbour cutoff 2 (1 d + neighbors.skin) = {twice:.3g} d (a "
                "pair would meet through two periodic images); use neighbors.skin <= "
                f"{CHAIN_PERIOD / 2.0 - 1.0:g}")
    if sc.kind == "hexagonal":
        a = spacing(target_overlap(cfg))
        _, ny = lattice_size(cfg, a)
        if ny * a >= twice:
            return None
        return (f"scene.aspect_ratio = {sc.aspect_ratio:g}, scene.n_particles = "
                f"{sc.n_particles}: the crystal has {ny} rows, a periodic height of "
                f"{ny * a:.4g} d, below twice the neighbour cutoff 2 (1 d + neighbors.skin = "
                f"{skin:g}) = {twice:.3g} d (a pair would meet through two periodic images); "
                "lower scene.aspect_ratio or neighbors.skin, or raise scene.n_particles")
    if sc.kind == "fcc":
        return _fcc_refusal(cfg, twice)
    ly = initial_state(cfg).box.ly
    if ly >= twice:
        return None
    # Ly ~ (N / aspect_ratio)^(1/D); the suggested ratio is rounded down, so it is admitted
    ar_max = sc.aspect_ratio * (ly / twice) ** sc.dimension
    ar_text = f"{math.floor(ar_max * 100.0) / 100.0:.3g}"
    n_min = smallest_n(cfg, twice)
    return (f"scene.aspect_ratio = {sc.aspect_ratio:g}, scene.n_particles = {sc.n_particles}: "
            f"the disordered packing's periodic height would be {ly:.3g} d (at the protocol's "
            f"starting packing fraction minimize.phi_initial = {cfg.minimize.phi_initial:g}), "
            f"below twice the neighbour cutoff 2 (2 R_max + neighbors.skin) = {twice:.3g} d (a "
            f"pair would meet through two periodic images); lower scene.aspect_ratio to at most "
            f"{ar_text} at this N, or raise scene.n_particles to at least about {n_min} at "
            "this aspect ratio")


def _fcc_refusal(cfg: PackConfig, twice: float) -> str | None:
    """Why the fcc crystal's period n a (n cells of side a across) is too small."""
    period = expected_box(cfg)[1]
    if period >= twice:
        return None
    return (f"neighbors.skin = {cfg.neighbors.skin:g}: the fcc crystal's periodic section is "
            f"{period:.4g} d wide, below twice the neighbour cutoff 2 (1 d + neighbors.skin) "
            f"= {twice:.3g} d (a pair would meet through two periodic images); lower "
            "neighbors.skin or scene.aspect_ratio, or raise scene.n_particles")
