"""A level of detail cut into one quantised vertex/index set per segment, ready for glTF encoding.

All segments share one position grid (the LoD's bounding box, one uniform step), so vertices on the
border between two segments land on the same integer coordinates and the parts meet without cracks.
Stored normals come from the whole mesh (area-weighted) before cutting, so shading is continuous across
borders; without them (html.normals = "computed") the viewer welds the parts' vertices by grid point and
computes the same sums over the whole level.
"""

from __future__ import annotations

from dataclasses import dataclass

import meshopt
import numpy as np

from ...model import Mesh, Segment

__all__ = ["Grid", "Part", "position_grid", "vertex_normals", "split_parts"]


@dataclass(frozen=True)
class Grid:
    """Position quantisation: ``position = origin + step * q`` with q integer in [0, 2**bits - 1].

    origin : (3,) float64 lower corner of the box; step : the grid spacing in scan units.
    """

    origin: np.ndarray
    step: float
    bits: int

    def quantise(self, vertices: np.ndarray) -> np.ndarray:
        """(n, 3) float64 -> (n, 3) uint16 grid coordinates."""
        top = (1 << self.bits) - 1
        q = np.rint((vertices - self.origin) / self.step)
        return np.clip(q, 0, top).astype(np.uint16)


@dataclass(frozen=True, eq=False)
class Part:
    """One segment of one level, in glTF-ready arrays (vertices ordered for the GPU's caches).

    positions : (n, 3) uint16 grid coordinates; normals : (n, 3) float32 unit vectors, or None (left to
    the viewer)
    colors : (n, 3) uint8 RGB, or None; uvs : (n, 2) float32 glTF UVs (v down), or None
    indices : (m, 3) uint32
    """

    segment: Segment
    positions: np.ndarray
    normals: np.ndarray | None
    colors: np.ndarray | None
    uvs: np.ndarray | None
    indices: np.ndarray


def position_grid(mesh: Mesh, bits: int) -> Grid:
    """The grid over ``mesh``'s bounding box with ``2**bits - 1`` steps along its longest edge."""
    lo, hi = mesh.bounds()
    extent = float(np.max(hi - lo))
    step = extent / ((1 << bits) - 1) if extent > 0 else 1.0
    return Grid(origin=lo, step=step, bits=bits)


def vertex_normals(mesh: Mesh) -> np.ndarray:
    """(n, 3) float32 unit normals: the mesh's own, else area-weighted face normals summed per vertex."""
    if mesh.normals is not None:
        return np.asarray(mesh.normals, np.float32)
    tri = mesh.vertices[mesh.faces]
    face_normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])  # length = 2 * area
    sums = np.zeros_like(mesh.vertices)
    for corner in range(3):
        np.add.at(sums, mesh.faces[:, corner], face_normals)
    length = np.linalg.norm(sums, axis=1, keepdims=True)
    unit = np.divide(sums, length, out=np.tile([0.0, 0.0, 1.0], (len(sums), 1)), where=length > 0)
    return unit.astype(np.float32)


def _wedges(faces: np.ndarray, uvs: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Unique corners of ``faces`` ((m, 3) int32): a corner is a vertex, or a (vertex, UV) pair when
    ``uvs`` ((m, 3, 2) float32) is given. Returns each new vertex's source vertex (k,), the new (m, 3)
    indices, and (k, 2) float32 UVs (or None)."""
    if uvs is None:
        used, inverse = np.unique(faces.reshape(-1), return_inverse=True)
        return used, inverse.reshape(-1, 3), None
    uv_bits = np.ascontiguousarray(uvs.reshape(-1, 2), np.float32).view(np.uint32)
    keys = np.empty(len(uv_bits), dtype=[("v", np.int64), ("u", np.uint32), ("w", np.uint32)])
    keys["v"], keys["u"], keys["w"] = faces.reshape(-1), uv_bits[:, 0], uv_bits[:, 1]
    unique, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return unique["v"], inverse.reshape(-1, 3), uvs.reshape(-1, 2)[first]


def split_parts(mesh: Mesh, segments: tuple[Segment, ...], grid: Grid, normals: bool = True) -> list[Part]:
    """One :class:`Part` per segment that has faces in ``mesh`` (segments without faces are skipped);
    with ``normals`` False the parts carry none (the viewer computes them)."""
    vertex_normal = vertex_normals(mesh) if normals else None
    quantised = grid.quantise(mesh.vertices)
    parts = []
    for segment in segments:
        mask = mesh.labels == segment.code
        if not mask.any():
            continue
        faces = mesh.faces[mask]
        source, local, uvs = _wedges(faces, None if mesh.uvs is None else mesh.uvs[mask])
        indices, remap, unique = meshopt.reorder_mesh(local.astype(np.uint32), True, False)
        order = np.empty(unique, np.int64)
        order[remap[: len(source)]] = np.arange(len(source))  # new place -> old corner
        src = source[order]
        colors = None if mesh.colors is None or uvs is not None else mesh.colors[src, :3]
        if uvs is not None:
            uvs = np.column_stack([uvs[order, 0], 1.0 - uvs[order, 1]]).astype(np.float32)
        parts.append(Part(segment=segment, positions=quantised[src],
                          normals=None if vertex_normal is None else vertex_normal[src], colors=colors,
                          uvs=uvs, indices=indices.reshape(-1, 3).astype(np.uint32)))
    return parts
