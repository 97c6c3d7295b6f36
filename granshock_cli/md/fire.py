"""FIRE 2.0 energy / enthalpy minimisation (Guenole et al., Comput. Mater. Sci.
175, 109584, 2020), semi-implicit Euler variant, optionally with the box
lengths as degrees of freedom.

With a target pressure P_t the minimised function is the enthalpy
H = U + P_t V, V = Lx Ly (Lx Ly Lz for spheres in 3D: the box's ``lz``, None in
2D, picks the kernel's dimension when Numba compiles it, as for the force
kernels). The box degrees of freedom are e_a = c ln(L_a / L_a0)
(``c`` = :attr:`FireParams.cell_factor` * sqrt(N), so that the box mode is as
stiff as a particle mode); their generalised forces are
(W_aa - P_t V) / c, with W the contact virial. Changing e_a rescales the
positions affinely about the origin (the left wall stays at x = 0). At the
minimum every grain is force-balanced and sigma_xx = sigma_yy (= sigma_zz) = P_t, which is
how the packing protocol gets isotropic stress at a set pressure.

Pseudocode of one iteration (all vectors include the box)::

    P = F . v
    if P > 0: after N_delay such steps grow dt (<= dt_max), shrink alpha
    else:     shrink dt (>= dt_min, not during the first N_delay steps),
              alpha = alpha_start, x -= dt/2 v, v = 0
    v += dt F;  v = (1 - alpha) v + alpha |v| F / |F|;  x += dt v
              (ABC-FIRE, FireParams.abc: after a downhill step the mix is also
              divided by 1 - (1 - alpha)^k, k steps since the last reset)
    F = F(x);  converged if max|F_i| <= force_tol * <|f_contact|> and,
               with a box, |sigma_aa - P_t| <= pressure_tol * P_t
    every stall_window iterations once the best residual (in units of the
               tolerances) is within stall_near of them: no progress if it
               has not fallen by stall_factor since the last window's end

A run that makes no progress (or goes uphill n_neg_max times in a row) is
restarted by :func:`minimize` from where it is, with fresh (zero) velocities
and a smaller dt_max, at most ``max_restarts`` times; what is then left is the
caller's to judge (:attr:`FireResult.excess`).

In the kernel these are :func:`_adapt` (dt, alpha, the reset), :func:`_mixing`
(the velocity mix), :func:`_strain_box` and :func:`_move` (the update of the
box and the grains), :func:`_rows`, :func:`_columns` and :func:`_gather` (the
forces and the reductions) and :func:`_check` (the convergence test).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba
import numpy as np
from numba import types
from numba.extending import overload

from granshock_cli.md.bundles import Law, Walls, law_terms
from granshock_cli.md.forces import (
    A_FSUM,
    A_NCONTACT,
    A_WXX,
    A_WYY,
    A_WZZ,
    any_set,
    column_first,
    n_chunks,
    row_chunk,
)
from granshock_cli.md.geometry import (
    add,
    dot,
    norm2,
    period,
    prod,
    put,
    row,
    scale,
    sub,
    times,
    zero,
)
from granshock_cli.md.jit import CHUNK, inline, kernel, loop_body, slot
from granshock_cli.md.parts import NoDamping
from granshock_cli.md.system import Box, System

CONVERGED, REBUILD, MAX_ITER, STALLED, NO_PROGRESS = 0, 1, 2, 3, 4
STATUS_NAMES = {CONVERGED: "converged", MAX_ITER: "max_iter", STALLED: "stalled",
                NO_PROGRESS: "no_progress"}
_RUNNING = -1  # not a status the kernel returns: the iteration goes on

BOX_MODES = {"fixed": 0, "independent": 1, "isotropic": 2}
_INDEPENDENT = BOX_MODES["independent"]

STATE = np.dtype([
    ("dt", np.float64),  # current FIRE time step [t]
    ("alpha", np.float64),  # current mixing parameter
    ("ex", np.float64), ("ey", np.float64),  # box coordinates c ln(L_a / L_a0)
    ("vex", np.float64), ("vey", np.float64),  # their velocities
    ("power", np.float64),  # P = F . v after the last force evaluation (box included)
    ("f2", np.float64), ("v2", np.float64),  # |F|^2 and |v|^2 (box included)
    ("fmax2", np.float64),  # largest grain |F_i|^2 [E*^2 d^4]
    ("wxx", np.float64), ("wyy", np.float64),  # contact virial [E* d^3]
    ("fmean", np.float64),  # mean contact force [E* d^2]
    ("lx", np.float64), ("ly", np.float64),  # box lengths [d] (left wall at x = 0)
    ("n_pos", np.int64), ("n_neg", np.int64),  # consecutive steps with P > 0, P <= 0
    ("it", np.int64),  # iterations done
    ("it0", np.int64),  # iteration of the last (re)start: FIRE's N_delay counts from it
    ("best", np.float64),  # smallest residual so far, in units of the tolerances (excess)
    ("win_best", np.float64),  # ``best`` at the end of the last stall window
    ("win_it", np.int64),  # iteration at which that window ended
    ("excess", np.float64),  # the residual of the last force evaluation, in those units
    ("it_up", np.int64),  # iterations done at the last uphill step or (re)start (ABC-FIRE)
    ("ez", np.float64), ("vez", np.float64),  # 3D: the z box coordinate and its velocity
    ("wzz", np.float64),  # 3D: contact virial W_zz [E* d^3]
    ("lz", np.float64),  # 3D: box length in z [d]
], align=True)
"""The mutable state of a minimisation: one record, kept between kernel calls."""

REDUCTION = np.dtype([("power", np.float64), ("f2", np.float64), ("v2", np.float64),
                      ("fmax2", np.float64)], align=True)
"""Per-chunk sums of F . v, |F|^2, |v|^2 and the largest |F_i|^2 over the grains."""


class Controls(NamedTuple):
    """:class:`FireParams` as the kernel takes them, times already in [t].

    box_mode: 0 fixed box, 1 independent box lengths, 2 isotropic (one scale).
    cell: c = cell_factor * sqrt(N), the scale of the box coordinates.
    p_target: target pressure P_t [E*]. max_iter: the kernel returns MAX_ITER
    when the iteration count reaches it.
    """

    dt_max: float
    dt_min: float
    f_inc: float
    f_dec: float
    alpha_start: float
    f_alpha: float
    n_delay: int
    n_neg_max: int
    max_step: float
    force_tol: float
    pressure_tol: float
    p_target: float
    box_mode: int
    cell: float
    max_iter: int
    max_strain: float
    stall_window: int
    stall_factor: float
    stall_near: float


# Iterations of a stall window and the distance from the tolerances, in units
# of them, from which windows are judged (FireParams.stall_window, stall_near).
# Measured with the detector off on the slowest packings of make fig5 (delta0 =
# 1e-5, N = 10^4, seeds 1-3, and seeds 1-2 with push_off_skin 0.5; 315k to 862k
# FIRE iterations each; benchmarks/results/pack_fig5.json): in the minimisations
# at the final force tolerance the best residual stayed flat (no halving) for at
# most 19k iterations within 10x of it, so a 200k window (10x that) leaves them
# as they were; the stall that motivated it (1.5x the tolerance for 5e6 iterations)
# is inside and ends within about four windows (3 restarts). The overlap hunt at
# its loose 1e-5 tolerance stayed flat for up to 92k iterations within 10x and
# 421k within 30x and converged by itself: the packer judges stalls only at the
# final tolerance (scenes/disordered.py Relaxer.stall_tol).
STALL_WINDOW = 200_000
STALL_NEAR = 10.0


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
    stall_window, stall_factor, stall_near: no progress (a stall) when the
        best residual, in units of the tolerances, has not fallen below
        stall_factor x its value of stall_window iterations before; judged
        only once that best is within stall_near of the tolerances (the
        window starts there; farther out a plateau is the packing rearranging,
        which ends by itself, measured); stall_window 0: no stall detection.
    max_restarts, restart_dt_factor: a stall restarts FIRE with zero
        velocities and dt_max (and dt_start) times restart_dt_factor, at most
        max_restarts times.
    abc: ABC-FIRE (:class:`BiasCorrected`): the velocity mix divided by
        1 - (1 - alpha)^k, k the steps since the last uphill step, and the box
        velocities capped like the grains' (``max_step``, ``max_strain``).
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
    stall_window: int = STALL_WINDOW
    stall_factor: float = 0.5
    stall_near: float = STALL_NEAR
    max_restarts: int = 3
    restart_dt_factor: float = 0.5
    abc: bool = False


class PlainMix(NamedTuple):
    """FIRE 2.0's velocity mix (the default). A type of its own, as
    :class:`BiasCorrected`, so that the kernel is compiled without the ABC-FIRE
    code (see :func:`bias_corrected`), as parts.NoDamping drops the dashpot."""

    abc: bool


class BiasCorrected(NamedTuple):
    """ABC-FIRE (Echeverri Restrepo & Andric, Comput. Mater. Sci. 218, 111978,
    2023; LAMMPS ``min_modify abcfire yes``): FIRE 2.0 with the mix
    v <- (1 - alpha) v + alpha |v| F / |F| divided by 1 - (1 - alpha)^k, k the
    steps since the last uphill step (the mix as a moving average of the
    force direction started from zero at the reset, bias-corrected as in
    Adam), and the velocities capped: a grain's by ``max_step`` per step (as
    in plain FIRE), the box's by ``max_strain`` per step."""

    abc: bool


