"""Pages whose levels are Draco-compressed (html.codec = "draco" / "auto"): the GLB round trip through the
reader twin, the decoder in the page only when needed, auto's choice, and real headless Chromium opening
the single file, its unpacked variant and the folder from file://, with the same checks as the meshopt
page (no console error, no request that is not file:/data:/blob:, segments, levels, measuring).
Screenshots go to test-artifacts/html/draco-*.png.
"""

from __future__ import annotations

import dataclasses
import gzip

import numpy as np
import pytest

from publisher.builders.html import build_html
from publisher.builders.html.draco_decoder import decoder_files
from publisher.builders.html.draco_glb import DRACO
from publisher.builders.html.glb_read import read_glb
from publisher.builders.html.models import encode_lod
from publisher.builders.html.octets import page_blocks
from publisher.config import HtmlSettings
from publisher.gltf_container import glb_chunks
from publisher.model import Lod, Mesh
from tests.builders.browser import (
    ARTIFACTS,
    canvas_pixels,
    changed_fraction,
    model_fraction,
    open_page,
    opened_deliverable,
    settle,
    state,
    wait_ready,
    write_files,
)
from tests.builders.objects import PLINTH_EDGE, SEGMENTS, make_publication, three_boxes


def _levels(page: bytes) -> dict[str, bytes]:
    return {attrs["data-lod"]: gzip.decompress(data) for attrs, data in page_blocks(page) if "data-lod" in attrs}


def _grid_triangles(vertices, faces, lo, step):
    """Each triangle as its 3 grid points, corners sorted, rows sorted (order-free comparison)."""
    grid = np.rint((vertices[faces] - lo) / step).astype(np.int64)
    keys = grid @ np.array([1, 1 << 20, 1 << 40])
    corners = np.take_along_axis(grid, np.argsort(keys, axis=1)[:, :, None], axis=1).reshape(-1, 9)
    return corners[np.lexsort(corners.T[::-1])]


@pytest.mark.parametrize("normals", ["computed", "stored"])
@pytest.mark.parametrize("n,textured", [(16, False), (2, True)])
def test_draco_glb_round_trip(n, textured, normals):
    mesh = three_boxes(n, textured=textured)
    settings = HtmlSettings(normals=normals)
    glb = encode_lod(Lod("x", mesh, "quadric"), SEGMENTS, settings, "draco")
    assert encode_lod(Lod("x", mesh, "quadric"), SEGMENTS, settings, "draco") == glb  # deterministic
    gltf, _ = glb_chunks(glb)
    assert gltf["extensionsRequired"] == [DRACO]
    assert [node["name"] for node in gltf["nodes"][1:]] == [s.id for s in SEGMENTS]
    assert ("baseColorTexture" in gltf["materials"][0]["pbrMetallicRoughness"]) == textured
    parts = read_glb(glb)
    assert [p.id for p in parts] == [s.id for s in SEGMENTS]
    lo = mesh.vertices.min(axis=0)
    step = float(np.max(np.ptp(mesh.vertices, axis=0))) / ((1 << settings.position_bits) - 1)
    for segment, part in zip(SEGMENTS, parts):
        mask = mesh.labels == segment.code
        faces = mesh.faces[mask]
        assert len(part.faces) == len(faces)
        # the same triangles on the same grid as the meshopt GLB: segments meet without cracks
        assert np.array_equal(_grid_triangles(part.vertices, part.faces, lo, step),
                              _grid_triangles(mesh.vertices, faces, lo, step))
        assert np.abs(part.vertices - lo - np.rint((part.vertices - lo) / step) * step).max() < 1e-9
        if normals == "stored":
            assert np.allclose(np.linalg.norm(part.normals, axis=1), 1, atol=0.02)
        else:
            assert part.normals is None
        if textured:
            assert part.colors is None and part.uvs is not None
            # every decoded (grid point, UV) is a source wedge (v flipped: glTF's orientation) within a step
            wedges: dict = {}
            for v, uv in zip(mesh.vertices[faces].reshape(-1, 3), mesh.uvs[mask].reshape(-1, 2)):
                wedges.setdefault(tuple(np.rint((v - lo) / step).astype(int)), []).append((uv[0], 1.0 - uv[1]))
            for v, uv in zip(part.vertices, part.uvs):
                near = np.abs(np.asarray(wedges[tuple(np.rint((v - lo) / step).astype(int))]) - uv).max(axis=1)
                assert near.min() < 1.0 / 4095
        else:
            assert part.uvs is None
            colour_of = {tuple(np.rint((v - lo) / step).astype(int)): c[:3]
                         for v, c in zip(mesh.vertices, mesh.colors)}
            expected = np.array([colour_of[tuple(np.rint((v - lo) / step).astype(int))] for v in part.vertices])
            assert np.array_equal(part.colors, expected)


