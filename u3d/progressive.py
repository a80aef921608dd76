"""The CLOD progressive mesh continuation (ECMA-363 clause 9.6.1.3): a small base mesh, then one
resolution update (vertex split) per remaining position, as numba kernels.

Collapse sequence. Vertices are renumbered: the base vertices first (one root per connected
component, every unused vertex, and every vertex of a degenerate face), then the others in
breadth-first order from the roots, so that each vertex's spanning-tree parent (a neighbour on the
surface) has a smaller index. Update k splits vertex k off its parent: read backwards, vertex k is
collapsed into its parent; the faces that then hold the parent twice disappear (they are the
split's new faces) and the other faces holding k get the parent instead (the split's moved
faces). No link condition is needed for that to be a valid stream, and the position difference of
every update is one edge of the surface.

What the stream codes depends on the decoder's own state: the set of faces at the split position,
in decreasing face index order, the set of positions they use (local third-position indices
count in it, decreasing), and the stay/move predictions made from the faces already seen. One
kernel (:func:`_updates`) therefore runs both ways: encoding, it keeps the same state a decoder
keeps and writes what the original mesh asks for; decoding, it reads those values instead.

Content: positions, faces, optional per-vertex diffuse colours (8-bit, decoded exactly at the
colour step 1/255) and optional per-corner UVs (one 2-D layer), normals excluded (mesh
attribute bit 0), one shading.
Each update adds one colour, its vertex's, as a difference from the split position's colour; the
reference decoder keeps colours as B, G, R, A in memory and codes those differences in that
channel order, so this module does too.

Texture coordinates (one layer of 2-D UVs per corner): a wedge is a distinct (vertex, UV) pair,
so a vertex on a seam has several. Wedges are numbered by vertex; the base mesh holds the base
vertices' wedges exactly (F32) and update k adds vertex k's, each coded as a difference from the
mean of the texcoords at the split position, quantised on the declaration's texcoord inverse
quantisation (:attr:`Progressive.uv_step`, default 2^-14: a quarter texel at 4096 texels), so
every added UV is decoded within half a step. A corner shows its own wedge once it is at its own
vertex and, while it sits at an ancestor p, the wedge of p nearest in UV; so a moved face's
split corner changes to a wedge of the new vertex (coded as a new index), and a new face's
split, new and third corners are coded as repeated, local (in the split or third position's
texcoord set, decreasing) or global indices. Per face, the decoder reads the diffuse colour
before the texcoord (moved faces, then new faces), and so does this module. Checked against the
reference decoder: texcoord counts and every corner's UV equal to this module's decoding.
Models with normals are written as a base mesh (:mod:`u3d.build` falls back).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from . import coder
from .coder import STATIC_FULL, get_compressed, put_compressed

__all__ = ["Progressive", "CollapseOrder", "collapse_order", "encode_updates", "decode_updates",
           "PositionStepError", "UVStepError", "UV_STEP"]

# Contexts of the resolution update (the reference implementation's numbering, clause 9.6.1.3).
CTX_NEW_FACES = 1
CTX_ORIENTATION = 2
CTX_THIRD_TYPE = 3
CTX_LOCAL_THIRD = 4
CTX_STAY_MOVE = 15  # + prediction 0..4
CTX_POS_SIGNS = 20
CTX_POS_X = 21
CTX_SHADING = 65
CTX_NEW_DIFFUSE = 99
CTX_NEW_SPECULAR = 101
CTX_NEW_TEXCOORDS = 123
CTX_DIFFUSE_SIGNS = 100
CTX_COLOR_R = 60  # .. 63, the four channels in the decoder's memory order (see _MEMORY)
CTX_KEEP_CHANGE = 104
CTX_CHANGE_TYPE = 105
CTX_CHANGE_NEW = 106
CTX_CHANGE_LOCAL = 107
CTX_CHANGE_GLOBAL = 108
CTX_COLOR_DUP = 56
CTX_COLOR_TYPE = 55
CTX_COLOR_LOCAL = 119
CTX_COLOR_GLOBAL = 120
CTX_TEX_SIGNS = 103
CTX_TEX_U = 33  # .. 36: U, V, S, T
CTX_TEX_KEEP_CHANGE = 114
CTX_TEX_CHANGE_TYPE = 115
CTX_TEX_CHANGE_NEW = 116
CTX_TEX_CHANGE_LOCAL = 117
CTX_TEX_CHANGE_GLOBAL = 118
CTX_TEX_DUP = 39
CTX_TEX_TYPE = 29
CTX_TEX_LOCAL = 121
CTX_TEX_GLOBAL = 122
CHANGE, KEEP = 1, 2
INDEX_NEW, INDEX_LOCAL, INDEX_GLOBAL = 1, 2, 3
DUPLICATE_BIT = (1, 2, 4)  # a new face's split, new, third corner repeats the previous new face's
# The reference decoder keeps a colour as B, G, R, A in memory and codes the progressive colour
# differences channel by channel in that order (the base mesh stores R, G, B, A): memory channel
# c is RGBA channel _MEMORY[c].
_MEMORY = np.array([2, 1, 0, 3], np.int64)

UV_STEP = 2.0**-14  # the default texcoord inverse quantisation: a quarter texel of a 4096-texel texture

LEFT, RIGHT = 1, 2  # orientation: (split, new, third) or (new, split, third)
LOCAL, GLOBAL = 1, 2  # third position index: in the local position set, or any position
STAY, MOVE = 0, 1
PREDICT_NONE, PREDICT_MOVE, PREDICT_STAY, PREDICT_MOVE2, PREDICT_STAY2 = 0, 1, 2, 3, 4

_ADAPTIVE = (CTX_NEW_FACES, CTX_ORIENTATION, CTX_THIRD_TYPE, CTX_LOCAL_THIRD, 15, 16, 17, 18, 19,
             CTX_POS_SIGNS, 21, 22, 23, CTX_SHADING, CTX_NEW_DIFFUSE, CTX_NEW_SPECULAR, CTX_NEW_TEXCOORDS,
             CTX_DIFFUSE_SIGNS, 60, 61, 62, 63, CTX_KEEP_CHANGE, CTX_CHANGE_TYPE, CTX_CHANGE_NEW, CTX_CHANGE_LOCAL,
             CTX_CHANGE_GLOBAL, CTX_COLOR_DUP, CTX_COLOR_TYPE, CTX_COLOR_LOCAL, CTX_COLOR_GLOBAL,
             CTX_TEX_SIGNS, 33, 34, 35, 36, CTX_TEX_KEEP_CHANGE, CTX_TEX_CHANGE_TYPE, CTX_TEX_CHANGE_NEW,
             CTX_TEX_CHANGE_LOCAL, CTX_TEX_CHANGE_GLOBAL, CTX_TEX_DUP, CTX_TEX_TYPE, CTX_TEX_LOCAL, CTX_TEX_GLOBAL)
SLOT = np.zeros(128, dtype=np.int64)  # context -> row of the histogram array (0: static/plain)
for _i, _c in enumerate(_ADAPTIVE):
    SLOT[_c] = _i + 1
N_SLOTS = len(_ADAPTIVE) + 1

# Error codes the kernels return (decoding: what is wrong in the stream).
OK, NO_ROOM, BAD_SPLIT, BAD_VALUE, TOO_MANY_FACES, UNSUPPORTED, PAST_END = 0, -1, -2, -3, -4, -5, -6
_MESSAGES = {
    BAD_SPLIT: "a split position index is not below the resolution",
    BAD_VALUE: "a value is out of its range (orientation, index type, local index, stay/move flag, shading id)",
    TOO_MANY_FACES: "the updates make more faces than the declaration's face count",
    UNSUPPORTED: "an update adds colours or texture coordinates the shading has none of, or specular colours",
    PAST_END: "the updates run past the end of the block",
}


@dataclass(frozen=True)
class Progressive:
    """The encoder option of :func:`u3d.encode` that writes meshes progressively.

    position_step : the position quantisation step (the declaration's inverse quantisation), in
        scene units: every decoded position is within half a step (plus float32 rounding) of the
        given one. Use the scan's real precision, e.g. 0.0001 for 0.1 mm in metres.
    uv_step : the texture coordinate quantisation step of the updates (the declaration's texcoord
        inverse quantisation): every UV a resolution update adds is decoded within half a step
        (plus float32 rounding); the base mesh's UVs are exact. The default 2^-14 is a quarter
        texel of a 4096-texel texture.
    Per-vertex colours are kept exactly; meshes with normals are written as base meshes.
    """

    position_step: float
    uv_step: float = UV_STEP


class PositionStepError(ValueError):
    """A position difference does not fit a U32 magnitude at the given step."""


class UVStepError(ValueError):
    """A texture coordinate difference does not fit a U32 magnitude at the given UV step."""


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
# The resolution-update kernels run without numba's reference counting (_nrt=False): they allocate
# nothing (their scratch arrays come from _State), so the atomic increments and decrements numba
# would add around every array view and call (about 40 % of the time on a coloured mesh) are gone.
_kernel = numba.njit(cache=True, nogil=True, _nrt=False)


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


def collapse_order(n: int, faces: np.ndarray) -> CollapseOrder:
    """The collapse sequence of a mesh of n positions and faces (m, 3) int64."""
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
    tin, tout = _preorder(parent)
    return CollapseOrder(order, parent, int(nb), rank[faces] if len(faces) else faces, tin, tout)


@_jit
def _collapse(nb, parent, fo, degenerate):  # pragma: no cover - compiled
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


@numba.njit("Tuple((UniTuple(int64, 4), int64))(boolean, uint8[::1], UniTuple(int64, 4), int32[:, ::1], int64, int64, int64)",
            cache=True, nogil=True, _nrt=False)
def _code(enc, buf, s, hists, context, value, nbytes):  # pragma: no cover - compiled
    """Write value (enc) or read one; returns (state, value), value -1 when corrupt."""
    h = hists[SLOT[context]] if context < 128 else hists[0]
    if enc:
        s, ok = put_compressed(buf, s, h, context, value, nbytes)
        return s, value if ok else -1
    return get_compressed(buf, s, h, context, nbytes)


@_kernel
def _set_insert_desc(arr, size, v):  # pragma: no cover - compiled
    """Insert v into arr[:size] kept in decreasing order (no duplicates); returns the new size."""
    i = 0
    while i < size and arr[i] > v:
        i += 1
    if i < size and arr[i] == v:
        return size
    j = size
    while j > i:
        arr[j] = arr[j - 1]
        j -= 1
    arr[i] = v
    return size + 1


@_kernel
def _tex_of(w, p, wvert, wptr, wuv):  # pragma: no cover - compiled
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
def _tex_at(w, p, wvert, wptr, wuv):  # pragma: no cover - compiled
    """:func:`_tex_of`, with its common case (the corner at its own vertex) inlined."""
    return w if wvert[w] == p else _tex_of(w, p, wvert, wptr, wuv)


@_kernel
def _attr_set(out, pos, head, pool_val, pool_next, dface, dattr):  # pragma: no cover - compiled
    """The size of out[:size]: the attribute indices dattr at the corners at position pos of its
    faces, decreasing; -1 if out is full (it holds every attribute index plus one)."""
    size = 0
    e = head[pos]
    while e != -1:
        f = pool_val[e]
        for c in range(3):
            if dface[f, c] == pos:
                if size == out.shape[0]:
                    return -1
                size = _set_insert_desc(out, size, dattr[f, c])
                break
        e = pool_next[e]
    return size


@_jit
def _base_tex(base_faces, base_wedges, wvert, wptr, wuv):  # pragma: no cover - compiled
    """The texture coordinate at each base-mesh corner (see :func:`_tex_of`)."""
    out = np.empty_like(base_faces)
    for f in range(base_faces.shape[0]):
        for c in range(3):
            out[f, c] = _tex_of(base_wedges[f, c], base_faces[f, c], wvert, wptr, wuv)
    return out


@numba.njit(cache=True, nogil=True, inline="always")
def _mean_of(table, rows, n, out):  # pragma: no cover - compiled
    """out (4,) float32 = the mean of table[rows[:n]] (T, 4) float32, summed in float32 in
    that order as the reference decoder does; zeros when n is 0 (the prediction of an update)."""
    for c in range(4):
        acc = np.float32(0.0)
        for i in range(n):
            acc = acc + table[rows[i], c]
        out[c] = acc / np.float32(n) if n > 0 else np.float32(0.0)


@numba.njit(cache=True, nogil=True, inline="always")
def _difference(enc, buf, s, hists, ctx_signs, ctx_first, signs, mags, n, iq, pred, out):  # pragma: no cover
    """Code a quantised difference of n components both ways: its sign bits (bit c: component c
    is negative), then each magnitude in context ctx_first + c. mags (n,) int64 holds the
    magnitudes to write (encoding) and gets the ones read; out[c] = pred[c] +/- float32(iq) *
    magnitude, in float32 as the decoder computes it. Returns (state, ok)."""
    s, signs = _code(enc, buf, s, hists, ctx_signs, signs, 1)
    if signs < 0:
        return s, False
    for c in range(n):
        s, mags[c] = _code(enc, buf, s, hists, ctx_first + c, mags[c], 4)
        if mags[c] < 0:
            return s, False
        r = np.float32(iq) * np.float32(mags[c])
        if signs & (1 << c):
            r = -r
        out[c] = r + pred[c]
    return s, True


@numba.njit(cache=True, nogil=True, inline="always")
def _new_face_attributes(enc, buf, s, hists, ctx_dup, ctx_type, ctx_local, ctx_global, want, prev,
                         split_set, n_split, third_set, n_third, count, is_left, out, fi):  # pragma: no cover
    """Code the colour or texcoord indices of new face fi at its split, new and third corners, both ways.

    Each corner repeats the previous new face's (a bit of the duplicate flags), or is an index in
    the split position's set (split and new corners) or the third position's (third corner), or a
    global index below count. want (3,): the indices to write (encoding); prev (3,): the previous
    face's, replaced by this face's; out (M, 3): the corner attribute table, row fi written in
    the face's corner order. Returns (state, ok); ok False when a read value is out of range.
    """
    dup = 0
    if enc:
        for which in range(3):
            if want[which] == prev[which]:
                dup |= DUPLICATE_BIT[which]
    s, dup = _code(enc, buf, s, hists, ctx_dup, dup, 1)
    if dup < 0 or dup > 7:
        return s, False
    for which in range(3):
        if dup & DUPLICATE_BIT[which]:
            continue
        arr = third_set if which == 2 else split_set
        size = n_third if which == 2 else n_split
        kind = INDEX_GLOBAL
        local = 0
        if enc:
            for i in range(size):
                if arr[i] == want[which]:
                    kind = INDEX_LOCAL
                    local = i
                    break
        s, kind = _code(enc, buf, s, hists, ctx_type, kind, 1)
        if kind == INDEX_LOCAL:
            s, local = _code(enc, buf, s, hists, ctx_local, local, 4)
            if local < 0 or local >= size:
                return s, False
            prev[which] = arr[local]
        elif kind == INDEX_GLOBAL:
            s, v = _code(enc, buf, s, hists, ctx_global, want[which], 4)
            if v < 0 or v >= count:
                return s, False
            prev[which] = v
        else:
            return s, False
    if is_left:
        out[fi, 0], out[fi, 1] = prev[0], prev[1]
    else:
        out[fi, 0], out[fi, 1] = prev[1], prev[0]
    out[fi, 2] = prev[2]
    return s, True


@_kernel
def _updates(enc, buf, s, hists, start, end, iq,
             dpos, dface, dorig, nfaces, head, pool_val, pool_next, free,
             colored, ciq, dcol, dfc, ncol,
             textured, tiq, dtex, dft, ntex, dwedge,
             # encoding only (empty arrays when decoding):
             positions, parent, new_ptr, new_faces, fo, third_of, left_of, tin, tout, colors,
             wptr, wuv, wvert, cw,
             lists, marks, small, fsmall):  # pragma: no cover
    """Code the resolution updates start .. end - 1 (one block), both ways.

    State, shared by consecutive blocks: dpos (n, 3) float32 decoded positions; dface (M, 3)
    int64 decoded faces, nfaces[0] of them; dorig (M, 3) the original (renumbered) vertex at each
    decoded corner (encoding only); head (n,) the first node of each position's face set, a
    linked list of pool_val / pool_next in decreasing face order; free[0] the free-list head,
    free[1] the next unused node.

    Colours (colored: the one shading has per-vertex diffuse colours): ciq the diffuse inverse
    quantisation; dcol (C, 4) float32 the decoded colours in the decoder's memory order B, G, R, A,
    ncol[0] of them; dfc (M, 3) int64 the colour index at each decoded corner. Encoding, vertex v
    gets colour v (the base vertices' from the base mesh, every update adds one).

    Texture coordinates (textured: the one shading has one 2-D layer): tiq the texcoord inverse
    quantisation; dtex (T, 4) float32 decoded, ntex[0] of them; dft (M, 3) int64 the texcoord at
    each decoded corner; dwedge (M, 3) the final texcoord (wedge) of each decoded corner (encoding).
    Encoding, wedges (distinct (vertex, UV) pairs) are numbered by vertex: vertex v's are
    wptr[v] .. wptr[v + 1] - 1, wuv (W, 2) their UVs, wvert (W,) their vertex, cw (m, 3) each
    original corner's wedge; a corner at position p shows :func:`_tex_of` (its wedge at its own
    vertex). Update k adds vertex k's wedges, predicted from the split position's texcoords.

    Encoding: positions (n, 3) float32 renumbered; colors (n, 4) uint8 RGBA renumbered; parent (n,); new faces of update k are
    new_faces[new_ptr[k]:new_ptr[k + 1]] (original ids) with third_of / left_of; fo (m, 3) the
    faces renumbered; tin / tout the ancestor test. Returns (state, code, k): code OK, or an
    error code (NO_ROOM: grow buf and start again) at update k.

    Scratch (:meth:`_State.scratch`): lists (9, L) int64 with L past every face, position, colour
    and texcoord count; marks (4, n) int64 filled with -1; small (7, 4) int64; fsmall (3, 4) float32 (row 2 stays zero).
    """
    n = dpos.shape[0]
    cap_faces = dface.shape[0]
    bset, cset, moved, pend, scol, tcol, tpend, tsp, tth = (lists[0], lists[1], lists[2], lists[3], lists[4],
                                                            lists[5], lists[6], lists[7], lists[8])
    leftset, rightset, moveset, stayset = marks[0], marks[1], marks[2], marks[3]
    mags, cm, tm = small[0, :3], small[1], small[2]
    # a new face's colour / texcoord at its split, new and third corners: as wanted (encoding),
    # and as coded for the face before
    cwant, twant, cprev, tprev = small[3, :3], small[4, :3], small[5, :3], small[6, :3]
    cpred, tpred, origin = fsmall[0], fsmall[1], fsmall[2, :3]
    nbuf = buf.shape[0]
    for k in range(start, end):
        if (s[3] >> 3) + 64 > nbuf:
            return s, (NO_ROOM if enc else PAST_END), k
        # 1. split position, static context of the resolution; the first position of a mesh
        # without a base mesh (k = 0, only when decoding) splits off nothing and is predicted
        # from zero
        if k > 0:
            sp = parent[k] if enc else 0
            s, sp = _code(enc, buf, s, hists, STATIC_FULL + k, sp, 4)
            if sp < 0 or sp >= k:
                return s, BAD_SPLIT, k
            e = head[sp]
        else:
            s, sp = _code(enc, buf, s, hists, 0, 0, 4)
            sp = -1
            e = -1
        # B: faces at the split position (decreasing); C: their positions but the split
        nb_ = 0
        while e != -1:
            if nb_ == bset.shape[0]:
                return s, TOO_MANY_FACES, k
            bset[nb_] = pool_val[e]
            nb_ += 1
            e = pool_next[e]
        if enc and (s[3] >> 3) + 8 * (16 + nb_ + 4 * (new_ptr[k + 1] - new_ptr[k])) + 64 > nbuf:
            return s, NO_ROOM, k
        nc = 0
        for i in range(nb_):
            f = bset[i]
            for c in range(3):
                v = dface[f, c]
                if v != sp:
                    nc = _set_insert_desc(cset, nc, v)
        # the colours at the split position (decreasing colour index). Encoding, colour v is
        # vertex v's and every corner at position p shows colour p (base corners index their
        # position, new faces' corners are their positions, a moved corner takes the new colour
        # k), so the set is {sp}, or empty while sp has no face, without walking the faces
        nsc = 0
        if colored:
            if enc:
                scol[0] = sp
                nsc = 1 if nb_ > 0 else 0
            elif sp >= 0:
                nsc = _attr_set(scol, sp, head, pool_val, pool_next, dface, dfc)
                if nsc < 0:
                    return s, TOO_MANY_FACES, k
        # 2. new diffuse colours: differences from the mean of the split position's colours
        n_old_col = ncol[0]
        s, ndc = _code(enc, buf, s, hists, CTX_NEW_DIFFUSE, 1 if colored else 0, 2)
        if ndc < 0 or (ndc > 0 and not colored):
            return s, (BAD_VALUE if ndc < 0 else UNSUPPORTED), k
        if n_old_col + ndc > dcol.shape[0]:
            return s, TOO_MANY_FACES, k
        if ndc > 0:
            _mean_of(dcol, scol, nsc, cpred)
            for j in range(ndc):
                csigns = 0
                if enc:
                    for c in range(4):
                        wantc = np.int64(colors[k, _MEMORY[c]])
                        jq = np.rint((np.float64(wantc) / 255.0 - np.float64(cpred[c])) / np.float64(ciq))
                        best = jq
                        for dj in (0.0, -1.0, 1.0):
                            r = np.float32(ciq) * np.float32(abs(jq + dj))
                            if jq + dj < 0:
                                r = -r
                            if np.rint(np.float64(r + cpred[c]) * 255.0) == wantc:
                                best = jq + dj
                                break
                        cm[c] = np.int64(abs(best))
                        if best < 0:
                            csigns |= 1 << c
                s, ok = _difference(enc, buf, s, hists, CTX_DIFFUSE_SIGNS, CTX_COLOR_R, csigns, cm, 4, ciq, cpred,
                                    dcol[n_old_col + j])
                if not ok:
                    return s, BAD_VALUE, k
        # specular colours: none
        s, cnt = _code(enc, buf, s, hists, CTX_NEW_SPECULAR, 0, 2)
        if cnt != 0:
            return s, UNSUPPORTED, k
        # new texture coordinates: differences from the mean of the split position's ones
        n_old_tex = ntex[0]
        ntsp = 0
        if textured:
            if enc and wptr[sp + 1] - wptr[sp] == 1:  # every corner at sp shows a wedge of sp: its one
                tsp[0] = wptr[sp]
                ntsp = 1 if nb_ > 0 else 0
            elif sp >= 0:
                ntsp = _attr_set(tsp, sp, head, pool_val, pool_next, dface, dft)
                if ntsp < 0:
                    return s, TOO_MANY_FACES, k
        ntc = (wptr[k + 1] - wptr[k]) if (enc and textured) else 0
        s, ntc = _code(enc, buf, s, hists, CTX_NEW_TEXCOORDS, ntc, 2)
        if ntc < 0 or (ntc > 0 and not textured):
            return s, (BAD_VALUE if ntc < 0 else UNSUPPORTED), k
        if n_old_tex + ntc > dtex.shape[0]:
            return s, TOO_MANY_FACES, k
        if enc and (s[3] >> 3) + 8 * (8 + 5 * ntc) + 64 > nbuf:
            return s, NO_ROOM, k
        if ntc > 0:
            _mean_of(dtex, tsp, ntsp, tpred)
            for j in range(ntc):
                tsigns = 0
                if enc:
                    for c in range(4):
                        want = np.float64(wuv[wptr[k] + j, c]) if c < 2 else 0.0
                        jq = np.rint((want - np.float64(tpred[c])) / np.float64(tiq))
                        best = jq
                        bd = np.inf
                        for dj in (0.0, -1.0, 1.0):
                            q = jq + dj
                            r = np.float32(tiq) * np.float32(abs(q))
                            if q < 0:
                                r = -r
                            d = abs(np.float64(r + tpred[c]) - want)
                            if d < bd:
                                bd = d
                                best = q
                        if abs(best) >= 4294967296.0:
                            return s, BAD_VALUE, k
                        tm[c] = np.int64(abs(best))
                        if best < 0 and tm[c] > 0:
                            tsigns |= 1 << c
                s, ok = _difference(enc, buf, s, hists, CTX_TEX_SIGNS, CTX_TEX_U, tsigns, tm, 4, tiq, tpred,
                                    dtex[n_old_tex + j])
                if not ok:
                    return s, BAD_VALUE, k
        # 3. new faces
        n_new = new_ptr[k + 1] - new_ptr[k] if enc else 0
        s, n_new = _code(enc, buf, s, hists, CTX_NEW_FACES, n_new, 4)
        if n_new < 0:
            return s, BAD_VALUE, k
        f0 = nfaces[0]
        if f0 + n_new > cap_faces:
            return s, TOO_MANY_FACES, k
        for j in range(n_new):
            s, sh = _code(enc, buf, s, hists, CTX_SHADING, 0, 4)
            if sh != 0:
                return s, BAD_VALUE, k
            if enc:
                of = new_faces[new_ptr[k] + j]
                t = third_of[of]
                orient = LEFT if left_of[of] else RIGHT
                kind = GLOBAL
                local = 0
                for i in range(nc):
                    if cset[i] == t:
                        kind = LOCAL
                        local = i
                        break
            else:
                orient = 0
                kind = 0
                local = 0
                t = 0
            s, orient = _code(enc, buf, s, hists, CTX_ORIENTATION, orient, 1)
            s, kind = _code(enc, buf, s, hists, CTX_THIRD_TYPE, kind, 1)
            if (orient != LEFT and orient != RIGHT) or (kind != LOCAL and kind != GLOBAL):
                return s, BAD_VALUE, k
            if kind == LOCAL:
                s, local = _code(enc, buf, s, hists, CTX_LOCAL_THIRD, local, 4)
                if local < 0 or local >= nc:
                    return s, BAD_VALUE, k
                t = cset[local]
            else:
                s, t = _code(enc, buf, s, hists, STATIC_FULL + k, t, 4)
                if t < 0 or t >= k:
                    return s, BAD_VALUE, k
                if nc == cset.shape[0]:
                    return s, TOO_MANY_FACES, k
                nc = _set_insert_desc(cset, nc, t)
            fi = f0 + j
            if orient == LEFT:
                leftset[t] = k
                dface[fi, 0] = sp
                dface[fi, 1] = k
            else:
                rightset[t] = k
                dface[fi, 0] = k
                dface[fi, 1] = sp
            dface[fi, 2] = t
            if enc:
                # the original vertices at the decoded corners: the new vertex's corner is the
                # one whose original vertex is in k's subtree; the others follow (see _collapse)
                ck = 0
                for c in range(3):
                    x = fo[of, c]
                    if tin[k] <= tin[x] and tin[x] < tout[k]:
                        ck = c
                c1 = ck + 1 if ck < 2 else 0
                c2 = c1 + 1 if c1 < 2 else 0
                if orient == LEFT:  # original cyclic order (new, third, split)
                    dorig[fi, 0] = fo[of, c2]
                    dorig[fi, 1] = fo[of, ck]
                    dorig[fi, 2] = fo[of, c1]
                    if textured:
                        dwedge[fi, 0] = cw[of, c2]
                        dwedge[fi, 1] = cw[of, ck]
                        dwedge[fi, 2] = cw[of, c1]
                else:  # (new, split, third)
                    dorig[fi, 0] = fo[of, ck]
                    dorig[fi, 1] = fo[of, c1]
                    dorig[fi, 2] = fo[of, c2]
                    if textured:
                        dwedge[fi, 0] = cw[of, ck]
                        dwedge[fi, 1] = cw[of, c1]
                        dwedge[fi, 2] = cw[of, c2]
        # 4. stay or move, for each face at the split position, in decreasing order
        n_moved = 0
        for i in range(nb_):
            f = bset[i]
            x0 = dface[f, 0]
            x1 = dface[f, 1]
            x2 = dface[f, 2]
            pred = PREDICT_NONE
            corner = -1
            if sp == x0:
                p1, p2, corner = x1, x2, 0
            elif sp == x1:
                p1, p2, corner = x2, x0, 1
            elif sp == x2:
                p1, p2, corner = x0, x1, 2
            else:
                p1, p2 = -1, -1
            if corner >= 0:
                if rightset[p1] == k:
                    pred = PREDICT_MOVE
                elif rightset[p2] == k:
                    pred = PREDICT_STAY
                elif leftset[p1] == k:
                    pred = PREDICT_STAY
                elif leftset[p2] == k:
                    pred = PREDICT_MOVE
            if pred == PREDICT_NONE and (moveset[x0] == k or moveset[x1] == k or moveset[x2] == k):
                pred = PREDICT_MOVE2
            if pred == PREDICT_NONE and (stayset[x0] == k or stayset[x1] == k or stayset[x2] == k):
                pred = PREDICT_STAY2
            flag = STAY
            if enc and corner >= 0:
                x = dorig[f, corner]
                if tin[k] <= tin[x] and tin[x] < tout[k]:
                    flag = MOVE
            s, flag = _code(enc, buf, s, hists, CTX_STAY_MOVE + pred, flag, 1)
            if flag != STAY and flag != MOVE:
                return s, BAD_VALUE, k
            if flag == MOVE:
                if corner < 0:
                    return s, BAD_VALUE, k
                moved[n_moved] = f
                n_moved += 1
                moveset[x0] = k
                moveset[x1] = k
                moveset[x2] = k
                moveset[sp] = -2
            else:
                stayset[x0] = k
                stayset[x1] = k
                stayset[x2] = k
                stayset[sp] = -2
        # moved faces, each in turn: its diffuse colour, then its texcoord, at the split corner:
        # keep it or change it (to the new colour / the new vertex's texcoord)
        if colored or textured:
            for i in range(n_moved):
                f = moved[i]
                corner = 0 if dface[f, 0] == sp else (1 if dface[f, 1] == sp else 2)
                if colored:
                    kc = CHANGE
                    s, kc = _code(enc, buf, s, hists, CTX_KEEP_CHANGE, kc, 1)
                    if kc == KEEP:
                        pend[i] = dfc[f, corner]
                    elif kc != CHANGE:
                        return s, BAD_VALUE, k
                    else:
                        s, kind = _code(enc, buf, s, hists, CTX_CHANGE_TYPE, INDEX_NEW, 1)
                        if kind == INDEX_NEW:
                            s, v = _code(enc, buf, s, hists, CTX_CHANGE_NEW, 0, 4)
                            v = v + n_old_col if v >= 0 else -1
                        elif kind == INDEX_LOCAL:
                            s, v = _code(enc, buf, s, hists, CTX_CHANGE_LOCAL, 0, 4)
                            v = scol[v] if 0 <= v < nsc else -1
                        elif kind == INDEX_GLOBAL:
                            s, v = _code(enc, buf, s, hists, CTX_CHANGE_GLOBAL, 0, 4)
                        else:
                            v = -1
                        if v < 0 or v >= n_old_col + ndc:
                            return s, BAD_VALUE, k
                        pend[i] = v
                if textured:
                    want = 0
                    kc = CHANGE
                    if enc:
                        want = _tex_at(dwedge[f, corner], k, wvert, wptr, wuv)
                        if want < 0:
                            return s, BAD_VALUE, k
                        kc = KEEP if want == dft[f, corner] else CHANGE
                    s, kc = _code(enc, buf, s, hists, CTX_TEX_KEEP_CHANGE, kc, 1)
                    if kc == KEEP:
                        tpend[i] = dft[f, corner]
                    elif kc != CHANGE:
                        return s, BAD_VALUE, k
                    else:
                        kind = INDEX_GLOBAL
                        value = want
                        if enc:
                            if want >= n_old_tex:
                                kind = INDEX_NEW
                                value = want - n_old_tex
                            else:
                                for x in range(ntsp):
                                    if tsp[x] == want:
                                        kind = INDEX_LOCAL
                                        value = x
                                        break
                        s, kind = _code(enc, buf, s, hists, CTX_TEX_CHANGE_TYPE, kind, 1)
                        if kind == INDEX_NEW:
                            s, v = _code(enc, buf, s, hists, CTX_TEX_CHANGE_NEW, value, 4)
                            v = v + n_old_tex if v >= 0 else -1
                        elif kind == INDEX_LOCAL:
                            s, v = _code(enc, buf, s, hists, CTX_TEX_CHANGE_LOCAL, value, 4)
                            v = tsp[v] if 0 <= v < ntsp else -1
                        elif kind == INDEX_GLOBAL:
                            s, v = _code(enc, buf, s, hists, CTX_TEX_CHANGE_GLOBAL, value, 4)
                        else:
                            v = -1
                        if v < 0 or v >= n_old_tex + ntc:
                            return s, BAD_VALUE, k
                        tpend[i] = v
            # new faces, each in turn: the colours, then the texcoords at their split, new and
            # third corners
            for j in range(n_new):
                fi = f0 + j
                is_left = dface[fi, 0] == sp and dface[fi, 1] == k
                t = dface[fi, 2]
                if colored:
                    if enc:  # {t} or empty, as the split position's set above
                        tcol[0] = t
                        nt = 1 if head[t] != -1 else 0
                    else:
                        nt = _attr_set(tcol, t, head, pool_val, pool_next, dface, dfc)
                        if nt < 0:
                            return s, TOO_MANY_FACES, k
                    cwant[0], cwant[1], cwant[2] = sp, k, t  # colour v is vertex v's
                    s, ok = _new_face_attributes(enc, buf, s, hists, CTX_COLOR_DUP, CTX_COLOR_TYPE, CTX_COLOR_LOCAL,
                                                 CTX_COLOR_GLOBAL, cwant, cprev, scol, nsc, tcol, nt,
                                                 n_old_col + ndc, is_left, dfc, fi)
                    if not ok:
                        return s, BAD_VALUE, k
                if textured:
                    if enc and wptr[t + 1] - wptr[t] == 1:  # as the split position's set above
                        tth[0] = wptr[t]
                        ntt = 1 if head[t] != -1 else 0
                    else:
                        ntt = _attr_set(tth, t, head, pool_val, pool_next, dface, dft)
                        if ntt < 0:
                            return s, TOO_MANY_FACES, k
                    if enc:
                        cs, cn = (0, 1) if is_left else (1, 0)
                        twant[0] = _tex_at(dwedge[fi, cs], sp, wvert, wptr, wuv)
                        twant[1] = _tex_at(dwedge[fi, cn], k, wvert, wptr, wuv)
                        twant[2] = _tex_at(dwedge[fi, 2], t, wvert, wptr, wuv)
                        if twant[0] < 0 or twant[1] < 0 or twant[2] < 0:
                            return s, BAD_VALUE, k
                    s, ok = _new_face_attributes(enc, buf, s, hists, CTX_TEX_DUP, CTX_TEX_TYPE, CTX_TEX_LOCAL,
                                                 CTX_TEX_GLOBAL, twant, tprev, tsp, ntsp, tth, ntt,
                                                 n_old_tex + ntc, is_left, dft, fi)
                    if not ok:
                        return s, BAD_VALUE, k
            for i in range(n_moved):
                f = moved[i]
                corner = 0 if dface[f, 0] == sp else (1 if dface[f, 1] == sp else 2)
                if colored:
                    dfc[f, corner] = pend[i]
                if textured:
                    dft[f, corner] = tpend[i]
        if colored:
            ncol[0] = n_old_col + ndc
        if textured:
            ntex[0] = n_old_tex + ntc
        # moved faces: their split corner becomes the new position; they leave the split's set
        # and form the new position's set (decreasing, as moved is)
        if n_moved:
            for i in range(n_moved):
                f = moved[i]
                if dface[f, 0] == sp:
                    dface[f, 0] = k
                elif dface[f, 1] == sp:
                    dface[f, 1] = k
                else:
                    dface[f, 2] = k
            prev = -1
            e = head[sp]
            i = 0
            while e != -1:
                ne = pool_next[e]
                if i < n_moved and pool_val[e] == moved[i]:
                    i += 1
                    if prev == -1:
                        head[sp] = ne
                    else:
                        pool_next[prev] = ne
                    pool_next[e] = free[0]
                    free[0] = e
                else:
                    prev = e
                e = ne
            tail = -1
            for i in range(n_moved):
                e = free[0]
                if e != -1:
                    free[0] = pool_next[e]
                else:
                    e = free[1]
                    free[1] += 1
                pool_val[e] = moved[i]
                pool_next[e] = -1
                if tail == -1:
                    head[k] = e
                else:
                    pool_next[tail] = e
                tail = e
        # new faces join the sets of their corners (the largest indices: at the front)
        for j in range(n_new):
            fi = f0 + j
            for c in range(3):
                v = dface[fi, c]
                dup = False
                for c0 in range(c):
                    if dface[fi, c0] == v:
                        dup = True
                if dup:
                    continue
                e = free[0]
                if e != -1:
                    free[0] = pool_next[e]
                else:
                    e = free[1]
                    free[1] += 1
                pool_val[e] = fi
                pool_next[e] = head[v]
                head[v] = e
        nfaces[0] = f0 + n_new
        # 5. the position: a quantised difference from the split position
        signs = 0
        if enc:
            for a in range(3):
                d = np.float32(positions[k, a] - dpos[sp, a])
                q = np.floor(0.5 + abs(np.float64(d)) / np.float64(iq))
                if q >= 4294967296.0:
                    return s, BAD_VALUE, k
                mags[a] = np.int64(q)
                if d < 0 and mags[a] > 0:
                    signs |= 1 << a
        s, ok = _difference(enc, buf, s, hists, CTX_POS_SIGNS, CTX_POS_X, signs, mags, 3, iq,
                            dpos[sp] if sp >= 0 else origin, dpos[k])
        if not ok:
            return s, BAD_VALUE, k
    return s, OK, end


@_jit
def _wedges(vertex, ubits, vbits, n):  # pragma: no cover - compiled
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


@_jit
def _init_sets(dface, nbf, head, pool_val, pool_next, free):  # pragma: no cover - compiled
    """The face sets of the base mesh's nbf faces (each face once per distinct corner)."""
    for f in range(nbf):
        for c in range(3):
            v = dface[f, c]
            if (c > 0 and dface[f, 0] == v) or (c > 1 and dface[f, 1] == v):
                continue
            e = free[1]
            free[1] += 1
            pool_val[e] = f
            pool_next[e] = head[v]
            head[v] = e


class _State:
    """The decoder state carried from one progressive block to the next (see :func:`_updates`)."""

    def __init__(self, n: int, m: int, base_positions: np.ndarray, base_faces: np.ndarray,
                 base_orig: np.ndarray | None = None, n_colors: int = 0, base_colors: np.ndarray | None = None,
                 base_color_faces: np.ndarray | None = None, n_tex: int = 0, base_tex: np.ndarray | None = None,
                 base_tex_faces: np.ndarray | None = None, base_wedges: np.ndarray | None = None) -> None:
        nb, nbf = len(base_positions), len(base_faces)
        self.textured = base_tex is not None
        self.dtex = np.zeros((n_tex if self.textured else 0, 4), np.float32)
        self.dft = np.full((max(m, nbf) if self.textured else 0, 3), -1, np.int64)
        self.dwedge = np.full((max(m, nbf) if base_wedges is not None else 0, 3), -1, np.int64)
        self.ntex = np.zeros(1, np.int64)
        if self.textured:
            bt = np.asarray(base_tex, np.float32).reshape(len(base_tex), -1)
            self.dtex[: len(bt), : bt.shape[1]] = bt
            self.dft[:nbf] = base_tex_faces
            self.ntex[0] = len(bt)
        if base_wedges is not None:
            self.dwedge[:nbf] = base_wedges
        self.colored = base_colors is not None
        self.dcol = np.zeros((n_colors if self.colored else 0, 4), np.float32)
        self.dfc = np.full((max(m, nbf) if self.colored else 0, 3), -1, np.int64)
        self.ncol = np.zeros(1, np.int64)
        if self.colored:
            # the base mesh's R, G, B, A in the decoder's memory order
            self.dcol[: len(base_colors)] = np.asarray(base_colors, np.float32)[:, _MEMORY]
            self.dfc[:nbf] = base_color_faces
            self.ncol[0] = len(base_colors)
        self.dpos = np.zeros((n, 3), np.float32)
        self.dpos[:nb] = base_positions
        self.dface = np.full((max(m, nbf), 3), -1, np.int64)
        self.dface[:nbf] = base_faces
        self.dorig = np.zeros((len(self.dface), 3) if base_orig is not None else (0, 3), np.int64)
        if base_orig is not None:
            self.dorig[:nbf] = base_orig
        self.nfaces = np.array([nbf], np.int64)
        self.head = np.full(n, -1, np.int64)
        self.pool_val = np.zeros(3 * len(self.dface) + 3, np.int64)
        self.pool_next = np.zeros(3 * len(self.dface) + 3, np.int64)
        self.free = np.array([-1, 0], np.int64)
        _init_sets(self.dface, nbf, self.head, self.pool_val, self.pool_next, self.free)
        # _updates' scratch: no set it keeps outgrows a face, position, colour or texcoord count
        width = max(len(self.dface), n, len(self.dcol), len(self.dtex)) + 64
        self._lists = np.empty((9, width), np.int64)
        self._marks = np.empty((4, n), np.int64)
        self._small = np.zeros((7, 4), np.int64)
        self._fsmall = np.zeros((3, 4), np.float32)

    def scratch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The scratch arrays of one _updates call (its last four arguments), marks reset to -1."""
        self._marks.fill(-1)
        return self._lists, self._marks, self._small, self._fsmall


_E = np.zeros(0, np.int64)
_E2 = np.zeros((0, 3), np.int64)
_EB = np.zeros(0, np.bool_)
_EF = np.zeros((0, 3), np.float32)
_EC = np.zeros((0, 4), np.uint8)
_EF4 = np.zeros((0, 4), np.float32)


@dataclass(frozen=True, eq=False)
class EncodedMesh:
    """One mesh, progressively: the base mesh, the coded updates, what a decoder rebuilds.

    base_positions (nb, 3) float32, base_faces (f, 3) int64: the base mesh; base_colors (nb, 4)
    float32 RGBA in 0..1 (vertex i has colour i) or None;
    updates : the coded resolution updates nb .. n - 1 (flushed), for one continuation block;
    positions (n, 3) float32 and faces (m, 3) int64: the decoded mesh, in decoder order; colors
    (n, 4) float32 RGBA decoded (vertex i's colour is i), or None;
    order (n,) int64: decoded vertex i is the given vertex order[i];
    base_texcoords (tb, 4) float32 (U, V, 0, 0) and base_tex_faces (f, 3) int64: the base mesh's
    texcoords and corner texcoord indices, or None; texcoords (T, 4) float32 decoded and
    tex_faces (m, 3) int64 the decoded corners' texcoords (faces' order), or None.
    """

    base_positions: np.ndarray
    base_faces: np.ndarray
    updates: bytes
    positions: np.ndarray
    faces: np.ndarray
    order: np.ndarray
    base_colors: np.ndarray | None = None
    colors: np.ndarray | None = None
    base_texcoords: np.ndarray | None = None
    base_tex_faces: np.ndarray | None = None
    texcoords: np.ndarray | None = None
    tex_faces: np.ndarray | None = None


COLOR_STEP = 1.0 / 255.0  # the diffuse inverse quantisation: 8-bit colours are decoded exactly


def encode_updates(positions: np.ndarray, faces: np.ndarray, step: float,
                   colors: np.ndarray | None = None, uvs: np.ndarray | None = None,
                   uv_step: float = UV_STEP) -> EncodedMesh:
    """Encode a mesh progressively: positions (n, 3) float32, faces (m, 3) int64, step > 0,
    colors (n, 4) uint8 RGBA per vertex or None (quantised at :data:`COLOR_STEP`), uvs (m, 3, 2)
    float32 per corner or None: the base mesh keeps its texcoords exactly, every update's are
    within uv_step / 2 (plus float32 rounding).

    Raises PositionStepError when a position difference is 2^31 steps or more, UVStepError when
    a UV difference is.
    """
    positions = np.ascontiguousarray(positions, dtype=np.float32)
    faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    n, m = len(positions), len(faces)
    co = collapse_order(n, faces)
    p = np.ascontiguousarray(positions[co.order])
    nb = co.n_base
    if n > nb:
        span = np.abs(p[nb:].astype(np.float64) - p[co.parent[nb:]].astype(np.float64)).max()
        if not span / step < 2.0**31:
            raise PositionStepError(f"an edge of {span:g} is {span / step:.3g} steps of {step:g}, past a U32 magnitude")
    fo = co.faces
    degenerate = (fo[:, 0] == fo[:, 1]) | (fo[:, 1] == fo[:, 2]) | (fo[:, 0] == fo[:, 2])
    death, third, left, cur = _collapse(nb, co.parent, fo, degenerate)
    alive = (death < 0) & ~degenerate
    base_faces = np.r_[cur[alive], fo[degenerate]]
    base_orig = np.r_[fo[alive], fo[degenerate]]
    created = np.flatnonzero(death >= 0)
    created = created[np.argsort(death[created], kind="stable")]
    new_ptr = np.zeros(n + 1, np.int64)
    new_ptr[1:] = np.cumsum(np.bincount(death[created], minlength=n))
    col = None if colors is None else np.ascontiguousarray(np.asarray(colors, np.uint8)[co.order])
    base_colors = None if col is None else col[:nb].astype(np.float32) / np.float32(255.0)
    textured = uvs is not None
    if textured:
        uv = np.ascontiguousarray(np.asarray(uvs, np.float32).reshape(m, 3, 2))
        if m and not (np.abs(uv).max() / uv_step < 2.0**30):
            raise UVStepError(f"a UV of {np.abs(uv).max():g} is {np.abs(uv).max() / uv_step:.3g} steps of "
                              f"{uv_step:g}, past a U32 magnitude")
        # wedges: distinct (vertex, UV) pairs, numbered by vertex
        bits = uv.view(np.uint32).reshape(m * 3, 2)
        corner_wedge, wvert, first, wptr = _wedges(fo.ravel(), bits[:, 0].copy(), bits[:, 1].copy(), n)
        cw = corner_wedge.reshape(m, 3)
        wuv = np.zeros((len(wvert), 4), np.float32)
        wuv[:, :2] = uv.reshape(m * 3, 2)[first]
        base_wedges = np.ascontiguousarray(np.r_[cw[alive], cw[degenerate]])
        base_tex_faces = _base_tex(np.ascontiguousarray(base_faces), base_wedges, wvert, wptr, wuv)
        base_tex = wuv[: wptr[nb]].copy()
        n_tex = len(wuv)
    else:
        cw, wvert, wptr, wuv = _E2, _E, _E, np.zeros((0, 4), np.float32)
        base_wedges = base_tex_faces = base_tex = None
        n_tex = 0
    capacity = coder.capacity_bytes((12 if col is None else 40) * n + (40 if textured else 0) * n + 6 * m + 64)
    while True:
        st = _State(n, m, p[:nb], base_faces, base_orig, n, base_colors, base_faces, n_tex, base_tex,
                    base_tex_faces, base_wedges)
        buf = np.zeros(capacity, np.uint8)
        hists = coder.new_histograms(N_SLOTS)
        s, code, k = _updates(True, buf, coder.INITIAL, hists, nb, n, float(step), st.dpos, st.dface, st.dorig,
                              st.nfaces, st.head, st.pool_val, st.pool_next, st.free,
                              st.colored, COLOR_STEP, st.dcol, st.dfc, st.ncol,
                              st.textured, float(uv_step), st.dtex, st.dft, st.ntex, st.dwedge,
                              p, co.parent, new_ptr, created, fo, third, left, co.tin, co.tout,
                              col if col is not None else _EC, wptr, wuv, wvert, cw, *st.scratch())
        if code == NO_ROOM:
            capacity *= 2
            continue
        if code != OK:
            raise (UVStepError if textured else PositionStepError)(f"update {k}: {_MESSAGES.get(code, code)}")
        break
    _, size = coder.flush(buf, s, n > nb)
    return EncodedMesh(p[:nb].copy(), base_faces, buf[:size].tobytes(), st.dpos, st.dface[: st.nfaces[0]].copy(),
                       co.order, base_colors, st.dcol[:, _MEMORY] if st.colored else None,
                       base_tex, base_tex_faces, st.dtex.copy() if textured else None,
                       st.dft[: st.nfaces[0]].copy() if textured else None)


def decode_updates(n: int, m: int, step: float, base_positions: np.ndarray, base_faces: np.ndarray,
                   blocks: list[tuple[int, int, bytes]], *, n_colors: int = 0, color_step: float = COLOR_STEP,
                   base_colors: np.ndarray | None = None, base_color_faces: np.ndarray | None = None,
                   n_tex: int = 0, tex_step: float = UV_STEP, base_tex: np.ndarray | None = None,
                   base_tex_faces: np.ndarray | None = None) -> tuple:
    """Rebuild a mesh from its base and its progressive blocks [(start, end, coded updates)].

    n, m : the declaration's position and face counts; step its position inverse quantisation.
    With base_colors (c, 4) RGBA float32 and base_color_faces (f, 3) int64 (the one shading has
    per-vertex diffuse colours; n_colors the declared diffuse count, color_step its inverse
    quantisation), colours are read too. Returns (positions (r, 3) float32, faces (f, 3) int64,
    r, colours (c', 4) float32 RGBA or None, colour faces (f, 3) int64 or None) at the resolution
    r the blocks reach, texcoords (t, 4) float32 or None, texcoord faces (f, 3) int64 or None);
    texcoords are read with base_tex (tb, 4) and base_tex_faces (f, 3) (one 2-D layer; n_tex the
    declared count, tex_step its inverse quantisation). Raises ValueError naming the update.
    """
    st = _State(n, m, np.asarray(base_positions, np.float32), np.asarray(base_faces, np.int64), None,
                n_colors, base_colors, base_color_faces, n_tex, base_tex, base_tex_faces)
    res = len(base_positions)
    for start, end, data in blocks:
        if start != res or end < start or end > n:
            raise ValueError(f"a progressive block covers updates {start} .. {end}, expected from {res} up to {n}")
        buf = np.frombuffer(bytes(data) + bytes(72), dtype=np.uint8).copy()
        hists = coder.new_histograms(N_SLOTS)
        s, code, k = _updates(False, buf, coder.INITIAL, hists, start, end, float(step), st.dpos, st.dface, st.dorig,
                              st.nfaces, st.head, st.pool_val, st.pool_next, st.free,
                              st.colored, float(color_step), st.dcol, st.dfc, st.ncol,
                              st.textured, float(tex_step), st.dtex, st.dft, st.ntex, st.dwedge,
                              _EF, _E, _E, _E, _E2, _E, _EB, _E, _E, _EC, _E, _EF4, _E, _E2, *st.scratch())
        if code != OK or (s[3] >> 3) > len(data) + 8:
            raise ValueError(f"update {k}: {_MESSAGES.get(code if code != OK else PAST_END, code)}")
        res = end
    nf = st.nfaces[0]
    colors = st.dcol[: st.ncol[0]][:, _MEMORY].copy() if st.colored else None
    color_faces = st.dfc[:nf].copy() if st.colored else None
    tex = st.dtex[: st.ntex[0]].copy() if st.textured else None
    tex_faces = st.dft[:nf].copy() if st.textured else None
    return st.dpos[:res].copy(), st.dface[:nf].copy(), res, colors, color_faces, tex, tex_faces