def bias_corrected(mix) -> bool:
    """Whether the kernel applies ABC-FIRE's correction; in compiled code the
    constant answer of the argument's type."""
    return isinstance(mix, BiasCorrected)


@overload(bias_corrected)
def _bias_corrected(mix):
    if isinstance(mix, types.BaseNamedTuple) and mix.instance_class is BiasCorrected:
        return lambda mix: True
    return lambda mix: False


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
    restarts: int = 0  # restarts after a stall
    # max(force residual / force_tol, relative stress error / pressure_tol) at the end
    # (<= 1 when converged; what a caller judges a stalled state by) and the smallest seen
    excess: float = math.inf
    best_excess: float = math.inf
    sigma_zz: float | None = None  # 3D only


@inline
def _adapt(st, prm):
    """FIRE 2.0's control of dt and alpha from the power of the last step.

    Returns (stalled, reset): ``stalled`` after n_neg_max uphill steps in a
    row; ``reset`` when the last step went uphill (P <= 0), so the state is
    moved back by half a step and the velocities are zeroed.
    """
    dt = st.dt
    a = st.alpha
    if st.power > 0.0:
        st.n_pos += 1
        st.n_neg = 0
        if st.n_pos > prm.n_delay:
            dt = min(dt * prm.f_inc, prm.dt_max)
            a *= prm.f_alpha
        reset = False
    else:
        st.n_pos = 0
        st.n_neg += 1
        if st.n_neg > prm.n_neg_max:
            return True, True
        if st.it - st.it0 >= prm.n_delay:
            if dt * prm.f_dec >= prm.dt_min:
                dt *= prm.f_dec
            a = prm.alpha_start
        reset = True
    st.dt = dt
    st.alpha = a
    return False, reset


