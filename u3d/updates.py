"""The resolution update kernel (ECMA-363 clause 9.6.1.3.4), both ways, as numba kernels.

What the stream codes depends on the decoder's own state: the set of faces at the split position,
in decreasing face index order, the set of positions they use (local third-position indices
count in it, decreasing), and the stay/move predictions made from the faces already seen. One
kernel (:func:`code_updates`) therefore runs both ways: encoding, it keeps the same state a
decoder keeps and writes what the original mesh asks for; decoding, it reads those values
instead. Each update is a sequence of named steps, in the order of the clause:

1. :func:`_split_position`;
2. the faces at it and their positions (:func:`_faces_at`, :func:`_positions_around`) and its
   colours and texcoords (:func:`_attribute_set`);
3. new colours, no specular colours, new texcoords (:func:`_new_values`, one step for both);
4. new faces (:func:`_new_faces`); 5. stay or move for each face at the split (:func:`_stay_or_move`);
6. the moved faces' and new faces' colours and texcoords (:func:`_moved_corner`,
   :func:`_new_face_attributes`); 7. the face sets updated (:func:`_move_faces`, :func:`_join_sets`);
8. the new position (:func:`_difference`).

The state travels in named tuples of arrays (:data:`Decoded`, :data:`FaceSets`, :data:`Attribute`,
:data:`Source`, :data:`Scratch`); a colour and a texcoord are one :data:`Attribute` type, so the
steps that code either are compiled once.
"""

from __future__ import annotations

from collections import namedtuple

import numba
import numpy as np

from .coder import STATIC_FULL, get_compressed, put_compressed
from .contexts import (
    CHANGE,
    COLOUR,
    CTX_LOCAL_THIRD,
    CTX_NEW_FACES,
    CTX_NEW_SPECULAR,
    CTX_ORIENTATION,
    CTX_POS_SIGNS,
    CTX_POS_X,
    CTX_SHADING,
    CTX_STAY_MOVE,
    CTX_THIRD_TYPE,
    DUPLICATE_BIT,
    GLOBAL,
    INDEX_GLOBAL,
    INDEX_LOCAL,
    INDEX_NEW,
    KEEP,
    LEFT,
    LOCAL,
    MEMORY_ORDER,
    MOVE,
    PREDICT_MOVE,
    PREDICT_MOVE2,
    PREDICT_NONE,
    PREDICT_STAY,
    PREDICT_STAY2,
    RIGHT,
    SLOT,
    STAY,
    TEXCOORD,
)
from .wedges import shown_wedge_inline

__all__ = ["Decoded", "FaceSets", "Attribute", "Source", "Scratch", "State", "code_updates", "MESSAGES",
           "OK", "NO_ROOM", "PAST_END"]

# Error codes the kernels return (decoding: what is wrong in the stream).
OK, NO_ROOM, BAD_SPLIT, BAD_VALUE, TOO_MANY_FACES, UNSUPPORTED, PAST_END = 0, -1, -2, -3, -4, -5, -6
MESSAGES = {
    BAD_SPLIT: "a split position index is not below the resolution",
    BAD_VALUE: "a value is out of its range (orientation, index type, local index, stay/move flag, shading id)",
    TOO_MANY_FACES: "the updates make more faces than the declaration's face count",
    UNSUPPORTED: "an update adds colours or texture coordinates the shading has none of, or specular colours",
    PAST_END: "the updates run past the end of the block",
}
COLOUR_KIND, TEXCOORD_KIND = 0, 1  # rows of the per-attribute scratch arrays

# The decoded mesh, carried from one block to the next: positions (n, 3) float32; faces (M, 3)
# int64, n_faces[0] of them; original (M, 3) the original (renumbered) vertex at each decoded
# corner (encoding only, else (0, 3)).
Decoded = namedtuple("Decoded", "positions faces original n_faces")
# The faces at each position, decreasing: a linked list from head[p] through value / next; free[0]
# the free-list head, free[1] the next unused node.
FaceSets = namedtuple("FaceSets", "head value next free")
# A per-corner attribute (diffuse colours or texcoords): present (the one shading has it), step its
# inverse quantisation, values (C, 4) float32 decoded (colours in memory order B, G, R, A),
# count[0] of them, corners (M, 3) int64 the index at each decoded corner, final (M, 3) the
# texcoord each decoded corner ends with (its wedge; encoding texcoords only, else (0, 3)).
Attribute = namedtuple("Attribute", "present step values count corners final")
# What the encoder codes (empty arrays when decoding): positions (n, 3) float32 and colors (n, 4)
# uint8 RGBA renumbered; parent (n,); the new faces of update k are new_faces[new_ptr[k]:new_ptr[k +
# 1]] (original ids) with third / left; faces (m, 3) renumbered; tin / tout the ancestor test;
# wedge_ptr (n + 1,), wedge_uv (W, 4), wedge_vertex (W,), corner_wedge (m, 3): see u3d.wedges.
Source = namedtuple("Source", "positions colors parent new_ptr new_faces third left faces tin tout "
                              "wedge_ptr wedge_uv wedge_vertex corner_wedge")
