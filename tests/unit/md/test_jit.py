"""md/jit.py: the choice of build and the thread count."""

from __future__ import annotations

import numba
import numpy as np

from granshock_cli.md import jit


def _double(x, out):
    for i in numba.prange(x.shape[0]):
        out[i] = 2.0 * x[i]


def test_two_builds_of_one_source():
    k = jit.kernel(_double)
    assert k.serial is not k.parallel
    # distinct qualified names: the on-disk cache must not mix the two builds
    assert k.serial.py_func.__qualname__ != k.parallel.py_func.__qualname__
    x = np.arange(5.0)
    for build in (k.serial, k.parallel):
        out = np.zeros(5)
        build(x, out)
        assert np.array_equal(out, 2.0 * x)


def test_build_for_size():
    k = jit.kernel(_double)
    jit.set_threads(1)
    assert k.for_size(10**6) is k.serial
    if numba.config.NUMBA_NUM_THREADS >= 2:
        jit.set_threads(2)
        assert k.for_size(jit.PARALLEL_MIN) is k.parallel
        assert k.for_size(jit.PARALLEL_MIN - 1) is k.serial
    jit.set_threads(1)


def test_set_threads_clamps():
    top = numba.config.NUMBA_NUM_THREADS
    assert jit.set_threads(10**6) == top
    assert jit.set_threads(0) == 1
    assert jit.set_threads(None) == top
    jit.set_threads(1)