@inline
def _mixing(st, reset):
    """(c1, c2) of the FIRE velocity mix v <- c1 (v + dt F) + c2 F.

    c2 = alpha |v + dt F| / |F|, with |v + dt F|^2 formed from the reductions
    of the last pass instead of another pass over the grains.
    """
    dt = st.dt
    f2 = st.f2
    v2 = dt * dt * f2 if reset else st.v2 + 2.0 * dt * st.power + dt * dt * f2
    c1 = 1.0 - st.alpha
    c2 = st.alpha * math.sqrt(max(v2, 0.0) / f2) if f2 > 0.0 else 0.0
    return c1, c2


@inline
def _bias_correction(st, c1, c2):
    """ABC-FIRE's (c1, c2) on a downhill step: both over 1 - (1 - alpha)^k, k >= 1
    the steps since the last uphill one (on which the mix is v = dt F whatever
    alpha, so it is left as it is)."""
    k = st.it - st.it_up
    b = 1.0 - (1.0 - st.alpha) ** k
    if b <= 0.0:  # alpha below the rounding of 1: nothing to correct
        return c1, c2
    return c1 / b, c2 / b


@inline
def _box_forces(wxx, wyy, area, prm):
    """Generalised forces (W_aa - P_t A) / c on the two box coordinates."""
    if prm.box_mode == _INDEPENDENT:
        return (wxx - prm.p_target * area) / prm.cell, (wyy - prm.p_target * area) / prm.cell
    fe = (0.5 * (wxx + wyy) - prm.p_target * area) / prm.cell
    return fe, fe


