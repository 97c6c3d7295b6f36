"""Ordered scenes built in closed form: the hexagonal crystal, the fcc crystal of
spheres and the chain.

All are monodisperse (radius 1/2) with a uniform precompression delta0 >= 0
(0: grains just touching, the sonic vacuum). The wall overlap is chosen so
that the grains next to a wall are force-balanced: in the hexagonal crystal a
grain of the first column is pushed by two neighbours at +-30 degrees, so the
wall force is sqrt(3) times a contact force; in the fcc crystal by four at 45
degrees, 2 sqrt(2) times; in the chain it equals it.
"""

from __future__ import annotations

import math
import time

import numpy as np

from granshock_cli.config import PackConfig
from granshock_cli.md.neighbors import max_cutoff
from granshock_cli.md.system import Box, System
from granshock_cli.scenes import moduli
from granshock_cli.scenes.law import law_from
from granshock_cli.scenes.packing import Packing, diagnose, masses

RADIUS = 0.5
CHAIN_PERIOD = 4.0  # [d]: far beyond the contact cutoff, so a chain never sees its image
# At delta0 = 0 the spacing is 2R (1 + TOUCH_GAP): rounding in the lattice sums
# would otherwise leave overlaps of ~1e-16 d that carry (negligible) force.
TOUCH_GAP = 1e-13


def _wall_overlap(law, delta0: float, balance: float) -> float:
    """Wall overlap whose force is ``balance`` times the contact force at delta0."""
    if delta0 == 0.0:
        return 0.0
    eps_pair = float(law.pair_eps(RADIUS, RADIUS))
    eps_wall = float(law.wall_eps(np.array([RADIUS]))[0])
    return (balance * eps_pair / eps_wall) ** (1.0 / (law.alpha - 1.0)) * delta0


def crystal_overlap_from_pressure(law, pressure: float, hexagonal: bool) -> float:
    """delta0 giving ``pressure``: P = sqrt(3) f / a (crystal, a = 1 - delta0) or f (chain)."""
    eps = float(law.pair_eps(RADIUS, RADIUS))
    delta = 0.0
    for _ in range(100):  # fixed point: a depends weakly on delta
        a = 2 * RADIUS - delta
        f = pressure * a / math.sqrt(3.0) if hexagonal else pressure
        new = (f / eps) ** (1.0 / (law.alpha - 1.0))
        if abs(new - delta) <= 1e-15 * new:
            break
        delta = new
    return new


def fcc_pressure(law, delta0: float) -> float:
    """The fcc crystal's pressure [E*] at overlap delta0: P = 2 sqrt(2) f / r^2, r =
    1 - delta0 the contact distance, f the contact force. Each sphere carries 12
    contacts whose normals sum to sum n n^T = 4 I over a volume r^3 / sqrt(2), so
    this is the bulk stress, sigma_xx exactly between the walls (their force per
    area), and sigma_yy, sigma_zz to O(1 / layers) (:func:`fcc_stresses`)."""
    r = spacing(delta0)
    return 2.0 * math.sqrt(2.0) * _pair_force(law, delta0) / r**2


def fcc_stresses(law, nx: int, delta0: float, x_hi: float) -> tuple[float, float]:
    """(sigma_xx, sigma_yy = sigma_zz) [E*] of :func:`fcc_lattice`'s crystal of ``nx``
    layers between walls at 0 and ``x_hi``, in closed form: per layer of 2 n^2
    spheres the in-layer and the next-layer contacts give W_yy = 2 n^2 f r each,
    2 n^2 f r (2 nx - 1) in all, over V = x_hi 2 n^2 r^2; sigma_xx is the wall
    pressure :func:`fcc_pressure` (force balance across any plane x = const)."""
    r = spacing(delta0)
    f = _pair_force(law, delta0)
    return fcc_pressure(law, delta0), (2 * nx - 1) * f / (x_hi * r)


def _pair_force(law, delta0: float) -> float:
    """The contact force [E* d^2] of two radius-1/2 grains at overlap delta0."""
    if delta0 == 0.0:
        return 0.0
    return float(law.force(law.pair_eps(RADIUS, RADIUS), delta0))


