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