@inline
def _box_forces3(w, volume, prm):
    """3D: generalised forces (W_aa - P_t V) / c on the three box coordinates, w =
    (W_xx, W_yy, W_zz)."""
    p_v = prm.p_target * volume
    if prm.box_mode == _INDEPENDENT:
        return (w[0] - p_v) / prm.cell, (w[1] - p_v) / prm.cell, (w[2] - p_v) / prm.cell
    fe = ((w[0] + w[1] + w[2]) / 3.0 - p_v) / prm.cell
    return fe, fe, fe


@inline
def _box_step(ve, fe, dt, c1, c2, reset, lim, cap):
    """FIRE update of one box coordinate; returns (its velocity, its capped change).
    With ``cap`` (ABC-FIRE) the velocity itself is capped at lim / dt, as a
    grain's is at max_step / dt: a bias-corrected step would otherwise keep an
    oversized box velocity for the next step."""
    shift = 0.0
    if reset:
        shift = -0.5 * dt * ve
        ve = 0.0
    ve = c1 * (ve + dt * fe) + c2 * fe
    if cap:
        vlim = lim / dt
        ve = min(max(ve, -vlim), vlim)
    return ve, min(max(shift + dt * ve, -lim), lim)


def _strain_box2(st, prm, c1, c2, reset, cap, lz):
    if prm.box_mode == 0:
        return 1.0, 1.0
    cf = prm.cell
    fex, fey = _box_forces(st.wxx, st.wyy, st.lx * st.ly, prm)
    lim = prm.max_strain * cf
    st.vex, step_x = _box_step(st.vex, fex, st.dt, c1, c2, reset, lim, cap)
    st.ex += step_x
    st.vey, step_y = _box_step(st.vey, fey, st.dt, c1, c2, reset, lim, cap)
    st.ey += step_y
    return math.exp(step_x / cf), math.exp(step_y / cf)


def _strain_box3(st, prm, c1, c2, reset, cap, lz):
    if prm.box_mode == 0:
        return 1.0, 1.0, 1.0
    cf = prm.cell
    fex, fey, fez = _box_forces3((st.wxx, st.wyy, st.wzz), st.lx * st.ly * st.lz, prm)
    lim = prm.max_strain * cf
    st.vex, step_x = _box_step(st.vex, fex, st.dt, c1, c2, reset, lim, cap)
    st.ex += step_x
    st.vey, step_y = _box_step(st.vey, fey, st.dt, c1, c2, reset, lim, cap)
    st.ey += step_y
    st.vez, step_z = _box_step(st.vez, fez, st.dt, c1, c2, reset, lim, cap)
    st.ez += step_z
    return math.exp(step_x / cf), math.exp(step_y / cf), math.exp(step_z / cf)


def _box_check2(st, prm, lz):
    area = st.lx * st.ly
    wxx = st.wxx
    wyy = st.wyy
    fex, fey = _box_forces(wxx, wyy, area, prm)
    st.power += fex * st.vex + fey * st.vey
    st.f2 += fex * fex + fey * fey
    st.v2 += st.vex ** 2 + st.vey ** 2
    p_t = prm.p_target
    tol = prm.pressure_tol * p_t
    if prm.box_mode == _INDEPENDENT:
        err = max(abs(wxx / area - p_t), abs(wyy / area - p_t))
        box_ok = abs(wxx / area - p_t) <= tol and abs(wyy / area - p_t) <= tol
    else:
        err = abs(0.5 * (wxx + wyy) / area - p_t)
        box_ok = err <= tol
    return box_ok, err / tol


