"""LAS / LAZ point clouds (ASPRS LAS 1.0-1.4) with laspy; LAZ decompression by the lazrs backend.

Positions are the scaled integers ``X * scale + offset`` computed in float64 (laspy's ``x``, ``y``, ``z``),
read a chunk of records at a time. RGB (point formats 2, 3, 5, 7, 8, 10) is 16-bit by the specification,
but many writers store 8-bit values in the 16-bit fields: when no channel exceeds 255 the values are taken
as 8-bit, otherwise scaled by 255/65535 with rounding. ``intensity``, ``classification`` and every
extra-bytes dimension are kept as vertex scalars.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ._common import MeshArrays, to_rgba8

__all__ = ["read_las", "READERS", "FORMAT"]

FORMAT = "las"
KEPT = ("intensity", "classification")


CHUNK = 2_000_000
"""Points decoded at once: the file's records are read a chunk at a time into the output arrays, so
reading holds one chunk of records (26 to 67 bytes a point) besides what it returns."""


def read_las(path: Path) -> MeshArrays:
    """Read a LAS or LAZ file: vertices (n, 3) float64, colours (n, 4) uint8 when the point format has
    RGB, scalars ``intensity`` (n,) uint16, ``classification`` (n,) uint8 and the extra dimensions."""
    import laspy

    try:
        with laspy.open(path) as reader:
            n = int(reader.header.point_count)
            point_format = reader.header.point_format
            dims = set(point_format.dimension_names)
            has_rgb = {"red", "green", "blue"} <= dims
            names = [d for d in KEPT if d in dims] + list(point_format.extra_dimension_names)
            vertices = np.empty((n, 3), np.float64)
            rgb = np.empty((3, n), np.uint16) if has_rgb else None
            scalars: dict[str, np.ndarray] = {}
            start = 0
            for chunk in reader.chunk_iterator(CHUNK):
                end = start + len(chunk)
                if end > n:
                    raise ValueError(f"more points than the header's {n:,}")
                for axis, name in enumerate("xyz"):
                    vertices[start:end, axis] = np.asarray(chunk[name], np.float64)
                if rgb is not None:
                    for k, name in enumerate(("red", "green", "blue")):
                        rgb[k, start:end] = np.asarray(chunk[name])
                for name in names:
                    values = np.asarray(chunk[name])
                    if values.ndim == 1:
                        scalars.setdefault(name, np.empty(n, values.dtype))[start:end] = values
                start = end
    except (laspy.errors.LaspyException, ValueError, OSError, EOFError, *_lazrs_errors()) as exc:
        raise InputError(f"cannot be read as LAS/LAZ ({exc})", path=path) from None
    if start < n:
        raise InputError(f"cannot be read as LAS/LAZ (the header declares {n:,} points, the file holds "
                         f"{start:,})", path=path)
    out = MeshArrays(vertices=vertices)
    if rgb is not None:
        out.colors = to_rgba8(list(rgb))
    out.vertex_scalars = scalars
    return out


def _lazrs_errors() -> tuple[type[Exception], ...]:
    """The LAZ backend's own error (a truncated or corrupt compressed chunk), when it is installed."""
    try:
        import lazrs
    except ImportError:
        return ()
    return (lazrs.LazrsError,)


READERS = {"las": read_las, "laz": read_las}
