"""Where granshock's kernels keep Numba's on-disk cache: a folder per version of md/.

Numba stamps a cached kernel with its own file's content only, but the machine
code holds everything the kernel inlines from other files. So after an update
that changes md/forces.py alone, a kernel of md/integrate.py or
analysis/coarse.py would load the old forces from its cache; and an update that
removes a type the cached signatures name (md.bundles.ElasticLaw, gone with the
contact parts) made every such kernel fail to load its index (Numba unpickles
the index before it compares the stamp: "Can't get attribute 'ElasticLaw'").
Kernels call into md/ only (the layers: md/ imports nothing above it), so a
digest of md/'s sources in the cache folder's name, beside Numba's own stamp
of the kernel's file, makes every stale entry unreachable. Old folders are
left behind (tens of MB each); ``make clean-cache`` removes them.

Installed once, by :mod:`granshock_cli.md.jit`, in front of Numba's own
locators; it serves only functions defined in granshock_cli's files and
defers to the first of Numba's locators that works (NUMBA_CACHE_DIR, the
source tree's __pycache__, the user-wide cache) for where the folder lives.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba.core import caching

# the names of numba 0.68 (CacheImpl) and of the releases before it (_CacheImpl)
_IMPL = getattr(caching, "CacheImpl", None) or caching._CacheImpl
_LOCATOR = getattr(caching, "CacheLocator", None) or caching._CacheLocator

PACKAGE = Path(__file__).resolve().parents[1]
MD = Path(__file__).resolve().parent


def sources_digest(folder: Path = MD) -> str:
    """16 hex digits of sha256 over every .py file under ``folder``, names and contents."""
    h = hashlib.sha256()
    for path in sorted(folder.rglob("*.py")):
        h.update(path.relative_to(folder).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:16]


DIGEST = sources_digest()
FOLDER = f"granshock-{DIGEST}"


def in_package(py_file: str) -> bool:
    """Whether ``py_file`` is one of granshock_cli's own files."""
    try:
        return Path(py_file).resolve().is_relative_to(PACKAGE)
    except OSError:
        return False


class DigestLocator(_LOCATOR):
    """Numba's locator for a granshock function, with :data:`FOLDER` appended to its path."""

    def __init__(self, inner):
        self._inner = inner
        self._path = os.path.join(inner.get_cache_path(), FOLDER)

    def get_cache_path(self):
        return self._path

    def get_source_stamp(self):
        return self._inner.get_source_stamp()

    def get_disambiguator(self):
        return self._inner.get_disambiguator()

    @classmethod
    def from_function(cls, py_func, py_file):
        if not in_package(py_file):
            return None
        for base in NUMBA_LOCATORS:
            inner = base.from_function(py_func, py_file)
            if inner is None:
                continue
            self = cls(inner)
            try:
                self.ensure_cache_path()
            except OSError:
                continue
            return self
        return None


NUMBA_LOCATORS = [c for c in _IMPL._locator_classes if c is not DigestLocator]


def install() -> None:
    """Put :class:`DigestLocator` first among Numba's locators (once)."""
    classes = _IMPL._locator_classes
    if DigestLocator not in classes:
        classes.insert(0, DigestLocator)
