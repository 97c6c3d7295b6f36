"""The one place where Numba compilation flags are set.

Every kernel in :mod:`granshock_cli.md` is compiled through :func:`kernel`, which
returns a serial and a parallel build of the same Python source. Both builds
perform the same floating-point operations in the same order (reductions go
through fixed-size chunks, see :data:`CHUNK`), so results do not depend on the
number of threads; the serial build exists because a parallel region costs a
few microseconds to enter, which dominates for small systems.

``fastmath`` stays off: it would let LLVM reassociate sums and break both the
thread-count independence and bit-identical restarts.

The on-disk cache of a kernel holds the machine code of everything it calls
or inlines, but is invalidated only by a change to the kernel's own file
(Numba does not track callees in other modules): after editing, say,
``forces.py`` alone, ``integrate``'s cached Verlet kernel would run the old
forces. :mod:`granshock_cli.md.jit_cache` keeps the cache in a folder named
by a digest of md/'s sources, so any edit of md/ starts a fresh cache.
``GRANSHOCK_NO_JIT_CACHE=1`` turns the cache off.
"""

from __future__ import annotations

import inspect
import os
import types
from collections.abc import Callable
from dataclasses import dataclass

import numba
from numba.core.errors import TypingError
from numba.extending import overload

from granshock_cli.md import jit_cache

jit_cache.install()  # before the first decorator: every kernel's cache under md/'s digest

# Fixed reduction granularity (particles per chunk). Partial sums are formed per
# chunk and then added in chunk order, so the total is independent of threads.
CHUNK = 512

_CACHE = os.environ.get("GRANSHOCK_NO_JIT_CACHE", "") == ""
_FLAGS = {"cache": _CACHE, "fastmath": False, "nogil": True, "error_model": "numpy"}

PART_FLAGS = {k: _FLAGS[k] for k in ("fastmath", "error_model")}
"""The flags of the contact parts' implementations (``overload(jit_options=...)``,
:mod:`granshock_cli.md.parts`): the kernels' arithmetic flags (the numpy error
model: a division is not guarded by a ZeroDivisionError test)."""

inline = numba.njit(inline="always", **_FLAGS)
"""Decorator for small device functions inlined into the kernels."""

serial = numba.njit(**_FLAGS)
"""Decorator for helper kernels that are never parallel (e.g. list builds)."""

loop_body = numba.njit(**_FLAGS)
"""Decorator for the per-chunk functions called inside ``prange`` loops.

They take the named bundles of :mod:`granshock_cli.md.bundles` and are called,
not inlined: inlined into a parallel loop, a write through an array that is a
namedtuple field (``g.force[i, 0] = f``) is dropped by the parfor dead-code
elimination, whose alias analysis does not follow attribute access (numba
issue 5872, still so in numba 0.68: the parallel forces came out zero). One
call per chunk of :data:`CHUNK` grains costs nothing measurable (a Verlet
step at N = 10^4: 0.36 ms before and after).
"""


# Below this many particles a parallel region costs more than it saves
# (measured on 2 cores, see benchmarks/); the serial build is used instead.
PARALLEL_MIN = int(os.environ.get("GRANSHOCK_PARALLEL_MIN", "4096"))


@dataclass(frozen=True)
class Kernel:
    """A serial and a parallel build of one kernel with identical arithmetic."""

    serial: Callable
    parallel: Callable

    def for_size(self, n: int) -> Callable:
        """The build to use for ``n`` particles with the current thread count."""
        if numba.get_num_threads() > 1 and n >= PARALLEL_MIN:
            return self.parallel
        return self.serial


def _renamed(fn: Callable, suffix: str) -> Callable:
    """A copy of ``fn`` under another qualified name.

    Numba's on-disk cache is keyed by the function's qualified name and
    signature, not by the ``parallel`` flag: two builds of one function would
    share (and overwrite) one cache entry, and the serial dispatcher could load
    the parallel machine code.
    """
    clone = types.FunctionType(fn.__code__, fn.__globals__, fn.__name__ + suffix,
                               fn.__defaults__, fn.__closure__)
    clone.__qualname__ = fn.__qualname__ + suffix
    clone.__module__ = fn.__module__
    clone.__doc__ = fn.__doc__
    return clone