def fcc_overlap_from_pressure(law, pressure: float) -> float:
    """delta0 giving :func:`fcc_pressure` = ``pressure`` (a fixed point: r depends
    weakly on delta0)."""
    eps = float(law.pair_eps(RADIUS, RADIUS))
    delta = 0.0
    for _ in range(100):
        f = pressure * (2 * RADIUS - delta) ** 2 / (2.0 * math.sqrt(2.0))
        new = (f / eps) ** (1.0 / (law.alpha - 1.0))
        if abs(new - delta) <= 1e-15 * new:
            break
        delta = new
    return new


def spacing(delta0: float) -> float:
    """Centre-to-centre distance of neighbours at overlap delta0 [d]."""
    return 2 * RADIUS * (1.0 + TOUCH_GAP) if delta0 == 0.0 else 2 * RADIUS - delta0


def _target_overlap(cfg: PackConfig, law, hexagonal: bool) -> float:
    if cfg.target.pressure is not None:
        return crystal_overlap_from_pressure(law, cfg.target.pressure, hexagonal)
    return float(cfg.target.delta0)


def lattice_size(cfg: PackConfig, a: float) -> tuple[int, int]:
    """(columns, rows) of the crystal at spacing ``a``: both from n_particles and
    aspect_ratio (full height), the rows cut to :func:`minimal_rows` with
    ``scene.height: minimal``. The columns, and so the box length and the path
    of the shock, do not depend on the height."""
    n = cfg.scene.n_particles
    ny = max(3, round(math.sqrt(n * math.sqrt(3.0) / (2.0 * cfg.scene.aspect_ratio))))
    nx = max(2, round(n / ny))
    if cfg.scene.height == "minimal":
        ny = min(ny, minimal_rows(a, cfg.neighbors.skin))
    return nx, ny


def minimal_rows(a: float, skin: float) -> int:
    """The fewest rows (at least 3) whose period ny a is at least twice the
    neighbour cutoff, as the neighbour list needs (neighbors.make_grid): 3 at
    spacing 1 for skins below 0.5 d. Any ny is a valid crystal: the columns
    alternate their offset a/2 along x, so the lattice has period ny a in y."""
    twice = 2.0 * max_cutoff(np.array([RADIUS]), skin)
    ny = max(3, math.ceil(twice / a))
    while ny * a < twice:  # ceil of a rounded quotient can fall one short
        ny += 1
    return ny


def build_hexagonal(cfg: PackConfig, log=None, progress=None) -> Packing:
    """Triangular crystal with close-packed columns parallel to the piston (along y)."""
    t0 = time.perf_counter()
    law = law_from(cfg)
    delta0 = _target_overlap(cfg, law, True)
    a = spacing(delta0)
    nx, ny = lattice_size(cfg, a)
    dw = _wall_overlap(law, delta0, math.sqrt(3.0))
    col = a * math.sqrt(3.0) / 2.0
    x0 = RADIUS - dw
    cols = np.arange(nx)
    rows = np.arange(ny)
    xs = np.repeat(x0 + cols * col, ny)
    ys = ((rows[None, :] + 0.5 * (cols[:, None] % 2)) * a).ravel() % (ny * a)
    pos = np.column_stack([xs, ys])
    radius = np.full(nx * ny, RADIUS)
    box = Box(0.0, x0 + (nx - 1) * col + RADIUS - dw, ny * a)
    return _finish("hexagonal", cfg, pos, radius, box, law, t0, delta0, False, log)


def fcc_layers(n_particles: int, aspect_ratio: float) -> tuple[int, int]:
    """(layers along x, conventional cells along y and along z) of an fcc crystal of
    about ``n_particles`` spheres with lx / ly = ``aspect_ratio`` and a square y-z
    section: each (100) layer holds 2 n^2 spheres at spacing a/2 in x and the
    section is n a, so N = 4 aspect n^3. At least 2 cells across (a period
    below 2 a would see its own images) and 2 layers."""
    n = max(2, round((n_particles / (4.0 * aspect_ratio)) ** (1.0 / 3.0)))
    return max(2, round(n_particles / (2 * n * n))), n