def _box_check3(st, prm, lz):
    vol = st.lx * st.ly * st.lz
    w = (st.wxx, st.wyy, st.wzz)
    fex, fey, fez = _box_forces3(w, vol, prm)
    st.power += fex * st.vex + fey * st.vey + fez * st.vez
    st.f2 += fex * fex + fey * fey + fez * fez
    st.v2 += st.vex ** 2 + st.vey ** 2 + st.vez ** 2
    p_t = prm.p_target
    tol = prm.pressure_tol * p_t
    if prm.box_mode == _INDEPENDENT:
        err = max(abs(w[0] / vol - p_t), abs(w[1] / vol - p_t), abs(w[2] / vol - p_t))
    else:
        err = abs((w[0] + w[1] + w[2]) / 3.0 / vol - p_t)
    return err <= tol, err / tol


def _lz_none(st, ref_lz):
    return None


def _lz_of(st, ref_lz):
    return st.lz


def _no_room(new_lz, ref_lz):
    return 0.0


def _room_z(new_lz, ref_lz):
    return abs(new_lz - ref_lz)


def _scale_none(lz, strain):
    return lz


def _scale_lz(lz, strain):
    return lz * strain[2]


def _three(lz) -> bool:
    """Whether ``lz`` (a value or its Numba type) is a 3D box's period."""
    return not (lz is None or isinstance(lz, (types.NoneType, types.Omitted)))


def _by_lz(position: int):
    """A slot key: whether argument ``position`` is a 3D box's period (see :func:`_three`)."""
    return lambda args: _three(args[position])


def _box_slot(name, table, doc, position):
    return slot(name, table, doc, _by_lz(position), "a 3D box (lz given):")


_strain_box = _box_slot("_strain_box", {False: _strain_box2, True: _strain_box3}, """\
Move the box coordinates; returns the scale factors (s_x, s_y[, s_z]) of the
step (``lz``: the box's period in z, None in 2D, picks the dimension).""", 6)

_box_check = _box_slot("_box_check", {False: _box_check2, True: _box_check3}, """\
Add the box degrees of freedom to the power and the sums; returns (the
stress within pressure_tol of P_t, the stress error in units of it).""", 2)

_lz_now = _box_slot("_lz_now", {False: _lz_none, True: _lz_of}, """\
The box's current period in z (None in 2D, from ``ref_lz``'s type).""", 1)

_lz_room = _box_slot("_lz_room", {False: _no_room, True: _room_z}, """\
|Lz - Lz_ref|, the part of the skin the z period has used (0 in 2D).""", 1)

_lz_scaled = _box_slot("_lz_scaled", {False: _scale_none, True: _scale_lz}, """\
lz times the step's z scale (None stays None).""", 0)


def _set_lz(st, lz):
    """st.lz = lz in 3D; nothing in 2D."""
    if lz is not None:
        st.lz = lz


@overload(_set_lz)
def _set_lz_impl(st, lz):
    if _three(lz):
        def store(st, lz):
            st.lz = lz
        return store
    return lambda st, lz: None


@loop_body
def _move(lo, hi, g, ref_pos, step, strain, limits, geo):
    """The FIRE velocity and position update of grains [lo, hi): ``step`` = (dt,
    c1, c2, reset) of :func:`_mixing`, the affine box rescaling ``strain`` =
    (sx, sy[, sz]), ``limits`` = (dmax, thr): a step is capped at dmax [d]; ``geo``:
    the geometry (md/geometry.py, its type the dimension). Returns 1 if a grain
    moved by sqrt(thr) or more since the list build."""
    dt, c1, c2, reset = step
    dmax, thr = limits
    pos, vel, force = g.pos, g.vel, g.force  # once, outside the loop: see forces.row_chunk
    flag = 0
    for j in range(lo, hi):
        v = row(geo, vel, j)
        x = row(geo, pos, j)
        if reset:
            x = sub(x, scale(0.5 * dt, v))
            v = zero(geo)
        f = row(geo, force, j)
        v = add(scale(c1, add(v, scale(dt, f))), scale(c2, f))
        sp2 = dt * dt * norm2(v)
        if sp2 > dmax * dmax:
            sp = math.sqrt(sp2)
            v = times(v, dmax / sp)
        x = prod(add(x, scale(dt, v)), strain)
        put(vel, j, v)
        put(pos, j, x)
        if norm2(sub(x, row(geo, ref_pos, j))) >= thr:
            flag = 1
    return flag


