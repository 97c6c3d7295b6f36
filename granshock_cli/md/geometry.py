"""The box geometry shared by the kernels, in D = 2 or 3: walls in x, periodic in the rest.

The dimension is a compile-time part, as the contact parts are (md/parts.py):
the periodic geometry is :class:`Plane` (D = 2, period ly in y) or :class:`Space`
(D = 3, periods ly in y and lz in z), and each function below is compiled for the
type it is given (``numba.extending.overload``). The vector helpers take and
return a D-tuple (a ``UniTuple``) and are compiled for its length. Every
implementation is written out per D, so LLVM sees straight-line code of fixed
size (a loop over ``pos.shape[1]`` would not unroll, and would cost the 2D
kernels their speed); the 2D one performs the operations, in the order, of the
2D code written with scalars (dx, dy), so the 2D results keep their bits.

Arrays are (N, D) C-order, one row per grain. Units: lengths [d].
"""

from __future__ import annotations

from typing import NamedTuple

from numba import types
from numba.extending import overload

from granshock_cli.md.jit import PART_FLAGS


class Plane(NamedTuple):
    """D = 2: periodic in y. ly: the period [d]; half: ly / 2 [d]."""

    ly: float
    half: float


class Space(NamedTuple):
    """D = 3: periodic in y and z. ly, lz: the periods [d]; half_y, half_z: their halves."""

    ly: float
    lz: float
    half_y: float
    half_z: float


def period(ly, lz=None):
    """The geometry of periods ly and lz [d]: a :class:`Plane` if lz is None, else a
    :class:`Space` (in compiled code: chosen by lz's type, a bundle's None field)."""
    if lz is None:
        return Plane(ly=ly, half=0.5 * ly)
    return Space(ly=ly, lz=lz, half_y=0.5 * ly, half_z=0.5 * lz)


def _kind(geo):
    """Plane or Space, given the geometry or (in compiled code) its Numba type."""
    return getattr(geo, "instance_class", type(geo))


def dim_of(v) -> int:
    """D of a D-tuple, given the tuple or its Numba type (for the dispatch of an
    overload: a Python function, never called from compiled code)."""
    return len(v.types) if isinstance(v, types.BaseTuple) else len(v)


# The geometry: what depends on the periods.

def _dim2(geo):
    return 2


def _dim3(geo):
    return 3


def _row2(geo, arr, i):
    return arr[i, 0], arr[i, 1]


def _row3(geo, arr, i):
    return arr[i, 0], arr[i, 1], arr[i, 2]


def _zero2(geo):
    return 0.0, 0.0


def _zero3(geo):
    return 0.0, 0.0, 0.0


def _separation2(geo, p, pos, j):
    dx = p[0] - pos[j, 0]
    dy = p[1] - pos[j, 1]
    if dy > geo.half:
        dy -= geo.ly
    elif dy < -geo.half:
        dy += geo.ly
    return dx, dy


def _separation3(geo, p, pos, j):
    dx = p[0] - pos[j, 0]
    dy = p[1] - pos[j, 1]
    dz = p[2] - pos[j, 2]
    if dy > geo.half_y:
        dy -= geo.ly
    elif dy < -geo.half_y:
        dy += geo.ly
    if dz > geo.half_z:
        dz -= geo.lz
    elif dz < -geo.half_z:
        dz += geo.lz
    return dx, dy, dz


def _depth2(geo, pos, i):
    return 0.0


def _depth3(geo, pos, i):
    return pos[i, 2]


_DIM = {Plane: _dim2, Space: _dim3}
_ROW = {Plane: _row2, Space: _row3}
_ZERO = {Plane: _zero2, Space: _zero3}
_SEPARATION = {Plane: _separation2, Space: _separation3}
_DEPTH = {Plane: _depth2, Space: _depth3}


def dim(geo) -> int:
    """D (a compile-time constant in compiled code)."""
    return _DIM[_kind(geo)](geo)


def row(geo, arr, i):
    """Row i of an (N, D) array as a D-tuple."""
    return _ROW[_kind(geo)](geo, arr, i)


def zero(geo):
    """The D-tuple of zeros."""
    return _ZERO[_kind(geo)](geo)