def fcc_lattice(law, nx: int, n: int, delta0: float):
    """The uniformly compressed fcc crystal between flat walls, cube axes along x, y, z.

    Every one of the 12 contacts overlaps by delta0: nearest neighbours at
    r = 2R - delta0, cube side a = r sqrt(2); ``nx`` (100) layers along x at a / 2,
    each of 2 n^2 spheres filling the periodic n a x n a section exactly. A
    boundary sphere has 4 contacts with the next layer at 45 degrees to x (the 4
    in its own layer are normal to x), so the wall force balances 4 cos 45 =
    2 sqrt(2) contact forces. Returns (pos (N, 3), radius (N,), x_hi, period),
    spheres ordered by layer, the walls at x = 0 and x_hi.
    """
    a = spacing(delta0) * math.sqrt(2.0)
    dw = _wall_overlap(law, delta0, 2.0 * math.sqrt(2.0))
    k, j, m = np.meshgrid(np.arange(nx), np.arange(2 * n), np.arange(2 * n), indexing="ij")
    keep = ((k + j + m) % 2 == 0).ravel()
    half = a / 2.0
    pos = np.column_stack([(RADIUS - dw) + k.ravel()[keep] * half, j.ravel()[keep] * half,
                           m.ravel()[keep] * half])
    return (pos, np.full(len(pos), RADIUS), *fcc_box(law, nx, n, delta0))


def fcc_box(law, nx: int, n: int, delta0: float) -> tuple[float, float]:
    """(x_hi, period) [d] of :func:`fcc_lattice`'s crystal: the walls touch the
    boundary layers with the balancing overlap, the section is n cube sides."""
    a = spacing(delta0) * math.sqrt(2.0)
    dw = _wall_overlap(law, delta0, 2.0 * math.sqrt(2.0))
    return 2.0 * (RADIUS - dw) + (nx - 1) * (a / 2.0), n * a


def fcc_target_overlap(cfg: PackConfig, law) -> float:
    """The fcc crystal's delta0 [d]: target.delta0, or the overlap of target.pressure."""
    if cfg.target.pressure is not None:
        return fcc_overlap_from_pressure(law, cfg.target.pressure)
    return float(cfg.target.delta0)


def build_fcc(cfg: PackConfig, log=None, progress=None) -> Packing:
    """The fcc crystal of spheres at a uniform overlap, compressed along x ([100],
    the piston's axis) as along y and z, in a periodic square y-z section."""
    t0 = time.perf_counter()
    law = law_from(cfg)
    delta0 = fcc_target_overlap(cfg, law)
    nx, n = fcc_layers(cfg.scene.n_particles, cfg.scene.aspect_ratio)
    pos, radius, x_hi, period = fcc_lattice(law, nx, n, delta0)
    box = Box(0.0, x_hi, period, period)
    packing = _finish("fcc", cfg, pos, radius, box, law, t0, delta0, False, log)
    packing.diagnostics["fcc_layers"] = nx
    packing.diagnostics["fcc_cells"] = n
    return packing


def build_chain(cfg: PackConfig, log=None, progress=None) -> Packing:
    """N equal grains on the line y = CHAIN_PERIOD / 2."""
    t0 = time.perf_counter()
    law = law_from(cfg)
    delta0 = _target_overlap(cfg, law, False)
    a = spacing(delta0)
    n = cfg.scene.n_particles
    dw = _wall_overlap(law, delta0, 1.0)
    x0 = RADIUS - dw
    pos = np.column_stack([x0 + a * np.arange(n), np.full(n, CHAIN_PERIOD / 2)])
    radius = np.full(n, RADIUS)
    box = Box(0.0, x0 + (n - 1) * a + RADIUS - dw, CHAIN_PERIOD)
    return _finish("chain", cfg, pos, radius, box, law, t0, delta0, True, log)


def _finish(kind, cfg, pos, radius, box, law, t0, delta0, one_d, log=None) -> Packing:
    system = System(pos, np.zeros_like(pos), radius, masses(radius, cfg.contact.mass), box, law,
                    skin=cfg.neighbors.skin)
    diag = diagnose(system, one_dimensional=one_d)
    # every box length is set with the lattice (a chain has only its length)
    diag.update(moduli.measure(system, float(delta0), box_dof=1 if one_d else box.dim,
                               one_dimensional=one_d, log=log))
    diag["delta0_lattice"] = float(delta0)
    diag["wall_seconds"] = time.perf_counter() - t0
    return Packing(kind, system.pos, system.radius, system.mass, box, law, cfg.neighbors.skin,
                   diag)
