"""The bridge between :class:`publisher.model.Mesh` and pymeshlab.

Segment labels ride through MeshLab filters as the per-face quality (an exact float64 copy of the
int32 code); vertex colours as RGBA floats in [0, 1]. Everything that crosses the bridge is converted
here and nowhere else.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pymeshlab

from .model import Mesh

__all__ = ["meshset", "to_pymeshlab", "from_pymeshlab", "new_meshset", "canonical_order", "snap_positions",
           "vertex_normals"]


def new_meshset() -> pymeshlab.MeshSet:
    """An empty MeshSet with MeshLab's own console output silenced."""
    ms = pymeshlab.MeshSet()
    ms.set_verbosity(False)
    return ms


def to_pymeshlab(mesh: Mesh, vertex_quality: np.ndarray | None = None) -> pymeshlab.Mesh:
    """Convert a model mesh (or point cloud) to a pymeshlab mesh; labels become face quality, and
    ``vertex_quality`` (n,) float64, when given, the vertex quality."""
    kwargs: dict = {"vertex_matrix": np.asarray(mesh.vertices, np.float64)}
    if vertex_quality is not None:
        kwargs["v_scalar_array"] = np.asarray(vertex_quality, np.float64)
    if mesh.n_faces:
        kwargs["face_matrix"] = np.asarray(mesh.faces, np.int32)
        kwargs["f_scalar_array"] = mesh.labels.astype(np.float64)
    if mesh.normals is not None:
        kwargs["v_normals_matrix"] = mesh.normals.astype(np.float64)
    if mesh.colors is not None:
        kwargs["v_color_matrix"] = mesh.colors.astype(np.float64) / 255.0
    if mesh.uvs is not None:
        kwargs["w_tex_coords_matrix"] = mesh.uvs.reshape(-1, 2).astype(np.float64)
    return pymeshlab.Mesh(**kwargs)


def from_pymeshlab(m: pymeshlab.Mesh, *, colors: bool = True, labels: bool = True) -> Mesh:
    """Convert a pymeshlab mesh back; deleted elements are compacted away first.

    colors : keep vertex colours when the mesh has them
    labels : read segment labels from face quality when present (else all 0)
    """
    if not m.is_compact():
        m.compact()
    vertices = m.vertex_matrix()
    faces = m.face_matrix().astype(np.int32) if m.face_number() else np.zeros((0, 3), np.int32)
    normals = m.vertex_normal_matrix().astype(np.float32) if m.vertex_number() else None
    if normals is not None:
        length = np.linalg.norm(normals, axis=1, keepdims=True)
        normals = np.divide(normals, length, out=np.zeros_like(normals), where=length > 0)
    vcolors = None
    if colors and m.has_vertex_color():
        vcolors = np.clip(np.rint(m.vertex_color_matrix() * 255.0), 0, 255).astype(np.uint8)
    flabels = None
    if labels and len(faces) and m.has_face_scalar():
        flabels = np.rint(m.face_scalar_array()).astype(np.int32)
    return Mesh(vertices=vertices, faces=faces, colors=vcolors, normals=normals, labels=flabels)


def meshset(*meshes: Mesh) -> pymeshlab.MeshSet:
    """A MeshSet holding the given meshes, ids 0, 1, ... in order; the last one is current."""
    ms = new_meshset()
    for mesh in meshes:
        ms.add_mesh(to_pymeshlab(mesh))
    return ms


def snap_positions(mesh: Mesh, bits: int = 20) -> Mesh:
    """``mesh`` with its vertices rounded to a grid of 2**-``bits`` of its largest extent (a power of two).

    Multi-threaded filters add in an order that follows the thread count, so a few positions differ in
    their last bits (about 1e-14 of the size) between runs with different threads; on the grid they are
    equal, unless a value lies within that much of a grid boundary. 2**-20 is far finer than any octree
    cell (2**-14 at depth 14) and than a scan's precision.
    """
    extent = float(np.ptp(mesh.vertices, axis=0).max()) if mesh.n_vertices else 0.0
    if extent <= 0:
        return mesh
    step = 2.0 ** (np.floor(np.log2(extent)) - bits)
    return mesh.with_(vertices=np.rint(mesh.vertices / step) * step)


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(n, 3) float32 unit normals: the area-weighted sum of the normals of the faces around each vertex.

    vertices : (n, 3) float64; faces : (m, 3) int32. Summed in face order (``np.add.at``), so the same
    mesh gives the same bits; a vertex on no face gets (0, 0, 0).
    """
    tri = vertices[faces]
    face_normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    sums = np.zeros_like(vertices)
    for corner in range(3):
        np.add.at(sums, faces[:, corner], face_normals)
    length = np.linalg.norm(sums, axis=1, keepdims=True)
    return np.divide(sums, length, out=np.zeros_like(sums), where=length > 0).astype(np.float32)


def canonical_order(mesh: Mesh) -> Mesh:
    """The same surface with its vertices and faces in an order that depends on the geometry alone.

    MeshLab's multi-threaded filters (screened Poisson) emit the same vertices and faces in an order
    that follows the scheduling of their threads; every later stage (decimation above all) depends on
    that order. Here vertices are sorted lexicographically by position (x, then y, then z; ties by
    normal, then colour), faces re-indexed, each face rotated so that its smallest index comes first
    (its orientation is kept) and the faces sorted by their index triples. Labels, wedge UVs and
    per-vertex scalars follow their faces and vertices. A point cloud is returned unchanged.
    """
    if mesh.n_faces == 0:
        return mesh
    v = mesh.vertices
    keys = [v[:, 2], v[:, 1], v[:, 0]]
    if mesh.normals is not None:
        keys = [mesh.normals[:, 2], mesh.normals[:, 1], mesh.normals[:, 0]] + keys
    if mesh.colors is not None:
        keys = [mesh.colors[:, i] for i in range(mesh.colors.shape[1] - 1, -1, -1)] + keys
    order = np.lexsort(keys)
    rank = np.empty(len(order), np.int64)
    rank[order] = np.arange(len(order))
    faces = rank[mesh.faces]
    shift = np.argmin(faces, axis=1)
    corners = (shift[:, None] + np.arange(3)) % 3
    faces = np.take_along_axis(faces, corners, axis=1)
    face_order = np.lexsort((faces[:, 2], faces[:, 1], faces[:, 0]))
    uvs = None
    if mesh.uvs is not None:
        uvs = np.take_along_axis(mesh.uvs, corners[:, :, None], axis=1)[face_order]
    return dataclasses.replace(
        mesh, vertices=v[order], faces=faces[face_order].astype(np.int32),
        colors=None if mesh.colors is None else mesh.colors[order],
        normals=None if mesh.normals is None else mesh.normals[order],
        uvs=uvs, labels=mesh.labels[face_order],
        vertex_scalars={name: values[order] for name, values in mesh.vertex_scalars.items()})
