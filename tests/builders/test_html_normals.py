"""html.normals: "computed" levels carry no NORMAL (the viewer computes them over the whole level, welding
the parts' vertices by grid point), "stored" ones carry the mesh's; both pages draw the same picture of a
smooth surface cut into three segments, with vertex colours and with a texture (UV seams), meshopt and
Draco. Screenshots go to test-artifacts/html/normals-*.png.
"""

from __future__ import annotations

import numpy as np
import pytest

from publisher.builders.html import build_html
from publisher.builders.html.draco import DRACO
from publisher.builders.html.geometry import vertex_normals
from publisher.builders.html.glb import glb_chunks
from publisher.builders.html.glb_read import read_glb
from publisher.builders.html.models import encode_lod
from publisher.config import HtmlSettings
from publisher.model import Lod, Mesh
from publisher.publication import Publication
from publisher.views import standard_views
from tests.builders.browser import canvas_pixels, model_fraction, open_page, state, wait_ready
from tests.builders.objects import SEGMENTS, box_project, checker_texture


def bumpy_sphere(textured: bool) -> Mesh:
    """A smooth closed surface (a sphere with gentle bumps, about 5k faces) in three segments by height
    (borders cross many faces); textured: longitude/latitude UVs with a seam along one meridian."""
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=4)
    v = np.asarray(sphere.vertices, float)
    v *= (1.0 + 0.06 * np.sin(5 * v[:, 0]) * np.cos(4 * v[:, 1]) + 0.04 * np.sin(6 * v[:, 2]))[:, None]
    faces = np.asarray(sphere.faces, np.int32)
    height = v[faces].mean(axis=1)[:, 2]
    labels = np.digitize(height, [-0.35, 0.4]).astype(np.int32)
    if not textured:
        shade = (170 + 50 * np.sin(3 * v[:, 0] + 2 * v[:, 2])).astype(np.uint8)
        colors = np.column_stack([shade, shade - 20, shade - 40, np.full(len(v), 255)]).astype(np.uint8)
        return Mesh(vertices=v, faces=faces, labels=labels, colors=colors)
    unit = v / np.linalg.norm(v, axis=1, keepdims=True)
    lon = (np.arctan2(unit[:, 1], unit[:, 0]) / (2 * np.pi)) % 1.0
    lat = np.arccos(np.clip(unit[:, 2], -1, 1)) / np.pi
    u = lon[faces]
    wrap = (u.max(axis=1) - u.min(axis=1)) > 0.5  # faces across the seam: their small u go past 1
    u[wrap] = np.where(u[wrap] < 0.5, u[wrap] + 1.0, u[wrap])
    uvs = np.stack([0.05 + 0.9 * u / 1.1, 0.05 + 0.9 * lat[faces]], axis=-1).astype(np.float32)
    return Mesh(vertices=v, faces=faces, labels=labels, uvs=uvs, texture=checker_texture(256))


def sphere_publication(html: dict, textured: bool) -> Publication:
    mesh = bumpy_sphere(textured)
    return Publication(project=box_project(html), origin=np.zeros(3), segments=SEGMENTS,
                       views=standard_views(mesh, "z"), lods=(Lod("full", mesh, "original"),), deviation=())


@pytest.mark.parametrize("codec", ["meshopt", "draco"])
@pytest.mark.parametrize("textured", [False, True], ids=["colours", "texture"])
def test_computed_levels_carry_no_normals(codec, textured):
    mesh = bumpy_sphere(textured)
    for normals in ("computed", "stored"):
        glb = encode_lod(Lod("x", mesh, "quadric"), SEGMENTS, HtmlSettings(normals=normals), codec)
        gltf, _ = glb_chunks(glb)
        for m in gltf["meshes"]:
            primitive = m["primitives"][0]
            assert ("NORMAL" in primitive["attributes"]) == (normals == "stored")
            if codec == "draco":
                assert ("NORMAL" in primitive["extensions"][DRACO]["attributes"]) == (normals == "stored")
        parts = read_glb(glb)
        assert all((p.normals is None) == (normals == "computed") for p in parts)
        if normals == "stored":  # the scan has none: the computed ones, 8-bit
            expected = vertex_normals(mesh)
            for part in parts:
                gaps = np.linalg.norm(mesh.vertices[:, None] - part.vertices[None, :3], axis=2)
                nearest = gaps.argmin(axis=0)
                assert np.abs(part.normals[:3] - expected[nearest]).max() < 0.03


def test_computed_normals_make_the_level_smaller():
    mesh = bumpy_sphere(False)
    sizes = {n: len(encode_lod(Lod("x", mesh, "quadric"), SEGMENTS, HtmlSettings(normals=n)))
             for n in ("computed", "stored")}
    assert sizes["computed"] < 0.9 * sizes["stored"]


def _picture(browser, tmp_path, html: dict, textured: bool, name: str) -> tuple[np.ndarray, dict]:
    files = build_html(sphere_publication(html, textured))
    path = tmp_path / f"{name}.html"
    path.write_bytes(files["test-column.html"])
    context, watched = open_page(browser, path.as_uri())
    wait_ready(watched.page)
    watched.page.select_option("#hp-light", "raking")  # grazing light: shading differences show most
    wait_ready(watched.page)
    pixels = canvas_pixels(watched.page, name)
    current = state(watched.page)
    watched.assert_clean()
    context.close()
    return pixels, current


@pytest.mark.browser
@pytest.mark.parametrize("codec", ["meshopt", "draco"])
@pytest.mark.parametrize("textured", [False, True], ids=["colours", "texture"])
def test_computed_and_stored_normals_draw_the_same_picture(browser, tmp_path, codec, textured):
    kind = "texture" if textured else "colours"
    stored, _ = _picture(browser, tmp_path, {"codec": codec, "normals": "stored"}, textured,
                         f"normals-{codec}-{kind}-stored")
    computed, current = _picture(browser, tmp_path, {"codec": codec, "normals": "computed"}, textured,
                                 f"normals-{codec}-{kind}-computed")
    assert model_fraction(computed) > 0.1
    assert current["timings"]["levels"]["full"]["codec"] == codec
    diff = np.abs(stored.astype(int) - computed.astype(int)).max(axis=2)
    # 8-bit stored normals against float ones from 14-bit positions: at most 3 levels of shading here (0.1
    # on average); normals summed per part (three's computeVertexNormals) differ by more along segment
    # borders and UV seams (0.03 % of the pixels on this mesh)
    assert diff.mean() < 0.5 and (diff > 3).mean() < 5e-5, (diff.mean(), (diff > 3).mean())
