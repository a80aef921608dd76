"""Ingest: read a scan file of any supported format into one frozen :class:`~publisher.model.Scan`.

One registry, :data:`READERS`, maps a file extension to a :class:`Reader`; each format is a small module
(``ply``, ``obj``, ``gltf``, ``las``, ``e57``, ``xyz``) whose ``READERS`` dict is merged here and whose
function returns plain arrays (:class:`MeshArrays`, absolute float64 coordinates). :func:`read_scan` then
does what is common to all formats, once:

1. checks the path (missing, a folder, empty, unknown extension -> :class:`InputError` naming the file);
2. validates the arrays: finite coordinates, face indices inside the vertex list, a usable size
   (errors name the file and the vertex/face row and field);
3. scales normals to unit length;
4. recentres georeferenced coordinates (see :func:`choose_origin`) on a float64 origin kept in
   :attr:`Scan.origin`, so float32 outputs keep the file's precision.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import Mesh, Scan
from . import e57, gltf, las, obj, ply, xyz
from ._common import MeshArrays
from .ply import write_ply

__all__ = [
    "READERS",
    "Reader",
    "MeshArrays",
    "read_scan",
    "read_arrays",
    "scan_from_arrays",
    "choose_origin",
    "validate",
    "write_ply",
    "ABSOLUTE_LIMIT",
    "RELATIVE_LIMIT",
    "MIN_CLOUD_POINTS",
]

#: Recentre when some coordinate's magnitude exceeds this many scan units (UTM eastings are ~1e5..1e6,
#: northings ~1e6..1e7; float32 spacing at 1e4 is already 1e-3) ...
ABSOLUTE_LIMIT = 1e4
#: ... or exceeds this many bounding-box diagonals (the offset dwarfs the object: float32 would keep
#: less than ~1e-5 of the object's size).
RELATIVE_LIMIT = 100.0
#: The smallest point cloud worth reading: fewer points cannot span a volume.
MIN_CLOUD_POINTS = 4


@dataclass(frozen=True)
class Reader:
    """One registry entry: ``format`` is the name stored in :attr:`Scan.format`; ``read`` the function
    ``(path) -> MeshArrays``."""

    format: str
    read: Callable[[Path], MeshArrays]


READERS: dict[str, Reader] = {
    f".{ext}": Reader(module.FORMAT, func)
    for module in (ply, obj, gltf, las, e57, xyz)
    for ext, func in module.READERS.items()
}


def read_arrays(path: str | Path) -> tuple[MeshArrays, str]:
    """Check ``path`` and run its format's reader: (raw arrays in file coordinates, format name)."""
    path = Path(path)
    if path.is_dir():
        raise InputError("is a folder, not a scan file", path=path)
    if not path.exists():
        raise InputError("file not found", path=path)
    reader = READERS.get(path.suffix.lower())
    if reader is None:
        known = ", ".join(sorted(READERS))
        raise InputError(f"unknown file extension {path.suffix or '(none)'!r} (known: {known})", path=path)
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise InputError(f"cannot be read ({exc.strerror})", path=path) from None
    if size == 0:
        raise InputError("file is empty", path=path)
    try:
        return reader.read(path), reader.format
    except PermissionError as exc:
        raise InputError(f"cannot be read ({exc.strerror})", path=Path(exc.filename or path)) from None


def read_scan(path: str | Path) -> Scan:
    """Read one scan file into a validated, recentred :class:`Scan`.

    The format follows the extension (case-insensitive, see :data:`READERS`). Raises
    :class:`InputError` (exit code 2) naming the file, and where known the element, row and property.
    """
    path = Path(path)
    arrays, fmt = read_arrays(path)
    return scan_from_arrays(arrays, path=path, format=fmt)


def scan_from_arrays(arrays: MeshArrays, *, path: Path, format: str) -> Scan:
    """Validate ``arrays`` (file coordinates), recentre them and freeze them into a :class:`Scan`."""
    faces = validate(arrays, path)
    origin = choose_origin(arrays.vertices)
    vertices = arrays.vertices - origin if origin.any() else arrays.vertices
    # The arrays are the reader's own, fresh ones: handing them over read-only spares Mesh its
    # defensive copy (about a second for 5 million points).
    mesh = Mesh(
        vertices=_sealed(vertices),
        faces=_sealed(faces),
        colors=_sealed(arrays.colors),
        normals=_sealed(_unit_normals(arrays.normals)),
        uvs=_sealed(arrays.uvs) if arrays.texture is not None else None,
        texture=arrays.texture if arrays.uvs is not None else None,
        labels=_sealed(arrays.labels),
        vertex_scalars={k: _sealed(np.ascontiguousarray(v)) for k, v in arrays.vertex_scalars.items()},
    )
    return Scan(mesh=mesh, origin=origin, sources=(path, *arrays.sources), format=format)