# One call's scratch (:meth:`State.scratch`): face_set / position_set / moved (L,) with L past every
# face, position, colour and texcoord count; per attribute (rows COLOUR_KIND, TEXCOORD_KIND):
# split_set / third_set / pending (2, L), wanted / previous (2, 3) int64, magnitudes (2, 4) int64,
# predicted (2, 4) float32; counts (3, 2) int64 (per attribute: before the update, after it, in the
# split position's set); position_magnitudes (3,) int64; origin (3,) float32 zeros; marks
# left / right / moved_near / stayed_near (n,) int64 filled with -1.
Scratch = namedtuple("Scratch", "face_set position_set moved split_set third_set pending wanted previous "
                                "magnitudes predicted counts position_magnitudes origin left right moved_near "
                                "stayed_near")

_jit = numba.njit(cache=True, nogil=True)
# The resolution-update kernels run without numba's reference counting (_nrt=False): they allocate
# nothing (their scratch arrays come from State), so the atomic increments and decrements numba
# would add around every array view and call (about 40 % of the time on a coloured mesh) are gone.
_kernel = numba.njit(cache=True, nogil=True, _nrt=False)
_step = numba.njit(cache=True, nogil=True, _nrt=False, inline="always")


@numba.njit("Tuple((UniTuple(int64, 4), int64))"
            "(boolean, uint8[::1], UniTuple(int64, 4), int32[:, ::1], int64, int64, int64)",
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
def _attr_set(out, pos, sets, faces, corners):  # pragma: no cover - compiled
    """The size of out[:size]: the attribute indices ``corners`` at the corners at position pos of
    its faces, decreasing; -1 if out is full (it holds every attribute index plus one)."""
    size = 0
    e = sets.head[pos]
    while e != -1:
        f = sets.value[e]
        for c in range(3):
            if faces[f, c] == pos:
                if size == out.shape[0]:
                    return -1
                size = _set_insert_desc(out, size, corners[f, c])
                break
        e = sets.next[e]
    return size


@_step
def _mean_of(table, rows, n, out):  # pragma: no cover - compiled
    """out (4,) float32 = the mean of table[rows[:n]] (T, 4) float32, summed in float32 in
    that order as the reference decoder does; zeros when n is 0 (the prediction of an update)."""
    for c in range(4):
        acc = np.float32(0.0)
        for i in range(n):
            acc = acc + table[rows[i], c]
        out[c] = acc / np.float32(n) if n > 0 else np.float32(0.0)


@_step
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


@_step
def _split_position(enc, buf, s, hists, k, src):  # pragma: no cover - compiled
    """Step 1: (state, split position, code). In the static context of the resolution; the first
    position of a mesh without a base mesh (k = 0, decoding only) has none (-1): its index is a
    plain U32 (0) and it is predicted from the origin."""
    if k == 0:
        s, sp = _code(enc, buf, s, hists, 0, 0, 4)
        return s, -1, OK
    sp = src.parent[k] if enc else 0
    s, sp = _code(enc, buf, s, hists, STATIC_FULL + k, sp, 4)
    if sp < 0 or sp >= k:
        return s, sp, BAD_SPLIT
    return s, sp, OK


@_step
def _faces_at(sp, sets, out):  # pragma: no cover - compiled
    """Step 2: the faces at position sp into out, decreasing; their count, -1 if out is full."""
    n = 0
    e = sets.head[sp] if sp >= 0 else -1
    while e != -1:
        if n == out.shape[0]:
            return -1
        out[n] = sets.value[e]
        n += 1
        e = sets.next[e]
    return n


@_step
def _positions_around(faces, face_set, n_faces, sp, out):  # pragma: no cover - compiled
    """Step 2: the positions but sp of the faces face_set[:n_faces] into out, decreasing; their count."""
    n = 0
    for i in range(n_faces):
        f = face_set[i]
        for c in range(3):
            v = faces[f, c]
            if v != sp:
                n = _set_insert_desc(out, n, v)
    return n


@_step
def _attribute_set(enc, attr, kind, p, has_faces, src, sets, faces, out):  # pragma: no cover - compiled
    """Step 2: the colours or texcoords (kind) at the corners at position p, decreasing, into out;
    their count, -1 if out is full, 0 for no position (p < 0).

    Encoding, colour v is vertex v's and every corner at p shows colour p, and a position of one
    wedge shows only it: then the set is that one index (empty while p has no face, has_faces
    False) without walking the faces."""
    if p < 0:
        return 0
    if enc and kind == COLOUR_KIND:
        out[0] = p
        return 1 if has_faces else 0
    if enc and src.wedge_ptr[p + 1] - src.wedge_ptr[p] == 1:
        out[0] = src.wedge_ptr[p]
        return 1 if has_faces else 0
    return _attr_set(out, p, sets, faces, attr.corners)


@_step
def _colour_magnitudes(src, k, j, step, pred, mags):  # pragma: no cover - compiled
    """Encoding: sign bits and magnitudes (mags (4,)) of vertex k's colour against pred (memory
    order), chosen so that the decoded 8-bit value is exact."""
    signs = 0
    for c in range(4):
        want = np.int64(src.colors[k, MEMORY_ORDER[c]])
        jq = np.rint((np.float64(want) / 255.0 - np.float64(pred[c])) / np.float64(step))
        best = jq
        for dj in (0.0, -1.0, 1.0):
            r = np.float32(step) * np.float32(abs(jq + dj))
            if jq + dj < 0:
                r = -r
            if np.rint(np.float64(r + pred[c]) * 255.0) == want:
                best = jq + dj
                break
        mags[c] = np.int64(abs(best))
        if best < 0:
            signs |= 1 << c
    return signs, True


@_step
def _uv_magnitudes(src, k, j, step, pred, mags):  # pragma: no cover - compiled
    """Encoding: sign bits and magnitudes (mags (4,)) of vertex k's j-th wedge's (U, V, 0, 0)
    against pred, the nearest decoded value; ok False past a U32 magnitude."""
    signs = 0
    for c in range(4):
        want = np.float64(src.wedge_uv[src.wedge_ptr[k] + j, c]) if c < 2 else 0.0
        jq = np.rint((want - np.float64(pred[c])) / np.float64(step))
        best = jq
        bd = np.inf
        for dj in (0.0, -1.0, 1.0):
            q = jq + dj
            r = np.float32(step) * np.float32(abs(q))
            if q < 0:
                r = -r
            d = abs(np.float64(r + pred[c]) - want)
            if d < bd:
                bd = d
                best = q
        if abs(best) >= 4294967296.0:
            return signs, False
        mags[c] = np.int64(abs(best))
        if best < 0 and mags[c] > 0:
            signs |= 1 << c
    return signs, True


@_step
def _new_values(enc, buf, s, hists, ctx, attr, kind, k, count, split_set, n_split, pred, mags,
                src):  # pragma: no cover - compiled
    """Step 3: the count new colours or texcoords (kind) of update k, each a difference from the
    mean of the split position's (pred (4,) float32 gets it). Returns (state, ok)."""
    first = attr.count[0]
    if count > 0:
        _mean_of(attr.values, split_set, n_split, pred)
        for j in range(count):
            signs = 0
            if enc:
                if kind == COLOUR_KIND:
                    signs, ok = _colour_magnitudes(src, k, j, attr.step, pred, mags)
                else:
                    signs, ok = _uv_magnitudes(src, k, j, attr.step, pred, mags)
                if not ok:
                    return s, False
            s, ok = _difference(enc, buf, s, hists, ctx.signs, ctx.first, signs, mags, 4, attr.step, pred,
                                attr.values[first + j])
            if not ok:
                return s, False
    return s, True


@_step
def _new_faces(enc, buf, s, hists, k, sp, mesh, src, tex, nc, sc):  # pragma: no cover - compiled
    """Step 4: update k's new faces, appended to mesh.faces (their corners' original vertices and
    final wedges too, encoding); the positions set sc.position_set[:nc] grows by the global thirds.
    Returns (state, count of new faces, nc, code)."""
    cset = sc.position_set
    n_new = src.new_ptr[k + 1] - src.new_ptr[k] if enc else 0
    s, n_new = _code(enc, buf, s, hists, CTX_NEW_FACES, n_new, 4)
    if n_new < 0:
        return s, n_new, nc, BAD_VALUE
    f0 = mesh.n_faces[0]
    if f0 + n_new > mesh.faces.shape[0]:
        return s, n_new, nc, TOO_MANY_FACES
    for j in range(n_new):
        s, sh = _code(enc, buf, s, hists, CTX_SHADING, 0, 4)
        if sh != 0:
            return s, n_new, nc, BAD_VALUE
        of = 0
        orient = 0
        kind = 0
        local = 0
        t = 0
        if enc:
            of = src.new_faces[src.new_ptr[k] + j]
            t = src.third[of]
            orient = LEFT if src.left[of] else RIGHT
            kind = GLOBAL
            for i in range(nc):
                if cset[i] == t:
                    kind = LOCAL
                    local = i
                    break
        s, orient = _code(enc, buf, s, hists, CTX_ORIENTATION, orient, 1)
        s, kind = _code(enc, buf, s, hists, CTX_THIRD_TYPE, kind, 1)
        if (orient != LEFT and orient != RIGHT) or (kind != LOCAL and kind != GLOBAL):
            return s, n_new, nc, BAD_VALUE
        if kind == LOCAL:
            s, local = _code(enc, buf, s, hists, CTX_LOCAL_THIRD, local, 4)
            if local < 0 or local >= nc:
                return s, n_new, nc, BAD_VALUE
            t = cset[local]
        else:
            s, t = _code(enc, buf, s, hists, STATIC_FULL + k, t, 4)
            if t < 0 or t >= k:
                return s, n_new, nc, BAD_VALUE
            if nc == cset.shape[0]:
                return s, n_new, nc, TOO_MANY_FACES
            nc = _set_insert_desc(cset, nc, t)
        fi = f0 + j
        if orient == LEFT:
            sc.left[t] = k
            mesh.faces[fi, 0] = sp
            mesh.faces[fi, 1] = k
        else:
            sc.right[t] = k
            mesh.faces[fi, 0] = k
            mesh.faces[fi, 1] = sp
        mesh.faces[fi, 2] = t
        if enc:
            # the original vertices at the decoded corners: the new vertex's corner is the one
            # whose original vertex is in k's subtree; the others follow (see collapse_faces)
            ck = 0
            for c in range(3):
                x = src.faces[of, c]
                if src.tin[k] <= src.tin[x] and src.tin[x] < src.tout[k]:
                    ck = c
            c1 = ck + 1 if ck < 2 else 0
            c2 = c1 + 1 if c1 < 2 else 0
            if orient == LEFT:  # original cyclic order (new, third, split)
                a, b, c = c2, ck, c1
            else:  # (new, split, third)
                a, b, c = ck, c1, c2
            mesh.original[fi, 0] = src.faces[of, a]
            mesh.original[fi, 1] = src.faces[of, b]
            mesh.original[fi, 2] = src.faces[of, c]
            if tex.present:
                tex.final[fi, 0] = src.corner_wedge[of, a]
                tex.final[fi, 1] = src.corner_wedge[of, b]
                tex.final[fi, 2] = src.corner_wedge[of, c]
    return s, n_new, nc, OK


@_step
def _stay_or_move(enc, buf, s, hists, k, sp, mesh, src, n_at, sc):  # pragma: no cover - compiled
    """Step 5: for each face at the split (sc.face_set[:n_at], decreasing), stay or move, coded in
    the context of its prediction; the movers into sc.moved. Returns (state, movers, code)."""
    n_moved = 0
    for i in range(n_at):
        f = sc.face_set[i]
        x0 = mesh.faces[f, 0]
        x1 = mesh.faces[f, 1]
        x2 = mesh.faces[f, 2]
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
            if sc.right[p1] == k:
                pred = PREDICT_MOVE
            elif sc.right[p2] == k:
                pred = PREDICT_STAY
            elif sc.left[p1] == k:
                pred = PREDICT_STAY
            elif sc.left[p2] == k:
                pred = PREDICT_MOVE
        if pred == PREDICT_NONE and (sc.moved_near[x0] == k or sc.moved_near[x1] == k or sc.moved_near[x2] == k):
            pred = PREDICT_MOVE2
        if pred == PREDICT_NONE and (sc.stayed_near[x0] == k or sc.stayed_near[x1] == k
                                     or sc.stayed_near[x2] == k):
            pred = PREDICT_STAY2
        flag = STAY
        if enc and corner >= 0:
            x = mesh.original[f, corner]
            if src.tin[k] <= src.tin[x] and src.tin[x] < src.tout[k]:
                flag = MOVE
        s, flag = _code(enc, buf, s, hists, CTX_STAY_MOVE + pred, flag, 1)
        if flag != STAY and flag != MOVE:
            return s, n_moved, BAD_VALUE
        if flag == MOVE:
            if corner < 0:
                return s, n_moved, BAD_VALUE
            sc.moved[n_moved] = f
            n_moved += 1
            near = sc.moved_near
        else:
            near = sc.stayed_near
        near[x0] = k
        near[x1] = k
        near[x2] = k
        near[sp] = -2
    return s, n_moved, OK


@_step
def _moved_corner(enc, buf, s, hists, ctx, attr, current, want, n_old, n_all, split_set,
                  n_split):  # pragma: no cover - compiled
    """Step 6: a moved face's colour or texcoord at its split corner: keep ``current`` or change,
    to a new index (past n_old), one in the split position's set, or any below n_all. want: the
    index the encoder writes. Returns (state, the index, ok)."""
    kc = KEEP if enc and want == current else CHANGE
    s, kc = _code(enc, buf, s, hists, ctx.keep_change, kc, 1)
    if kc == KEEP:
        return s, current, True
    if kc != CHANGE:
        return s, -1, False
    kind = INDEX_GLOBAL
    value = want
    if enc:
        if want >= n_old:
            kind = INDEX_NEW
            value = want - n_old
        else:
            for x in range(n_split):
                if split_set[x] == want:
                    kind = INDEX_LOCAL
                    value = x
                    break
    s, kind = _code(enc, buf, s, hists, ctx.change_type, kind, 1)
    if kind == INDEX_NEW:
        s, v = _code(enc, buf, s, hists, ctx.change_new, value, 4)
        v = v + n_old if v >= 0 else -1
    elif kind == INDEX_LOCAL:
        s, v = _code(enc, buf, s, hists, ctx.change_local, value, 4)
        v = split_set[v] if 0 <= v < n_split else -1
    elif kind == INDEX_GLOBAL:
        s, v = _code(enc, buf, s, hists, ctx.change_global, value, 4)
    else:
        v = -1
    if v < 0 or v >= n_all:
        return s, v, False
    return s, v, True


@_step
def _new_face_attributes(enc, buf, s, hists, ctx, want, prev, split_set, n_split, third_set, n_third, count,
                         is_left, out, fi):  # pragma: no cover - compiled
    """Step 6: the colour or texcoord indices of new face fi at its split, new and third corners.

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
    s, dup = _code(enc, buf, s, hists, ctx.duplicate, dup, 1)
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
        s, kind = _code(enc, buf, s, hists, ctx.index_type, kind, 1)
        if kind == INDEX_LOCAL:
            s, local = _code(enc, buf, s, hists, ctx.local, local, 4)
            if local < 0 or local >= size:
                return s, False
            prev[which] = arr[local]
        elif kind == INDEX_GLOBAL:
            s, v = _code(enc, buf, s, hists, ctx.global_, want[which], 4)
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


@_step
def _corner_of(faces, f, p):  # pragma: no cover - compiled
    """The corner of face f at position p (2 if neither of the first two)."""
    return 0 if faces[f, 0] == p else (1 if faces[f, 1] == p else 2)


@_step
def _attributes(enc, buf, s, hists, k, sp, mesh, sets, col, tex, src, n_moved, f0, n_new, n_old,
                n_all, n_split, sc):  # pragma: no cover - compiled
    """Step 6: the colours, then the texcoords, of the moved faces' split corners, then of the new
    faces' corners; the moved corners take theirs after. n_old / n_all / n_split (2,): per
    attribute, the count before and after this update and the size of the split position's set.
    Returns (state, code)."""
    for i in range(n_moved):
        f = sc.moved[i]
        corner = _corner_of(mesh.faces, f, sp)
        if col.present:
            # encoding, a moved corner takes the new colour, vertex k's (index n_old)
            s, v, ok = _moved_corner(enc, buf, s, hists, COLOUR, col, col.corners[f, corner], n_old[0], n_old[0],
                                     n_all[0], sc.split_set[0], n_split[0])
            if not ok:
                return s, BAD_VALUE
            sc.pending[0, i] = v
        if tex.present:
            shown = 0
            if enc:
                shown = shown_wedge_inline(tex.final[f, corner], k, src.wedge_vertex, src.wedge_ptr, src.wedge_uv)
                if shown < 0:
                    return s, BAD_VALUE
            s, v, ok = _moved_corner(enc, buf, s, hists, TEXCOORD, tex, tex.corners[f, corner], shown, n_old[1],
                                     n_all[1], sc.split_set[1], n_split[1])
            if not ok:
                return s, BAD_VALUE
            sc.pending[1, i] = v
    for j in range(n_new):
        fi = f0 + j
        is_left = mesh.faces[fi, 0] == sp and mesh.faces[fi, 1] == k
        t = mesh.faces[fi, 2]
        has_faces = sets.head[t] != -1
        if col.present:
            nt = _attribute_set(enc, col, COLOUR_KIND, t, has_faces, src, sets, mesh.faces, sc.third_set[0])
            if nt < 0:
                return s, TOO_MANY_FACES
            cw = sc.wanted[0]
            cw[0], cw[1], cw[2] = sp, k, t  # colour v is vertex v's
            s, ok = _new_face_attributes(enc, buf, s, hists, COLOUR, cw, sc.previous[0], sc.split_set[0],
                                         n_split[0], sc.third_set[0], nt, n_all[0], is_left, col.corners, fi)
            if not ok:
                return s, BAD_VALUE
        if tex.present:
            nt = _attribute_set(enc, tex, TEXCOORD_KIND, t, has_faces, src, sets, mesh.faces, sc.third_set[1])
            if nt < 0:
                return s, TOO_MANY_FACES
            tw = sc.wanted[1]
            if enc:
                cs, cn = (0, 1) if is_left else (1, 0)
                tw[0] = shown_wedge_inline(tex.final[fi, cs], sp, src.wedge_vertex, src.wedge_ptr, src.wedge_uv)
                tw[1] = shown_wedge_inline(tex.final[fi, cn], k, src.wedge_vertex, src.wedge_ptr, src.wedge_uv)
                tw[2] = shown_wedge_inline(tex.final[fi, 2], t, src.wedge_vertex, src.wedge_ptr, src.wedge_uv)
                if tw[0] < 0 or tw[1] < 0 or tw[2] < 0:
                    return s, BAD_VALUE
            s, ok = _new_face_attributes(enc, buf, s, hists, TEXCOORD, tw, sc.previous[1], sc.split_set[1],
                                         n_split[1], sc.third_set[1], nt, n_all[1], is_left, tex.corners, fi)
            if not ok:
                return s, BAD_VALUE
    for i in range(n_moved):
        f = sc.moved[i]
        corner = _corner_of(mesh.faces, f, sp)
        if col.present:
            col.corners[f, corner] = sc.pending[0, i]
        if tex.present:
            tex.corners[f, corner] = sc.pending[1, i]
    return s, OK


@_step
def _take_node(sets):  # pragma: no cover - compiled
    """A free node of the face sets' pool."""
    e = sets.free[0]
    if e != -1:
        sets.free[0] = sets.next[e]
    else:
        e = sets.free[1]
        sets.free[1] += 1
    return e


@_step
def _move_faces(k, sp, mesh, sets, moved, n_moved):  # pragma: no cover - compiled
    """Step 7: the moved faces' split corner becomes position k; they leave the split's set and
    form k's (decreasing, as moved is)."""
    if n_moved == 0:
        return
    for i in range(n_moved):
        f = moved[i]
        mesh.faces[f, _corner_of(mesh.faces, f, sp)] = k
    prev = -1
    e = sets.head[sp]
    i = 0
    while e != -1:
        ne = sets.next[e]
        if i < n_moved and sets.value[e] == moved[i]:
            i += 1
            if prev == -1:
                sets.head[sp] = ne
            else:
                sets.next[prev] = ne
            sets.next[e] = sets.free[0]
            sets.free[0] = e
        else:
            prev = e
        e = ne
    tail = -1
    for i in range(n_moved):
        e = _take_node(sets)
        sets.value[e] = moved[i]
        sets.next[e] = -1
        if tail == -1:
            sets.head[k] = e
        else:
            sets.next[tail] = e
        tail = e


@_step
def _join_sets(mesh, sets, f0, n_new):  # pragma: no cover - compiled
    """Step 7: the new faces join the sets of their distinct corners (the largest indices: at the front)."""
    for j in range(n_new):
        fi = f0 + j
        for c in range(3):
            v = mesh.faces[fi, c]
            dup = False
            for c0 in range(c):
                if mesh.faces[fi, c0] == v:
                    dup = True
            if dup:
                continue
            e = _take_node(sets)
            sets.value[e] = fi
            sets.next[e] = sets.head[v]
            sets.head[v] = e
    mesh.n_faces[0] = f0 + n_new


@_step
def _new_position(enc, buf, s, hists, k, sp, iq, mesh, src, sc):  # pragma: no cover - compiled
    """Step 8: position k, a quantised difference from the split position's. Returns (state, ok)."""
    mags = sc.position_magnitudes
    signs = 0
    if enc:
        for a in range(3):
            d = np.float32(src.positions[k, a] - mesh.positions[sp, a])
            q = np.floor(0.5 + abs(np.float64(d)) / np.float64(iq))
            if q >= 4294967296.0:
                return s, False
            mags[a] = np.int64(q)
            if d < 0 and mags[a] > 0:
                signs |= 1 << a
    return _difference(enc, buf, s, hists, CTX_POS_SIGNS, CTX_POS_X, signs, mags, 3, iq,
                       mesh.positions[sp] if sp >= 0 else sc.origin, mesh.positions[k])


@_kernel
def code_updates(enc, buf, s, hists, start, end, iq, mesh, sets, col, tex, src, sc):  # pragma: no cover
    """Code the resolution updates start .. end - 1 (one block), both ways.

    enc: write (True) or read; buf (B,) uint8 the stream; s the coder state; hists the adaptive
    histograms; iq the position inverse quantisation; mesh (:data:`Decoded`), sets
    (:data:`FaceSets`), col and tex (:data:`Attribute`): the decoder state, shared by consecutive
    blocks; src (:data:`Source`): what the encoder writes; sc (:data:`Scratch`).

    Returns (state, code, k): code OK, or an error code (NO_ROOM: grow buf and start again) at
    update k.
    """
    nbuf = buf.shape[0]
    n_old, n_all, n_split = sc.counts[0], sc.counts[1], sc.counts[2]
    for k in range(start, end):
        if (s[3] >> 3) + 64 > nbuf:
            return s, (NO_ROOM if enc else PAST_END), k
        s, sp, code = _split_position(enc, buf, s, hists, k, src)
        if code != OK:
            return s, code, k
        n_at = _faces_at(sp, sets, sc.face_set)
        if n_at < 0:
            return s, TOO_MANY_FACES, k
        if enc and (s[3] >> 3) + 8 * (16 + n_at + 4 * (src.new_ptr[k + 1] - src.new_ptr[k])) + 64 > nbuf:
            return s, NO_ROOM, k
        nc = _positions_around(mesh.faces, sc.face_set, n_at, sp, sc.position_set)
        # new colours: differences from the mean of the split position's colours
        ncs = 0
        if col.present:
            ncs = _attribute_set(enc, col, COLOUR_KIND, sp, n_at > 0, src, sets, mesh.faces, sc.split_set[0])
            if ncs < 0:
                return s, TOO_MANY_FACES, k
        old_col = col.count[0]
        s, ndc = _code(enc, buf, s, hists, COLOUR.new_count, 1 if col.present else 0, 2)
        if ndc < 0 or (ndc > 0 and not col.present):
            return s, (BAD_VALUE if ndc < 0 else UNSUPPORTED), k
        if old_col + ndc > col.values.shape[0]:
            return s, TOO_MANY_FACES, k
        s, ok = _new_values(enc, buf, s, hists, COLOUR, col, COLOUR_KIND, k, ndc, sc.split_set[0], ncs,
                            sc.predicted[0], sc.magnitudes[0], src)
        if not ok:
            return s, BAD_VALUE, k
        # specular colours: none
        s, cnt = _code(enc, buf, s, hists, CTX_NEW_SPECULAR, 0, 2)
        if cnt != 0:
            return s, UNSUPPORTED, k
        # new texture coordinates: differences from the mean of the split position's ones
        nts = 0
        if tex.present:
            nts = _attribute_set(enc, tex, TEXCOORD_KIND, sp, n_at > 0, src, sets, mesh.faces, sc.split_set[1])
            if nts < 0:
                return s, TOO_MANY_FACES, k
        old_tex = tex.count[0]
        ntc = (src.wedge_ptr[k + 1] - src.wedge_ptr[k]) if (enc and tex.present) else 0
        s, ntc = _code(enc, buf, s, hists, TEXCOORD.new_count, ntc, 2)
        if ntc < 0 or (ntc > 0 and not tex.present):
            return s, (BAD_VALUE if ntc < 0 else UNSUPPORTED), k
        if old_tex + ntc > tex.values.shape[0]:
            return s, TOO_MANY_FACES, k
        if enc and (s[3] >> 3) + 8 * (8 + 5 * ntc) + 64 > nbuf:
            return s, NO_ROOM, k
        s, ok = _new_values(enc, buf, s, hists, TEXCOORD, tex, TEXCOORD_KIND, k, ntc, sc.split_set[1], nts,
                            sc.predicted[1], sc.magnitudes[1], src)
        if not ok:
            return s, BAD_VALUE, k
        f0 = mesh.n_faces[0]
        s, n_new, nc, code = _new_faces(enc, buf, s, hists, k, sp, mesh, src, tex, nc, sc)
        if code != OK:
            return s, code, k
        s, n_moved, code = _stay_or_move(enc, buf, s, hists, k, sp, mesh, src, n_at, sc)
        if code != OK:
            return s, code, k
        if col.present or tex.present:
            n_old[0], n_old[1] = old_col, old_tex
            n_all[0], n_all[1] = old_col + ndc, old_tex + ntc
            n_split[0], n_split[1] = ncs, nts
            s, code = _attributes(enc, buf, s, hists, k, sp, mesh, sets, col, tex, src, n_moved, f0, n_new, n_old,
                                  n_all, n_split, sc)
            if code != OK:
                return s, code, k
        if col.present:
            col.count[0] = old_col + ndc
        if tex.present:
            tex.count[0] = old_tex + ntc
        _move_faces(k, sp, mesh, sets, sc.moved, n_moved)
        _join_sets(mesh, sets, f0, n_new)
        s, ok = _new_position(enc, buf, s, hists, k, sp, iq, mesh, src, sc)
        if not ok:
            return s, BAD_VALUE, k
    return s, OK, end


@_jit
def _init_sets(faces, nbf, sets):  # pragma: no cover - compiled
    """The face sets of the base mesh's nbf faces (each face once per distinct corner)."""
    for f in range(nbf):
        for c in range(3):
            v = faces[f, c]
            if (c > 0 and faces[f, 0] == v) or (c > 1 and faces[f, 1] == v):
                continue
            e = sets.free[1]
            sets.free[1] += 1
            sets.value[e] = f
            sets.next[e] = sets.head[v]
            sets.head[v] = e


_NO_INT = np.zeros(0, np.int64)
_NO_ROWS = np.zeros((0, 3), np.int64)
NO_SOURCE = Source(np.zeros((0, 3), np.float32), np.zeros((0, 4), np.uint8), _NO_INT, _NO_INT, _NO_INT, _NO_INT,
                   np.zeros(0, np.bool_), _NO_ROWS, _NO_INT, _NO_INT, _NO_INT, np.zeros((0, 4), np.float32), _NO_INT,
                   _NO_ROWS)


def _attribute(present: bool, step: float, n: int, rows: int, base: np.ndarray | None, corners: np.ndarray | None,
               nbf: int, final: np.ndarray | None = None) -> Attribute:
    values = np.zeros((n if present else 0, 4), np.float32)
    table = np.full((rows if present else 0, 3), -1, np.int64)
    count = np.zeros(1, np.int64)
    if present:
        values[: len(base), : base.shape[1]] = base
        table[:nbf] = corners
        count[0] = len(base)
    wedges = np.full((rows if final is not None else 0, 3), -1, np.int64)
    if final is not None:
        wedges[:nbf] = final
    return Attribute(present, float(step), values, count, table, wedges)


class State:
    """The decoder state carried from one progressive block to the next (see :func:`code_updates`).

    n, m: the declaration's position and face counts; base_positions (nb, 3) float32, base_faces
    (f, 3) int64; base_orig (f, 3) the original vertex at each base corner (encoding); colours:
    n_colors, color_step, base_colors (c, 4) float32 RGBA, base_color_faces (f, 3); texcoords:
    n_tex, tex_step, base_tex (tb, 4) float32, base_tex_faces (f, 3), base_wedges (f, 3) (encoding).
    """

    def __init__(self, n: int, m: int, base_positions: np.ndarray, base_faces: np.ndarray,
                 base_orig: np.ndarray | None = None, *, n_colors: int = 0, color_step: float = 0.0,
                 base_colors: np.ndarray | None = None, base_color_faces: np.ndarray | None = None, n_tex: int = 0,
                 tex_step: float = 0.0, base_tex: np.ndarray | None = None, base_tex_faces: np.ndarray | None = None,
                 base_wedges: np.ndarray | None = None) -> None:
        nb, nbf = len(base_positions), len(base_faces)
        rows = max(m, nbf)
        bt = None if base_tex is None else np.asarray(base_tex, np.float32).reshape(-1, 4)  # empty without a base mesh
        self.tex = _attribute(base_tex is not None, tex_step, n_tex, rows, bt, base_tex_faces, nbf, base_wedges)
        # the base mesh's R, G, B, A in the decoder's memory order
        bc = None if base_colors is None else np.asarray(base_colors, np.float32)[:, MEMORY_ORDER]
        self.col = _attribute(base_colors is not None, color_step, n_colors, rows, bc, base_color_faces, nbf)
        positions = np.zeros((n, 3), np.float32)
        positions[:nb] = base_positions
        faces = np.full((rows, 3), -1, np.int64)
        faces[:nbf] = base_faces
        original = np.zeros((rows, 3) if base_orig is not None else (0, 3), np.int64)
        if base_orig is not None:
            original[:nbf] = base_orig
        self.mesh = Decoded(positions, faces, original, np.array([nbf], np.int64))
        self.sets = FaceSets(np.full(n, -1, np.int64), np.zeros(3 * rows + 3, np.int64),
                             np.zeros(3 * rows + 3, np.int64), np.array([-1, 0], np.int64))
        _init_sets(faces, nbf, self.sets)
        # no set code_updates keeps outgrows a face, position, colour or texcoord count
        width = max(rows, n, len(self.col.values), len(self.tex.values)) + 64
        lists = lambda *shape: np.empty(shape + (width,), np.int64)  # noqa: E731
        self._marks = np.empty((4, n), np.int64)
        self._scratch = Scratch(lists(), lists(), lists(), lists(2), lists(2), lists(2), np.zeros((2, 3), np.int64),
                                np.zeros((2, 3), np.int64), np.zeros((2, 4), np.int64), np.zeros((2, 4), np.float32),
                                np.zeros((3, 2), np.int64), np.zeros(3, np.int64), np.zeros(3, np.float32),
                                self._marks[0], self._marks[1], self._marks[2], self._marks[3])

    def scratch(self) -> Scratch:
        """The scratch arrays of one code_updates call (one block): marks reset to -1 and the
        previous new face's colour and texcoord indices to 0, as the reference decoder starts
        every progressive block."""
        self._marks.fill(-1)
        self._scratch.previous.fill(0)
        return self._scratch
