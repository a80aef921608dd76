"""Wedges of a textured progressive mesh: the distinct (vertex, UV) pairs, and which one a corner shows.

A vertex on a seam has several wedges. Wedges are numbered by vertex; the base mesh holds the
base vertices' wedges exactly (F32) and update k adds vertex k's. A corner shows its own wedge
once it is at its own vertex and, while it sits at an ancestor p, the wedge of p nearest in UV.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["number_wedges", "shown_wedge", "shown_wedge_inline", "base_texcoords"]

_jit = numba.njit(cache=True, nogil=True)
_kernel = numba.njit(cache=True, nogil=True, _nrt=False)


@_jit
def number_wedges(vertex, ubits, vbits, n):  # pragma: no cover - compiled
    """The wedges (distinct (vertex, UV) pairs) of the corners, numbered by vertex, then by U's and
    V's float32 bits: the order of np.unique over (vertex, ubits, vbits) rows.

    vertex (k,) int64 below n, ubits / vbits (k,) uint32: each corner's. Returns (corner_wedge (k,),
    wvert (W,) each wedge's vertex, first (W,) a corner of each wedge, wptr (n + 1,): vertex v's
    wedges are wptr[v] .. wptr[v + 1] - 1).
    """
    k = vertex.shape[0]
    start = np.zeros(n + 1, np.int64)
    for i in range(k):
        start[vertex[i] + 1] += 1
    for v in range(n):
        start[v + 1] += start[v]
    fill = start[:n].copy()
    by_vertex = np.empty(k, np.int64)
    for i in range(k):
        by_vertex[fill[vertex[i]]] = i
        fill[vertex[i]] += 1
    corner_wedge = np.empty(k, np.int64)
    wvert = np.empty(k, np.int64)
    first = np.empty(k, np.int64)
    wptr = np.zeros(n + 1, np.int64)
    w = 0
    for v in range(n):
        a, b = start[v], start[v + 1]
        if b - a > 32:  # a vertex of many corners (a fan): one sort of its (U bits, V bits) keys
            keys = np.empty(b - a, np.uint64)
            for i in range(a, b):
                c = by_vertex[i]
                keys[i - a] = (np.uint64(ubits[c]) << np.uint64(32)) | np.uint64(vbits[c])
            by_vertex[a:b] = by_vertex[a:b][np.argsort(keys, kind="mergesort")]
        else:  # insertion sort of the vertex's few corners by (U bits, V bits)
            for i in range(a + 1, b):
                c = by_vertex[i]
                j = i
                while j > a and (ubits[by_vertex[j - 1]] > ubits[c]
                                 or (ubits[by_vertex[j - 1]] == ubits[c] and vbits[by_vertex[j - 1]] > vbits[c])):
                    by_vertex[j] = by_vertex[j - 1]
                    j -= 1
                by_vertex[j] = c
        for i in range(a, b):
            c = by_vertex[i]
            if i == a or ubits[c] != ubits[by_vertex[i - 1]] or vbits[c] != vbits[by_vertex[i - 1]]:
                wvert[w] = v
                first[w] = c
                w += 1
            corner_wedge[c] = w - 1
        wptr[v + 1] = w
    return corner_wedge, wvert[:w].copy(), first[:w].copy(), wptr


@_kernel
def shown_wedge(w, p, wvert, wptr, wuv):  # pragma: no cover - compiled
    """The texture coordinate a corner whose final one is wedge w shows while at position p: w
    itself at w's vertex, else the wedge of p nearest to it in UV (-1: p has none)."""
    if wvert[w] == p:
        return w
    best = -1
    bd = np.inf
    for x in range(wptr[p], wptr[p + 1]):
        du = np.float64(wuv[x, 0]) - np.float64(wuv[w, 0])
        dv = np.float64(wuv[x, 1]) - np.float64(wuv[w, 1])
        d = du * du + dv * dv
        if d < bd:
            bd = d
            best = x
    return best


@numba.njit(cache=True, nogil=True, _nrt=False, inline="always")
def shown_wedge_inline(w, p, wvert, wptr, wuv):  # pragma: no cover - compiled
    """:func:`shown_wedge`, with its common case (the corner at its own vertex) inlined."""
    return w if wvert[w] == p else shown_wedge(w, p, wvert, wptr, wuv)


@_jit
def base_texcoords(base_faces, base_wedges, wvert, wptr, wuv):  # pragma: no cover - compiled
    """The texture coordinate at each base-mesh corner (see :func:`shown_wedge`)."""
    out = np.empty_like(base_faces)
    for f in range(base_faces.shape[0]):
        for c in range(3):
            out[f, c] = shown_wedge(base_wedges[f, c], base_faces[f, c], wvert, wptr, wuv)
    return out
