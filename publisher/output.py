"""The functions that write files: a build's folder (all into a temporary folder, then moved into
place) and a single file (``publisher init``'s project file).

A build that fails, is interrupted or runs out of disk leaves the previous deliverable untouched and
no stray files: the temporary folder lives beside the target (same file system, so the final rename is
atomic) and is removed on any error.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path

from .errors import OutputError

__all__ = ["write_outputs", "write_file"]


def _check_relative(name: str) -> Path:
    rel = Path(name)
    if rel.is_absolute() or ".." in rel.parts or not rel.parts:
        raise ValueError(f"output name {name!r} must be a relative path inside the output folder")
    return rel


def _explain(exc: OSError, where: Path) -> OutputError:
    if exc.errno == errno.ENOSPC:
        return OutputError("no space left on the device", path=where)
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return OutputError("permission denied: the output folder cannot be written", path=where)
    return OutputError(f"cannot write: {exc.strerror or exc}", path=where)


def write_outputs(out: Path, files: Mapping[str, bytes]) -> list[Path]:
    """Write ``files`` (relative name -> content) as the folder ``out``, replacing it whole.

    Returns the written paths (inside ``out``), sorted.
    """
    out = Path(out)
    rels = {name: _check_relative(name) for name in files}
    if out.exists() and not out.is_dir():
        raise OutputError("exists and is not a folder", path=out)
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError("the parent folder does not exist", path=parent)
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=parent))
    except OSError as exc:
        raise _explain(exc, parent) from None
    old: Path | None = None
    try:
        for name in sorted(files):
            target = staging / rels[name]
            target.parent.mkdir(parents=True, exist_ok=True)
            with open(target, "wb") as handle:
                handle.write(files[name])
        os.chmod(staging, 0o755)
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=parent))
            os.rename(out, old / out.name)
        os.rename(staging, out)
    except BaseException as exc:  # interrupted or failed: put the previous deliverable back
        shutil.rmtree(staging, ignore_errors=True)
        if old is not None and not out.exists():
            os.rename(old / out.name, out)
        if isinstance(exc, OSError):
            raise _explain(exc, out) from None
        raise
    finally:
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    return sorted(out / rel for rel in rels.values())


def _umask() -> int:
    """The process's umask (read by setting it and putting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def write_file(path: Path, data: bytes) -> Path:
    """Write ``data`` as the file ``path``, replacing it atomically (a temporary file beside it, then a
    rename), with the permissions a plain ``open()`` would give it under the user's umask."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise OutputError("the parent folder does not exist", path=parent)
    if path.is_dir():
        raise OutputError("is a folder", path=path)
    tmp: str | None = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=parent)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise _explain(exc, path) from None
        raise
    return path
