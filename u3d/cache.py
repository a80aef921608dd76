"""Where numba keeps the compiled u3d kernels: one directory per version of the u3d sources.

numba's own cache keys a kernel on the file that defines it, so an edit to a kernel inlined from
another module (the coder, into the face and update kernels) went unnoticed. Here every u3d
kernel is cached under ``<base>/u3d-<hash>``, the hash over every ``u3d/*.py`` file and the numba
and Python versions: any edit to the package, or another numba, selects a fresh directory.
``<base>`` is ``NUMBA_CACHE_DIR`` when set, else the user's cache folder (``$XDG_CACHE_HOME`` or
``~/.cache``) / ``heritage-publisher/numba``; directories of other versions can be deleted.
``python -m u3d warm`` compiles every kernel into it (``make setup`` runs it), so that the first
encode of a fresh install does not wait for numba.

:func:`install` registers the locator with numba; it must run before the kernel modules are
imported (``u3d/__init__.py`` does it first). If numba's caching internals change, u3d falls
back to numba's own locators and still works, only without this keying.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

import numba

__all__ = ["PACKAGE", "sources_hash", "cache_dir", "install"]

PACKAGE = Path(__file__).resolve().parent


def sources_hash(package: Path = PACKAGE) -> str:
    """16 hex digits of sha1 over the package's sources (names and bytes, sorted) and the numba and
    Python versions."""
    h = hashlib.sha1(f"numba {numba.__version__} python {sys.version_info[:3]}".encode())
    for path in sorted(package.glob("*.py")):
        h.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def _base() -> Path:
    given = os.environ.get("NUMBA_CACHE_DIR")
    if given:
        return Path(given)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "heritage-publisher" / "numba"


def cache_dir() -> Path:
    """The directory the kernels of these u3d sources are cached in (not created here)."""
    return _base() / f"u3d-{sources_hash()}"


def install() -> bool:
    """Make numba cache u3d's kernels in :func:`cache_dir`; False if numba's internals do not allow it."""
    try:
        from numba.core import caching
    except ImportError:  # pragma: no cover - another numba layout
        return False
    impl = getattr(caching, "CacheImpl", None) or getattr(caching, "_CacheImpl", None)  # the older name
    mixin = getattr(caching, "_SourceFileBackedLocatorMixin", None)
    base = getattr(caching, "_CacheLocator", None)
    if None in (impl, mixin, base) or not isinstance(getattr(impl, "_locator_classes", None), list):
        return False  # pragma: no cover
    if any(getattr(c, "_u3d", False) for c in impl._locator_classes):
        return True
    directory = str(cache_dir())
    stamp = sources_hash()

    class SourcesLocator(mixin, base):
        """Every function defined in a u3d module: cached in ``directory``, fresh while the sources are."""

        _u3d = True

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno

        def get_cache_path(self):
            return directory

        def get_source_stamp(self):
            return stamp

        @classmethod
        def from_function(cls, py_func, py_file):
            try:
                if Path(py_file).resolve().parent != PACKAGE:
                    return None
            except OSError:  # pragma: no cover
                return None
            return super().from_function(py_func, py_file)  # None when the directory is not writable

    impl._locator_classes.insert(0, SourcesLocator)
    return True
