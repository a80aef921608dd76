"""The points a scan file declares in its header, read without reading the points (for the plan's first
check: whether reading the file can fit at all)."""

from __future__ import annotations

from pathlib import Path

__all__ = ["declared_points", "reading_bytes"]

HEAD_BYTES = 1 << 16
"""How much of a PLY file is read for its header."""

HELD_PER_POINT = 40
"""What reading holds per point besides the file's own records: float64 positions, RGBA colours and
float32 normals (:mod:`publisher.plan`'s calibration counts the rest)."""


def declared_points(path: Path) -> tuple[int, int] | None:
    """(points, bytes of one stored point) the header of the PLY, LAS or LAZ file at ``path`` declares;
    None for other formats and for files whose header cannot be read (the reader then says why)."""
    suffix = path.suffix.lower()
    try:
        if suffix == ".ply":
            from .ply import parse_header

            with path.open("rb") as file:
                header = parse_header(file.read(HEAD_BYTES), path)
            vertex = next((e for e in header.elements if e.name == "vertex"), None)
            if vertex is None or header.format == "ascii":
                return None if vertex is None else (vertex.count, 0)
            import numpy as np

            return vertex.count, sum(np.dtype(p.dtype).itemsize for p in vertex.properties if not p.is_list)
        if suffix in (".las", ".laz"):
            import laspy

            with laspy.open(path) as reader:
                return int(reader.header.point_count), int(reader.header.point_format.size)
    except Exception:  # noqa: BLE001 - a broken header is the reader's to report, with its place
        return None
    return None


def reading_bytes(path: Path) -> tuple[int, int] | None:
    """(declared points, bytes reading them holds at most) for ``path``, or None when it does not say."""
    declared = declared_points(path)
    if declared is None:
        return None
    points, record = declared
    return points, points * (HELD_PER_POINT + record)