def separation(geo, p, pos, j):
    """p - pos[j] (p a D-tuple) with the minimum image in the periodic directions.

    Valid for a periodic component below 1.5 periods, which holds for
    coordinates wrapped into [0, L) at the last list build plus a drift below
    the skin.
    """
    return _SEPARATION[_kind(geo)](geo, p, pos, j)


def depth(geo, pos, i):
    """The z coordinate of grain i, 0 in 2D (the cell list's third index)."""
    return _DEPTH[_kind(geo)](geo, pos, i)


# D-tuples: compiled for the tuple's length.

def _add2(a, b):
    return a[0] + b[0], a[1] + b[1]


def _add3(a, b):
    return a[0] + b[0], a[1] + b[1], a[2] + b[2]


def _sub2(a, b):
    return a[0] - b[0], a[1] - b[1]


def _sub3(a, b):
    return a[0] - b[0], a[1] - b[1], a[2] - b[2]


def _scale2(f, a):
    return f * a[0], f * a[1]


def _scale3(f, a):
    return f * a[0], f * a[1], f * a[2]


def _times2(a, s):
    return a[0] * s, a[1] * s


def _times3(a, s):
    return a[0] * s, a[1] * s, a[2] * s


def _prod2(a, b):
    return a[0] * b[0], a[1] * b[1]


def _prod3(a, b):
    return a[0] * b[0], a[1] * b[1], a[2] * b[2]


def _norm2_2(a):
    return a[0] * a[0] + a[1] * a[1]


def _norm2_3(a):
    return a[0] * a[0] + a[1] * a[1] + a[2] * a[2]


def _dot2(a, b):
    return a[0] * b[0] + a[1] * b[1]


