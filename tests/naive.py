"""Naive O(N^2) references for the MD kernels: slow, obvious, independent.

Nothing here shares code with :mod:`granshock_cli.md`: contact prefactors,
minimum images and wall terms are written out again from the model of docs/model.md.
"""

from __future__ import annotations

import numpy as np


def prefactor(kind, ri, rj, eps=1.0):
    if kind == "constant":
        return eps
    reff = ri if rj == np.inf else ri * rj / (ri + rj)
    return 4.0 / 3.0 * (np.sqrt(reff) if kind == "hertz" else reff)


def pairs_within(pos, radius, ly, skin):
    """All i < j with |x_i - x_j| < R_i + R_j + skin (minimum image in y)."""
    out = set()
    n = len(radius)
    for i in range(n):
        for j in range(i + 1, n):
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            dy -= ly * np.round(dy / ly)
            if np.hypot(dx, dy) < radius[i] + radius[j] + skin:
                out.add((i, j))
    return out


def forces_energy_virial(pos, radius, ly, x_lo, x_hi, alpha, kind, eps=1.0):
    """Total force per grain, total elastic energy and the contact virial.

    Returns (force (N,2), energy, virial (2,2)), virial = sum over contacts of
    branch (x) force, the wall branch running from the plane to the centre.
    """
    n = len(radius)
    force = np.zeros((n, 2))
    energy = 0.0
    virial = np.zeros((2, 2))
    for i in range(n):
        for j in range(i + 1, n):
            r = pos[i] - pos[j]
            r[1] -= ly * np.round(r[1] / ly)
            dist = np.linalg.norm(r)
            delta = radius[i] + radius[j] - dist
            if delta > 0:
                e = prefactor(kind, radius[i], radius[j], eps)
                f = e * delta ** (alpha - 1) * r / dist
                force[i] += f
                force[j] -= f
                energy += e / alpha * delta**alpha
                virial += np.outer(r, f)
        for plane, sign in ((x_lo, 1.0), (x_hi, -1.0)):
            gap = sign * (pos[i, 0] - plane)
            delta = radius[i] - gap
            if delta > 0:
                e = prefactor(kind, radius[i], np.inf, eps)
                f = np.array([sign * e * delta ** (alpha - 1), 0.0])
                force[i] += f
                energy += e / alpha * delta**alpha
                virial += np.outer(np.array([pos[i, 0] - plane, 0.0]), f)
    return force, energy, virial


def disk_area_below(s, radius):
    """Area of a disk of ``radius`` left of the line ``s`` from its centre, numpy
    broadcast (the circular-segment integral; the package's is a compiled scalar)."""
    s = np.asarray(s, float)
    r = np.asarray(radius, float)
    c = np.clip(s, -r, r)
    return r * r * (0.5 * np.pi + np.arcsin(c / r)) + c * np.sqrt(np.maximum(r * r - c * c, 0.0))


def area_split(x, radius, edges):
    """Each disk's area on each bin it overlaps, as (bin index, area) arrays of shape
    (N, m), m the most bins one disk spans; the parts beyond the end edges count in
    the end bins. The per-disk form the recorder's one-pass split is checked
    against (it was the package's until issue 15)."""
    x = np.asarray(x, float)
    r = np.asarray(radius, float)
    n = len(edges) - 1
    lo = np.clip(np.searchsorted(edges, x - r, side="right") - 1, 0, n - 1)
    hi = np.clip(np.searchsorted(edges, x + r, side="right") - 1, 0, n - 1)
    span = int((hi - lo).max()) + 1 if len(x) else 1
    inner = np.concatenate([[-np.inf], np.asarray(edges[1:-1], float), [np.inf]])
    idx = lo[:, None] + np.arange(span)[None, :]
    used = idx <= hi[:, None]
    idx = np.minimum(idx, n - 1)
    left = disk_area_below(inner[idx] - x[:, None], r[:, None])
    right = disk_area_below(inner[idx + 1] - x[:, None], r[:, None])
    return idx, np.where(used, right - left, 0.0)


