"""The collapse sequence of a progressive mesh: which vertex splits off which, and the faces each split makes.

Vertices are renumbered: the base vertices first (one root per connected component, every
unused vertex, and every vertex of a degenerate face), then the others in breadth-first order
from the roots, so that each vertex's spanning-tree parent (a neighbour on the surface) has a
smaller index. Update k splits vertex k off its parent: read backwards, vertex k is collapsed into
its parent; the faces that then hold the parent twice disappear (they are the split's new faces)
and the other faces holding k get the parent instead (the split's moved faces). No link
condition is needed for that to be a valid stream, and the position difference of every update
is one edge of the surface.

Without a base mesh (``roots_in_base=False``, what the reference SDK's writer makes: minimum
resolution 0), only the vertices of degenerate faces stay in the base (no split makes such a
face); every other root splits off the vertex just before it, with no new faces and no moved
faces (its component is still collapsed into it), and the very first vertex, when nothing is
left in the base, is the first update, predicted from the origin.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

__all__ = ["CollapseOrder", "collapse_order", "collapse_faces"]


@dataclass(frozen=True, eq=False)
class CollapseOrder:
    """The collapse sequence of one mesh.

    order      : (n,) int64 new -> old vertex index
    parent     : (n,) int64 split position of each new vertex, -1 for the base vertices
    n_base     : the number of base vertices (new indices 0 .. n_base - 1)
    faces      : (m, 3) int64 the faces in new vertex indices, in their original corner order
    tin, tout  : (n,) int64 preorder interval of each vertex's subtree (ancestor test)
    """

    order: np.ndarray
    parent: np.ndarray
    n_base: int
    faces: np.ndarray
    tin: np.ndarray
    tout: np.ndarray


_jit = numba.njit(cache=True, nogil=True)


@_jit
def _bfs(n, indptr, indices, forced):  # pragma: no cover - compiled
    """(order new -> old, parent in old indices, base count) of the breadth-first forest whose roots
    are the forced vertices, then the first vertex of every component without one."""
    visited = np.zeros(n, np.bool_)
    parent = np.full(n, -1, np.int64)
    base = np.empty(n, np.int64)
    nb = 0
    for v in range(n):
        if forced[v]:
            visited[v] = True
            base[nb] = v
            nb += 1
    rest = np.empty(n, np.int64)
    nr = 0
    head = 0
    # sources: the forced vertices first (all of them, one wave), then every component's first vertex
    queue = np.empty(n, np.int64)
    q_end = 0
    for i in range(nb):
        queue[q_end] = base[i]
        q_end += 1
    v0 = 0
    while True:
        while head < q_end:
            u = queue[head]
            head += 1
            for e in range(indptr[u], indptr[u + 1]):
                w = indices[e]
                if not visited[w]:
                    visited[w] = True
                    parent[w] = u
                    rest[nr] = w
                    nr += 1
                    queue[q_end] = w
                    q_end += 1
        while v0 < n and visited[v0]:
            v0 += 1
        if v0 == n:
            break
        visited[v0] = True
        base[nb] = v0
        nb += 1
        queue[q_end] = v0
        q_end += 1
    order = np.empty(n, np.int64)
    order[:nb] = base[:nb]
    order[nb:] = rest[:nr]
    return order, parent, nb


@_jit
def _adjacency(n, faces):  # pragma: no cover - compiled
    """(indptr (n + 1,), indices) of the vertex neighbours along face edges, in face order
    (an edge of two faces is listed twice; self-loops of degenerate faces are left out)."""
    deg = np.zeros(n + 1, np.int64)
    for f in range(faces.shape[0]):
        for c in range(3):
            a = faces[f, c]
            b = faces[f, c + 1 if c < 2 else 0]
            if a != b:
                deg[a + 1] += 1
                deg[b + 1] += 1
    for v in range(n):
        deg[v + 1] += deg[v]
    fill = deg[:n].copy()
    indices = np.empty(deg[n], np.int64)
    for f in range(faces.shape[0]):
        for c in range(3):
            a = faces[f, c]
            b = faces[f, c + 1 if c < 2 else 0]
            if a != b:
                indices[fill[a]] = b
                fill[a] += 1
                indices[fill[b]] = a
                fill[b] += 1
    return deg, indices


@_jit
def _preorder(parent):  # pragma: no cover - compiled
    """(tin, tout): u is an ancestor-or-self of v iff tin[u] <= tin[v] < tout[u]."""
    n = parent.shape[0]
    count = np.zeros(n + 1, np.int64)
    for v in range(n):
        if parent[v] >= 0:
            count[parent[v] + 1] += 1
    for v in range(n):
        count[v + 1] += count[v]
    child = np.empty(max(n, 1), np.int64)
    fill = count[:n].copy()
    for v in range(n):
        p = parent[v]
        if p >= 0:
            child[fill[p]] = v
            fill[p] += 1
    tin = np.empty(n, np.int64)
    tout = np.empty(n, np.int64)
    stack = np.empty(n, np.int64)
    it = np.empty(n, np.int64)
    clock = 0
    for r in range(n):
        if parent[r] >= 0:
            continue
        top = 0
        stack[0] = r
        it[0] = count[r]
        tin[r] = clock
        clock += 1
        while top >= 0:
            u = stack[top]
            if it[top] < count[u + 1]:
                w = child[it[top]]
                it[top] += 1
                top += 1
                stack[top] = w
                it[top] = count[w]
                tin[w] = clock
                clock += 1
            else:
                tout[u] = clock
                top -= 1
    return tin, tout


def collapse_order(n: int, faces: np.ndarray, roots_in_base: bool = True) -> CollapseOrder:
    """The collapse sequence of a mesh of n positions and faces (m, 3) int64.

    roots_in_base : the base holds one root per connected component (True), or only the
        vertices of degenerate faces (False: the other roots become updates, see above).
    """
    faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    degenerate = (faces[:, 0] == faces[:, 1]) | (faces[:, 1] == faces[:, 2]) | (faces[:, 0] == faces[:, 2])
    forced = np.zeros(n, np.bool_)
    forced[faces[degenerate].ravel()] = True
    indptr, indices = _adjacency(n, faces)
    order, parent_old, nb = _bfs(n, indptr, indices, forced)
    rank = np.empty(n, np.int64)
    rank[order] = np.arange(n)
    po = parent_old[order]
    parent = np.where(po >= 0, rank[np.maximum(po, 0)], -1)
    if not roots_in_base:
        # the forced vertices come first in the order, then the other roots: chain those
        n_forced = int(forced.sum())
        roots = np.arange(max(n_forced, 1), nb)
        parent[roots] = roots - 1
        nb = n_forced
    tin, tout = _preorder(parent)
    return CollapseOrder(order, parent, int(nb), rank[faces] if len(faces) else faces, tin, tout)


@_jit
def collapse_faces(nb, parent, fo, degenerate):  # pragma: no cover - compiled
    """Collapse vertices n-1 .. nb into their parents, in that order.

    Returns (death, third, left, cur): death[f] is the update that creates face f (-1: a base
    face); third[f] its third position then; left[f] its orientation; cur (m, 3) the base faces'
    corners at the base resolution (the other rows are scratch).
    """
    n = parent.shape[0]
    m = fo.shape[0]
    cur = fo.copy()
    head = np.full(n, -1, np.int64)
    nxt = np.full(3 * m, -1, np.int64)
    dead = degenerate.copy()
    for f in range(m):
        if dead[f]:
            continue
        for c in range(3):
            e = 3 * f + c
            v = cur[f, c]
            nxt[e] = head[v]
            head[v] = e
    death = np.full(m, -1, np.int64)
    third = np.full(m, -1, np.int64)
    left = np.zeros(m, np.bool_)
    for k in range(n - 1, nb - 1, -1):
        s = parent[k]
        e = head[k]
        keep_head = -1
        keep_tail = -1
        while e != -1:
            ne = nxt[e]
            f = e // 3
            c = e - 3 * f
            if not dead[f]:
                c1 = c + 1 if c < 2 else 0
                c2 = c1 + 1 if c1 < 2 else 0
                if cur[f, c1] == s:  # (new, split, third): right
                    dead[f] = True
                    death[f] = k
                    third[f] = cur[f, c2]
                elif cur[f, c2] == s:  # (new, third, split) = (split, new, third): left
                    dead[f] = True
                    death[f] = k
                    third[f] = cur[f, c1]
                    left[f] = True
                else:
                    cur[f, c] = s
                    if keep_head == -1:
                        keep_head = e
                    else:
                        nxt[keep_tail] = e
                    keep_tail = e
            e = ne
        head[k] = -1
        if keep_head != -1:
            nxt[keep_tail] = head[s]
            head[s] = keep_head
    return death, third, left, cur