def kernel(fn: Callable) -> Kernel:
    """Compile ``fn`` (which may use ``numba.prange``) serially and in parallel."""
    return Kernel(
        numba.njit(**_FLAGS)(_renamed(fn, "_serial")),
        numba.njit(parallel=True, **_FLAGS)(_renamed(fn, "_parallel")),
    )


def set_threads(n: int | None) -> int:
    """Set the Numba thread count (None: all cores Numba sees). Returns it.

    When the first call of a process asks for several threads, OpenMP threads
    are bound to cores (unless the user set OMP_PROC_BIND): unbound, the two
    threads of a FIRE iteration were measured to share a core often enough to
    make 2 threads slower than 1 at N = 4096 (338 vs 204 us per iteration;
    bound: 144 us). Single-thread processes (sweep workers) stay unbound, or
    they would all be pinned to the first core.
    """
    top = numba.config.NUMBA_NUM_THREADS
    n = top if n is None else max(1, min(int(n), top))
    if n > 1 and not _state["launched"]:
        os.environ.setdefault("OMP_PROC_BIND", "true")
        os.environ.setdefault("OMP_PLACES", "cores")
    _state["launched"] = True
    numba.set_num_threads(n)
    return n


_state = {"launched": False}


# Functions compiled per part: one Python source per case, picked by a key of the
# arguments' types when a kernel is compiled.

def slot(name: str, table: dict, doc: str, key: Callable, noun: str = "a part of type"):
    """The function ``name``: a Python function calling the implementation
    ``table`` holds for ``key(args)``, and the Numba overload that compiles that
    implementation for the arguments' types, so a kernel holds the code of its
    case only (a contact part, a dimension). ``key`` maps the arguments, values
    in Python and Numba types when compiling, to a table key (see
    :func:`part_class`, :func:`tuple_length`). Every implementation takes the
    same parameters; a key the table lacks is refused, in Python (TypeError)
    and in compiled code (a TypingError), naming the function, ``noun`` and
    the key."""
    sig = inspect.signature(next(iter(table.values())))
    for impl in table.values():
        if inspect.signature(impl) != sig:
            raise TypeError(f"{name}: {impl.__name__}{inspect.signature(impl)} does not "
                            f"take the parameters {sig} of the other implementations")

    def pick(args, error):
        case = key(args)
        if case not in table:
            known = ", ".join(_label(k) for k in table)
            raise error(f"{name}: no implementation for {noun} {_label(case)} (known: {known})")
        return table[case]

    def dispatch(*args):
        return pick(args, TypeError)(*args)

    def typer(*args):  # args: Numba types
        return pick(args, TypingError)

    dispatch.__name__ = dispatch.__qualname__ = name
    dispatch.__doc__ = doc
    dispatch.__signature__ = typer.__signature__ = sig  # Numba matches typer's to the impl's
    # not inline="always": inlined at the Numba IR level, such an overload made Numba
    # drop a later array write of chain_forces (numba 0.68). LLVM inlines these
    # one-liners all the same.
    overload(dispatch, jit_options=PART_FLAGS)(typer)
    return dispatch


def _label(case) -> str:
    return getattr(case, "__name__", str(case))


def part_class(position: int = 0) -> Callable:
    """A :func:`slot` key: the class of argument ``position`` (a NamedTuple part),
    from the value or its Numba type (a Numba type that is no NamedTuple: itself)."""
    def key(args):
        arg = args[position]
        if isinstance(arg, numba.types.Type):
            return getattr(arg, "instance_class", arg)
        return type(arg)
    return key


def tuple_length(position: int, item: int | None = None) -> Callable:
    """A :func:`slot` key: the length D of the tuple argument ``position`` (or of its
    element ``item``), from the tuple or its Numba type (not a tuple: its type)."""
    def key(args):
        arg = args[position] if item is None else args[position][item]
        if isinstance(arg, numba.types.BaseTuple):
            return len(arg.types)
        if isinstance(arg, tuple):
            return len(arg)
        return arg if isinstance(arg, numba.types.Type) else type(arg)
    return key