def _dot3(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _diag2(f, a):
    return f * a[0] * a[0], f * a[1] * a[1]


def _diag3(f, a):
    return f * a[0] * a[0], f * a[1] * a[1], f * a[2] * a[2]


def _rel_dot2(arr, i, j, a):
    return (arr[i, 0] - arr[j, 0]) * a[0] + (arr[i, 1] - arr[j, 1]) * a[1]


def _rel_dot3(arr, i, j, a):
    return ((arr[i, 0] - arr[j, 0]) * a[0] + (arr[i, 1] - arr[j, 1]) * a[1]
            + (arr[i, 2] - arr[j, 2]) * a[2])


def _with_x2(a, x):
    return x, a[1]


def _with_x3(a, x):
    return x, a[1], a[2]


def _put2(arr, i, a):
    arr[i, 0] = a[0]
    arr[i, 1] = a[1]


def _put3(arr, i, a):
    arr[i, 0] = a[0]
    arr[i, 1] = a[1]
    arr[i, 2] = a[2]


def _add_at2(arr, i, a):
    arr[i, 0] += a[0]
    arr[i, 1] += a[1]


def _add_at3(arr, i, a):
    arr[i, 0] += a[0]
    arr[i, 1] += a[1]
    arr[i, 2] += a[2]


def _sub_at2(arr, i, a):
    arr[i, 0] -= a[0]
    arr[i, 1] -= a[1]


def _sub_at3(arr, i, a):
    arr[i, 0] -= a[0]
    arr[i, 1] -= a[1]
    arr[i, 2] -= a[2]


_ADD = {2: _add2, 3: _add3}
_SUB = {2: _sub2, 3: _sub3}
_SCALE = {2: _scale2, 3: _scale3}
_TIMES = {2: _times2, 3: _times3}
_PROD = {2: _prod2, 3: _prod3}
_NORM2 = {2: _norm2_2, 3: _norm2_3}
_DOT = {2: _dot2, 3: _dot3}
_DIAG = {2: _diag2, 3: _diag3}
_REL_DOT = {2: _rel_dot2, 3: _rel_dot3}
_WITH_X = {2: _with_x2, 3: _with_x3}
_PUT = {2: _put2, 3: _put3}
_ADD_AT = {2: _add_at2, 3: _add_at3}
_SUB_AT = {2: _sub_at2, 3: _sub_at3}


def add(a, b):
    """a + b, component by component."""
    return _ADD[dim_of(a)](a, b)


def sub(a, b):
    """a - b, component by component."""
    return _SUB[dim_of(a)](a, b)


def scale(f, a):
    """f a (the scalar on the left of each product)."""
    return _SCALE[dim_of(a)](f, a)


def times(a, s):
    """a s (the scalar on the right of each product)."""
    return _TIMES[dim_of(a)](a, s)


def prod(a, b):
    """a_k b_k, component by component (an affine rescaling of the box)."""
    return _PROD[dim_of(a)](a, b)


def norm2(a):
    """|a|^2, summed from x up."""
    return _NORM2[dim_of(a)](a)


def dot(a, b):
    """a . b, summed from x up."""
    return _DOT[dim_of(a)](a, b)


def diag(f, a):
    """The diagonal of f a (x) a: (f a_x a_x, f a_y a_y, ...)."""
    return _DIAG[dim_of(a)](f, a)


def rel_dot(arr, i, j, a):
    """(arr[i] - arr[j]) . a, with a D-tuple (a relative velocity along a branch)."""
    return _REL_DOT[dim_of(a)](arr, i, j, a)


def with_x(a, x):
    """a with its x component replaced by x."""
    return _WITH_X[dim_of(a)](a, x)


def put(arr, i, a):
    """arr[i] = a."""
    _PUT[dim_of(a)](arr, i, a)


def add_at(arr, i, a):
    """arr[i] += a."""
    _ADD_AT[dim_of(a)](arr, i, a)


def sub_at(arr, i, a):
    """arr[i] -= a."""
    _SUB_AT[dim_of(a)](arr, i, a)


def _is_none(t) -> bool:
    return isinstance(t, (types.NoneType, types.Omitted)) or t is None


# Each function compiled for its geometry's type or its tuple's length; not
# inline="always", for the reason of md/parts.py (LLVM inlines them all the same).

@overload(period, jit_options=PART_FLAGS)
def _period(ly, lz=None):
    if _is_none(lz):
        def plane(ly, lz=None):
            return Plane(ly=ly, half=0.5 * ly)
        return plane

    def space(ly, lz=None):
        return Space(ly=ly, lz=lz, half_y=0.5 * ly, half_z=0.5 * lz)
    return space


@overload(dim, jit_options=PART_FLAGS)
def _dim_impl(geo):
    return _DIM[_kind(geo)]


@overload(row, jit_options=PART_FLAGS)
def _row(geo, arr, i):
    return _ROW[_kind(geo)]


@overload(zero, jit_options=PART_FLAGS)
def _zero(geo):
    return _ZERO[_kind(geo)]


@overload(separation, jit_options=PART_FLAGS)
def _separation(geo, p, pos, j):
    return _SEPARATION[_kind(geo)]


@overload(depth, jit_options=PART_FLAGS)
def _depth(geo, pos, i):
    return _DEPTH[_kind(geo)]


@overload(add, jit_options=PART_FLAGS)
def _add(a, b):
    return _ADD[dim_of(a)]


@overload(sub, jit_options=PART_FLAGS)
def _sub(a, b):
    return _SUB[dim_of(a)]


@overload(scale, jit_options=PART_FLAGS)
def _scale(f, a):
    return _SCALE[dim_of(a)]


@overload(times, jit_options=PART_FLAGS)
def _times(a, s):
    return _TIMES[dim_of(a)]


@overload(prod, jit_options=PART_FLAGS)
def _prod(a, b):
    return _PROD[dim_of(a)]


@overload(norm2, jit_options=PART_FLAGS)
def _norm2(a):
    return _NORM2[dim_of(a)]


@overload(dot, jit_options=PART_FLAGS)
def _dot(a, b):
    return _DOT[dim_of(a)]


@overload(diag, jit_options=PART_FLAGS)
def _diag(f, a):
    return _DIAG[dim_of(a)]


@overload(rel_dot, jit_options=PART_FLAGS)
def _rel_dot(arr, i, j, a):
    return _REL_DOT[dim_of(a)]


@overload(with_x, jit_options=PART_FLAGS)
def _with_x(a, x):
    return _WITH_X[dim_of(a)]


@overload(put, jit_options=PART_FLAGS)
def _put(arr, i, a):
    return _PUT[dim_of(a)]


@overload(add_at, jit_options=PART_FLAGS)
def _add_at(arr, i, a):
    return _ADD_AT[dim_of(a)]


@overload(sub_at, jit_options=PART_FLAGS)
def _sub_at(arr, i, a):
    return _SUB_AT[dim_of(a)]
