"""Numba's on-disk cache of granshock's kernels lives in a folder named by md/'s sources,
so an update of md/ can reach no stale entry (a kernel inlining old code of another
file, or an index naming a type that is gone)."""

from __future__ import annotations

import shutil

import numba
import numpy as np

from granshock_cli.md import contact, jit_cache


def test_a_kernel_of_the_package_caches_under_the_digest_folder():
    contact.ContactLaw().pair_eps(np.array([0.5]), np.array([0.5]))  # compiles _pair_eps
    locator = contact._pair_eps._cache._impl.locator
    assert isinstance(locator, jit_cache.DigestLocator)
    path = locator.get_cache_path()
    assert path.endswith(jit_cache.FOLDER)
    # Numba's own choice, without the digest, is the folder a stale cache sits in
    assert locator._inner.get_cache_path() != path


def test_a_function_outside_the_package_keeps_numbas_own_locator():
    @numba.njit(cache=True)
    def outside(x):
        return x + 1.0

    assert outside(1.0) == 2.0
    assert not isinstance(outside._cache._impl.locator, jit_cache.DigestLocator)


def test_the_digest_follows_every_source_file_of_md(tmp_path):
    copy = tmp_path / "md"
    shutil.copytree(jit_cache.MD, copy, ignore=shutil.ignore_patterns("__pycache__"))
    assert jit_cache.sources_digest(copy) == jit_cache.DIGEST
    forces = copy / "forces.py"
    forces.write_text(forces.read_text() + "\n# an edit\n")
    assert jit_cache.sources_digest(copy) != jit_cache.DIGEST
    (copy / "forces.py").unlink()
    assert jit_cache.sources_digest(copy) != jit_cache.DIGEST
