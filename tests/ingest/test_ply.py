"""PLY reader and writer: round trips, hand-built files (struct.pack), exact error messages."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from publisher.errors import InputError, PublisherWarning
from publisher.ingest import read_scan, write_ply
from publisher.ingest.ply import read_ply
from publisher.model import Mesh, Texture

XYZ = ["float x", "float y", "float z"]
FACE = ["list uchar int vertex_indices"]


def tetra() -> tuple[np.ndarray, np.ndarray]:
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float64)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, f


@pytest.mark.parametrize("binary", [True, False])
def test_write_read_round_trip_keeps_every_attribute(tmp_path, binary):
    v, f = tetra()
    rng = np.random.default_rng(0)
    mesh = Mesh(
        v,
        f,
        colors=rng.integers(0, 256, (4, 4)).astype(np.uint8),
        normals=((v - 0.25) / np.linalg.norm(v - 0.25, axis=1, keepdims=True)).astype(np.float32),
        uvs=rng.random((4, 3, 2)).astype(np.float32),
        texture=Texture(np.zeros((2, 2, 3), np.uint8)),
        labels=np.array([0, 1, 1, 2], np.int32),
        vertex_scalars={"scalar_intensity": np.arange(4, dtype=np.float32), "quality": np.arange(4, dtype=np.int16)},
    )
    from PIL import Image

    Image.fromarray(np.full((2, 2, 3), 7, np.uint8)).save(tmp_path / "tex.png")
    path = tmp_path / "m.ply"
    path.write_bytes(write_ply(mesh, binary=binary, texture_file="tex.png"))
    back = read_scan(path).mesh
    np.testing.assert_array_equal(back.vertices, v)
    np.testing.assert_array_equal(back.faces, f)
    np.testing.assert_array_equal(back.colors, mesh.colors)
    np.testing.assert_allclose(back.normals, mesh.normals, rtol=1e-6)
    np.testing.assert_array_equal(back.uvs, mesh.uvs)
    np.testing.assert_array_equal(back.labels, mesh.labels)
    assert back.texture.mime == "image/png" and back.texture.image[0, 0, 0] == 7
    assert back.vertex_scalars["quality"].dtype == np.int16
    np.testing.assert_array_equal(back.vertex_scalars["scalar_intensity"], np.arange(4))


def test_point_cloud_round_trip(tmp_path):
    v = np.random.default_rng(3).random((100, 3))
    path = tmp_path / "c.ply"
    path.write_bytes(write_ply(Mesh(v)))
    scan = read_scan(path)
    assert scan.mesh.is_point_cloud
    np.testing.assert_allclose(scan.mesh.vertices, v, rtol=1e-7)


def test_georeferenced_mesh_is_written_in_double_and_read_back_to_the_same_origin(tmp_path):
    v, f = tetra()
    origin = np.array([512300.0, 5034500.0, 200.0])
    local = (v - 0.5) * 3.0 + 0.123456789  # centred near 0, so the reader picks the same round origin
    data = write_ply(Mesh(local, f), origin=origin)
    assert b"property double x" in data
    path = tmp_path / "geo.ply"
    path.write_bytes(data)
    scan = read_scan(path)
    np.testing.assert_array_equal(scan.origin, origin)
    np.testing.assert_allclose(scan.mesh.vertices, local, atol=1e-9)
    # off-centre: another round origin, the same absolute coordinates
    path.write_bytes(write_ply(Mesh(local + 2.0, f), origin=origin))
    scan = read_scan(path)
    assert scan.origin.tolist() == [512302.0, 5034502.0, 202.0]
    np.testing.assert_allclose(scan.mesh.vertices + scan.origin, local + 2.0 + origin, rtol=0, atol=1e-9)
    assert b"property float x" in write_ply(Mesh(local, f))


def test_write_ply_size_is_header_plus_packed_records():
    v, f = tetra()
    data = write_ply(Mesh(v, f))
    body = len(data) - data.index(b"end_header\n") - len(b"end_header\n")
    assert body == 4 * 12 + 4 * (1 + 12)


@pytest.mark.parametrize("order", ["<", ">"])
def test_hand_built_binary_with_quads_rgba_float_colours_and_scalars(tmp_path, order, kit):
    fmt = {"<": "binary_little_endian", ">": "binary_big_endian"}[order]
    head = kit.ply_header(fmt, [
        ("vertex", 4, XYZ + ["float red", "float green", "float blue", "float alpha", "float scalar_Dip"]),
        ("face", 1, ["list uint int vertex_indices", "int label", "uchar flags"]),
    ])  # fmt: skip
    rows = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    body = b"".join(kit.pack(order + "8f", *p, 1.0, 0.5, 0.0, 1.0, i * 0.5) for i, p in enumerate(rows))
    body += kit.pack(order + "I4iiB", 4, 0, 1, 2, 3, 7, 9)
    path = tmp_path / "quad.ply"
    path.write_bytes(head + body)
    with pytest.warns(PublisherWarning, match="per-face properties flags ignored"):
        mesh = read_scan(path).mesh
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3]])
    np.testing.assert_array_equal(mesh.labels, [7, 7])
    np.testing.assert_array_equal(mesh.colors[0], [255, 128, 0, 255])
    np.testing.assert_array_equal(mesh.vertex_scalars["scalar_Dip"], [0, 0.5, 1.0, 1.5])
    assert mesh.vertex_scalars["scalar_Dip"].dtype.isnative


def test_binary_mixed_triangles_and_quads(tmp_path, kit):
    head = kit.ply_header("binary_little_endian", [("vertex", 5, XYZ), ("face", 2, FACE)])
    body = b"".join(kit.pack("<3f", *p) for p in [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0)])
    body += kit.pack("<B3i", 3, 1, 4, 2) + kit.pack("<B4i", 4, 0, 1, 2, 3)
    path = tmp_path / "mixed.ply"
    path.write_bytes(head + body)
    arrays = read_ply(path)
    np.testing.assert_array_equal(arrays.faces, [[1, 4, 2], [0, 1, 2], [0, 2, 3]])
    np.testing.assert_array_equal(arrays.face_rows, [0, 1, 1])


def test_ascii_polygons_16bit_colour_and_comments(tmp_path, kit):
    head = kit.ply_header("ascii", [
        ("vertex", 4, XYZ + ["ushort red", "ushort green", "ushort blue"]), ("face", 2, FACE),
    ], comments=["made by hand"])  # fmt: skip
    body = b"0 0 0 65535 0 257\n1 0 0 0 0 0\n1 1 0 0 0 0\n0 1 0 0 0 0\n4 0 1 2 3\n3 0 2 3\n"
    path = tmp_path / "a.ply"
    path.write_bytes(head + body)
    mesh = read_scan(path).mesh
    np.testing.assert_array_equal(mesh.faces, [[0, 1, 2], [0, 2, 3], [0, 2, 3]])
    np.testing.assert_array_equal(mesh.colors[0], [255, 0, 1, 255])


# -- errors: each with its exact message ---------------------------------------------------------


def test_truncated_binary(tmp_path, kit):
    head = kit.ply_header("binary_little_endian", [("vertex", 3, XYZ), ("face", 1, FACE)])
    body = kit.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + kit.pack("<B2i", 3, 0, 1)  # last index missing
    path = tmp_path / "t.ply"
    path.write_bytes(head + body)
    with kit.untouched(path), pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: element face: truncated: the file ends after 0 of 1 rows"
    path.write_bytes(head + body[:20])
    with pytest.raises(InputError, match=r"element vertex: truncated: the file ends after 1 of 3 rows$"):
        read_scan(path)


def test_truncated_ascii(tmp_path, kit):
    head = kit.ply_header("ascii", [("vertex", 3, XYZ), ("face", 2, FACE)])
    path = tmp_path / "t.ply"
    path.write_bytes(head + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    with kit.untouched(path), pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: element face: truncated: the file ends after 1 of 2 rows"


def test_ascii_row_with_a_missing_value(tmp_path, kit):
    head = kit.ply_header("ascii", [("vertex", 3, XYZ)])
    path = tmp_path / "short.ply"
    path.write_bytes(head + b"0 0 0\n1 0\n0 1 0\n")
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: element vertex, property z: row 1 (line 9) has only 2 values"


def test_ascii_list_count_mismatch(tmp_path, kit):
    head = kit.ply_header("ascii", [("vertex", 3, XYZ), ("face", 1, FACE)])
    path = tmp_path / "count.ply"
    path.write_bytes(head + b"0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n")
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == (
        f"{path}: element face, property vertex_indices: row 0 (line 13): list length 4 does not match "
        "the 4 values on the line"
    )


def test_ascii_token_that_is_not_a_number(tmp_path, kit):
    head = kit.ply_header("ascii", [("vertex", 3, XYZ)])
    path = tmp_path / "nan.ply"
    path.write_bytes(head + b"0 0 0\n1 0 zero\n0 1 0\n")
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: line 9: 'zero' is not a number"


@pytest.mark.parametrize(
    "header, message",
    [
        (b"plyx\n", "not a PLY file (it starts with b'plyx\\n', not 'ply')"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "bad header: no 'end_header' line"),
        (b"ply\nformat ascii 2.0 x\nend_header\n", "header line 2: bad header: unknown format 'format ascii 2.0 x'"),
        (b"ply\nformat ascii 1.0\nelement vertex many\nend_header\n",
         "header line 3: bad header: 'element vertex many' needs a name and a count"),
        (b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n",
         "header line 4: bad header: cannot read 'property quad x'"),
        (b"ply\nformat ascii 1.0\nelement face 0\nend_header\n", "the file has no 'vertex' element"),
    ],
)  # fmt: skip
def test_bad_header(tmp_path, header, message):
    path = tmp_path / "h.ply"
    path.write_bytes(header)
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: {message}"


def test_faces_past_the_vertex_list(tmp_path, kit):
    head = kit.ply_header("ascii", [("vertex", 3, XYZ), ("face", 2, FACE)])
    path = tmp_path / "past.ply"
    path.write_bytes(head + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n4 0 1 2 3\n")
    with kit.untouched(path), pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == (
        f"{path}: face 1: vertex index 3 is past the end of the vertex list (3 vertices); 1 faces are affected"
    )


def test_negative_face_index(tmp_path, kit):
    head = kit.ply_header("binary_little_endian", [("vertex", 3, XYZ), ("face", 1, FACE)])
    body = kit.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + kit.pack("<B3i", 3, 0, -1, 2)
    path = tmp_path / "neg.ply"
    path.write_bytes(head + body)
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: face 0: vertex index -1 is negative; 1 faces are affected"


def test_nan_coordinate(tmp_path, kit):
    head = kit.ply_header("binary_little_endian", [("vertex", 4, XYZ)])
    body = kit.pack("<12f", 0, 0, 0, 1, 0, 0, 0, float("nan"), 0, 0, 0, 1)
    path = tmp_path / "nan.ply"
    path.write_bytes(head + body)
    with kit.untouched(path), pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == (f"{path}: vertex 2, property y: coordinate is nan"
                              " (1 of 4 vertices have non-finite coordinates)")


def test_missing_texture_file_named_in_comment(tmp_path):
    v, f = tetra()
    mesh = Mesh(v, f, uvs=np.zeros((4, 3, 2), np.float32), texture=Texture(np.zeros((1, 1, 3), np.uint8)))
    path = tmp_path / "t.ply"
    path.write_bytes(write_ply(mesh, texture_file="gone.png"))
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: comment TextureFile: texture file '{tmp_path / 'gone.png'}' not found"


def test_uvs_without_texture_file_are_dropped_with_a_warning(tmp_path):
    v, f = tetra()
    mesh = Mesh(v, f, uvs=np.zeros((4, 3, 2), np.float32), texture=Texture(np.zeros((1, 1, 3), np.uint8)))
    path = tmp_path / "t.ply"
    path.write_bytes(write_ply(mesh))
    with pytest.warns(PublisherWarning, match="no 'comment TextureFile'"):
        assert read_scan(path).mesh.uvs is None


def test_float32_georeferenced_positions_warn_about_precision(tmp_path):
    v, f = tetra()
    path = tmp_path / "utm.ply"
    path.write_bytes(write_ply(Mesh(v + [500000.0, 5000000.0, 0.0], f)))
    with pytest.warns(PublisherWarning, match="stored as float32 with values up to 5e\\+06"):
        scan = read_scan(path)
    assert scan.origin.tolist() == [500000.0, 5000000.0, 0.0]


def test_no_warnings_on_a_clean_file(tmp_path):
    v, f = tetra()
    path = tmp_path / "ok.ply"
    path.write_bytes(write_ply(Mesh(v, f)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read_scan(path)
