"""The progressive (CLOD progressive mesh continuation) writer and its reader twin."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from u3d_scenes import grid_mesh, jpeg_bytes

import u3d
from u3d import progressive as prog
from u3d.bitstream import BitReader
from u3d.blocks import read_blocks
from u3d.records import BaseMesh, MeshDeclaration, ModifierChain, ProgressiveMesh
from u3d.wedges import number_wedges

STEP = 0.125  # a power of two: positions on its grid are decoded exactly


def scene_of(*meshes: u3d.Mesh, colors: bool = False) -> u3d.Scene:
    models = tuple(u3d.Model(f"part{i}", m, "s", parent="obj") for i, m in enumerate(meshes))
    return u3d.Scene((u3d.Group("obj"),) + models, (u3d.Shader("s", "m", vertex_colors=colors),), (u3d.Material("m"),))


def corner_triples(positions: np.ndarray, faces: np.ndarray, step: float) -> list:
    """Faces as sorted position triples (in grid steps), each rotated to its smallest corner first."""
    q = np.rint(np.asarray(positions, np.float64) / step).astype(np.int64)
    out = []
    for f in np.asarray(faces):
        t = [tuple(q[i]) for i in f]
        r = min(range(3), key=lambda i: t[i:] + t[:i])
        out.append(tuple(t[r:] + t[:r]))
    return sorted(out)


def used_positions(positions, step):
    return sorted(map(tuple, np.rint(np.asarray(positions, np.float64) / step).astype(np.int64)))


def blocks_of(data: bytes, kind) -> list:
    out = []
    for rec, _ in read_blocks(data):
        for r in (rec.blocks if isinstance(rec, ModifierChain) else (rec,)):
            if isinstance(r, kind):
                out.append(r)
    return out


@st.composite
def small_mesh(draw):
    """A few components, isolated vertices, degenerate and duplicate faces; positions on the grid."""
    n = draw(st.integers(1, 24))
    m = draw(st.integers(1, 40))
    faces = draw(st.lists(st.tuples(*(st.integers(0, n - 1),) * 3), min_size=m, max_size=m))
    if faces and draw(st.booleans()):
        faces = faces + faces[: draw(st.integers(1, len(faces)))]  # duplicates
    pos = draw(st.lists(st.tuples(*(st.integers(-40, 40),) * 3), min_size=n, max_size=n))
    return u3d.Mesh(np.asarray(pos, np.float32) * STEP, np.asarray(faces, np.int64).reshape(-1, 3))


def has_degenerate_faces(mesh: u3d.Mesh) -> bool:
    f = np.asarray(mesh.faces)
    return bool(((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 0] == f[:, 2])).any())


@settings(max_examples=150, deadline=None)
@given(st.lists(small_mesh(), min_size=1, max_size=3), st.sampled_from(["sdk", "single"]))
def test_round_trip_of_random_meshes(meshes, layout):
    data = u3d.encode(scene_of(*meshes), progressive=u3d.Progressive(STEP), layout=layout)
    f = u3d.decode(data)
    for i, mesh in enumerate(meshes):
        got = f.mesh_of(f"part{i}")
        assert got.positions.shape == (mesh.n_positions, 3)
        assert got.faces.shape == (mesh.n_faces, 3)
        assert used_positions(got.positions, STEP) == used_positions(mesh.positions, STEP)
        assert corner_triples(got.positions, got.faces, STEP) == corner_triples(mesh.positions, mesh.faces, STEP)
        # the "sdk" layout has a base mesh only for the vertices of degenerate faces
        assert (got.stored_base is not None) == (layout == "single" or has_degenerate_faces(mesh))
        assert got.declaration.min_resolution == (len(got.stored_base.positions) if got.stored_base else 0)


@settings(max_examples=60, deadline=None)
@given(small_mesh(), st.floats(1e-3, 10.0))
def test_positions_within_half_a_step(mesh, step):
    rng = np.random.default_rng(len(mesh.faces))
    positions = (np.asarray(mesh.positions, np.float64) + rng.uniform(-1, 1, (mesh.n_positions, 3))).astype(np.float32)
    enc = prog.encode_updates(positions, mesh.faces, step)
    dec = prog.decode_updates(len(positions), mesh.n_faces, step, enc.base_positions, enc.base_faces,
                              [(len(enc.base_positions), len(positions), enc.updates)])
    got, faces, r = dec.positions, dec.faces, dec.resolution
    assert r == len(positions) and np.array_equal(got, enc.positions) and np.array_equal(faces, enc.faces)
    tolerance = np.float32(step) / 2 + 4 * np.spacing(np.abs(positions).max() + 2 * step, dtype=np.float32)
    assert np.abs(got - positions[enc.order]).max() <= tolerance
    # the decoded faces are the given ones, vertex for vertex, up to a rotation of the corners
    rank = np.empty(len(positions), np.int64)
    rank[enc.order] = np.arange(len(positions))
    canon = lambda fs: sorted(tuple(np.roll(t, -int(np.argmin(t)))) for t in np.asarray(fs).tolist())  # noqa: E731
    assert canon(faces) == canon(rank[np.asarray(mesh.faces, np.int64)]) if mesh.n_faces else len(faces) == 0


def test_grid_is_written_progressively_and_much_smaller():
    mesh = grid_mesh(20, normals=False, colors=False)
    data = u3d.encode(scene_of(mesh), progressive=u3d.Progressive(0.001))
    (decl,) = blocks_of(data, MeshDeclaration)
    (upd,) = blocks_of(data, ProgressiveMesh)
    assert (decl.min_resolution, decl.max_resolution, decl.position_count, decl.face_count) == (0, 441, 441, 800)
    assert decl.position_iq == pytest.approx(0.001) and decl.attributes & 1
    assert blocks_of(data, BaseMesh) == []
    assert (upd.start_resolution, upd.end_resolution) == (0, 441)
    single = u3d.encode(scene_of(mesh), progressive=u3d.Progressive(0.001), layout="single")
    (base,) = blocks_of(single, BaseMesh)
    assert len(base.positions) == 1 and base.face_count == 0
    assert len(data) * 3 < len(u3d.encode(scene_of(mesh)))
    got = u3d.decode(data).mesh_of("part0")
    assert corner_triples(got.positions, got.faces, 0.001) == corner_triples(mesh.positions, mesh.faces, 0.001)


@pytest.mark.parametrize("layout", ["single", "sdk"])
def test_explicit_triangle_stream(layout):
    """One triangle, every field of the stream read back in its context.

    Base ("single" layout): vertex 0 alone (the component's root); without a base mesh ("sdk"),
    update 0 makes vertex 0: its split position a plain U32 0, no colours, no faces, its position
    from the origin. Update 1 splits vertex 1 off 0: no face yet
    (a face needs three distinct positions). Update 2 splits vertex 2 off 0 and creates the
    face (2, 0, 1) = (new, split, third), orientation 'right' (2); the split position has no
    faces, so its local position set is empty and the third position 1 is coded globally (type
    2) in the static context of the resolution. No faces at the split position: no stay/move
    flags. Positions: sign bits (x 1, y 2, z 4) and magnitudes in steps from the split position.
    """
    mesh = u3d.Mesh(np.array([[0, 0, 0], [2, 0, 0], [0, 3, -1]], np.float32) * STEP, np.array([[0, 1, 2]]))
    data = u3d.encode(scene_of(mesh), progressive=u3d.Progressive(STEP), layout=layout)
    (upd,) = blocks_of(data, ProgressiveMesh)
    first = 1 if layout == "single" else 0
    assert (upd.start_resolution, upd.end_resolution) == (first, 3)
    r = BitReader(upd.updates)
    values = []
    if first == 0:
        values.append(("split", r.u32()))
        values.append(("colours", r.compressed(99, 2), r.compressed(101, 2), r.compressed(123, 2)))
        values.append(("new faces", r.compressed(1)))
        values.append(("position", r.compressed(20, 1), r.compressed(21), r.compressed(22), r.compressed(23)))
    for k in (1, 2):
        values.append(("split", r.compressed(0x400 + k)))
        values.append(("colours", r.compressed(99, 2), r.compressed(101, 2), r.compressed(123, 2)))
        n_new = r.compressed(1)
        values.append(("new faces", n_new))
        for _ in range(n_new):
            shading, orient, kind = r.compressed(65), r.compressed(2, 1), r.compressed(3, 1)
            third = r.compressed(4) if kind == 1 else r.compressed(0x400 + k)
            values.append(("face", shading, orient, kind, third))
        values.append(("position", r.compressed(20, 1), r.compressed(21), r.compressed(22), r.compressed(23)))
    vertex_0 = [("split", 0), ("colours", 0, 0, 0), ("new faces", 0), ("position", 0b000, 0, 0, 0)]
    assert values == vertex_0[: 4 * (1 - first)] + [
        ("split", 0), ("colours", 0, 0, 0), ("new faces", 0), ("position", 0b000, 2, 0, 0),
        ("split", 0), ("colours", 0, 0, 0), ("new faces", 1), ("face", 0, 2, 2, 1), ("position", 0b100, 0, 3, 1),
    ]
    assert r.u32() == 0  # the flush
    assert (r.bit_count + 7) // 8 == len(upd.updates)
    got = u3d.decode(data).mesh_of("part0")
    assert got.positions.tolist() == (mesh.positions).tolist()
    assert got.faces.tolist() == [[2, 0, 1]]


def test_meshes_with_normals_fall_back_to_the_base_mesh():
    plain = grid_mesh(3, normals=False, colors=False)
    coloured = grid_mesh(3, normals=False, colors=True, seed=2)
    with_normals = grid_mesh(3, normals=True, colors=False)
    textured = grid_mesh(2, normals=False, colors=False, uvs=True)
    sc = scene_of(plain, coloured, with_normals, textured)
    sc = u3d.Scene(sc.nodes[:2] + (u3d.Model("part1", coloured, "vc", parent="obj"),) + sc.nodes[3:],
                   sc.shaders + (u3d.Shader("vc", "m", vertex_colors=True),), sc.materials)
    data = u3d.encode(sc, progressive=u3d.Progressive(STEP))
    assert [u.name for u in blocks_of(data, ProgressiveMesh)] == ["part0", "part1", "part3"]
    f = u3d.decode(data)
    assert np.array_equal(f.mesh_of("part2").normals, with_normals.normals)
    assert f.mesh_of("part2").progressive == ()


UV_STEP = 2.0**-10


def corner_uvs(positions, faces, uvs, step):
    """Faces as (grid positions (3,), UVs (3, 2)) in corner order."""
    q = np.rint(np.asarray(positions, np.float64) / step).astype(np.int64)
    return [(tuple(map(tuple, q[f])), np.asarray(uv, np.float64)) for f, uv in zip(np.asarray(faces), uvs)]


def uvs_match(got, want, uv_step):
    """Every decoded face matches its own given face: the same positions at the same corners
    (up to rotation; several vertices may share a position) and each corner's UV within half a
    step (plus float32 rounding)."""
    tol = uv_step / 2 + 1e-6
    groups: dict = {}
    for pos, uv in want:
        groups.setdefault(tuple(sorted(pos)), []).append((pos, uv))
    for pos, uv in got:
        group = groups.get(tuple(sorted(pos)), [])
        for i, (wpos, wuv) in enumerate(group):
            if any(wpos[r:] + wpos[:r] == pos and np.abs(np.roll(wuv, -r, axis=0) - uv).max() <= tol for r in range(3)):
                del group[i]
                break
        else:
            raise AssertionError(f"no given face matches the decoded face {pos} with UVs {uv.tolist()}")
    assert not any(groups.values())


@st.composite
def textured_mesh(draw, colors):
    """A small_mesh with per-corner UVs on the UV grid or off it: one UV per vertex, then some
    corners given another (seams, shared by a few corners or one corner's own)."""
    mesh = draw(small_mesh())
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n, m = mesh.n_positions, mesh.n_faces
    per_vertex = rng.integers(-2048, 2048, (n, 2)) * UV_STEP
    if draw(st.booleans()):
        per_vertex = per_vertex + rng.uniform(-UV_STEP, UV_STEP, (n, 2))
    uvs = per_vertex[mesh.faces]
    seams = rng.random((m, 3)) < draw(st.sampled_from([0.0, 0.2, 0.6]))
    other = rng.integers(0, 4, (n, 2)) * 0.25  # a second UV per vertex, shared by its seam corners
    uvs[seams] = other[mesh.faces][seams]
    own = rng.random((m, 3)) < 0.1
    uvs[own] = rng.uniform(-1, 2, (int(own.sum()), 2))
    col = rng.integers(0, 256, (n, 4), dtype=np.uint8) if colors else None
    return u3d.Mesh(mesh.positions, mesh.faces, None, col, uvs.astype(np.float32))


def textured_scene(meshes, colors):
    models = tuple(u3d.Model(f"part{i}", m, "s", parent="obj") for i, m in enumerate(meshes))
    return u3d.Scene((u3d.Group("obj"),) + models,
                     (u3d.Shader("s", "m", texture="t", vertex_colors=colors),), (u3d.Material("m"),),
                     (u3d.Texture("t", jpeg_bytes()),))


@pytest.mark.parametrize("colors", [False, True])
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_uvs_round_trip(colors, data):
    meshes = data.draw(st.lists(textured_mesh(colors), min_size=1, max_size=2))
    out = u3d.encode(textured_scene(meshes, colors), progressive=u3d.Progressive(STEP, uv_step=UV_STEP))
    assert len(blocks_of(out, BaseMesh)) == sum(map(has_degenerate_faces, meshes))
    f = u3d.decode(out)
    for i, mesh in enumerate(meshes):
        got = f.mesh_of(f"part{i}")
        decl = got.declaration
        assert decl.texcoord_iq == UV_STEP and decl.shadings[0].texcoord_dims == (2,)
        assert corner_triples(got.positions, got.faces, STEP) == corner_triples(mesh.positions, mesh.faces, STEP)
        uvs_match(corner_uvs(got.positions, got.faces, got.uvs, STEP),
                  corner_uvs(mesh.positions, mesh.faces, mesh.uvs, STEP), UV_STEP)
        if colors:
            assert (colour_by_position(got.positions, got.faces, got.colors, STEP)
                    == colour_by_position(mesh.positions, mesh.faces, mesh.colors, STEP))


def test_textured_grid_with_seams_is_progressive():
    mesh = grid_mesh(12, normals=False, colors=True, uvs=True, seed=3)  # every corner its own UV
    data = u3d.encode(textured_scene([mesh], True), progressive=u3d.Progressive(0.01))
    (upd,) = blocks_of(data, ProgressiveMesh)
    got = u3d.decode(data).mesh_of("part0")
    assert got.declaration.min_resolution < 10 and got.declaration.texcoord_iq == prog.UV_STEP
    assert np.abs(got.positions).max() > 0
    uvs_match(corner_uvs(got.positions, got.faces, got.uvs, 0.01),
              corner_uvs(mesh.positions, mesh.faces, mesh.uvs, 0.01), prog.UV_STEP)


@pytest.mark.parametrize("uv_step", [0, -1.0, float("nan"), float("inf"), "0.1", True])
def test_bad_uv_step_is_refused(uv_step):
    with pytest.raises(u3d.SceneError) as info:
        u3d.encode(scene_of(grid_mesh(2, normals=False, colors=False)), progressive=u3d.Progressive(0.1, uv_step))
    assert (info.value.node, info.value.field) == ("<file>", "progressive.uv_step")


def test_uv_step_too_fine_names_the_model():
    mesh = grid_mesh(3, normals=False, colors=False, uvs=True)
    mesh = u3d.Mesh(mesh.positions, mesh.faces, None, None, mesh.uvs * np.float32(1e6))
    with pytest.raises(u3d.SceneError) as info:
        u3d.encode(textured_scene([mesh], False), progressive=u3d.Progressive(0.01, uv_step=1e-6))
    assert (info.value.node, info.value.field) == ("part0", "mesh.uvs")


def colour_by_position(positions, faces, colors, step):
    """(grid position, RGBA) of every vertex a face uses (an unused vertex shows no colour)."""
    used = np.unique(np.asarray(faces))
    q = np.rint(np.asarray(positions, np.float64)[used] / step).astype(np.int64)
    return sorted(zip(map(tuple, q), map(tuple, np.asarray(colors)[used].tolist())))


@settings(max_examples=60, deadline=None)
@given(st.lists(small_mesh(), min_size=1, max_size=2), st.integers(0, 2**32 - 1))
def test_colours_round_trip(meshes, seed):
    rng = np.random.default_rng(seed)
    meshes = [u3d.Mesh(m.positions, m.faces, None, rng.integers(0, 256, (m.n_positions, 4), dtype=np.uint8))
              for m in meshes]
    data = u3d.encode(scene_of(*meshes, colors=True), progressive=u3d.Progressive(STEP))
    f = u3d.decode(data)
    for i, mesh in enumerate(meshes):
        got = f.mesh_of(f"part{i}")
        assert got.declaration.diffuse_count == mesh.n_positions
        assert corner_triples(got.positions, got.faces, STEP) == corner_triples(mesh.positions, mesh.faces, STEP)
        assert got.colors is not None  # every corner of a position has that position's colour
        assert (colour_by_position(got.positions, got.faces, got.colors, STEP)
                == colour_by_position(mesh.positions, mesh.faces, mesh.colors, STEP))


def test_coloured_grid_colours_are_exact_per_vertex():
    mesh = grid_mesh(15, normals=False, colors=True, seed=7)
    enc = prog.encode_updates(mesh.positions, mesh.faces, 0.01, mesh.colors)
    assert np.array_equal(np.rint(enc.colors * 255).astype(np.uint8), mesh.colors[enc.order])
    data = u3d.encode(scene_of(mesh, colors=True), progressive=u3d.Progressive(0.01))
    got = u3d.decode(data).mesh_of("part0")
    assert np.array_equal(got.colors, mesh.colors[enc.order])
    assert np.abs(got.positions - mesh.positions[enc.order]).max() <= 0.005 + 1e-6


def test_no_compression_profile_writes_base_meshes():
    mesh = grid_mesh(3, normals=False, colors=False)
    data = u3d.encode(scene_of(mesh), progressive=u3d.Progressive(STEP), no_compression=True)
    assert data == u3d.encode(scene_of(mesh), no_compression=True)


def test_default_is_unchanged(scene):
    assert u3d.encode(scene, progressive=None) == u3d.encode(scene)


@pytest.mark.parametrize("step", [0, -1.0, float("nan"), float("inf"), "0.1", True])
def test_bad_step_is_refused(step):
    with pytest.raises(u3d.SceneError) as info:
        u3d.encode(scene_of(grid_mesh(2, normals=False, colors=False)), progressive=u3d.Progressive(step))
    assert (info.value.node, info.value.field) == ("<file>", "progressive.position_step")


def test_bad_option_is_refused():
    with pytest.raises(u3d.SceneError, match="progressive: must be a u3d.Progressive"):
        u3d.encode(scene_of(grid_mesh(2, normals=False, colors=False)), progressive=0.1)


def test_step_too_fine_for_the_edges_names_the_model():
    mesh = u3d.Mesh(np.array([[0, 0, 0], [1e6, 0, 0], [0, 1e6, 0]], np.float32), np.array([[0, 1, 2]]))
    with pytest.raises(u3d.SceneError) as info:
        u3d.encode(scene_of(mesh), progressive=u3d.Progressive(1e-6))
    assert (info.value.node, info.value.field) == ("part0", "mesh.positions")


def test_corrupt_updates_are_refused_with_the_offset():
    mesh = grid_mesh(6, normals=False, colors=False)
    data = bytearray(u3d.encode(scene_of(mesh), progressive=u3d.Progressive(0.01)))
    (upd,) = blocks_of(bytes(data), ProgressiveMesh)
    at = bytes(data).index(upd.updates)
    data[at : at + len(upd.updates)] = bytes(255 - b for b in upd.updates)
    with pytest.raises(u3d.DecodeError, match="progressive mesh 'part0'"):
        u3d.decode(bytes(data))


@pytest.mark.parametrize("n_uvs", [1, 3, 200])
def test_wedges_are_numbered_as_unique_rows_of_vertex_and_uv_bits(n_uvs):
    rng = np.random.default_rng(n_uvs)
    vertex = rng.integers(0, 50, 3000)
    vertex[:600] = 7  # one vertex with many corners (a fan)
    uv_bits = rng.integers(0, n_uvs, (3000, 2)).astype(np.uint32) * np.uint32(0x10001)
    corner_wedge, wvert, first, wptr = number_wedges(vertex, uv_bits[:, 0].copy(), uv_bits[:, 1].copy(), 60)
    rows, inverse = np.unique(np.c_[vertex, uv_bits.astype(np.int64)], axis=0, return_inverse=True)
    assert np.array_equal(corner_wedge, inverse.ravel()) and np.array_equal(wvert, rows[:, 0])
    assert np.array_equal(np.c_[vertex, uv_bits][first], rows)
    assert np.array_equal(wptr, np.r_[0, np.cumsum(np.bincount(wvert, minlength=60))])
