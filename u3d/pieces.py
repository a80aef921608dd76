"""Cutting one mesh into spatially compact pieces with a bounded vertex count.

In a base mesh every face index is coded in the static context of its array's count: a uniform
model of ``count`` symbols, so each corner costs log2(count) bits, and from 0x3FFF entries on a
plain 32-bit value (clause 9.6.1.2). Writing a large mesh as several small models (children of one
group) therefore shortens every index, at the price of repeating the vertices on the cuts. Faces
are first put in Morton (Z-curve) order of their centroids, so consecutive faces are neighbours and
each piece is a compact patch with a short border.
"""

from __future__ import annotations

import numba
import numpy as np

from .scene import Mesh

__all__ = ["morton_face_order", "split_compact", "piece_bounds", "first_use"]


def _spread_bits(v: np.ndarray) -> np.ndarray:
    """(k,) uint64 with the low 21 bits of v spread to every third bit."""
    v = v.astype(np.uint64) & np.uint64(0x1FFFFF)
    for shift, mask in ((32, 0x1F00000000FFFF), (16, 0x1F0000FF0000FF), (8, 0x100F00F00F00F00F),
                        (4, 0x10C30C30C30C30C3), (2, 0x1249249249249249)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def morton_face_order(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(m,) int64 permutation of the faces along a Z-order curve of their centroids.

    positions : (n, 3) float; faces : (m, 3) integer
    """
    faces = np.asarray(faces, dtype=np.int64)
    if len(faces) == 0:
        return np.zeros(0, np.int64)
    p = np.asarray(positions, dtype=np.float64)
    centroids = (p[faces[:, 0]] + p[faces[:, 1]] + p[faces[:, 2]]) / 3.0  # as .mean(axis=1), without (m, 3, 3)
    lo, hi = centroids.min(axis=0), centroids.max(axis=0)
    scale = (2**21 - 1) / np.maximum(hi - lo, 1e-300)
    q = np.floor((centroids - lo) * scale).astype(np.int64)
    code = _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << np.uint64(1)) | (_spread_bits(q[:, 2]) << np.uint64(2))
    return np.argsort(code, kind="stable")


@numba.njit(cache=True, nogil=True)
def _greedy_cuts(faces, n_vertices, limit):  # pragma: no cover - compiled
    """Face indices where a new piece starts, so that no piece uses more than ``limit`` vertices."""
    stamp = np.full(n_vertices, -1, np.int64)
    cuts = [0]
    piece, used = 0, 0
    for f in range(faces.shape[0]):
        new = 0
        for k in range(3):
            v = faces[f, k]
            if stamp[v] != piece:
                dup = False
                for j in range(k):
                    if faces[f, j] == v:
                        dup = True
                if not dup:
                    new += 1
        if used + new > limit and used > 0:
            piece += 1
            cuts.append(f)
            used = 0
        for k in range(3):
            v = faces[f, k]
            if stamp[v] != piece:
                stamp[v] = piece
                used += 1
    cuts.append(faces.shape[0])
    return np.array(cuts, np.int64)


@numba.njit(cache=True, nogil=True)
def _first_use(flat, n_vertices):  # pragma: no cover - compiled
    """(by_first, local): the distinct values of flat (k,) int64 (all below n_vertices) in the order
    of their first use, and flat renumbered to their positions in it."""
    local_of = np.full(n_vertices, -1, np.int64)
    by_first = np.empty(flat.shape[0], np.int64)
    local = np.empty(flat.shape[0], np.int64)
    k = 0
    for i in range(flat.shape[0]):
        v = flat[i]
        if local_of[v] < 0:
            local_of[v] = k
            by_first[k] = v
            k += 1
        local[i] = local_of[v]
    return by_first[:k], local


def _check_indices(faces: np.ndarray, n_vertices: int) -> None:
    """IndexError naming mesh.faces unless every index is in 0 .. n_vertices - 1 (the numba passes
    do not check bounds)."""
    if faces.size and not (0 <= faces.min() and faces.max() < n_vertices):
        raise IndexError(f"mesh.faces: a face index is outside 0 .. {n_vertices - 1} (the positions' rows)")


def first_use(faces: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """(used, local): the vertices faces (k, 3) use, (u,) int64 in the order of their first use, and
    faces (k, 3) int64 renumbered to positions in it. Indices outside 0 .. n_vertices - 1 are an
    IndexError naming mesh.faces."""
    faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    _check_indices(faces, n_vertices)
    used, local = _first_use(faces.ravel(), int(n_vertices))
    return used, local.reshape(-1, 3)


def piece_bounds(faces: np.ndarray, n_vertices: int, limit: int) -> np.ndarray:
    """(k + 1,) int64 face offsets: piece i is faces[b[i]:b[i + 1]], each using at most ``limit``
    distinct vertices (greedy over the faces in the order given)."""
    if limit < 3:
        raise ValueError(f"a piece needs at least 3 vertices, limit is {limit}")
    faces = np.ascontiguousarray(faces, dtype=np.int64)
    if len(faces) == 0:
        return np.zeros(1, np.int64)
    return _greedy_cuts(faces, int(n_vertices), int(limit))


def split_compact(mesh: Mesh, limit: int = 0x3FFE, *, reorder: bool = True) -> list[Mesh]:
    """Cut ``mesh`` into pieces of at most ``limit`` vertices (default: the largest count whose
    indices are still coded in a static context), each with vertices in first-use order.

    reorder : put faces in Morton order first (compact pieces); False keeps the face order
    Per-vertex arrays (normals, colours) follow their vertices; per-corner UVs their faces.
    """
    faces = np.asarray(mesh.faces, dtype=np.int64)
    n = int(np.shape(mesh.positions)[0])
    _check_indices(faces, n)
    order = morton_face_order(mesh.positions, faces) if reorder else np.arange(len(faces))
    faces = faces[order]
    uvs = None if mesh.uvs is None else np.asarray(mesh.uvs)[order]
    bounds = piece_bounds(faces, n, limit)
    pieces = []
    for a, b in zip(bounds[:-1], bounds[1:]):
        used, local = first_use(faces[a:b], n)
        pick = lambda arr: None if arr is None else np.asarray(arr)[used]  # noqa: E731
        pieces.append(Mesh(pick(mesh.positions), local, pick(mesh.normals), pick(mesh.colors),
                           None if uvs is None else uvs[a:b]))
    return pieces