@loop_body
def _rows(lo, hi, g, pl, box, normal, acc):
    """The row pass of grains [lo, hi) in the FIRE box ``box`` = (lx, ly, lz) (lz
    None in 2D), with contact statistics.

    The walls and the law (the normal part, NoDamping: there is no dashpot code
    at all) are built here, as literals inside the parallel loop's body, so
    that LLVM drops the piston terms.
    """
    elastic = Law(normal=normal, damping=NoDamping())
    lx, ly, lz = box
    # lz given: Numba's constructor of a namedtuple leaves a default field out (0.68)
    walls = Walls(x_lo=0.0, x_hi=lx, u_lo=0.0, ly=ly, lz=lz)
    row_chunk(lo, hi, g, pl, walls, elastic, True, acc)


@loop_body
def _columns(lo, hi, g, pl, red, geo):
    """The column pass of grains [lo, hi) and the chunk's sums into ``red``; ``geo``:
    the geometry (md/geometry.py, its type the dimension).

    Sums stay in registers with one store per chunk: rows of ``red`` share
    cache lines between threads.
    """
    vel, force = g.vel, g.force  # once, outside the loop: see forces.row_chunk
    tr_start, tr_slot, pair_force = pl.tr_start, pl.tr_slot, pl.pair_force
    fv = 0.0
    f2 = 0.0
    v2 = 0.0
    fm2 = 0.0
    for j in range(lo, hi):
        column_first(j, tr_start, tr_slot, pair_force, force, geo)
        f = row(geo, force, j)
        v = row(geo, vel, j)
        fv += dot(f, v)
        ff = norm2(f)
        f2 += ff
        v2 += norm2(v)
        fm2 = max(fm2, ff)
    red.power = fv
    red.f2 = f2
    red.v2 = v2
    red.fmax2 = fm2


@inline
def _gather(st, acc, red, nch):
    """Add the chunks' sums in chunk order into the state (grains only);
    returns (contacts, sum of contact |f|)."""
    p = 0.0
    f2 = 0.0
    v2 = 0.0
    fmax2 = 0.0
    wxx = 0.0
    wyy = 0.0
    wzz = 0.0
    ncont = 0.0
    fsum = 0.0
    for ch in range(nch):
        p += red[ch].power
        f2 += red[ch].f2
        v2 += red[ch].v2
        fmax2 = max(fmax2, red[ch].fmax2)
        wxx += acc[ch, A_WXX]
        wyy += acc[ch, A_WYY]
        wzz += acc[ch, A_WZZ]  # 0 in 2D
        ncont += acc[ch, A_NCONTACT]
        fsum += acc[ch, A_FSUM]
    st.power = p
    st.f2 = f2
    st.v2 = v2
    st.fmax2 = fmax2
    st.wxx = wxx
    st.wyy = wyy
    st.wzz = wzz
    return ncont, fsum


@inline
def _progress(st, prm, excess):
    """Keep the best excess; at the end of a stall window, NO_PROGRESS if it has
    not fallen by stall_factor over the window, else _RUNNING; windows start
    once the best is within stall_near. Reads and writes only its own fields: a
    run that does not stall is not changed by it."""
    if excess < st.best:
        st.best = excess
    if st.best > prm.stall_near:
        st.win_best = st.best
        st.win_it = st.it
        return _RUNNING
    if prm.stall_window > 0 and st.it - st.win_it >= prm.stall_window:
        if st.best > prm.stall_factor * st.win_best:
            return NO_PROGRESS
        st.win_best = st.best
        st.win_it = st.it
    return _RUNNING


@inline
def _check(st, prm, ncont, fsum, lz):
    """Add the box degrees of freedom to the sums and test convergence and progress
    (``lz``: None in 2D, see :func:`_strain_box`).

    Returns CONVERGED, NO_PROGRESS, MAX_ITER or _RUNNING.
    """
    box_ok = True
    p_excess = 0.0
    if prm.box_mode > 0:
        box_ok, p_excess = _box_check(st, prm, lz)
    fmean = fsum / ncont if ncont > 0 else 0.0
    st.fmean = fmean
    f_excess = math.sqrt(st.fmax2) / (prm.force_tol * fmean) if fmean > 0.0 else math.inf
    st.excess = max(f_excess, p_excess)
    if box_ok and fmean > 0.0 and math.sqrt(st.fmax2) <= prm.force_tol * fmean:
        return CONVERGED
    if _progress(st, prm, st.excess) == NO_PROGRESS:
        return NO_PROGRESS
    if st.it >= prm.max_iter:
        return MAX_ITER
    return _RUNNING


