"""OBJ reader: corner forms, negative indices, polygons, colours, normals, MTL textures, atlas, errors."""

from __future__ import annotations

import numpy as np
import pytest

from publisher.errors import InputError, PublisherWarning
from publisher.ingest import read_scan

SQUARE = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
UVS = "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"


def test_quad_with_negative_indices_and_all_corner_forms(tmp_path):
    path = tmp_path / "q.obj"
    path.write_text(
        "# a comment\no square\n" + SQUARE + UVS + "vn 0 0 1\n"
        "f -4/-4/-1 -3/-3/-1 -2/-2/-1 -1/-1/-1\n"  # the quad, relative
        "v 2 0 0\nf 2/2/1 5/2/1 3/3/1\n"  # a triangle after one more vertex (absolute)
    )
    scan = read_scan(path)
    mesh = scan.mesh
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [1, 4, 2]])
    np.testing.assert_allclose(mesh.normals[:4], [[0, 0, 1]] * 4)
    np.testing.assert_array_equal(mesh.normals[4], [0, 0, 1])
    assert mesh.uvs is None  # texture coordinates but no texture


@pytest.mark.parametrize("corner", ["{i}", "{i}/{i}", "{i}//1", "{i}/{i}/1"])
def test_each_corner_form(tmp_path, corner):
    path = tmp_path / "c.obj"
    face = "f " + " ".join(corner.format(i=i) for i in (1, 2, 3, 4))
    path.write_text(SQUARE + UVS + "vn 0 0 1\n" + face + "\n")
    np.testing.assert_array_equal(read_scan(path).mesh.faces, [[0, 1, 2], [0, 2, 3]])


def test_vertex_colours_and_crlf(tmp_path, kit):
    sample = kit.octahedron()
    path = tmp_path / "c.obj"
    path.write_bytes(kit.obj_text(sample).replace("\n", "\r\n").encode())
    mesh = read_scan(path).mesh
    np.testing.assert_array_equal(mesh.colors, sample.colors)
    np.testing.assert_allclose(mesh.normals, sample.normals, atol=1e-6)


def write_textured(tmp_path, kit, *, materials=("stone",), images=True, uv_scale=1.0):
    colours = [(200, 10, 10), (10, 200, 10), (10, 10, 200)]
    mtl = []
    for k, name in enumerate(materials):
        mtl.append(f"newmtl {name}\nKd 0.5 0.5 0.5")
        if images and name != "plain":
            img = np.zeros((4 + 4 * k, 8, 3), np.uint8)
            img[:] = colours[k]
            (tmp_path / f"{name}.png").write_bytes(kit.png_bytes(img))
            mtl.append(f"map_Kd -s 1 1 1 {name}.png")
    (tmp_path / "m.mtl").write_text("\n".join(mtl) + "\n")
    body = "mtllib m.mtl\n" + SQUARE + "".join(f"vt {u * uv_scale} {v * uv_scale}\n"
                                             for u, v in [(0, 0), (1, 0), (1, 1), (0, 1)])
    for name in materials:
        body += f"usemtl {name}\nf 1/1 2/2 3/3\n"
    path = tmp_path / "t.obj"
    path.write_text(body)
    return path


def test_single_texture_keeps_encoded_bytes_and_wedge_uvs(tmp_path, kit):
    path = write_textured(tmp_path, kit)
    with kit.untouched(tmp_path):
        scan = read_scan(path)
    mesh = scan.mesh
    assert mesh.texture.mime == "image/png"
    assert mesh.texture.encoded == (tmp_path / "stone.png").read_bytes()
    np.testing.assert_array_equal(mesh.uvs, [[[0, 0], [1, 0], [1, 1]]])
    assert scan.sources == (path, tmp_path / "m.mtl", tmp_path / "stone.png")


def test_two_textures_are_packed_into_an_atlas(tmp_path, kit):
    path = write_textured(tmp_path, kit, materials=("a", "b", "plain"))
    with pytest.warns(PublisherWarning, match="3 material images packed into one 16x16 atlas"):
        mesh = read_scan(path).mesh
    tex = mesh.texture
    assert tex.encoded is None
    # sample the atlas at each face's UV centroid: each face sees its own material's colour
    w, h = tex.size
    centre = mesh.uvs.mean(axis=1)
    px = tex.image[((1 - centre[:, 1]) * h).astype(int), (centre[:, 0] * w).astype(int)]
    np.testing.assert_array_equal(px, [[200, 10, 10], [10, 200, 10], [128, 128, 128]])


def test_repeating_textures_cannot_be_packed(tmp_path, kit):
    path = write_textured(tmp_path, kit, materials=("a", "b"), uv_scale=3.0)
    with pytest.raises(InputError,
                       match="2 materials have different textures and face 0 uses texture coordinates outside 0..1"):
        read_scan(path)


def test_missing_texture_names_the_mtl_and_map_kd(tmp_path, kit):
    path = write_textured(tmp_path, kit)
    (tmp_path / "stone.png").unlink()
    with kit.untouched(tmp_path), pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == (
        f"{tmp_path / 'm.mtl'}: material 'stone', map_Kd: texture file '{tmp_path / 'stone.png'}' not found"
    )


def test_missing_mtl_is_a_warning(tmp_path):
    path = tmp_path / "m.obj"
    path.write_text("mtllib gone.mtl\nusemtl x\n" + SQUARE + "f 1 2 3\n")
    with pytest.warns(PublisherWarning, match="mtllib 'gone.mtl' not found"):
        assert read_scan(path).mesh.n_faces == 1


@pytest.mark.parametrize(
    "text, message",
    [
        (SQUARE + "f 1 2 7\n",
         "line 5: vertex index 7 is past the end of the vertex list (4 defined); 1 corners are affected"),
        (SQUARE + "f 1 2 0\n", "line 5: vertex index 0 is not an index (OBJ counts from 1); 1 corners are affected"),
        (SQUARE + "f -1 -2 -5\n", "line 5: vertex index -5 points before the first vertex; 1 corners are affected"),
        ("v 0 0\n" + SQUARE + "f 1 2 3\n", "line 1: a vertex needs x y z, found 2 values"),
        (SQUARE + "v 1 nan? 2\n", "line 5: 'nan?' is not a number"),
        (SQUARE + UVS + "f 1/1 2/2 3//1\n", "line 9: face corners mix different forms (v, v/vt, v//vn, v/vt/vn)"),
        (SQUARE + "f 1/9 2/2 3/3\n",
         "line 5: texture coordinate index 9 is past the end of the texture coordinate list (0 defined);"
         " 3 corners are affected"),
    ],
)  # fmt: skip
def test_errors(tmp_path, text, message):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: {message}"
