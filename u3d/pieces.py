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


@numba.njit(cache=True, nogil=True, inline="always")
def _spread_bits(v):  # pragma: no cover - compiled
    """The low 21 bits of v (uint64) spread to every third bit."""
    v &= np.uint64(0x1FFFFF)
    v = (v | (v << np.uint64(32))) & np.uint64(0x1F00000000FFFF)
    v = (v | (v << np.uint64(16))) & np.uint64(0x1F0000FF0000FF)
    v = (v | (v << np.uint64(8))) & np.uint64(0x100F00F00F00F00F)
    v = (v | (v << np.uint64(4))) & np.uint64(0x10C30C30C30C30C3)
    v = (v | (v << np.uint64(2))) & np.uint64(0x1249249249249249)
    return v


@numba.njit(cache=True, nogil=True)
def _morton_codes(positions, faces):  # pragma: no cover - compiled
    """(m,) uint64 Z-order codes of the faces' centroids, (p0 + p1 + p2) / 3 in float64, on a
    grid of 2^21 steps per axis over their bounding box."""
    m = faces.shape[0]
    cen = np.empty((m, 3), np.float64)
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for f in range(m):
        for a in range(3):
            c = (np.float64(positions[faces[f, 0], a]) + np.float64(positions[faces[f, 1], a])
                 + np.float64(positions[faces[f, 2], a])) / 3.0
            cen[f, a] = c
            lo[a] = min(lo[a], c)
            hi[a] = max(hi[a], c)
    scale = np.empty(3, np.float64)
    for a in range(3):
        scale[a] = (2**21 - 1) / max(hi[a] - lo[a], 1e-300)
    codes = np.empty(m, np.uint64)
    for f in range(m):
        code = np.uint64(0)
        for a in range(3):
            q = np.uint64(np.int64(np.floor((cen[f, a] - lo[a]) * scale[a])))
            code |= _spread_bits(q) << np.uint64(a)
        codes[f] = code
    return codes


def morton_face_order(positions: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(m,) int64 permutation of the faces along a Z-order curve of their centroids.

    positions : (n, 3) float32 or float64; faces : (m, 3) integer (an index outside the rows of
    positions is an IndexError naming mesh.faces)
    """
    faces = np.ascontiguousarray(faces, dtype=np.int64)
    if len(faces) == 0:
        return np.zeros(0, np.int64)
    p = np.asarray(positions)
    if p.dtype not in (np.float32, np.float64):
        p = p.astype(np.float64)
    _check_indices(faces, len(p))
    return np.argsort(_morton_codes(np.ascontiguousarray(p), faces), kind="stable")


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
        normals, colors = (None if arr is None else np.asarray(arr)[used] for arr in (mesh.normals, mesh.colors))
        pieces.append(Mesh(np.asarray(mesh.positions)[used], local, normals, colors,
                           None if uvs is None else uvs[a:b]))
    return pieces
