"""glTF / GLB reader: plain and Draco-compressed files built here with pygltflib and DracoPy."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest

from publisher.errors import InputError
from publisher.ingest import read_scan


def seam_quad(kit):
    """A unit square as two triangles whose shared edge is split for a UV seam (6 vertex entries)."""
    s = kit.Sample(
        vertices=np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 0], [1, 1, 0], [0, 1, 0]], np.float64),
        faces=np.array([[0, 1, 2], [3, 4, 5]]),
        colors=np.array([[255, 0, 0, 255]] * 3 + [[0, 0, 255, 255]] * 3, np.uint8),
        normals=np.array([[0, 0, 1]] * 6, np.float64),
    )
    uvs = np.array([[0, 0], [0.5, 0], [0.5, 0.5], [0.5, 0.5], [1, 1], [0.5, 1]], np.float64)
    return s, uvs


@pytest.mark.parametrize("suffix", [".gltf", ".glb"])
@pytest.mark.parametrize("draco", [False, True])
def test_textured_seam_is_welded_and_uvs_become_wedges(tmp_path, kit, suffix, draco):
    s, uvs = seam_quad(kit)
    image = np.zeros((2, 2, 3), np.uint8)
    image[0, 0] = (9, 8, 7)  # top-left pixel
    png = kit.png_bytes(image)
    path = kit.save_gltf(kit.gltf_document(s, draco=draco, uvs=uvs, image=png), tmp_path / f"q{suffix}")
    with kit.untouched(path):
        mesh = read_scan(path).mesh
    assert mesh.n_vertices == 4 and mesh.n_faces == 2  # welded back by position
    assert mesh.texture.encoded == png and mesh.texture.mime == "image/png"
    corners = mesh.vertices[mesh.faces]
    np.testing.assert_allclose(corners, s.vertices[s.faces], atol=1e-4)
    flipped = uvs.copy()
    flipped[:, 1] = 1 - flipped[:, 1]  # glTF v runs down the image, the model's v runs up
    np.testing.assert_allclose(mesh.uvs, flipped[s.faces], atol=1e-3)
    np.testing.assert_allclose(mesh.normals, [[0, 0, 1]] * 4, atol=1e-3)
    # the colour of a welded vertex is the first occurrence's
    first = {tuple(np.round(p, 3)): c for p, c in zip(s.vertices[::-1], s.colors[::-1])}
    for p, c in zip(mesh.vertices, mesh.colors):
        np.testing.assert_array_equal(c, first[tuple(np.round(p, 3))])


def test_node_transform_is_applied_and_mirroring_flips_winding(tmp_path, kit):
    s = kit.octahedron()
    matrix = [-2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 20, 30, 1]  # column-major: mirror x, scale 2, move
    path = kit.save_gltf(kit.gltf_document(s, matrix=matrix), tmp_path / "t.gltf")
    mesh = read_scan(path).mesh
    expected = s.vertices * [-2, 1, 1] + [10, 20, 30]
    np.testing.assert_allclose(mesh.vertices, expected, atol=1e-6)
    np.testing.assert_allclose(mesh.normals, s.normals * [-1, 1, 1], atol=1e-6)
    # outward normals stay outward: face normals agree with the vertex normals
    tri = mesh.vertices[mesh.faces]
    fn = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    assert (np.einsum("ij,ij->i", fn, mesh.normals[mesh.faces].mean(axis=1)) > 0).all()


def test_trs_node_hierarchy(tmp_path, kit):
    s = kit.octahedron()
    doc = kit.gltf_document(s)
    import pygltflib as g

    doc.nodes = [g.Node(children=[1], translation=[5, 0, 0]),
                 g.Node(mesh=0, rotation=[0, 0, np.sqrt(0.5), np.sqrt(0.5)], scale=[2, 2, 2])]
    path = kit.save_gltf(doc, tmp_path / "trs.glb")
    mesh = read_scan(path).mesh
    rz = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]])  # 90 degrees about z
    np.testing.assert_allclose(mesh.vertices, (s.vertices * 2) @ rz.T + [5, 0, 0], atol=1e-5)


def test_normalised_ushort_colours(tmp_path, kit):
    import pygltflib as g

    s = kit.octahedron()
    doc = kit.gltf_document(kit.Sample(s.vertices, s.faces))
    blob = bytearray(doc.binary_blob())
    c16 = (s.colors[:, :3].astype(np.uint16) * 257).tobytes()
    doc.bufferViews.append(g.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(c16)))
    blob.extend(c16)
    doc.accessors.append(g.Accessor(bufferView=len(doc.bufferViews) - 1, componentType=g.UNSIGNED_SHORT,
                                    count=6, type="VEC3", normalized=True))  # fmt: skip
    doc.meshes[0].primitives[0].attributes.COLOR_0 = len(doc.accessors) - 1
    doc.buffers[0].byteLength = len(blob)
    doc.set_binary_blob(bytes(blob))
    mesh = read_scan(kit.save_gltf(doc, tmp_path / "c.glb")).mesh
    np.testing.assert_array_equal(mesh.colors, s.colors)


def glb(json_doc: dict, binary: bytes = b"") -> bytes:
    text = json.dumps(json_doc).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<II", len(text), 0x4E4F534A) + text
    if binary:
        chunks += struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks


@pytest.mark.parametrize(
    "data, message",
    [
        (b"glTF\x02\x00", "corrupt GLB: 6 bytes is shorter than the 12-byte header"),
        (b"GLTF" + struct.pack("<II", 2, 12), "corrupt GLB: magic is b'GLTF', not b'glTF'"),
        (b"glTF" + struct.pack("<II", 1, 12), "GLB version 1 is not supported (only glTF 2.0)"),
        (glb({"asset": {"version": "2.0"}})[:-4], "corrupt GLB: truncated, the header says 52 bytes, the file has 48"),
        (struct.pack("<4sII", b"glTF", 2, 24) + struct.pack("<II", 4, 0x004E4942) + b"\0" * 4,
         "corrupt GLB: the first chunk is not JSON"),
        (struct.pack("<4sII", b"glTF", 2, 24) + struct.pack("<II", 8, 0x4E4F534A) + b"{bad",
         "corrupt GLB: chunk 0 runs past the end of the file"),
        (glb({"asset": {"version": "1.0"}}), "not a glTF 2.0 document (no asset.version 2.0)"),
        (glb({"asset": {"version": "2.0"}}), "the default scene has no mesh primitives"),
    ],
)  # fmt: skip
def test_corrupt_glb(tmp_path, data, message):
    path = tmp_path / "bad.glb"
    path.write_bytes(data)
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: {message}"


def test_corrupt_glb_with_bad_json(tmp_path):
    path = tmp_path / "bad.glb"
    text = b"{not json"
    text += b" " * (-len(text) % 4)
    header = struct.pack("<4sII", b"glTF", 2, 20 + len(text)) + struct.pack("<II", len(text), 0x4E4F534A)
    path.write_bytes(header + text)
    with pytest.raises(InputError, match=r"bad.glb: corrupt glTF: the JSON cannot be read \(Expecting"):
        read_scan(path)


def test_accessor_past_the_end_of_the_buffer(tmp_path, kit):
    doc = kit.gltf_document(kit.octahedron())
    doc.set_binary_blob(doc.binary_blob()[:40])
    path = kit.save_gltf(doc, tmp_path / "short.glb")
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == (
        f"{path}: accessors[0]: needs bytes up to 72 but buffer view 0 / buffer 0 is shorter (truncated or corrupt)"
    )


def test_corrupt_draco_data(tmp_path, kit):
    doc = kit.gltf_document(kit.octahedron(), draco=True)
    blob = bytearray(doc.binary_blob())
    view = doc.bufferViews[doc.meshes[0].primitives[0].extensions["KHR_draco_mesh_compression"]["bufferView"]]
    blob[view.byteOffset : view.byteOffset + view.byteLength] = b"\xff" * view.byteLength
    doc.set_binary_blob(bytes(blob))
    path = kit.save_gltf(doc, tmp_path / "d.glb")
    with pytest.raises(InputError, match=r"d.glb: meshes\[0\].primitives\[0\]: Draco data cannot be decoded"):
        read_scan(path)


def test_missing_bin_file(tmp_path, kit):
    doc = kit.gltf_document(kit.octahedron())
    doc.buffers[0].uri = "gone.bin"
    path = tmp_path / "m.gltf"
    path.write_text(doc.to_json())
    with pytest.raises(InputError) as err:
        read_scan(path)
    assert str(err.value) == f"{path}: buffers[0].uri: file 'gone.bin' not found"


def test_separate_bin_and_image_files_are_sources(tmp_path, kit):
    s, uvs = seam_quad(kit)
    doc = kit.gltf_document(s, uvs=uvs, image=kit.png_bytes(np.zeros((2, 2, 3), np.uint8)))
    (tmp_path / "q.bin").write_bytes(doc.binary_blob())
    doc.buffers[0].uri = "q.bin"
    doc.images[0].uri, doc.images[0].bufferView = "tex.png", None
    (tmp_path / "tex.png").write_bytes(kit.png_bytes(np.zeros((2, 2, 3), np.uint8)))
    path = tmp_path / "q.gltf"
    path.write_text(doc.to_json())
    scan = read_scan(path)
    assert scan.sources == (path, tmp_path / "q.bin", tmp_path / "tex.png")


@pytest.mark.parametrize(
    "mode, expected",
    [(4, [[0, 1, 2], [3, 4, 5]]), (5, [[0, 1, 2], [2, 1, 3], [2, 3, 4], [4, 3, 5]]),
     (6, [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 5]])],
)  # fmt: skip
def test_strips_and_fans(mode, expected):
    from publisher.ingest.gltf import _triangles

    np.testing.assert_array_equal(_triangles(np.arange(6), mode), expected)


def test_sparse_accessor_overrides_positions(tmp_path, kit):
    import pygltflib as g

    s = kit.octahedron()
    doc = kit.gltf_document(kit.Sample(s.vertices, s.faces))
    blob = bytearray(doc.binary_blob())
    idx, val = np.array([4], np.uint32).tobytes(), np.array([[0, 0, 3]], np.float32).tobytes()
    for data in (idx, val):
        doc.bufferViews.append(g.BufferView(buffer=0, byteOffset=len(blob), byteLength=len(data)))
        blob.extend(data)
    doc.accessors[0].sparse = g.Sparse(
        count=1,
        indices=g.AccessorSparseIndices(bufferView=len(doc.bufferViews) - 2, componentType=g.UNSIGNED_INT),
        values=g.AccessorSparseValues(bufferView=len(doc.bufferViews) - 1),
    )
    doc.buffers[0].byteLength = len(blob)
    doc.set_binary_blob(bytes(blob))
    mesh = read_scan(kit.save_gltf(doc, tmp_path / "s.glb")).mesh
    np.testing.assert_array_equal(mesh.vertices[4], [0, 0, 3])
