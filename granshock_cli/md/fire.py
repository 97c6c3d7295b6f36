"""FIRE 2.0 energy / enthalpy minimisation (Guenole et al., Comput. Mater. Sci.
175, 109584, 2020), semi-implicit Euler variant, optionally with the box
lengths as degrees of freedom.

With a target pressure P_t the minimised function is the enthalpy
H = U + P_t Lx Ly. The box degrees of freedom are e_a = c ln(L_a / L_a0)
(``c`` = :attr:`FireParams.cell_factor` * sqrt(N), so that the box mode is as
stiff as a particle mode); their generalised forces are
(W_aa - P_t A) / c, with W the contact virial. Changing e_a rescales the
positions affinely about the origin (the left wall stays at x = 0). At the
minimum every grain is force-balanced and sigma_xx = sigma_yy = P_t, which is
how the packing protocol gets isotropic stress at a set pressure.

Pseudocode of one iteration (all vectors include the box)::

    P = F . v
    if P > 0: after N_delay such steps grow dt (<= dt_max), shrink alpha
    else:     shrink dt (>= dt_min, not during the first N_delay steps),
              alpha = alpha_start, x -= dt/2 v, v = 0
    v += dt F;  v = (1 - alpha) v + alpha |v| F / |F|;  x += dt v
    F = F(x);  converged if max|F_i| <= force_tol * <|f_contact|> and,
               with a box, |sigma_aa - P_t| <= pressure_tol * P_t
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from granshock_cli.md.forces import (
    A_FSUM,
    A_NCONTACT,
    A_WXX,
    A_WYY,
    column_forces,
    n_chunks,
    row_chunk,
)
from granshock_cli.md.jit import CHUNK, inline, kernel
from granshock_cli.md.system import Box, System

CONVERGED, REBUILD, MAX_ITER, STALLED = 0, 1, 2, 3

# float state
S_DT, S_ALPHA, S_EX, S_EY, S_VEX, S_VEY, S_P, S_F2, S_V2, S_FMAX2, S_WXX, S_WYY, S_FMEAN = range(13)
# int state
I_NPOS, I_NNEG, I_IT = range(3)
# parameters
(P_DTMAX, P_DTMIN, P_FINC, P_FDEC, P_ASTART, P_FA, P_NDELAY, P_NNEGMAX, P_DMAX, P_FTOL,
 P_PTOL, P_PT, P_BOX, P_CF, P_ITMAX, P_EMAX) = range(16)


@dataclass(frozen=True)
class FireParams:
    """FIRE 2.0 parameters; times in units of sqrt(m/k) of the target contacts.

    force_tol: converged when max |F_i| <= force_tol * mean contact force.
    pressure_tol: with a box, converged when |sigma_aa - P_t| <= pressure_tol * P_t.
    dt_start, dt_max, dt_min: FIRE time steps as multiples of ``dt_unit`` (set
        by the caller from the contact stiffness at the target overlap).
    max_step: cap on a grain's displacement per iteration [d] (guards the first
        iterations from random positions, where overlaps are huge).
    max_strain: cap on the box strain per iteration.
    """

    force_tol: float = 1e-9
    pressure_tol: float = 1e-4
    max_iter: int = 2_000_000
    dt_start: float = 0.1
    dt_max: float = 1.0
    dt_min: float = 0.002
    n_delay: int = 20
    n_neg_max: int = 2000
    f_inc: float = 1.1
    f_dec: float = 0.5
    alpha_start: float = 0.25
    f_alpha: float = 0.99
    max_step: float = 0.05
    max_strain: float = 1e-3
    cell_factor: float = 1.0


@dataclass
class FireResult:
    converged: bool
    status: str
    iterations: int
    force_residual: float  # max |F_i| / mean contact force
    max_force: float
    mean_contact_force: float
    pressure: float | None
    sigma_xx: float
    sigma_yy: float
    n_builds: int


@inline
def _box_step(fs, ie, iv, fe, dt, c1, c2, reset, lim):
    """FIRE update of one box coordinate; returns its (capped) change."""
    ve = fs[iv]
    shift = 0.0
    if reset:
        shift = -0.5 * dt * ve
        ve = 0.0
    ve = c1 * (ve + dt * fe) + c2 * fe
    step = min(max(shift + dt * ve, -lim), lim)
    fs[iv] = ve
    fs[ie] += step
    return step


def _fire(pos, vel, force, radius, wall_eps, n, start, index, eps, tr_start, tr_slot, ref_pos,
          skin, ref_ly, box, prm, fs, fi, start_mid, am1, law, pair_force, acc, red,
          flags):
    nch = (n + CHUNK - 1) // CHUNK
    box_mode = int(prm[P_BOX])
    cf = prm[P_CF]
    p_t = prm[P_PT]
    mid = start_mid
    while True:
        if not mid:
            dt = fs[S_DT]
            a = fs[S_ALPHA]
            it = fi[I_IT]
            reset = False
            if fs[S_P] > 0.0:
                fi[I_NPOS] += 1
                fi[I_NNEG] = 0
                if fi[I_NPOS] > prm[P_NDELAY]:
                    dt = min(dt * prm[P_FINC], prm[P_DTMAX])
                    a *= prm[P_FA]
            else:
                fi[I_NPOS] = 0
                fi[I_NNEG] += 1
                if fi[I_NNEG] > prm[P_NNEGMAX]:
                    return STALLED
                if it >= prm[P_NDELAY]:
                    if dt * prm[P_FDEC] >= prm[P_DTMIN]:
                        dt *= prm[P_FDEC]
                    a = prm[P_ASTART]
                reset = True
            fs[S_DT] = dt
            fs[S_ALPHA] = a
            f2 = fs[S_F2]
            # |v + dt F|^2 from the reductions, without another pass over the grains
            v2 = dt * dt * f2 if reset else fs[S_V2] + 2.0 * dt * fs[S_P] + dt * dt * f2
            c1 = 1.0 - a
            c2 = a * math.sqrt(max(v2, 0.0) / f2) if f2 > 0.0 else 0.0
            sx = 1.0
            sy = 1.0
            if box_mode > 0:
                area = box[0] * box[1]
                if box_mode == 1:
                    fex = (fs[S_WXX] - p_t * area) / cf
                    fey = (fs[S_WYY] - p_t * area) / cf
                else:
                    fex = (0.5 * (fs[S_WXX] + fs[S_WYY]) - p_t * area) / cf
                    fey = fex
                lim = prm[P_EMAX] * cf
                sx = math.exp(_box_step(fs, S_EX, S_VEX, fex, dt, c1, c2, reset, lim) / cf)
                sy = math.exp(_box_step(fs, S_EY, S_VEY, fey, dt, c1, c2, reset, lim) / cf)
            new_lx = box[0] * sx
            new_ly = box[1] * sy
            room = skin - abs(new_ly - ref_ly)
            thr = 0.25 * room * room if room > 0.0 else -1.0
            dmax = prm[P_DMAX]
            for ch in numba.prange(nch):
                flags[ch] = 0
                for j in range(ch * CHUNK, min(n, (ch + 1) * CHUNK)):
                    vx = vel[j, 0]
                    vy = vel[j, 1]
                    x = pos[j, 0]
                    y = pos[j, 1]
                    if reset:
                        x -= 0.5 * dt * vx
                        y -= 0.5 * dt * vy
                        vx = 0.0
                        vy = 0.0
                    vx = c1 * (vx + dt * force[j, 0]) + c2 * force[j, 0]
                    vy = c1 * (vy + dt * force[j, 1]) + c2 * force[j, 1]
                    sp2 = dt * dt * (vx * vx + vy * vy)
                    if sp2 > dmax * dmax:
                        sp = math.sqrt(sp2)
                        vx *= dmax / sp
                        vy *= dmax / sp
                    x = (x + dt * vx) * sx
                    y = (y + dt * vy) * sy
                    vel[j, 0] = vx
                    vel[j, 1] = vy
                    pos[j, 0] = x
                    pos[j, 1] = y
                    ddx = x - ref_pos[j, 0]
                    ddy = y - ref_pos[j, 1]
                    if ddx * ddx + ddy * ddy >= thr:
                        flags[ch] = 1
            box[0] = new_lx
            box[1] = new_ly
            fi[I_IT] += 1
            rebuild = False
            for ch in range(nch):
                if flags[ch] != 0:
                    rebuild = True
            if rebuild:
                return REBUILD
        mid = False
        ly = box[1]
        for ch in numba.prange(nch):
            row_chunk(ch * CHUNK, min(n, (ch + 1) * CHUNK), pos, vel, radius, start, index, eps,
                      wall_eps, ly, 0.0, box[0], 0.0, am1, law, 0.0, True, pair_force, force,
                      acc[ch])
        for ch in numba.prange(nch):
            # sums in registers, one store per chunk: rows of red share cache lines
            fv = 0.0
            f2c = 0.0
            v2c = 0.0
            fm2 = 0.0
            for j in range(ch * CHUNK, min(n, (ch + 1) * CHUNK)):
                column_forces(j, tr_start, tr_slot, pair_force, force)
                fx = force[j, 0]
                fy = force[j, 1]
                fv += fx * vel[j, 0] + fy * vel[j, 1]
                ff = fx * fx + fy * fy
                f2c += ff
                v2c += vel[j, 0] * vel[j, 0] + vel[j, 1] * vel[j, 1]
                fm2 = max(fm2, ff)
            red[ch, 0] = fv
            red[ch, 1] = f2c
            red[ch, 2] = v2c
            red[ch, 3] = fm2
        p = 0.0
        f2 = 0.0
        v2 = 0.0
        fmax2 = 0.0
        wxx = 0.0
        wyy = 0.0
        ncont = 0.0
        fsum = 0.0
        for ch in range(nch):
            p += red[ch, 0]
            f2 += red[ch, 1]
            v2 += red[ch, 2]
            fmax2 = max(fmax2, red[ch, 3])
            wxx += acc[ch, A_WXX]
            wyy += acc[ch, A_WYY]
            ncont += acc[ch, A_NCONTACT]
            fsum += acc[ch, A_FSUM]
        area = box[0] * box[1]
        box_ok = True
        if box_mode > 0:
            if box_mode == 1:
                fex = (wxx - p_t * area) / cf
                fey = (wyy - p_t * area) / cf
            else:
                fex = (0.5 * (wxx + wyy) - p_t * area) / cf
                fey = fex
            p += fex * fs[S_VEX] + fey * fs[S_VEY]
            f2 += fex * fex + fey * fey
            v2 += fs[S_VEX] ** 2 + fs[S_VEY] ** 2
            tol = prm[P_PTOL] * p_t
            if box_mode == 1:
                box_ok = abs(wxx / area - p_t) <= tol and abs(wyy / area - p_t) <= tol
            else:
                box_ok = abs(0.5 * (wxx + wyy) / area - p_t) <= tol
        fmean = fsum / ncont if ncont > 0 else 0.0
        fs[S_P] = p
        fs[S_F2] = f2
        fs[S_V2] = v2
        fs[S_FMAX2] = fmax2
        fs[S_WXX] = wxx
        fs[S_WYY] = wyy
        fs[S_FMEAN] = fmean
        if box_ok and fmean > 0.0 and math.sqrt(fmax2) <= prm[P_FTOL] * fmean:
            return CONVERGED
        if fi[I_IT] >= prm[P_ITMAX]:
            return MAX_ITER


fire_kernel = kernel(_fire)


def minimize(
    system: System,
    params: FireParams,
    dt_unit: float,
    target_pressure: float | None = None,
    box_mode: str = "independent",
    progress=None,
    report_every: int = 5000,
) -> FireResult:
    """Minimise the energy (fixed box) or the enthalpy at ``target_pressure``.

    ``system.box.x_lo`` must be 0 (positions are rescaled about the origin).
    Velocities are zeroed at the start and at the end. ``progress(it, result)``
    is called every ``report_every`` iterations. Raises nothing on failure: the
    caller inspects :attr:`FireResult.converged`.
    """
    if system.box.x_lo != 0.0:
        raise ValueError("FIRE box relaxation needs the left wall at x = 0")
    n = system.n
    modes = {"fixed": 0, "independent": 1, "isotropic": 2}
    mode = modes[box_mode] if target_pressure is not None else 0
    box = np.array([system.box.x_hi, system.box.ly])
    prm = np.array([
        params.dt_max * dt_unit, params.dt_min * dt_unit, params.f_inc, params.f_dec,
        params.alpha_start, params.f_alpha, params.n_delay, params.n_neg_max, params.max_step,
        params.force_tol, params.pressure_tol, target_pressure or 0.0, mode,
        params.cell_factor * math.sqrt(n), 0, params.max_strain,
    ])
    fs = np.zeros(13)
    fs[S_DT] = params.dt_start * dt_unit
    fs[S_ALPHA] = params.alpha_start
    fi = np.zeros(3, dtype=np.int64)
    system.vel[:] = 0.0
    red = np.zeros((n_chunks(n), 4))
    flags = np.zeros(n_chunks(n), dtype=np.int64)
    system.ensure_list()
    mid = True
    status = MAX_ITER
    next_report = report_every
    while True:
        prm[P_ITMAX] = min(params.max_iter, next_report)
        nl = system.nl
        status = fire_kernel.for_size(n)(
            system.pos, system.vel, system.force, system.radius, system.wall_eps, n,
            nl.start, nl.index, nl.eps, nl.tr_start, nl.tr_slot, nl.ref_pos, nl.skin,
            nl.ref_ly, box, prm, fs, fi, mid, system.law.alpha - 1.0, system.law.law,
            system.pair_force, system.acc, red, flags,
        )
        system.box = Box(0.0, float(box[0]), float(box[1]))
        if status == REBUILD:
            system.rebuild()
            mid = True
            continue
        mid = False
        if status == MAX_ITER and fi[I_IT] < params.max_iter:
            next_report += report_every
            if progress is not None:
                progress(int(fi[I_IT]), _result(system, fs, fi, status, target_pressure))
            continue
        break
    system.vel[:] = 0.0
    return _result(system, fs, fi, status, target_pressure)


def _result(system, fs, fi, status, target_pressure) -> FireResult:
    area = system.box.area
    fmax = math.sqrt(fs[S_FMAX2])
    fmean = fs[S_FMEAN]
    sxx = fs[S_WXX] / area
    syy = fs[S_WYY] / area
    return FireResult(
        converged=status == CONVERGED,
        status={CONVERGED: "converged", MAX_ITER: "max_iter", STALLED: "stalled"}[status],
        iterations=int(fi[I_IT]),
        force_residual=fmax / fmean if fmean > 0 else math.inf,
        max_force=fmax,
        mean_contact_force=fmean,
        pressure=0.5 * (sxx + syy),
        sigma_xx=sxx,
        sigma_yy=syy,
        n_builds=system.nl.n_builds,
    )
