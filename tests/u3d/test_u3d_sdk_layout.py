"""The "sdk" block layout (encode's default): the blocks the reference SDK's own writer makes.

What pymeshlab's U3D export (the SDK's writer) writes for one mesh: a priority update of
priority 0 right after the file header, the declarations, then, before each progressive
continuation block, a priority update of 256, 512, ...; no base mesh (minimum resolution 0) and
blocks of at most 4,096 resolution updates, contiguous from 0. test_u3d_meshlab_oracle.py
compares that shape with pymeshlab's own file of the same mesh.
"""

from __future__ import annotations

import numpy as np
import pytest
from u3d_scenes import grid_mesh, jpeg_bytes

import u3d
from u3d.blocks import read_blocks
from u3d.dump import block_sequence
from u3d.records import (
    BaseMesh,
    FileHeader,
    MeshDeclaration,
    ModifierChain,
    PriorityUpdate,
    ProgressiveMesh,
    TextureContinuation,
)

STEP = 2.0**-7  # positions snapped to it are decoded exactly
UV_STEP = 2.0**-12


def snapped(mesh: u3d.Mesh) -> u3d.Mesh:
    p = np.rint(np.asarray(mesh.positions, np.float64) / STEP) * STEP
    return u3d.Mesh(p.astype(np.float32), mesh.faces, None, mesh.colors, mesh.uvs)


def scene_of(models, textured=False, colours=False) -> u3d.Scene:
    shader = u3d.Shader("s", "m", texture="t" if textured else None, vertex_colors=colours)
    textures = (u3d.Texture("t", jpeg_bytes()),) if textured else ()
    return u3d.Scene(tuple(models), (shader,), (u3d.Material("m"),), textures)


def continuation_shape(data: bytes) -> list[tuple]:
    """The blocks after the declarations: ("priority", p), ("updates", name, start, end),
    ("base", name, positions), ("image", name)."""
    blocks = read_blocks(data)
    size = blocks[0][0].declaration_size
    out = []
    for rec, offset in blocks:
        if offset < size:
            continue
        if isinstance(rec, PriorityUpdate):
            out.append(("priority", rec.priority))
        elif isinstance(rec, ProgressiveMesh):
            out.append(("updates", rec.name, rec.start_resolution, rec.end_resolution))
        elif isinstance(rec, BaseMesh):
            out.append(("base", rec.name, len(rec.positions)))
        elif isinstance(rec, TextureContinuation):
            out.append(("image", rec.name))
        else:
            out.append((type(rec).__name__,))
    return out


def declarations(data: bytes) -> list:
    return [r for rec, _ in read_blocks(data) if isinstance(rec, ModifierChain) for r in rec.blocks
            if isinstance(r, MeshDeclaration)]


def canonical(faces: np.ndarray, uvs: np.ndarray | None = None):
    """Faces rotated to their smallest index first and sorted: (faces (m, 3), their UVs (m, 3, 2))."""
    faces = np.asarray(faces, np.int64)
    roll = (np.argmin(faces, axis=1)[:, None] + np.arange(3)) % 3
    f = np.take_along_axis(faces, roll, 1)
    order = np.lexsort(f.T[::-1])
    u = None if uvs is None else np.take_along_axis(np.asarray(uvs, np.float64), roll[:, :, None], 1)[order]
    return f[order], u


def assert_decodes_to(got: u3d.DecodedMesh, mesh: u3d.Mesh) -> None:
    """The decoded mesh is the given one: each vertex at its exact (snapped) position, the same
    faces, colours exact per vertex, UVs within half a UV step."""
    key = lambda p: [tuple(r) for r in np.rint(np.asarray(p, np.float64) / STEP).astype(np.int64)]  # noqa: E731
    index = {k: i for i, k in enumerate(key(mesh.positions))}
    assert len(index) == mesh.n_positions
    which = np.array([index[k] for k in key(got.positions)])
    assert len(np.unique(which)) == mesh.n_positions
    assert np.array_equal(got.positions, np.asarray(mesh.positions)[which])
    got_faces, got_uvs = canonical(which[got.faces], got.uvs)
    want_faces, want_uvs = canonical(mesh.faces, mesh.uvs)
    assert np.array_equal(got_faces, want_faces)
    if mesh.colors is not None:
        assert np.array_equal(got.colors, np.asarray(mesh.colors)[which])
    if mesh.uvs is not None:
        assert np.abs(got_uvs - want_uvs).max() <= UV_STEP / 2 + 1e-6


@pytest.mark.parametrize("colours, textured", [(False, False), (True, False), (False, True), (True, True)])
def test_a_mesh_of_several_blocks_is_laid_out_as_the_sdk_writes_it(colours, textured):
    mesh = snapped(grid_mesh(90, normals=False, colors=colours, uvs=textured, seed=4))  # 8,281 positions
    n = mesh.n_positions
    data = u3d.encode(scene_of([u3d.Model("a", mesh, "s")], textured, colours),
                      progressive=u3d.Progressive(STEP, UV_STEP))
    blocks = [rec for rec, _ in read_blocks(data)]
    assert isinstance(blocks[0], FileHeader) and blocks[1] == PriorityUpdate(0)
    (decl,) = declarations(data)
    assert (decl.min_resolution, decl.max_resolution, decl.position_count) == (0, n, n)
    assert not any(isinstance(rec, BaseMesh) for rec in blocks)
    updates = [rec for rec in blocks if isinstance(rec, ProgressiveMesh)]
    assert len(updates) == 3
    assert all(u.end_resolution - u.start_resolution <= 4096 for u in updates)
    assert [u.end_resolution - u.start_resolution for u in updates[:-1]] == [4096] * (len(updates) - 1)
    assert updates[0].start_resolution == 0 and updates[-1].end_resolution == n
    assert all(a.end_resolution == b.start_resolution for a, b in zip(updates, updates[1:]))
    # a priority update before each block, 256 more than the last, and the declarations end at the
    # first; the texture's image after the first block
    expected = [shape for j, u in enumerate(updates, 1)
                for shape in (("priority", 256 * j), ("updates", "a", u.start_resolution, u.end_resolution))]
    assert continuation_shape(data) == expected[:2] + [("image", "t")] * textured + expected[2:]
    assert_decodes_to(u3d.decode(data).mesh_of("a"), mesh)