def choose_origin(vertices: np.ndarray) -> np.ndarray:
    """The float64 origin to subtract from file coordinates: (3,) zeros unless they are georeferenced.

    Rule: with ``top`` the largest coordinate magnitude and ``d`` the bounding-box diagonal, the
    coordinates are georeferenced when ``top > ABSOLUTE_LIMIT`` (1e4) or ``top > RELATIVE_LIMIT * d``
    (100 d). Then the origin is the bounding-box centre rounded to a multiple of ``s``, the power of ten
    at or below ``d`` (at least 1 unit, so it is a whole number): a round number a person can read
    (e.g. 512300, 5034500, 200), and every recentred coordinate is within ``d`` of zero.
    Objects near the file's own origin keep origin 0 even when large (the rounding lands on 0).
    """
    v = np.asarray(vertices, np.float64)
    if not len(v):
        return np.zeros(3)
    lo, hi = v.min(axis=0), v.max(axis=0)
    diag = float(np.linalg.norm(hi - lo))
    top = float(np.abs(np.stack([lo, hi])).max())
    if top <= ABSOLUTE_LIMIT and top <= RELATIVE_LIMIT * diag:
        return np.zeros(3)
    step = max(10.0 ** np.floor(np.log10(diag)), 1.0) if diag > 0 else 1.0
    return np.round((lo + hi) / 2 / step) * step + 0.0  # + 0.0 turns -0.0 into 0.0


def validate(arrays: MeshArrays, path: Path) -> np.ndarray:
    """Check what every format must satisfy; return the faces as (m, 3) int32.

    Errors (:class:`InputError`, naming ``path`` and the row): no vertices; a NaN or infinite coordinate;
    a face index that is negative or past the end of the vertex list; all vertices at one point; a point
    cloud smaller than :data:`MIN_CLOUD_POINTS` or on one line; a mesh whose faces all have zero area.
    """
    v = np.asarray(arrays.vertices)
    n = len(v)
    if v.ndim != 2 or v.shape[1] != 3:  # pragma: no cover - a reader bug, not an input error
        raise ValueError(f"reader returned vertices of shape {v.shape}")
    if n == 0:
        raise InputError("contains no vertices", path=path)
    bad = ~np.isfinite(v)
    if bad.any():
        row, col = (int(i) for i in np.argwhere(bad)[0])
        count = int(bad.any(axis=1).sum())
        raise InputError(
            f"coordinate is {v[row, col]} ({count} of {n} vertices have non-finite coordinates)",
            path=path,
            where=f"vertex {row}, property {'xyz'[col]}",
        )
    faces = np.zeros((0, 3), np.int64) if arrays.faces is None else np.asarray(arrays.faces).reshape(-1, 3)
    if len(faces):
        wrong = (faces < 0) | (faces >= n)
        if wrong.any():
            tri, corner = (int(i) for i in np.argwhere(wrong)[0])
            index = int(faces[tri, corner])
            row = tri if arrays.face_rows is None else int(arrays.face_rows[tri])
            count = int(wrong.any(axis=1).sum())
            what = "is negative" if index < 0 else f"is past the end of the vertex list ({n} vertices)"
            raise InputError(
                f"vertex index {index} {what}; {count} faces are affected",
                path=path,
                where=f"{arrays.face_what} {row}",
            )
    lo, hi = v.min(axis=0), v.max(axis=0)
    if not (hi > lo).any():
        raise InputError(f"all {n} vertices are at the same position", path=path)
    if not len(faces):
        if n < MIN_CLOUD_POINTS:
            raise InputError(
                f"a point cloud of {n} points is too small (at least {MIN_CLOUD_POINTS} are needed)", path=path
            )
        sample = v[:: max(1, n // 100_000)]
        s = np.linalg.svd((sample - sample.mean(axis=0)) / (hi - lo).max(), compute_uv=False)
        if s[1] <= 1e-9 * s[0]:
            raise InputError(f"all {n} points lie on one line", path=path)
    else:
        if not any(_has_area(v, faces[k : k + 100_000]) for k in range(0, len(faces), 100_000)):
            raise InputError(f"all {len(faces)} faces have zero area", path=path)
    return faces.astype(np.int32)


def _has_area(v: np.ndarray, faces: np.ndarray) -> bool:
    """Whether any of these (k, 3) faces has nonzero area (chunked by the caller to bound memory)."""
    tri = v[faces]
    return bool((np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]) != 0).any())


def _unit_normals(normals: np.ndarray | None) -> np.ndarray | None:
    """(n, 3) float32 normals scaled to unit length (files such as the church scan store other lengths);
    zero or non-finite normals become (0, 0, 0)."""
    if normals is None:
        return None
    n = np.asarray(normals, np.float32)
    squared = np.einsum("ij,ij->i", n, n)
    if np.all(np.abs(squared - 1) < 1e-5):  # already unit (the usual case): no copy
        return n
    length = np.sqrt(squared)[:, None]
    ok = np.isfinite(length) & (length > 0)
    return np.divide(n, length, out=np.zeros_like(n), where=ok)


def _sealed(array: np.ndarray | None) -> np.ndarray | None:
    """``array`` made read-only in place (it belongs to this read and nobody else holds it)."""
    if array is not None:
        array.flags.writeable = False
    return array
