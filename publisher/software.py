"""The one list of software versions: each builder names what shaped its files, the manifest joins them.

    versions(("numpy", "pymeshlab"))     # {"numpy": "2.1.0", "pymeshlab": "2023.12"}

:func:`stage_software` is what the stages before the builders ran (this package, Python, the geometry
libraries); each :class:`~publisher.builders.built.Built` adds its own (the PDF its engine and TeX
program, the HTML three.js), so the PDF's provenance page and ``manifest.json`` list what ran, once.
"""

from __future__ import annotations

import platform
import re
import shutil
import subprocess
from collections.abc import Iterable
from functools import lru_cache
from importlib.metadata import PackageNotFoundError, version

from . import __version__

__all__ = ["versions", "stage_software", "program_version", "three_revision"]


def versions(packages: Iterable[str]) -> dict[str, str]:
    """Distribution name -> installed version, for those of ``packages`` that are installed."""
    out = {}
    for name in packages:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            pass
    return out


def stage_software(baked: bool) -> dict[str, str]:
    """This package, Python and the libraries of the stages (ingest, reconstruction, levels, deviation;
    xatlas when a level's texture was baked, not the input's own)."""
    libraries = ("numpy", "scipy", "pymeshlab", *(("xatlas",) if baked else ()))
    return {"heritage-publisher": __version__, "python": platform.python_version(), **versions(libraries)}


@lru_cache(maxsize=4)
def program_version(program: str) -> str | None:
    """The first line of ``program --version``, or None when it is not installed or says nothing."""
    if not shutil.which(program):
        return None
    try:
        run = subprocess.run([program, "--version"], capture_output=True, text=True, timeout=30,
                             stdin=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired):
        return None
    first = run.stdout.strip().splitlines()
    return first[0].strip() if first else None


def three_revision() -> str | None:
    """three.js's revision in the bundled viewer ("r170"), or None when the bundle is absent."""
    from .resources import resource_dir

    path = resource_dir("templates") / "html" / "dist" / "viewer.js"
    if not path.is_file():
        return None
    match = re.search(r'revision:"(\d+)"', path.read_text(encoding="utf-8", errors="replace"))
    return f"r{match.group(1)}" if match else None
