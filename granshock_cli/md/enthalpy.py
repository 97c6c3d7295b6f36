"""The enthalpy of a packing and its gradient in one pass, for line-search minimisers.

FIRE needs forces only; a line search (:mod:`granshock_cli.scenes.lbfgs`) needs the
energy too, at every trial point, with the forces and the box derivatives. The
force kernel of :mod:`granshock_cli.md.forces` has no energy, and adding one to
its hot loop would slow FIRE and MD; this serial kernel takes each listed pair
once (the scatter order of :func:`~granshock_cli.md.forces.scatter_chunk`) and
returns everything the minimiser judges by.

Coordinates are absolute, as in :mod:`granshock_cli.scenes.newton`: the left
wall at x = 0, the right wall at x = Lx, the pair separation d_y = y_i - y_j -
s Ly with s the nearest image (spheres: likewise z with Lz). So dU/dLx is minus
the right wall's force and dU/dLy = sum_pairs (f / r) s d_y (the image's overlap
falls as Ly grows). The image is found by rounding, not by one conditional
shift, so y and z need not be wrapped: the minimiser keeps its own unwrapped
iterate (a wrap in the middle of a line search would change the coordinates its
history was made in).
Units: lengths [d], forces [E* d^2], energies [E* d^3].
"""

from __future__ import annotations

import math

from granshock_cli.md.jit import serial
from granshock_cli.md.parts import normal_force


@serial
def evaluate(pos, radius, wall_eps, pairs, box, power, grad):
    """U, dU/dq and the contact statistics at ``pos`` ((N, D), y and z unwrapped).

    pairs: the half list's (start, index, eps) (see :class:`~granshock_cli.md.bundles.PairList`);
    box: (Lx, Ly, Lz) [d] (Lz unused for disks, D = 2); power: the
    :class:`~granshock_cli.md.parts.PowerLaw` part, whose force the contacts take
    (:func:`~granshock_cli.md.parts.normal_force`); the energy is fm delta times 1 /
    alpha, as this kernel always had it (:func:`~granshock_cli.md.parts.normal_energy`
    divides, which moved U by up to 3 ulp). grad ((N, D)): written with dU/dx_i
    (minus the net force on each grain). Returns (U, (W_xx, W_yy, W_zz), (dU/dLx,
    dU/dLy, dU/dLz), contacts (pairs + walls), sum of contact |f|, max |F_i|^2): W
    the contact virial (wall branches from the plane), as
    :meth:`~granshock_cli.md.system.System.compute_forces` has it; the z entries 0
    for disks.

    One source for both dimensions: for disks dz is 0, so every z term adds an
    exact zero (r2 + 0.0 is r2), and the 2D results keep the bits of the 2D-only
    kernel this replaced.
    """
    start, index, eps = pairs
    lx, ly, lz = box
    n = radius.shape[0]
    three = pos.shape[1] == 3
    grad[:] = 0.0
    u = wxx = wyy = wzz = dly = dlz = fsum = ncont = 0.0
    inv_a = 1.0 / power.alpha
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        zi = pos[i, 2] if three else 0.0
        ri = radius[i]
        gx = gy = gz = 0.0
        for k in range(start[i], start[i + 1]):
            j = index[k]
            dx = xi - pos[j, 0]
            dy = yi - pos[j, 1]
            s = math.floor(dy / ly + 0.5)
            dy -= s * ly
            dz = sz = 0.0
            if three:
                dz = zi - pos[j, 2]
                sz = math.floor(dz / lz + 0.5)
                dz -= sz * lz
            sr = ri + radius[j]
            r2 = dx * dx + dy * dy + dz * dz
            if r2 < sr * sr:
                r = math.sqrt(r2)
                d = sr - r
                fm = normal_force(power, eps[k], d)
                u += fm * d * inv_a
                f = fm / r
                wxx += f * dx * dx
                wyy += f * dy * dy
                dly += f * s * dy
                ncont += 1.0
                fsum += fm
                gx -= f * dx
                gy -= f * dy
                grad[j, 0] += f * dx
                grad[j, 1] += f * dy
                if three:
                    wzz += f * dz * dz
                    dlz += f * sz * dz
                    gz -= f * dz
                    grad[j, 2] += f * dz
        grad[i, 0] += gx
        grad[i, 1] += gy
        if three:
            grad[i, 2] += gz
    u, wxx, dlx, ncont, fsum = _add_walls(pos, radius, wall_eps, lx, power, grad,
                                          (u, wxx, ncont, fsum))
    return u, (wxx, wyy, wzz), (dlx, dly, dlz), ncont, fsum, _max_norm2(grad)


