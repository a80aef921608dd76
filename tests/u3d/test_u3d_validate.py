"""Bad scenes are refused with an error naming the node and the field."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from u3d_scenes import grid_mesh, jpeg_bytes, png_bytes, segmented_scene

import u3d


def _with_model(**changes) -> u3d.Scene:
    """The segmented scene with its 'head' model changed."""
    s = segmented_scene()
    nodes = tuple(dataclasses.replace(n, **changes) if n.name == "head" else n for n in s.nodes)
    return dataclasses.replace(s, nodes=nodes)


def _with_mesh(**changes) -> u3d.Scene:
    head = next(n for n in segmented_scene().nodes if n.name == "head")
    return _with_model(mesh=dataclasses.replace(head.mesh, **changes))


def _refused(scene, node, field, message):
    with pytest.raises(u3d.SceneError) as info:
        u3d.encode(scene)
    assert (info.value.node, info.value.field) == (node, field)
    assert message in str(info.value)
    return info.value


def test_duplicate_node_names():
    s = segmented_scene()
    s = dataclasses.replace(s, nodes=s.nodes + (u3d.Group("head"),))
    _refused(s, "head", "name", "duplicate node name")


def test_duplicate_texture_names():
    s = segmented_scene()
    s = dataclasses.replace(s, textures=s.textures * 2)
    _refused(s, "skin", "name", "duplicate texture name")


def test_name_with_a_dot():
    _refused(_with_model(name="head.v2"), "head.v2", "name", "must not contain '.'")


def test_non_ascii_name():
    _refused(_with_model(name="tête"), "tête", "name", "must be printable ASCII, has 'ê'")


def test_empty_name():
    _refused(_with_model(name=""), "", "name", "must not be empty")


def test_unknown_parent():
    _refused(_with_model(parent="nowhere"), "head", "parent", "no node named 'nowhere'")


def test_parent_cycle():
    s = u3d.Scene((u3d.Group("a", parent="b"), u3d.Group("b", parent="a")))
    _refused(s, "a", "parent", "loops back")


def test_face_index_out_of_range():
    faces = grid_mesh(3).faces.copy()
    faces[4, 1] = 16
    _refused(_with_mesh(faces=faces), "head", "mesh.faces", "face 4 has index [")


def test_negative_face_index():
    faces = grid_mesh(3).faces.copy()
    faces[0, 0] = -1
    _refused(_with_mesh(faces=faces), "head", "mesh.faces", "face 0 has index [-1,")


def test_nan_position():
    pos = grid_mesh(3).positions.copy()
    pos[7, 2] = np.nan
    _refused(_with_mesh(positions=pos), "head", "mesh.positions", "row 7 is not finite")


def test_infinite_normal():
    nrm = grid_mesh(3).normals.copy()
    nrm[2, 0] = np.inf
    _refused(_with_mesh(normals=nrm), "head", "mesh.normals", "row 2 is not finite")


def test_empty_mesh():
    _refused(_with_mesh(faces=np.zeros((0, 3), np.int32)), "head", "mesh.faces", "is empty")
    _refused(_with_mesh(positions=np.zeros((0, 3), np.float32), faces=np.zeros((0, 3), np.int32),
                        normals=None, colors=None), "head", "mesh.positions", "is empty")


def test_counts_past_u32():
    huge = np.broadcast_to(np.zeros(3, np.float32), (2**32, 3))  # no memory behind it
    _refused(_with_mesh(positions=huge), "head", "mesh.positions", "past the U32 limit")


def test_wrong_colour_dtype_and_shape():
    _refused(_with_mesh(colors=grid_mesh(3).colors.astype(np.uint16)), "head", "mesh.colors", "expected uint8")
    _refused(_with_mesh(colors=grid_mesh(3).colors[:, :3]), "head", "mesh.colors", "expected (16, 4)")


def test_unknown_shader_and_material():
    _refused(_with_model(shader="nope"), "head", "shader", "no shader named 'nope'")
    s = segmented_scene()
    s = dataclasses.replace(s, shaders=(dataclasses.replace(s.shaders[0], material="gold"), s.shaders[1]))
    _refused(s, "vc", "material", "no material named 'gold'")


def test_vertex_colour_shader_needs_colours():
    _refused(_with_mesh(colors=None), "head", "mesh.colors", "uses vertex colours")


def test_metadata_must_be_text():
    _refused(_with_model(metadata={"name": 3}), "head", "metadata['name']", "value must be a str")


@pytest.mark.parametrize("data, message", [
    (b"GIF89a" + bytes(20), "not a PNG or JPEG file"),
    (png_bytes(mode="L"), "PNG colour type 0 is not RGB (2) or RGBA (6)"),
    (png_bytes(mode="LA"), "PNG colour type 4 is not RGB (2) or RGBA (6)"),
    (jpeg_bytes(mode="L"), "JPEG has 1 components, not 3 (RGB)"),
    (jpeg_bytes(mode="CMYK"), "JPEG has 4 components, not 3 (RGB)"),
])
def test_textures_that_are_not_rgb_png_or_jpeg(data, message):
    s = segmented_scene()
    s = dataclasses.replace(s, textures=(u3d.Texture("skin", data),))
    _refused(s, "skin", "data", message)


def test_rgb_jpeg_and_rgba_png_are_accepted():
    for data, channels in ((jpeg_bytes(), 0x0E), (png_bytes(mode="RGB"), 0x0E), (png_bytes(), 0x0F)):
        s = dataclasses.replace(segmented_scene(), textures=(u3d.Texture("skin", data),))
        assert u3d.decode(u3d.encode(s)).textures["skin"].declaration.image_type == channels


def test_bad_units_scale():
    with pytest.raises(u3d.SceneError, match="units_scale: must be a positive finite number"):
        u3d.encode(segmented_scene(), units_scale=float("nan"))


@pytest.mark.parametrize("threads", [0, -1, 1.5, True, "2"])
def test_bad_threads(threads):
    with pytest.raises(u3d.SceneError, match="threads: must be a positive integer or None"):
        u3d.encode(segmented_scene(), threads=threads)


@pytest.mark.parametrize("progressive", [None, u3d.Progressive(2.0**-10)])
def test_meshes_coded_at_once_give_the_same_bytes(progressive):
    """Each mesh is coded on its own: one thread or several, the file is the same."""
    scene = segmented_scene()
    one = u3d.encode(scene, threads=1, progressive=progressive)
    assert u3d.encode(scene, threads=4, progressive=progressive) == one
    assert u3d.encode(scene, progressive=progressive) == one