def test_draco_drops_only_faces_degenerate_on_the_grid():
    """Draco leaves out triangles whose corners share a grid point (zero area, nothing to draw)."""
    mesh = three_boxes(4)
    tiny = mesh.vertices[mesh.faces[0]].copy()
    tiny[1] = tiny[0] + 1e-9  # collapses onto corner 0 on the grid
    vertices = np.concatenate([mesh.vertices, tiny])
    faces = np.concatenate([mesh.faces, [len(mesh.vertices) + np.arange(3)]]).astype(np.int32)
    labels = np.concatenate([mesh.labels, [0]]).astype(np.int32)
    colors = np.concatenate([mesh.colors, mesh.colors[:3]])
    glb = encode_lod(Lod("x", Mesh(vertices=vertices, faces=faces, labels=labels, colors=colors), "quadric"),
                     SEGMENTS, HtmlSettings(), "draco")
    parts = read_glb(glb)
    assert [len(p.faces) for p in parts] == [int((mesh.labels == s.code).sum()) for s in SEGMENTS]


def test_decoder_only_in_draco_pages():
    meshopt = build_html(make_publication({"codec": "meshopt"}))
    draco = build_html(make_publication({"codec": "draco"}))
    assert b"hp-draco-wasm" not in meshopt["test-column.html"] and "html/draco_decoder.js" not in meshopt
    page = draco["test-column.html"]
    blocks = {attrs.get("id"): (attrs, data) for attrs, data in page_blocks(page)}
    assert "hp-draco-wasm" in blocks and "hp-draco-wrapper" in blocks
    attrs, wasm = blocks["hp-draco-wasm"]
    assert attrs["data-encoding"] == "gzip+raw" and gzip.decompress(wasm) == decoder_files().wasm
    for name, glb in _levels(page).items():
        assert glb_chunks(glb)[0]["extensionsUsed"] == [DRACO], name
    assert '<script src="draco_decoder.js"></script>' in draco["html/index.html"].decode()
    assert draco["html/draco_decoder.js"].startswith(decoder_files().wrapper.rstrip().encode()[:200])


def _noisy_publication(html: dict):
    """The test object with a dense, jittered full level (scan-like geometry: Draco wins by far)."""
    publication = make_publication(html)
    dense = three_boxes(48)
    rng = np.random.default_rng(7)
    jittered = Mesh(vertices=dense.vertices + rng.normal(0, 2e-3, dense.vertices.shape), faces=dense.faces,
                    labels=dense.labels, colors=dense.colors)
    lods = (Lod("full", jittered, "original"),) + publication.lods[1:]
    return type(publication)(project=publication.project, origin=publication.origin, segments=publication.segments,
                             views=publication.views, lods=lods, deviation=())


# dense: with stored (jittered) normals, which Draco codes far smaller; with computed ones the two codecs
# come within 13 % of each other on this object (meshopt 393 KB, Draco 443 KB)
@pytest.mark.parametrize("make,html", [(make_publication, {}), (_noisy_publication, {"normals": "stored"})],
                         ids=["small", "dense"])
def test_auto_picks_the_smaller_page(make, html):
    sizes = {codec: len(build_html(make({**html, "codec": codec}))["test-column.html"])
             for codec in ("meshopt", "draco")}
    auto = build_html(make({**html, "codec": "auto"}))
    assert len(auto["test-column.html"]) == min(sizes.values())
    assert ("html/draco_decoder.js" in auto) == (sizes["draco"] < sizes["meshopt"])
    if make is make_publication:
        assert sizes["meshopt"] < sizes["draco"]  # three small levels: the decoder outweighs the gain
    else:
        assert sizes["draco"] < sizes["meshopt"]


# ---- in the browser ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def draco_files(tmp_path_factory):
    # every level named: "auto" would leave out the textured d2, heavier than d25 in a Draco page
    pub = make_publication({"codec": "draco"})
    html = pub.project.html.model_copy(update={"lods": ("full", "d25", "d2")})
    pub = dataclasses.replace(pub, project=pub.project.model_copy(update={"html": html}))
    return write_files(build_html(pub), tmp_path_factory.mktemp("html-draco"))


@pytest.fixture(scope="module", params=["single", "folder"])
def draco_viewer(request, browser, draco_files):
    yield from opened_deliverable(browser, draco_files, request.param)


@pytest.fixture
def dpage(draco_viewer):
    p = draco_viewer.page
    p.evaluate("() => { const v = window.heritageViewer; v.segments.showAll(); v.measure.setActive(false); }")
    if p.locator("#hp-measure").get_attribute("aria-pressed") == "true":
        p.locator("#hp-measure").click()
    p.select_option("#hp-lod", "auto")
    p.click("#hp-reset")
    settle(p)
    yield p
    draco_viewer.assert_clean()