def contacts(pos, radius, ly, x_lo, x_hi, alpha, kind, eps=1.0):
    """Every contact as (i, j, r (2,), f (2,)): r = x_i - x_j (minimum image in y), f the
    force of j on i; wall contacts with j = -1 (x_lo) or -2 (x_hi), r from the plane to
    the centre. The forces of :func:`forces_energy_virial`, contact by contact."""
    out = []
    n = len(radius)
    for i in range(n):
        for j in range(i + 1, n):
            r = pos[i] - pos[j]
            r[1] -= ly * np.round(r[1] / ly)
            dist = np.linalg.norm(r)
            delta = radius[i] + radius[j] - dist
            if delta > 0:
                f = prefactor(kind, radius[i], radius[j], eps) * delta ** (alpha - 1) * r / dist
                out.append((i, j, r, f))
        for side, (plane, sign) in enumerate(((x_lo, 1.0), (x_hi, -1.0))):
            delta = radius[i] - sign * (pos[i, 0] - plane)
            if delta > 0:
                e = prefactor(kind, radius[i], np.inf, eps)
                out.append((i, -1 - side, np.array([pos[i, 0] - plane, 0.0]),
                            np.array([sign * e * delta ** (alpha - 1), 0.0])))
    return out


def lucy(t, c):
    """The 1D Lucy kernel, numpy broadcast, from its textbook form (not the package's)."""
    q = np.abs(np.asarray(t, float)) / c
    return np.where(q < 1.0, 5.0 / (4.0 * c) * (1.0 + 3.0 * q) * (1.0 - q) ** 3, 0.0)


def coarse_grained(x, pos, vel, mass, cont, ly, x_lo, x_hi, u_lo, cutoff, n_line=4001):
    """CG density, momentum, kinetic and contact stress at the points x, by brute force:
    every grain and both its mirror images against every point (O(N x grid)), and each
    branch's line integral by Simpson's rule on ``n_line`` points of the segment (its
    images included), not the closed form the package uses.

    Returns a dict of (len(x),) arrays: rho, p_x, k_xx (sum m v_x^2 psi - rho u^2),
    s_xx, s_yy, s_xy; 0 outside [x_lo, x_hi].
    """
    x = np.asarray(x, float)
    inside = (x >= x_lo) & (x <= x_hi)
    vx = vel[:, 0]
    # grains (N,) and their images at both walls, with the mirrored x velocity
    centres = [pos[:, 0], 2 * x_lo - pos[:, 0], 2 * x_hi - pos[:, 0]]
    speeds = [vx, 2 * u_lo - vx, -vx]
    rho = np.zeros(len(x))
    px = np.zeros(len(x))
    mvv = np.zeros(len(x))
    for b, w in zip(centres, speeds, strict=True):
        k = lucy(x[:, None] - b[None, :], cutoff)
        rho += k @ mass
        px += k @ (mass * w)
        mvv += k @ (mass * w * w)
    rho, px, mvv = rho / ly * inside, px / ly * inside, mvv / ly * inside
    u = np.divide(px, rho, out=np.zeros_like(px), where=rho > 0)
    s = np.linspace(0.0, 1.0, n_line)
    wts = np.ones(n_line)
    wts[1:-1:2], wts[2:-1:2] = 4.0, 2.0
    wts /= 3.0 * (n_line - 1)
    sxx, syy, sxy = np.zeros(len(x)), np.zeros(len(x)), np.zeros(len(x))
    for i, _j, r, f in cont:
        line = pos[i, 0] - r[0] + s * r[0]  # from the other end to grain i
        psi = (lucy(x[:, None] - line[None, :], cutoff)
               + lucy(x[:, None] - (2 * x_lo - line)[None, :], cutoff)
               + lucy(x[:, None] - (2 * x_hi - line)[None, :], cutoff)) @ wts
        sxx += f[0] * r[0] * psi
        syy += f[1] * r[1] * psi
        sxy += f[0] * r[1] * psi
    return {"rho": rho, "p_x": px, "k_xx": mvv - rho * u * u, "s_xx": sxx / ly * inside,
            "s_yy": syy / ly * inside, "s_xy": sxy / ly * inside}


def sphere_slab_volumes(x, radius, edges):
    """(N, bins) volume of each sphere between each pair of edges, one sphere and one
    bin at a time: the integral of the cross-section pi (R^2 - t^2) over the slab's
    part within [-R, R], pi [R^2 t - t^3 / 3] (the antiderivative, not the cap);
    the parts beyond the end edges count in the end bins."""
    inner = np.concatenate([[-np.inf], np.asarray(edges[1:-1], float), [np.inf]])
    out = np.zeros((len(x), len(edges) - 1))
    for i, (xi, r) in enumerate(zip(x, radius, strict=True)):
        for b in range(len(edges) - 1):
            lo, hi = max(inner[b] - xi, -r), min(inner[b + 1] - xi, r)
            if hi > lo:
                out[i, b] = np.pi * ((r * r * hi - hi**3 / 3) - (r * r * lo - lo**3 / 3))
    return out
