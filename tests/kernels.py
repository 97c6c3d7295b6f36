"""Say which CPU kernels this process runs, and fail if they are not the ones asked
for (make test-portable runs it before each of its passes).

    OPENBLAS_CORETYPE=Sandybridge python -m tests.kernels

A pass of make test-portable under a kernel it did not get would prove nothing:
OPENBLAS_CORETYPE acts only on an OpenBLAS built with DYNAMIC_ARCH (numpy's and
scipy's wheels are), NPY_DISABLE_CPU_FEATURES only on features numpy dispatches
to, NUMBA_CPU_NAME only if Numba reads it. See docs/reproducibility.md.
"""

from __future__ import annotations

import os
import sys


def main() -> int:
    import numba
    import numpy as np
    import scipy.sparse.linalg  # noqa: F401  (loads scipy's OpenBLAS)
    from numpy._core._multiarray_umath import __cpu_features__
    from threadpoolctl import threadpool_info

    problems = []
    blas = [(i["filepath"].rsplit("/", 1)[-1], i.get("architecture") or "?")
            for i in threadpool_info() if i.get("internal_api") == "openblas"]
    want = os.environ.get("OPENBLAS_CORETYPE")
    if want and (not blas or any(arch.lower() != want.lower() for _, arch in blas)):
        problems.append(f"OPENBLAS_CORETYPE={want} but the kernels are {blas}")
    disabled = os.environ.get("NPY_DISABLE_CPU_FEATURES", "").split()
    on = [f for f in disabled if __cpu_features__.get(f)]
    if on:
        problems.append(f"NPY_DISABLE_CPU_FEATURES lists {on}, still enabled")
    cpu = os.environ.get("NUMBA_CPU_NAME")
    if cpu and cpu != numba.config.CPU_NAME:
        problems.append(f"NUMBA_CPU_NAME={cpu} but Numba targets {numba.config.CPU_NAME}")
    print(f"kernels: OpenBLAS {blas}; numpy {np.__version__} dispatch "
          f"{'without ' + ' '.join(disabled) if disabled else 'native'}; Numba CPU "
          f"{numba.config.CPU_NAME or 'host'}")
    for p in problems:
        print(f"tests.kernels: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
