"""Every field of every block survives write then read; scenes survive encode then decode."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from u3d_scenes import grid_mesh, segmented_scene

import u3d
from u3d.blocks import read_blocks, write_block
from u3d.records import (
    BaseMesh,
    FileHeader,
    GroupNode,
    ImageFormat,
    LitTextureShader,
    MaterialBlock,
    MeshDeclaration,
    MetaEntry,
    ModelNode,
    ModifierChain,
    Parent,
    ShadingDescription,
    ShadingModifier,
    TextureContinuation,
    TextureDeclaration,
    TextureLayer,
    UnknownBlock,
)

T = tuple(float(x) for x in range(16))
META = (MetaEntry("name", "Kopf – ü"), MetaEntry("blob", b"\x00\x01\xff", 1), MetaEntry("hidden", "h", 2))
DECL = MeshDeclaration(
    "m", 0, 1, 2, 3, 0, 2, 1, 4, (ShadingDescription(3, (2, 3), 0), ShadingDescription(0, (), 7)),
    3, 3, 500, 600, 700, 0.5, 0.25, 0.125, 2.0, 4.0, 0.75, 0.5, 0.25, 0, META,
)


def _fields_equal(a, b) -> bool:
    if type(a) is not type(b):
        return False
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray):
            if not (x.shape == y.shape and np.array_equal(x, y)):
                return False
        elif isinstance(x, tuple) and x and dataclasses.is_dataclass(x[0]):
            if len(x) != len(y) or not all(_fields_equal(p, q) for p, q in zip(x, y)):
                return False
        elif x != y:
            return False
    return True


RECORDS = [
    FileHeader(0, 0, 0x4 | 0x8, 36, 1234, 106, 0.001),
    FileHeader(1, 2, 0, 36, 99),
    GroupNode("g", (Parent("", T), Parent("other", T[::-1])), META),
    ModelNode("n", (Parent("g", T),), "res", 2, META),
    ShadingModifier("n", 1, 0xF, (("a", "b"), (), ("c",)), META),
    ModifierChain("c", 0, 0x3, (GroupNode("g", (Parent("", T),)), ShadingModifier("g", 1, 1, (("s",),))),
                  (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0), META),
    ModifierChain("abc", 2, 0, ()),
    LitTextureShader("s", 5, 0.5, 0x617, 0x606, 1, 0b101, 1, "mat",
                     (TextureLayer("t0"), TextureLayer("t2", 0.5, 1, 1, 0.25, 2, T, T, 1)), META),
    MaterialBlock("mat", 0x3F, (0.125, 0.25, 0.375), (0.5, 0.5, 0.625), (0.75, 0.875, 1.0), (0.0, 0.25, 0.5),
                  0.125, 0.5, META),
    TextureDeclaration("t", 4, 8, 0x0F, (ImageFormat(2, 0x0F, 0, 150), ImageFormat(1, 0x0E, 1, 0, ("a.jpg", "b.jpg"))),
                       META),
    TextureContinuation("t", 1, b"\x89PNG...", META),
    UnknownBlock(0xFFFFFF24, b"\x01\x02\x03\x04\x05", META),
    DECL,
]


@pytest.mark.parametrize("record", RECORDS, ids=lambda r: type(r).__name__)
def test_every_field_round_trips(record):
    data = write_block(record)
    assert len(data) % 4 == 0
    (back, offset), = read_blocks(data)
    assert offset == 0
    assert _fields_equal(back, record)


def _base_mesh(no_compression: bool) -> None:
    rng = np.random.default_rng(5)
    m = 7
    shading = rng.integers(0, 2, m)
    has = shading == 0  # shading 0 has diffuse, specular and two layers; shading 1 none
    cpos = rng.integers(0, 3, (m, 3))
    cnrm = np.zeros((m, 0), np.int64)  # normals excluded (attribute bit 0 of DECL)
    cdif = np.where(has[:, None], rng.integers(0, 2, (m, 3)), -1)
    cspe = np.where(has[:, None], np.zeros((m, 3), np.int64), -1)
    ctex = np.where(has[:, None, None], rng.integers(0, 4, (m, 2, 3)), -1)
    f32 = lambda *s: rng.random(s, dtype=np.float32)  # noqa: E731
    base = BaseMesh("m", 0, f32(3, 3), f32(0, 3), f32(2, 4), f32(1, 4), f32(4, 4), shading, cpos, cnrm,
                    cdif, cspe, ctex, META)
    header = FileHeader(0, 0, 0x4 if no_compression else 0, 0, 0)
    data = b"".join(write_block(r, no_compression=no_compression) for r in (header, DECL, base))
    back = read_blocks(data)[2][0]
    assert _fields_equal(back, base)


@pytest.mark.parametrize("no_compression", [False, True])
def test_base_mesh_with_mixed_shadings_round_trips(no_compression):
    _base_mesh(no_compression)


@pytest.mark.parametrize("no_compression", [False, True])
def test_scene_round_trips(scene, no_compression):
    data = u3d.encode(scene, no_compression=no_compression, units_scale=0.001)
    f = u3d.decode(data)
    assert f.header.file_size == len(data)
    assert f.header.units_scale == 0.001
    assert f.header.profile == (0xC if no_compression else 0x8)
    assert {n: (v.kind, v.parent) for n, v in f.nodes.items()} == {
        "statue": ("group", ""), "head": ("model", "statue"), "torso": ("model", "statue"),
        "plinth": ("model", "statue"),
    }
    assert f.nodes["statue"].metadata == {"title": "Statue", "description": "Ünïcode – text"}
    assert f.nodes["head"].metadata == {"name": "Kopf"}
    assert f.nodes["plinth"].visibility == 1
    assert np.array_equal(f.nodes["plinth"].transform, np.diag([2, 2, 2, 1]))
    assert f.nodes["head"].shaders == ("vc",) and f.nodes["plinth"].shaders == ("tex",)
    for model in scene.models:
        mesh, got = model.mesh, f.mesh_of(model.name)
        assert np.array_equal(got.positions, mesh.positions)
        assert np.array_equal(got.faces, mesh.faces)
        for attr in ("normals", "colors", "uvs"):
            want = getattr(mesh, attr)
            assert (getattr(got, attr) is None) if want is None else np.array_equal(getattr(got, attr), want), attr
    assert f.mesh_of("torso").declaration.attributes & 1  # normals excluded
    assert f.shaders["vc"].attributes == 0x5 and f.shaders["tex"].attributes == 0x1
    assert f.shaders["tex"].layers[0].texture == "skin" and f.shaders["tex"].channels == 1
    assert f.materials["stone"].diffuse == (1.0, 0.5, 0.25)
    tex = f.textures["skin"]
    assert (tex.width, tex.height, tex.declaration.image_type) == (8, 4, 0x0F)
    assert tex.images == (scene.textures[0].data,)


def test_decoded_scene_re_encodes_to_the_same_bytes(scene):
    data = u3d.encode(scene)
    f = u3d.decode(data)
    again = u3d.Scene(
        nodes=tuple(
            u3d.Group(n.name, n.parent, n.transform, n.metadata) if n.kind == "group" else
            u3d.Model(n.name, u3d.Mesh(f.mesh_of(n.name).positions, f.mesh_of(n.name).faces, f.mesh_of(n.name).normals,
                                       f.mesh_of(n.name).colors, f.mesh_of(n.name).uvs), n.shaders[0], n.parent,
                      n.transform, n.visibility, n.metadata)
            for n in f.nodes.values()),
        shaders=scene.shaders, materials=scene.materials, textures=scene.textures,
    )
    assert u3d.encode(again) == data


@settings(max_examples=25, deadline=None)
@given(k=st.integers(1, 12), normals=st.booleans(), colors=st.booleans(), uvs=st.booleans(),
       seed=st.integers(0, 1000), palette=st.integers(1, 300))
def test_random_meshes_round_trip(k, normals, colors, uvs, seed, palette):
    mesh = grid_mesh(k, normals=normals, colors=colors, uvs=uvs, seed=seed)
    if colors:  # few distinct colours: the de-duplicated palette is what gets indexed
        mesh = dataclasses.replace(mesh, colors=mesh.colors[np.arange(mesh.n_positions) % palette])
    shader = u3d.Shader("s", "m", texture="t" if uvs else None, vertex_colors=colors)
    scene = u3d.Scene((u3d.Model("a", mesh, "s"),), (shader,), (u3d.Material("m"),),
                      (u3d.Texture("t", segmented_scene().textures[0].data),) if uvs else ())
    got = u3d.decode(u3d.encode(scene)).mesh_of("a")
    assert np.array_equal(got.faces, mesh.faces)
    assert np.array_equal(got.positions, mesh.positions)
    if colors:
        assert np.array_equal(got.colors, mesh.colors)
        assert got.counts["diffuse"] == len(np.unique(mesh.colors.view(np.uint32)))
    if uvs:
        assert np.array_equal(got.uvs, mesh.uvs)
    if normals:
        assert np.array_equal(got.normals, mesh.normals)


def test_large_index_arrays_use_plain_u32_through_the_coder():
    """Past 0x3FFF positions every index is a plain U32 through the coder; still exact."""
    mesh = grid_mesh(130, seed=2)  # 17,161 positions
    scene = u3d.Scene((u3d.Model("a", mesh, "s"),), (u3d.Shader("s", "m", vertex_colors=True),), (u3d.Material("m"),))
    got = u3d.decode(u3d.encode(scene)).mesh_of("a")
    assert mesh.n_positions > 0x3FFF
    assert np.array_equal(got.faces, mesh.faces) and np.array_equal(got.colors, mesh.colors)
