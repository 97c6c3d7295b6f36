"""Coarse-grained continuum fields on a 1D grid in x (Goldhirsch; Weinhart et al.).

Transverse averages (over the period ly) of the coarse-graining of the grains with
a 1D Lucy kernel of standard deviation w (``analysis.cg_width``) and cutoff
c = w sqrt(21/2) = 3.24 w, psi(t) = 5/(4c) (1 + 3|t|/c) (1 - |t|/c)^3 for |t| < c,
mirrored at both walls: psi_m(x; a) = psi(x - a) + psi(x - 2 x_lo + a) +
psi(x - 2 x_hi + a) (images with velocity 2 u_wall - v_x) integrates to 1 over the
box, so no mass leaks out of the walls. Fields: density, momentum and velocity, the
kinetic stress (fluctuations about the local u(x)) and the contact stress
(1/ly) sum f_a r_b int_0^1 psi_m(x; x_j + s r) ds, f the force of j on i,
r = x_i - x_j (a wall is a grain of infinite radius: the branch ends on its plane).

The line integral is exact: f_x r_x int_0^1 psi_m ds = f_x (H(x_i) - H(x_j)),
H(a) = -Phi(x - a) + Phi(x - 2 x_lo + a) + Phi(x - 2 x_hi + a), Phi the kernel's
antiderivative (dH/da = psi_m), with no division by r_x; cell averages on the bins'
grid are exact through the second antiderivative, so the mass and the contact
virial W_xx / ly integrate exactly, to round-off. Positive stresses are compressive
(the bins' sign). The formulas and their checks in full: docs/analysis.md.
"""

from __future__ import annotations

import math

import numpy as np

from granshock_cli.md.jit import serial

LUCY_CUTOFF = math.sqrt(10.5)  # cutoff / standard deviation of the 1D Lucy kernel

# CG profile fields beside the bins' (analysis/profiles.py FIELDS), with units.
CG_FIELDS = {
    "cg_density": "rho",
    "cg_momentum_x": "rho d/t",
    "cg_u_x": "d/t",
    "cg_sigma_xx": "E*",
    "cg_sigma_yy": "E*",
    "cg_sigma_xy": "E*",
    "cg_kinetic_xx": "E*",
    "cg_kinetic_yy": "E*",
}


@serial
def lucy(t, c):
    """The 1D Lucy kernel of cutoff c at t (scalars; integrates to 1)."""
    q = abs(t) / c
    if q >= 1.0:
        return 0.0
    return 1.25 / c * (1.0 + 3.0 * q) * (1.0 - q) ** 3


@serial
def lucy_cdf(t, c):
    """int_-inf^t of :func:`lucy` (scalars)."""
    q = abs(t) / c
    if q >= 1.0:
        return 1.0 if t > 0 else 0.0
    half = 1.25 * q * (1.0 + q * q * (-2.0 + q * (2.0 - 0.6 * q)))
    return 0.5 + half if t >= 0 else 0.5 - half


@serial
def lucy_cdf2(t, c):
    """int_-inf^t of :func:`lucy_cdf` (scalars): 0 below -c, t above c."""
    q = abs(t) / c
    if q >= 1.0:
        return t if t > 0 else 0.0
    up = 0.125 * c + 0.5 * abs(t) + 1.25 * c * q * q * (0.5 + q * q * (-0.5 + q * (0.4 - 0.1 * q)))
    return up if t >= 0 else up - abs(t)


@serial
def _weight(k, x, mode, b, c, lo, hi):
    """The kernel centred at b seen by output k: its value at x[k] (mode 0), or its
    integral over the part of cell [x[k], x[k+1]] inside the box over the cell (mode 1)."""
    if mode == 0:
        return lucy(x[k] - b, c)
    e0 = max(x[k], lo)
    e1 = min(x[k + 1], hi)
    if e1 <= e0:
        return 0.0
    return (lucy_cdf(e1 - b, c) - lucy_cdf(e0 - b, c)) / (x[k + 1] - x[k])


@serial
def _antiderivative(k, x, mode, a, c, lo, hi):
    """H at output k (see the module docstring), its cell average in mode 1."""
    if mode == 0:
        xk = x[k]
        return (-lucy_cdf(xk - a, c) + lucy_cdf(xk - 2.0 * lo + a, c)
                + lucy_cdf(xk - 2.0 * hi + a, c))
    e0 = max(x[k], lo)
    e1 = min(x[k + 1], hi)
    if e1 <= e0:
        return 0.0
    tot = (-(lucy_cdf2(e1 - a, c) - lucy_cdf2(e0 - a, c))
           + lucy_cdf2(e1 - 2.0 * lo + a, c) - lucy_cdf2(e0 - 2.0 * lo + a, c)
           + lucy_cdf2(e1 - 2.0 * hi + a, c) - lucy_cdf2(e0 - 2.0 * hi + a, c))
    return tot / (x[k + 1] - x[k])


@serial
def _outside(k, x, mode, lo, hi):
    if mode == 0:
        return x[k] < lo or x[k] > hi
    return x[k + 1] <= lo or x[k] >= hi