def test_several_meshes_share_the_priority_groups_and_the_texture_comes_in_the_first():
    big = snapped(grid_mesh(70, normals=False, colors=False, uvs=True, seed=1))  # 5,041 positions: two blocks
    small = snapped(grid_mesh(10, normals=False, colors=False, uvs=True, seed=2))  # 121: one block
    with_normals = grid_mesh(3, normals=True, colors=False, uvs=True)  # a base mesh only
    models = [u3d.Model("big", big, "s"), u3d.Model("small", small, "s"), u3d.Model("normals", with_normals, "s")]
    data = u3d.encode(scene_of(models, textured=True), progressive=u3d.Progressive(STEP, UV_STEP))
    assert continuation_shape(data) == [
        ("priority", 256), ("updates", "big", 0, 4096), ("updates", "small", 0, 121), ("base", "normals", 16),
        ("image", "t"),
        ("priority", 512), ("updates", "big", 4096, 5041),
    ]
    f = u3d.decode(data)
    assert_decodes_to(f.mesh_of("big"), big)
    assert_decodes_to(f.mesh_of("small"), small)
    assert np.array_equal(f.mesh_of("normals").positions, with_normals.positions)


def test_a_mesh_with_a_degenerate_face_keeps_only_that_face_in_its_base_mesh():
    grid = snapped(grid_mesh(8, normals=False, colors=True, seed=3))
    faces = np.r_[np.asarray(grid.faces), [[5, 5, 40]]]
    mesh = u3d.Mesh(grid.positions, faces, None, grid.colors)
    data = u3d.encode(scene_of([u3d.Model("a", mesh, "s")], colours=True), progressive=u3d.Progressive(STEP))
    (decl,) = declarations(data)
    assert decl.min_resolution == 2
    assert continuation_shape(data) == [("priority", 256), ("base", "a", 2), ("priority", 512),
                                        ("updates", "a", 2, mesh.n_positions)]
    got = u3d.decode(data).mesh_of("a")
    assert got.stored_base.face_count == 1
    assert_decodes_to(got, mesh)


def test_components_and_unused_vertices_split_off_the_vertex_before_them():
    a = snapped(grid_mesh(4, normals=False, colors=False, seed=5))
    pos = np.r_[a.positions, a.positions + np.float32(10), [[-3, 2, 1]]].astype(np.float32)  # two grids, a lone vertex
    mesh = u3d.Mesh(pos, np.r_[a.faces, np.asarray(a.faces) + a.n_positions])
    data = u3d.encode(scene_of([u3d.Model("a", mesh, "s")]), progressive=u3d.Progressive(STEP))
    assert continuation_shape(data) == [("priority", 256), ("updates", "a", 0, len(pos))]
    assert_decodes_to(u3d.decode(data).mesh_of("a"), mesh)


def test_the_single_layout_writes_a_base_mesh_and_one_block_without_priority_updates():
    mesh = snapped(grid_mesh(70, normals=False, colors=True, uvs=True, seed=6))
    scene = scene_of([u3d.Model("a", mesh, "s")], textured=True, colours=True)
    data = u3d.encode(scene, progressive=u3d.Progressive(STEP, UV_STEP), layout="single")
    assert continuation_shape(data) == [("base", "a", 1), ("updates", "a", 1, mesh.n_positions), ("image", "t")]
    assert not any(isinstance(rec, PriorityUpdate) for rec, _ in read_blocks(data))
    assert_decodes_to(u3d.decode(data).mesh_of("a"), mesh)


@pytest.mark.parametrize("layout", ["SDK", "", None, 1])
def test_an_unknown_layout_is_refused(layout):
    with pytest.raises(u3d.SceneError) as info:
        u3d.encode(scene_of([u3d.Model("a", grid_mesh(2, normals=False, colors=False), "s")]), layout=layout)
    assert (info.value.node, info.value.field) == ("<file>", "layout")


def test_the_block_sequence_lists_priorities_and_resolutions():
    mesh = snapped(grid_mesh(70, normals=False, colors=False, seed=7))
    lines = block_sequence(u3d.encode(scene_of([u3d.Model("a", mesh, "s")]), progressive=u3d.Progressive(STEP)))
    assert lines[:2] == ["FileHeader", "PriorityUpdate 0"]
    assert lines[-4:] == ["PriorityUpdate 256", "ProgressiveMesh 'a' 0..4096", "PriorityUpdate 512",
                          "ProgressiveMesh 'a' 4096..5041"]
    assert "ModifierChain 'a' [MeshDeclaration 'a' resolution 0..5041]" in lines
