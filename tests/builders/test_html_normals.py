"""html.normals: "computed" levels carry no NORMAL (the viewer computes them over the whole level, welding
the parts' vertices by grid point), "stored" ones carry the mesh's; both pages draw the same picture of a
smooth surface cut into three segments, with vertex colours and with a texture (UV seams), meshopt and
Draco; the normals the page computed are the area-weighted sums welded by grid point (numpy here), also
for a level of 328k faces. Screenshots go to test-artifacts/html/normals-*.png.
"""

from __future__ import annotations

import numpy as np
import pytest

from publisher.builders.html import build_html
from publisher.builders.html.draco_glb import DRACO
from publisher.builders.html.geometry import vertex_normals
from publisher.builders.html.glb_read import read_glb
from publisher.builders.html.models import encode_lod
from publisher.config import HtmlSettings
from publisher.gltf_container import glb_chunks
from publisher.model import Lod, Mesh
from publisher.publication import Publication
from publisher.views import standard_views
from tests.builders.browser import canvas_pixels, model_fraction, open_page, state, wait_ready
from tests.builders.objects import SEGMENTS, box_project, checker_texture


def bumpy_sphere(textured: bool, subdivisions: int = 4) -> Mesh:
    """A smooth closed surface (a sphere with gentle bumps, 20 * 4**subdivisions faces: about 5k by
    default) in three segments by height (borders cross many faces); textured: longitude/latitude UVs
    with a seam along one meridian."""
    import trimesh

    sphere = trimesh.creation.icosphere(subdivisions=subdivisions)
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


def sphere_publication(html: dict, textured: bool, subdivisions: int = 4) -> Publication:
    mesh = bumpy_sphere(textured, subdivisions)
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


_LEVEL_ARRAYS = """() => {
    const bytes = (a) => {
        const u8 = new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
        let text = '';
        for (let i = 0; i < u8.length; i += 0x8000) text += String.fromCharCode.apply(null, u8.subarray(i, i + 0x8000));
        return btoa(text);
    };
    const viewer = window.heritageViewer;
    return [...viewer.levels[viewer.current].meshes.values()].map(({ geometry }) => {
        const position = geometry.attributes.position;
        const grid = new Float64Array(position.count * 3);
        for (let i = 0; i < position.count; i++) {
            grid[3 * i] = position.getX(i); grid[3 * i + 1] = position.getY(i); grid[3 * i + 2] = position.getZ(i);
        }
        return { grid: bytes(grid), index: bytes(Uint32Array.from(geometry.index.array)),
                 normal: bytes(geometry.attributes.normal.array) };
    });
}"""


def _decoded(text: str, dtype) -> np.ndarray:
    import base64

    return np.frombuffer(base64.b64decode(text), dtype)


def welded_normals(grids: list[np.ndarray], faces: list[np.ndarray]) -> list[np.ndarray]:
    """What the viewer computes for a level: per part, (n, 3) float64 unit normals, each vertex's the
    sum of the cross products (twice the area) of all faces of all parts around its grid point.

    grids : per part (n, 3) float64 integral grid coordinates; faces : per part (m, 3) int64 indices
    """
    points = np.concatenate(grids)
    starts = np.cumsum([0] + [len(g) for g in grids])
    corners = np.concatenate([f + start for f, start in zip(faces, starts)])
    tri = points[corners]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    _, point_of = np.unique(points, axis=0, return_inverse=True)
    point_of = point_of.reshape(-1)
    sums = np.zeros((point_of.max() + 1, 3))
    for corner in range(3):
        np.add.at(sums, point_of[corners[:, corner]], cross)
    per_vertex = sums[point_of]
    length = np.linalg.norm(per_vertex, axis=1, keepdims=True)
    unit = np.divide(per_vertex, length, out=np.tile([0.0, 0.0, 1.0], (len(points), 1)), where=length > 0)
    return [unit[a:b] for a, b in zip(starts[:-1], starts[1:])]


@pytest.mark.browser
@pytest.mark.parametrize(("codec", "textured", "subdivisions"), [
    ("meshopt", False, 4), ("meshopt", True, 4), ("draco", False, 4), ("draco", True, 4), ("meshopt", True, 7)],
    ids=["meshopt-colours", "meshopt-texture", "draco-colours", "draco-texture", "meshopt-texture-328k"])
def test_the_page_computes_area_weighted_normals_welded_by_grid_point(browser, tmp_path, codec, textured,
                                                                      subdivisions):
    files = build_html(sphere_publication({"codec": codec, "normals": "computed"}, textured, subdivisions))
    path = tmp_path / "page.html"
    path.write_bytes(files["test-column.html"])
    context, watched = open_page(browser, path.as_uri())
    wait_ready(watched.page, timeout=120_000)
    meshes = watched.page.evaluate(_LEVEL_ARRAYS)
    watched.assert_clean()
    context.close()
    grids = [_decoded(m["grid"], np.float64).reshape(-1, 3) for m in meshes]
    faces = [_decoded(m["index"], np.uint32).reshape(-1, 3).astype(np.int64) for m in meshes]
    assert len(meshes) == 3 and sum(len(f) for f in faces) == 20 * 4 ** subdivisions
    assert all(np.array_equal(g, np.rint(g)) for g in grids)  # grid coordinates, as the GLB carries them
    expected = welded_normals(grids, faces)
    for mesh, want in zip(meshes, expected):
        got = _decoded(mesh["normal"], np.float32).reshape(-1, 3)
        assert got.shape == want.shape
        assert np.abs(got - want).max() < 1e-5, np.abs(got - want).max()
    # a seam or border vertex has copies in other parts or at other UVs: they share one normal
    points = np.concatenate(grids)
    normals = np.concatenate([_decoded(m["normal"], np.float32).reshape(-1, 3) for m in meshes])
    _, point_of, copies = np.unique(points, axis=0, return_inverse=True, return_counts=True)
    shared = copies[point_of.reshape(-1)] > 1
    assert shared.sum() > 100
    first = np.zeros((len(copies), 3), np.float32)
    first[point_of.reshape(-1)[::-1]] = normals[::-1]
    assert np.array_equal(normals[shared], first[point_of.reshape(-1)][shared])