@serial
def _add_walls(pos, radius, wall_eps, lx, power, grad, sums):
    """The wall contacts (x = 0 and x = Lx) added to grad and to the running sums
    (U, W_xx, contacts, sum |f|) of :func:`evaluate`, in its order (so the sums keep
    their bits); returns (U, W_xx, dU/dLx, contacts, sum |f|)."""
    u, wxx, ncont, fsum = sums
    inv_a = 1.0 / power.alpha
    dlx = 0.0
    for i in range(radius.shape[0]):
        x = pos[i, 0]
        ri = radius[i]
        d = ri - x  # the left wall, x = 0
        if d > 0.0:
            fm = normal_force(power, wall_eps[i], d)
            u += fm * d * inv_a
            grad[i, 0] -= fm
            wxx += fm * x
            ncont += 1.0
            fsum += fm
        d = ri - (lx - x)
        if d > 0.0:
            fm = normal_force(power, wall_eps[i], d)
            u += fm * d * inv_a
            grad[i, 0] += fm
            wxx += fm * (lx - x)
            dlx -= fm
            ncont += 1.0
            fsum += fm
    return u, wxx, dlx, ncont, fsum


@serial
def _max_norm2(grad):
    """max_i |grad_i|^2 over the rows of grad ((N, D))."""
    three = grad.shape[1] == 3
    fmax2 = 0.0
    for i in range(grad.shape[0]):
        g2 = grad[i, 0] * grad[i, 0] + grad[i, 1] * grad[i, 1]
        if three:
            g2 += grad[i, 2] * grad[i, 2]
        fmax2 = max(fmax2, g2)
    return fmax2


@serial
def moved_beyond(z, ref_pos, periods, thr2):
    """True if a grain of ``z`` ((N, D), y and z unwrapped) is sqrt(thr2) or more
    from its position at the list build, y and z by the nearest image; periods:
    (Ly, Lz) [d] (Lz unused for disks)."""
    ly, lz = periods
    three = z.shape[1] == 3
    for i in range(ref_pos.shape[0]):
        dx = z[i, 0] - ref_pos[i, 0]
        dy = z[i, 1] - ref_pos[i, 1]
        dy -= ly * math.floor(dy / ly + 0.5)
        r2 = dx * dx + dy * dy
        if three:
            dz = z[i, 2] - ref_pos[i, 2]
            dz -= lz * math.floor(dz / lz + 0.5)
            r2 += dz * dz
        if r2 >= thr2:
            return True
    return False


@serial
def axpy_to(out, x, t, d):
    """out = x + t d (vectors)."""
    for k in range(out.shape[0]):
        out[k] = x[k] + t * d[k]


@serial
def dot(a, b):
    """a . b in four interleaved partial sums: one running sum cannot be
    vectorised without fastmath (which jit.py keeps off), and its add latency
    made the L-BFGS two-loop recursion cost more than an evaluation."""
    n = a.shape[0]
    s0 = s1 = s2 = s3 = 0.0
    m = n - n % 4
    for k in range(0, m, 4):
        s0 += a[k] * b[k]
        s1 += a[k + 1] * b[k + 1]
        s2 += a[k + 2] * b[k + 2]
        s3 += a[k + 3] * b[k + 3]
    for k in range(m, n):
        s0 += a[k] * b[k]
    return (s0 + s1) + (s2 + s3)


@serial
def axpy(y, a, x):
    """y += a x."""
    for k in range(y.shape[0]):
        y[k] += a * x[k]


@serial
def max_grain_step(d, n, dim):
    """The largest grain displacement |d_i| of a direction d (grains first, ``dim``
    entries a grain)."""
    m = 0.0
    for i in range(n):
        a = dim * i
        m2 = d[a] * d[a] + d[a + 1] * d[a + 1]
        if dim == 3:
            m2 += d[a + 2] * d[a + 2]
        m = max(m, m2)
    return math.sqrt(m)
