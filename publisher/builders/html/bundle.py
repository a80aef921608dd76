"""The built viewer: ``templates/html/dist/viewer.js``, and the page's minified boot script and style
sheet (``dist/boot.js``, ``dist/viewer.css``), made by ``npm ci && npm run build``.

They are build products (esbuild, from the ES modules in ``templates/html/src`` and from
``templates/html/boot.js`` and ``viewer.css``): never in git, always in the wheel.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from ...errors import StageError
from ...resources import resource_dir

__all__ = ["BUNDLE", "BOOT", "STYLE", "bundle_path", "viewer_script", "boot_script", "page_style"]

BUNDLE = "html/dist/viewer.js"
"""Where the bundle lives inside the templates folder."""
BOOT = "html/dist/boot.js"
"""The single file's boot script, minified (source: ``templates/html/boot.js``)."""
STYLE = "html/dist/viewer.css"
"""The page's style sheet, minified (source: ``templates/html/viewer.css``)."""


def _built(relative: str, what: str) -> Path:
    path = resource_dir("templates") / relative
    if not path.is_file():
        raise StageError(
            f"the {what} {path} is missing: build it with `npm ci && npm run build` in the "
            "source checkout (or `make setup`); installed wheels carry it", where="html")
    return path


def bundle_path() -> Path:
    """The built viewer bundle, or a :class:`StageError` telling how to build it."""
    return _built(BUNDLE, "viewer bundle")


@lru_cache(maxsize=4)
def _read(path: Path, mtime_ns: int) -> str:
    return path.read_text(encoding="utf-8")


def viewer_script() -> str:
    """The bundle's text (one classic IIFE script)."""
    path = bundle_path()
    return _read(path, path.stat().st_mtime_ns)


def boot_script() -> str:
    """The single file's only inline script: unpacks the viewer's raw gzip block and runs it."""
    path = _built(BOOT, "viewer's boot script")
    return _read(path, path.stat().st_mtime_ns)


def page_style() -> str:
    """The page's CSS."""
    path = _built(STYLE, "viewer's style sheet")
    return _read(path, path.stat().st_mtime_ns)