def _shot(page, viewer, name):
    return canvas_pixels(page, f"draco-{viewer.variant}-{name}")


@pytest.mark.browser
def test_draco_page_opens_and_draws(dpage, draco_viewer):
    pixels = _shot(dpage, draco_viewer, "default")
    assert 0.05 < model_fraction(pixels) < 0.9
    dpage.screenshot(path=str(ARTIFACTS / f"draco-{draco_viewer.variant}-page.png"))
    assert {url.split(":", 1)[0] for url in draco_viewer.requests} <= {"file", "data", "blob"}
    timings = state(dpage)["timings"]["levels"]
    assert timings and all(t["codec"] == "draco" for t in timings.values())


@pytest.mark.browser
def test_draco_toggling_each_segment_changes_the_picture(dpage, draco_viewer):
    before = _shot(dpage, draco_viewer, "all-parts")
    for segment in SEGMENTS:
        box = dpage.locator(f'#hp-parts [data-segment="{segment.id}"] .hp-seg-visible')
        box.uncheck()
        settle(dpage)
        assert segment.id not in state(dpage)["shown"]
        assert changed_fraction(before, _shot(dpage, draco_viewer, f"without-{segment.id}")) > 0.005, segment.id
        box.check()
        settle(dpage)
        assert changed_fraction(before, canvas_pixels(dpage)) < 0.002, f"{segment.id} did not come back"


@pytest.mark.browser
@pytest.mark.parametrize("level", ["full", "d25", "d2"])
def test_draco_every_level_loads(dpage, draco_viewer, level):
    dpage.select_option("#hp-lod", level)
    dpage.wait_for_function("(name) => window.heritageViewer.state().level === name", arg=level)
    settle(dpage)
    current = state(dpage)
    timing = current["timings"]["levels"][level]
    assert timing["codec"] == "draco" and timing["faces"] == make_publication().lod(level).mesh.n_faces
    assert model_fraction(_shot(dpage, draco_viewer, f"level-{level}")) > 0.05


@pytest.mark.browser
def test_draco_and_meshopt_pictures_match(dpage, draco_viewer, browser, tmp_path):
    """The same level drawn from either codec: the same picture (normals computed by the same code)."""
    files = build_html(make_publication({"codec": "meshopt"}))
    (tmp_path / "m.html").write_bytes(files["test-column.html"])
    context, watched = open_page(browser, (tmp_path / "m.html").as_uri())
    wait_ready(watched.page)
    for page in (watched.page, dpage):
        page.select_option("#hp-lod", "full")
        page.wait_for_function("() => window.heritageViewer.state().level === 'full'")
        settle(page)
    meshopt = canvas_pixels(watched.page, "draco-reference-meshopt")
    draco = _shot(dpage, draco_viewer, "same-as-meshopt")
    watched.assert_clean()
    context.close()
    assert changed_fraction(meshopt, draco) < 0.01


@pytest.mark.browser
def test_draco_measuring_a_known_edge(dpage, draco_viewer):
    dpage.locator("#hp-measure").click()
    inner = np.array([0.0, 0.0, 0.1])
    for corner in PLINTH_EDGE:
        target = np.asarray(corner) + 0.02 * (inner - np.asarray(corner))
        x, y = dpage.evaluate("(p) => window.heritageViewer.toScreen(p)", target.tolist())
        dpage.mouse.click(x, y)
    settle(dpage)
    assert state(dpage)["distance"] == pytest.approx(1.0, abs=1e-4)
    assert dpage.locator("#hp-readout").inner_text() == "Distance: 1.000 m"
    _shot(dpage, draco_viewer, "measured")


@pytest.mark.browser
def test_draco_uncompressed_single_file_opens(browser, tmp_path):
    """compress_payload = false: the wrapper is an inline script (allowed by its hash), the wasm base64."""
    files = build_html(make_publication({"codec": "draco", "compress_payload": False}))
    page_bytes = files["test-column.html"]
    assert b'id="hp-draco-wrapper"' not in page_bytes and b'data-encoding="base64"' in page_bytes
    (tmp_path / "plain.html").write_bytes(page_bytes)
    context, watched = open_page(browser, (tmp_path / "plain.html").as_uri())
    wait_ready(watched.page)
    assert model_fraction(canvas_pixels(watched.page, "draco-plain")) > 0.05
    assert all(t["codec"] == "draco" for t in state(watched.page)["timings"]["levels"].values())
    watched.assert_clean()
    context.close()
