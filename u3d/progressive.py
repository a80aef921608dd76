"""The CLOD progressive mesh continuation (ECMA-363 clause 9.6.1.3): a small base mesh, then one
resolution update (vertex split) per remaining position.

The parts: :mod:`u3d.collapse` chooses which vertex splits off which (the collapse order) and the
faces each split makes; :mod:`u3d.wedges` numbers a textured mesh's (vertex, UV) pairs;
:mod:`u3d.contexts` lists the coder contexts beside the fields of clause 9.6.1.3.4; and
:mod:`u3d.updates` is the one kernel that writes and reads the updates. This module ties them
together: :func:`encode_updates` (to :class:`EncodedMesh`) and :func:`decode_updates` (to its twin
:class:`DecodedUpdates`).

Content: positions, faces, optional per-vertex diffuse colours (8-bit, decoded exactly at the
colour step 1/255) and optional per-corner UVs (one 2-D layer), normals excluded (mesh
attribute bit 0), one shading.
Each update adds one colour, its vertex's, as a difference from the split position's colour; the
reference decoder keeps colours as B, G, R, A in memory and codes those differences in that
channel order, so this module does too.

Texture coordinates (one layer of 2-D UVs per corner): the base mesh holds the base vertices'
wedges exactly (F32) and update k adds vertex k's, each coded as a difference from the mean of the
texcoords at the split position, quantised on the declaration's texcoord inverse quantisation
(:attr:`Progressive.uv_step`, default 2^-14: a quarter texel at 4096 texels), so every added UV is
decoded within half a step. A moved face's split corner changes to a wedge of the new vertex
(coded as a new index), and a new face's split, new and third corners are coded as repeated,
local (in the split or third position's texcoord set, decreasing) or global indices. Per face,
the decoder reads the diffuse colour before the texcoord (moved faces, then new faces), and so
does this module. Checked against the reference decoder: texcoord counts and every corner's UV
equal to this module's decoding.
Models with normals are written as a base mesh (:mod:`u3d.build` falls back).

Block layout (:func:`encode_updates`' base_mesh and block_updates): what the reference SDK's
writer makes is no base mesh (minimum resolution 0: the first update has no split position and
is predicted from the origin; only a mesh with degenerate faces keeps those faces' vertices in a
base mesh, since no split makes such a face) and blocks of at most :data:`SDK_BLOCK_UPDATES`
updates, each block with its own coder and fresh adaptive contexts (the decoder restarts them
per block too); the other layout is a base mesh of one root per connected component and all
updates in one block.

Decoding also reads files without a base mesh (MeshLab and IDTF write none: the first update
starts at resolution 0), which the oracle tests compare with the meshes pymeshlab was given.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import coder
from .collapse import CollapseOrder, collapse_faces, collapse_order
from .contexts import MEMORY_ORDER, N_SLOTS
from .updates import MESSAGES, NO_ROOM, NO_SOURCE, OK, PAST_END, Source, State, code_updates
from .wedges import base_texcoords, number_wedges

__all__ = ["Progressive", "CollapseOrder", "collapse_order", "encode_updates", "decode_updates", "EncodedMesh",
           "DecodedUpdates", "PositionStepError", "UVStepError", "UV_STEP", "COLOR_STEP", "SDK_BLOCK_UPDATES",
           "block_bounds"]

UV_STEP = 2.0**-14  # the default texcoord inverse quantisation: a quarter texel of a 4096-texel texture
SDK_BLOCK_UPDATES = 4096  # resolution updates per progressive block in the reference SDK's writer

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
class EncodedMesh:
    """One mesh, progressively: the base mesh, the coded updates, what a decoder rebuilds.

    base_positions (nb, 3) float32, base_faces (f, 3) int64: the base mesh (nb may be 0);
    base_colors (nb, 4) float32 RGBA in 0..1 (vertex i has colour i) or None;
    blocks : ((start, end, coded updates start .. end - 1, flushed), ...), one per progressive
        continuation block, contiguous from nb to n (none when nb == n);
    positions (n, 3) float32 and faces (m, 3) int64: the decoded mesh, in decoder order; colors
    (n, 4) float32 RGBA decoded (vertex i's colour is i), or None;
    order (n,) int64: decoded vertex i is the given vertex order[i];
    base_texcoords (tb, 4) float32 (U, V, 0, 0) and base_tex_faces (f, 3) int64: the base mesh's
    texcoords and corner texcoord indices, or None; texcoords (T, 4) float32 decoded and
    tex_faces (m, 3) int64 the decoded corners' texcoords (faces' order), or None.
    """

    base_positions: np.ndarray
    base_faces: np.ndarray
    blocks: tuple
    positions: np.ndarray
    faces: np.ndarray
    order: np.ndarray
    base_colors: np.ndarray | None = None
    colors: np.ndarray | None = None
    base_texcoords: np.ndarray | None = None
    base_tex_faces: np.ndarray | None = None
    texcoords: np.ndarray | None = None
    tex_faces: np.ndarray | None = None

    @property
    def updates(self) -> bytes:
        """The coded updates of a mesh written as one block (b"" for none)."""
        if len(self.blocks) > 1:
            raise ValueError(f"the updates are {len(self.blocks)} blocks, not one")
        return self.blocks[0][2] if self.blocks else b""


def block_bounds(start: int, end: int, block_updates: int | None) -> list[tuple[int, int]]:
    """[(start, end)] of consecutive blocks covering resolutions start .. end - 1, each of at most
    block_updates updates (None: one block); [] when start == end."""
    if end <= start:
        return []
    size = end - start if block_updates is None else block_updates
    cuts = list(range(start, end, size)) + [end]
    return list(zip(cuts[:-1], cuts[1:]))


COLOR_STEP = 1.0 / 255.0  # the diffuse inverse quantisation: 8-bit colours are decoded exactly


def encode_updates(positions: np.ndarray, faces: np.ndarray, step: float,
                   colors: np.ndarray | None = None, uvs: np.ndarray | None = None,
                   uv_step: float = UV_STEP, *, base_mesh: bool = True,
                   block_updates: int | None = None) -> EncodedMesh:
    """Encode a mesh progressively: positions (n, 3) float32, faces (m, 3) int64, step > 0,
    colors (n, 4) uint8 RGBA per vertex or None (quantised at :data:`COLOR_STEP`), uvs (m, 3, 2)
    float32 per corner or None: the base mesh keeps its texcoords exactly, every update's are
    within uv_step / 2 (plus float32 rounding).

    base_mesh : a base mesh of one root per connected component (True), or none but the
        vertices of degenerate faces (False, the reference SDK's writer: minimum resolution 0)
    block_updates : at most this many updates per block (:data:`SDK_BLOCK_UPDATES` as the SDK),
        None for one block

    Raises PositionStepError when a position difference is 2^31 steps or more, UVStepError when
    a UV difference is.
    """
    positions = np.ascontiguousarray(positions, dtype=np.float32)
    faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    n, m = len(positions), len(faces)
    co = collapse_order(n, faces, roots_in_base=base_mesh)
    p = np.ascontiguousarray(positions[co.order])
    nb = co.n_base
    if n > nb:
        par = co.parent[nb:]  # -1: the first vertex of a mesh without a base, predicted from the origin
        ref = np.where(par[:, None] >= 0, p[np.maximum(par, 0)].astype(np.float64), 0.0)
        span = np.abs(p[nb:].astype(np.float64) - ref).max()
        if not span / step < 2.0**31:
            raise PositionStepError(f"an edge of {span:g} is {span / step:.3g} steps of {step:g}, past a U32 magnitude")
    fo = co.faces
    degenerate = (fo[:, 0] == fo[:, 1]) | (fo[:, 1] == fo[:, 2]) | (fo[:, 0] == fo[:, 2])
    death, third, left, cur = collapse_faces(nb, co.parent, fo, degenerate)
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
        corner_wedge, wvert, first, wptr = number_wedges(fo.ravel(), bits[:, 0].copy(), bits[:, 1].copy(), n)
        cw = corner_wedge.reshape(m, 3)
        wuv = np.zeros((len(wvert), 4), np.float32)
        wuv[:, :2] = uv.reshape(m * 3, 2)[first]
        base_wedges = np.ascontiguousarray(np.r_[cw[alive], cw[degenerate]])
        base_tex_faces = base_texcoords(np.ascontiguousarray(base_faces), base_wedges, wvert, wptr, wuv)
        base_tex = wuv[: wptr[nb]].copy()
        n_tex = len(wuv)
    else:
        cw, wvert, wptr, wuv = NO_SOURCE.corner_wedge, NO_SOURCE.wedge_vertex, NO_SOURCE.wedge_ptr, NO_SOURCE.wedge_uv
        base_wedges = base_tex_faces = base_tex = None
        n_tex = 0
    src = Source(p, col if col is not None else NO_SOURCE.colors, co.parent, new_ptr, created, third, left, fo, co.tin,
                 co.tout, wptr, wuv, wvert, cw)
    bounds = block_bounds(nb, n, block_updates)
    capacity = coder.capacity_bytes((12 if col is None else 40) * n + (40 if textured else 0) * n + 6 * m
                                    + 64 * (1 + len(bounds)))
    while True:
        st = State(n, m, p[:nb], base_faces, base_orig, n_colors=n, color_step=COLOR_STEP, base_colors=base_colors,
                   base_color_faces=base_faces, n_tex=n_tex, tex_step=float(uv_step), base_tex=base_tex,
                   base_tex_faces=base_tex_faces, base_wedges=base_wedges)
        buf = np.zeros(capacity, np.uint8)
        spans, at, code, k = [], 0, OK, nb
        for start, end in bounds:
            # each block: a fresh coder (starting at the byte where the last one ended) and contexts
            s = (coder.INITIAL[0], coder.INITIAL[1], coder.INITIAL[2], 8 * at)
            s, code, k = code_updates(True, buf, s, coder.new_histograms(N_SLOTS), start, end, float(step), st.mesh,
                                      st.sets, st.col, st.tex, src, st.scratch())
            if code != OK:
                break
            _, stop = coder.flush(buf, s, True)
            spans.append((start, end, at, stop))
            at = stop
        if code == NO_ROOM:
            capacity *= 2
            continue
        if code != OK:
            raise (UVStepError if textured else PositionStepError)(f"update {k}: {MESSAGES.get(code, code)}")
        break
    blocks = tuple((start, end, buf[a:b].tobytes()) for start, end, a, b in spans)
    nf = st.mesh.n_faces[0]
    return EncodedMesh(p[:nb].copy(), base_faces, blocks, st.mesh.positions, st.mesh.faces[:nf].copy(),
                       co.order, base_colors, st.col.values[:, MEMORY_ORDER] if st.col.present else None,
                       base_tex, base_tex_faces, st.tex.values.copy() if textured else None,
                       st.tex.corners[:nf].copy() if textured else None)


@dataclass(frozen=True, eq=False)
class DecodedUpdates:
    """One mesh rebuilt from its base mesh and progressive blocks (the twin of :class:`EncodedMesh`).

    positions (r, 3) float32 and faces (f, 3) int64 at the resolution r the blocks reach, in
    decoder order; colors (c, 4) float32 RGBA and color_faces (f, 3) int64 each corner's colour,
    or None; texcoords (t, 4) float32 (U, V, S, T) and tex_faces (f, 3) int64, or None.
    """

    positions: np.ndarray
    faces: np.ndarray
    colors: np.ndarray | None = None
    color_faces: np.ndarray | None = None
    texcoords: np.ndarray | None = None
    tex_faces: np.ndarray | None = None

    @property
    def resolution(self) -> int:
        return len(self.positions)


def decode_updates(n: int, m: int, step: float, base_positions: np.ndarray, base_faces: np.ndarray,
                   blocks: list[tuple[int, int, bytes]], *, n_colors: int = 0, color_step: float = COLOR_STEP,
                   base_colors: np.ndarray | None = None, base_color_faces: np.ndarray | None = None,
                   n_tex: int = 0, tex_step: float = UV_STEP, base_tex: np.ndarray | None = None,
                   base_tex_faces: np.ndarray | None = None) -> DecodedUpdates:
    """Rebuild a mesh from its base and its progressive blocks [(start, end, coded updates)].

    n, m : the declaration's position and face counts; step its position inverse quantisation.
    With base_colors (c, 4) RGBA float32 and base_color_faces (f, 3) int64 (the one shading has
    per-vertex diffuse colours; n_colors the declared diffuse count, color_step its inverse
    quantisation), colours are read too; texcoords with base_tex (tb, 4) and base_tex_faces (f, 3)
    (one 2-D layer; n_tex the declared count, tex_step its inverse quantisation). A mesh without
    a base mesh has empty base arrays (its first block starts at 0). Raises ValueError naming the
    update.
    """
    st = State(n, m, np.asarray(base_positions, np.float32), np.asarray(base_faces, np.int64), None,
               n_colors=n_colors, color_step=float(color_step), base_colors=base_colors,
               base_color_faces=base_color_faces, n_tex=n_tex, tex_step=float(tex_step), base_tex=base_tex,
               base_tex_faces=base_tex_faces)
    res = len(base_positions)
    for start, end, data in blocks:
        if start != res or end < start or end > n:
            raise ValueError(f"a progressive block covers updates {start} .. {end}, expected from {res} up to {n}")
        buf = np.frombuffer(bytes(data) + bytes(72), dtype=np.uint8).copy()
        hists = coder.new_histograms(N_SLOTS)
        s, code, k = code_updates(False, buf, coder.INITIAL, hists, start, end, float(step), st.mesh, st.sets, st.col,
                                  st.tex, NO_SOURCE, st.scratch())
        if code != OK or (s[3] >> 3) > len(data) + 8:
            raise ValueError(f"update {k}: {MESSAGES.get(code if code != OK else PAST_END, code)}")
        res = end
    nf = st.mesh.n_faces[0]
    col, tex = st.col, st.tex
    return DecodedUpdates(st.mesh.positions[:res].copy(), st.mesh.faces[:nf].copy(),
                          col.values[: col.count[0]][:, MEMORY_ORDER].copy() if col.present else None,
                          col.corners[:nf].copy() if col.present else None,
                          tex.values[: tex.count[0]].copy() if tex.present else None,
                          tex.corners[:nf].copy() if tex.present else None)