def _fire(g, pl, start, prm, state, normal, scratch, mix):
    """FIRE iterations (module docstring) until a status other than running.

    g (Grains), pl (PairList): see :mod:`granshock_cli.md.bundles`; normal: the
    law's normal part (md/parts.py; FIRE minimises the energy, there is no damping);
    start = (skin, ref_ly, ref_lz, start_mid): the neighbour list's skin and periods
    at its build [d] (ref_lz None in 2D: its type picks the dimension), and whether
    the forces are stale (after a list rebuild: evaluate them before the next step);
    prm (Controls); state ((1,) STATE): updated in place; scratch = (acc, red,
    flags): per-chunk scratch ((n_chunks, ACC_WIDTH) float64, (n_chunks,)
    REDUCTION, int64); mix
    (PlainMix or BiasCorrected): FIRE 2.0 or ABC-FIRE, by type (compiled apart).
    """
    skin, ref_ly, ref_lz, start_mid = start
    acc, red, flags = scratch
    n = g.radius.shape[0]
    nch = (n + CHUNK - 1) // CHUNK
    st = state[0]
    mid = start_mid
    while True:
        if not mid:
            stalled, reset = _adapt(st, prm)
            if stalled:
                return STALLED
            c1, c2 = _mixing(st, reset)
            abc = bias_corrected(mix)
            if abc:
                if reset:
                    st.it_up = st.it
                else:
                    c1, c2 = _bias_correction(st, c1, c2)
            strain = _strain_box(st, prm, c1, c2, reset, abc, ref_lz)
            dt = st.dt
            new_ly = st.ly * strain[1]
            new_lz = _lz_scaled(_lz_now(st, ref_lz), strain)
            room = skin - abs(new_ly - ref_ly) - _lz_room(new_lz, ref_lz)
            thr = 0.25 * room * room if room > 0.0 else -1.0
            step, limits = (dt, c1, c2, reset), (prm.max_step, thr)
            for ch in numba.prange(nch):
                lo = ch * CHUNK
                # the geometry's type is all _move reads of it
                flags[ch] = _move(lo, min(n, lo + CHUNK), g, pl.ref_pos, step, strain, limits,
                                  period(new_ly, ref_lz))
            st.lx = st.lx * strain[0]
            st.ly = new_ly
            _set_lz(st, new_lz)
            st.it += 1
            if any_set(flags, nch):
                return REBUILD
        mid = False
        box = (st.lx, st.ly, _lz_now(st, ref_lz))
        for ch in numba.prange(nch):
            _rows(ch * CHUNK, min(n, (ch + 1) * CHUNK), g, pl, box, normal, acc[ch])
        for ch in numba.prange(nch):
            _columns(ch * CHUNK, min(n, (ch + 1) * CHUNK), g, pl, red[ch],
                     period(box[1], box[2]))
        ncont, fsum = _gather(st, acc, red, nch)
        status = _check(st, prm, ncont, fsum, ref_lz)
        if status != _RUNNING:
            return status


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
    is called every ``report_every`` iterations. A stall (no progress over
    ``params.stall_window`` iterations, or n_neg_max uphill steps in a row) is
    restarted from the current positions with zero velocities and a smaller
    dt_max, at most ``params.max_restarts`` times. Raises nothing on failure:
    the caller inspects :attr:`FireResult.converged` and ``excess``.
    """
    if system.box.x_lo != 0.0:
        raise ValueError("FIRE box relaxation needs the left wall at x = 0")
    n = system.n
    mode = BOX_MODES[box_mode] if target_pressure is not None else 0
    prm = Controls(
        dt_max=params.dt_max * dt_unit, dt_min=params.dt_min * dt_unit,
        f_inc=float(params.f_inc), f_dec=float(params.f_dec),
        alpha_start=float(params.alpha_start), f_alpha=float(params.f_alpha),
        n_delay=int(params.n_delay), n_neg_max=int(params.n_neg_max),
        max_step=float(params.max_step), force_tol=float(params.force_tol),
        pressure_tol=float(params.pressure_tol), p_target=float(target_pressure or 0.0),
        box_mode=mode, cell=params.cell_factor * math.sqrt(n), max_iter=0,
        max_strain=float(params.max_strain), stall_window=int(params.stall_window),
        stall_factor=float(params.stall_factor), stall_near=float(params.stall_near),
    )
    state = np.zeros(1, dtype=STATE)
    st = state[0]
    st["dt"] = params.dt_start * dt_unit
    st["alpha"] = params.alpha_start
    st["lx"] = system.box.x_hi
    st["ly"] = system.box.ly
    three = system.box.lz is not None
    if three:
        st["lz"] = system.box.lz
    st["best"] = st["win_best"] = math.inf
    system.vel[:] = 0.0
    mix = BiasCorrected(abc=True) if params.abc else PlainMix(abc=False)
    red = np.zeros(n_chunks(n), dtype=REDUCTION)
    flags = np.zeros(n_chunks(n), dtype=np.int64)
    system.ensure_list()
    mid = True
    status = MAX_ITER
    restarts = 0
    next_report = report_every
    while True:
        prm = prm._replace(max_iter=int(min(params.max_iter, next_report)))
        status = fire_kernel.for_size(n)(
            system.grains(), system.pair_list(gather=True),
            (system.nl.skin, system.nl.ref_ly, system.nl.ref_lz, mid), prm, state,
            law_terms(system.law).normal, (system.acc, red, flags), mix,
        )
        system.box = Box(0.0, float(st["lx"]), float(st["ly"]),
                         float(st["lz"]) if three else None)
        if status == REBUILD:
            system.rebuild()
            mid = True
            continue
        mid = False
        if status in (STALLED, NO_PROGRESS) and restarts < params.max_restarts:
            restarts += 1
            prm = _restart(system, st, prm, params, dt_unit, restarts)
            mid = True  # the power and the mix of the next step from zero velocities
            continue
        if status == MAX_ITER and st["it"] < params.max_iter:
            next_report += report_every
            if progress is not None:
                progress(int(st["it"]), _result(system, st, status, restarts))
            continue
        break
    system.vel[:] = 0.0
    return _result(system, st, status, restarts)


def _restart(system, st, prm: Controls, params: FireParams, dt_unit: float,
             restarts: int) -> Controls:
    """A fresh FIRE start from the current positions: zero velocities (grains and
    box), alpha_start, the N_delay count from now, and dt_max, dt_start (and
    dt_min, so that dt_min < dt_max) times restart_dt_factor^restarts. A stall
    just above a tight tolerance is FIRE overshooting in a stiff mode: a shorter
    step resolves it. The stall window starts again."""
    scale = params.restart_dt_factor ** restarts
    system.vel[:] = 0.0
    st["vex"] = st["vey"] = st["vez"] = 0.0
    st["alpha"] = params.alpha_start
    st["dt"] = params.dt_start * dt_unit * scale
    st["n_pos"] = st["n_neg"] = 0
    st["it0"] = st["win_it"] = st["it_up"] = st["it"]
    st["win_best"] = st["best"]
    return prm._replace(dt_max=params.dt_max * dt_unit * scale,
                        dt_min=min(params.dt_min, params.dt_max * scale) * dt_unit)


def _result(system, st, status, restarts: int = 0) -> FireResult:
    volume = system.box.volume
    fmax = math.sqrt(st["fmax2"])
    fmean = float(st["fmean"])
    sxx = st["wxx"] / volume
    syy = st["wyy"] / volume
    szz = None if system.box.lz is None else float(st["wzz"] / volume)
    return FireResult(
        converged=status == CONVERGED,
        status=STATUS_NAMES[status],
        iterations=int(st["it"]),
        force_residual=fmax / fmean if fmean > 0 else math.inf,
        max_force=fmax,
        mean_contact_force=fmean,
        pressure=float(0.5 * (sxx + syy)) if szz is None else float((sxx + syy + szz) / 3.0),
        sigma_xx=float(sxx),
        sigma_yy=float(syy),
        n_builds=system.nl.n_builds,
        restarts=restarts,
        excess=float(st["excess"]),
        best_excess=float(st["best"]),
        sigma_zz=szz,
    )
