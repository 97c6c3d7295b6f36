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

from granshock_cli.md.jit import PART_FLAGS, part_class, slot, tuple_length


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


def _geometry_slot(name, table, doc):
    return slot(name, table, doc, part_class(0), "a geometry of type")


dim = _geometry_slot("dim", {Plane: _dim2, Space: _dim3}, """\
D (a compile-time constant in compiled code).""")

row = _geometry_slot("row", {Plane: _row2, Space: _row3}, """\
Row i of an (N, D) array as a D-tuple.""")

zero = _geometry_slot("zero", {Plane: _zero2, Space: _zero3}, """\
The D-tuple of zeros.""")

separation = _geometry_slot("separation", {Plane: _separation2, Space: _separation3}, """\
p - pos[j] (p a D-tuple) with the minimum image in the periodic directions.

Valid for a periodic component below 1.5 periods, which holds for
coordinates wrapped into [0, L) at the last list build plus a drift below
the skin.""")

depth = _geometry_slot("depth", {Plane: _depth2, Space: _depth3}, """\
The z coordinate of grain i, 0 in 2D (the cell list's third index).""")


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


def _tuple_slot(name, table, doc, position):
    return slot(name, table, doc, tuple_length(position), "a tuple of length")


add = _tuple_slot("add", {2: _add2, 3: _add3}, "a + b, component by component.", 0)
sub = _tuple_slot("sub", {2: _sub2, 3: _sub3}, "a - b, component by component.", 0)
scale = _tuple_slot("scale", {2: _scale2, 3: _scale3},
                    "f a (the scalar on the left of each product).", 1)
times = _tuple_slot("times", {2: _times2, 3: _times3},
                    "a s (the scalar on the right of each product).", 0)
prod = _tuple_slot("prod", {2: _prod2, 3: _prod3},
                   "a_k b_k, component by component (an affine rescaling of the box).", 0)
norm2 = _tuple_slot("norm2", {2: _norm2_2, 3: _norm2_3}, "|a|^2, summed from x up.", 0)
dot = _tuple_slot("dot", {2: _dot2, 3: _dot3}, "a . b, summed from x up.", 0)
diag = _tuple_slot("diag", {2: _diag2, 3: _diag3},
                   "The diagonal of f a (x) a: (f a_x a_x, f a_y a_y, ...).", 1)
rel_dot = _tuple_slot("rel_dot", {2: _rel_dot2, 3: _rel_dot3}, """\
(arr[i] - arr[j]) . a, with a D-tuple (a relative velocity along a branch).""", 3)
with_x = _tuple_slot("with_x", {2: _with_x2, 3: _with_x3},
                     "a with its x component replaced by x.", 0)
put = _tuple_slot("put", {2: _put2, 3: _put3}, "arr[i] = a.", 2)
add_at = _tuple_slot("add_at", {2: _add_at2, 3: _add_at3}, "arr[i] += a.", 2)
sub_at = _tuple_slot("sub_at", {2: _sub_at2, 3: _sub_at3}, "arr[i] -= a.", 2)


def _is_none(t) -> bool:
    return isinstance(t, (types.NoneType, types.Omitted)) or t is None


# period's case is lz's type (None or a float), not a table key.

@overload(period, jit_options=PART_FLAGS)
def _period(ly, lz=None):
    if _is_none(lz):
        def plane(ly, lz=None):
            return Plane(ly=ly, half=0.5 * ly)
        return plane

    def space(ly, lz=None):
        return Space(ly=ly, lz=lz, half_y=0.5 * ly, half_z=0.5 * lz)
    return space