@serial
def _grains(x, mode, pos, vel, mass, c, lo, hi, u_lo, out):
    """Sums over grains and their images: rho, p_x, p_y, m vx vx, m vy vy, m vx vy."""
    n_out = out.shape[0]
    for i in range(pos.shape[0]):
        a = pos[i, 0]
        m = mass[i]
        vx = vel[i, 0]
        vy = vel[i, 1]
        # the image at each wall, and the outputs each kernel reaches
        for img in range(3):
            if img == 0:
                b, wx = a, vx
            elif img == 1:
                b, wx = 2.0 * lo - a, 2.0 * u_lo - vx
            else:
                b, wx = 2.0 * hi - a, -vx
            if b + c <= lo or b - c >= hi:
                continue
            k0 = max(np.searchsorted(x, b - c) - 1, 0)
            k1 = min(np.searchsorted(x, b + c) + 1, n_out)
            for k in range(k0, k1):
                if _outside(k, x, mode, lo, hi):
                    continue
                w = _weight(k, x, mode, b, c, lo, hi)
                if w == 0.0:
                    continue
                out[k, 0] += m * w
                out[k, 1] += m * wx * w
                out[k, 2] += m * vy * w
                out[k, 3] += m * wx * wx * w
                out[k, 4] += m * vy * vy * w
                out[k, 5] += m * wx * vy * w


@serial
def _mirrored(k, x, mode, a, c, lo, hi):
    return (_weight(k, x, mode, a, c, lo, hi) + _weight(k, x, mode, 2.0 * lo - a, c, lo, hi)
            + _weight(k, x, mode, 2.0 * hi - a, c, lo, hi))


@serial
def _contacts(x, mode, pos, table, c, lo, hi, out):
    """Sums over contacts of f_a r_b times the branch's line integral: xx, yy, xy."""
    n_out = out.shape[0]
    tiny = 1e-7 * c  # below, the branch is vertical: the kernel at its midpoint
    for n in range(table.shape[0]):
        i = int(table[n, 0])
        rx, ry, fx, fy = table[n, 2], table[n, 3], table[n, 4], table[n, 5]
        ai = pos[i, 0]
        aj = ai - rx  # the other end: grain j's centre, or the contact point on a wall
        left = min(ai, aj) - c
        right = max(ai, aj) + c
        # outputs reached by the segment or one of its images
        k0 = max(np.searchsorted(x, min(left, 2.0 * lo - right, 2.0 * hi - right)) - 1, 0)
        k1 = min(np.searchsorted(x, max(right, 2.0 * lo - left, 2.0 * hi - left)) + 1, n_out)
        for k in range(k0, k1):
            if _outside(k, x, mode, lo, hi):
                continue
            if abs(rx) > tiny:
                dh = (_antiderivative(k, x, mode, ai, c, lo, hi)
                      - _antiderivative(k, x, mode, aj, c, lo, hi))
                sxx = fx * dh
                syy = fy * ry * dh / rx
                sxy = fx * ry * dh / rx
            else:
                w = _mirrored(k, x, mode, 0.5 * (ai + aj), c, lo, hi)
                sxx = fx * rx * w
                syy = fy * ry * w
                sxy = fx * ry * w
            out[k, 0] += sxx
            out[k, 1] += syy
            out[k, 2] += sxy


def cg_profiles(x, pos, vel, mass, table, ly: float, x_lo: float, x_hi: float, u_lo: float,
                width: float, cells: bool = False) -> dict[str, np.ndarray]:
    """The :data:`CG_FIELDS` of one state at the points ``x`` (sorted), or with ``cells``
    averaged over the cells between successive ``x`` (bin edges: len(x) - 1 values).

    Cell averages are the fields integrated exactly over the part of each cell
    inside the box, over the cell's width (the kernel's first and second
    antiderivatives): sum_k rho_k dx_k ly is the total mass to round-off, and a
    kernel narrower than the lattice does not alias its ripple into the profile.
    pos, vel ((N, 2)); mass ((N,)); table: the contacts
    (:func:`granshock_cli.md.contact_table.contact_table`: i, j, r_x, r_y, f_x, f_y);
    ly the period in y; x_lo, x_hi the walls (the piston at x_lo moving at u_lo);
    width: the kernel's standard deviation w [d]. Points (cells) outside
    [x_lo, x_hi] get 0 (u_x there too).
    """
    x = np.ascontiguousarray(x, dtype=np.float64)
    c = float(width) * LUCY_CUTOFF
    if not 2.0 * c < x_hi - x_lo:
        raise ValueError(f"the CG kernel (cutoff {c:g} d) must be less than half the box")
    mode = 1 if cells else 0
    n_out = len(x) - mode
    g = np.zeros((n_out, 6))
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    _grains(x, mode, pos, np.ascontiguousarray(vel, dtype=np.float64),
            np.ascontiguousarray(mass, dtype=np.float64), c, float(x_lo), float(x_hi),
            float(u_lo), g)
    s = np.zeros((n_out, 3))
    table = np.ascontiguousarray(table, dtype=np.float64).reshape(-1, 6)
    _contacts(x, mode, pos, table, c, float(x_lo), float(x_hi), s)
    g /= ly
    s /= ly
    rho = g[:, 0]
    has = rho > 0
    safe = np.where(has, rho, 1.0)
    ux = np.where(has, g[:, 1] / safe, 0.0)
    uy = np.where(has, g[:, 2] / safe, 0.0)
    return {
        "cg_density": rho,
        "cg_momentum_x": g[:, 1],
        "cg_u_x": ux,
        "cg_sigma_xx": s[:, 0],
        "cg_sigma_yy": s[:, 1],
        "cg_sigma_xy": s[:, 2],
        "cg_kinetic_xx": np.where(has, g[:, 3] - rho * ux * ux, 0.0),
        "cg_kinetic_yy": np.where(has, g[:, 4] - rho * uy * uy, 0.0),
    }
