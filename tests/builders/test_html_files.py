"""The HTML builder's files without a browser: GLB round trip, escaping, CSP, zip, level choice, bundle."""

from __future__ import annotations

import gzip
import io
import json
import re
import zipfile
from dataclasses import replace

import numpy as np
import pytest

from publisher.builders.html import build_html
from publisher.builders.html import bundle as bundle_module
from publisher.builders.html.escape import csp_hash, script_json
from publisher.builders.html.glb_read import read_glb
from publisher.builders.html.models import choose_lods, encode_lod, log_spread
from publisher.builders.html.octets import page_blocks
from publisher.config import HtmlSettings
from publisher.errors import ConfigError, StageError
from publisher.gltf_container import glb_chunks
from publisher.model import Lod, Mesh
from tests.builders.objects import SEGMENTS, make_publication, three_boxes


@pytest.fixture(scope="module")
def files(publication):
    return build_html(publication)


def _payloads(page: bytes) -> dict[str, bytes]:
    return {attrs["data-lod"]: gzip.decompress(data) for attrs, data in page_blocks(page) if "data-lod" in attrs}


def _text(page: bytes) -> str:
    """The single file without the contents of its octet-stream blocks: ASCII text, or a UnicodeDecodeError."""
    return re.sub(rb'(<script type="application/octet-stream"[^>]*>).*?(</script>)', rb"\1\2", page,
                  flags=re.S).decode("ascii")


def test_files_and_names(files):
    assert sorted(files) == ["html/index.html", "html/model.js", "html/viewer.js", "test-column-email.zip",
                             "test-column.html"]


@pytest.mark.parametrize("n,textured", [(16, False), (2, True)])
def test_glb_round_trip_one_node_per_segment(n, textured):
    mesh = three_boxes(n, textured=textured)
    settings = HtmlSettings()
    glb = encode_lod(Lod("x", mesh, "quadric"), SEGMENTS, settings)
    gltf, _ = glb_chunks(glb)
    assert {"KHR_meshopt_compression", "KHR_mesh_quantization"} <= set(gltf["extensionsRequired"])
    material = gltf["materials"][0]["pbrMetallicRoughness"]
    assert material["metallicFactor"] == 0.0 and ("baseColorTexture" in material) == textured
    parts = read_glb(glb)
    assert [p.id for p in parts] == [s.id for s in SEGMENTS]
    lo = mesh.vertices.min(axis=0)
    step = float(np.max(np.ptp(mesh.vertices, axis=0))) / ((1 << settings.position_bits) - 1)

    def triangles(vertices, faces):  # each triangle as its 3 grid points, corners sorted, rows sorted
        grid = np.rint((vertices[faces] - lo) / step).astype(np.int64)  # (m, 3, 3)
        keys = grid @ np.array([1, 1 << 20, 1 << 40])
        corners = np.take_along_axis(grid, np.argsort(keys, axis=1)[:, :, None], axis=1).reshape(-1, 9)
        return corners[np.lexsort(corners.T[::-1])]

    for segment, part in zip(SEGMENTS, parts):
        faces = mesh.faces[mesh.labels == segment.code]
        assert len(part.faces) == len(faces)
        assert np.array_equal(triangles(part.vertices, part.faces), triangles(mesh.vertices, faces))
        assert np.abs(part.vertices - lo - np.rint((part.vertices - lo) / step) * step).max() < 1e-9
        assert (part.colors is None) == textured and (part.uvs is not None) == textured


def test_every_carried_level_is_in_the_page(files, publication):
    payloads = _payloads(files["test-column.html"])
    assert list(payloads) == ["full", "d25", "d2"]
    for name, glb in payloads.items():
        parts = read_glb(glb)
        assert sum(len(p.faces) for p in parts) == publication.lod(name).mesh.n_faces
    model_js = files["html/model.js"].decode()
    assert model_js.count("window.HP_MODELS[") == 3


def test_user_text_is_escaped_everywhere(files):
    html = _text(files["test-column.html"])
    assert "<script>alert(1)</script>" not in html
    assert "Plinth </script>" not in html and "<b>&amp;" not in html
    assert "\u2028" not in html.split('id="hp-config">')[1].split("</script>")[0]
    config = json.loads(html.split('id="hp-config">')[1].split("</script>")[0])
    assert config["segments"][0]["name"] == "Plinth </script><b>&amp;"
    assert config["title"] == 'Test column "A" <script>alert(1)</script> & co'
    assert script_json({"a": "</script>&\u2029"}) == '{"a":"\\u003c/script\\u003e\\u0026\\u2029"}'


def test_csp_forbids_requests_and_hashes_the_inline_viewer(files):
    html = _text(files["test-column.html"])
    policy = re.search(r'http-equiv="Content-Security-Policy" content="([^"]+)"', html).group(1)
    policy = policy.replace("&#39;", "'")
    assert policy.startswith("default-src 'none'")
    inline = re.findall(r"<script>(.*?)</script>", html, flags=re.S)
    assert len(inline) == 1 and csp_hash(inline[0]) in policy
    assert "unsafe-inline" not in policy.split("script-src")[1].split(";")[0]
    folder = files["html/index.html"].decode()
    assert "<script>" not in folder and '<script src="viewer.js">' in folder
    assert re.search(r'<link|src="https?:|href="(?!https?:|mailto:)', folder) is None


def test_licence_meta_and_no_download_link(files):
    html = _text(files["test-column.html"])
    assert '<meta name="dcterms.license" content="https://creativecommons.org/licenses/by/4.0/">' in html
    assert " download" not in html.split("<script")[0]


def test_email_zip_is_deterministic(files, publication):
    again = build_html(publication)
    assert again == files
    with zipfile.ZipFile(io.BytesIO(files["test-column-email.zip"])) as archive:
        (info,) = archive.infolist()
        assert info.filename == "test-column.html" and info.date_time == (1980, 1, 1, 0, 0, 0)
        assert archive.read(info) == files["test-column.html"]


def test_uncompressed_payload_setting():
    files = build_html(make_publication({"compress_payload": False}))
    config = json.loads(_text(files["test-column.html"]).split('id="hp-config">')[1].split("</script>")[0])
    assert {level["encoding"] for level in config["lods"]} == {"base64"}


def test_choose_lods(publication):
    auto = choose_lods(publication.lods, HtmlSettings(max_levels=2))
    assert [lod.name for lod in auto] == ["full", "d2"]
    assert [lod.name for lod in choose_lods(publication.lods, HtmlSettings(max_faces=3000))] == ["d25", "d2"]
    assert [lod.name for lod in choose_lods(publication.lods, HtmlSettings(lods=("d2", "full")))] == ["full", "d2"]
    with pytest.raises(ConfigError, match=r"html.lods: no level named d99 \(levels: full, d25, d2\)"):
        choose_lods(publication.lods, HtmlSettings(lods=("d99",)))


def test_a_level_heavier_than_its_parent_is_left_out():
    """A small level with a large noisy texture weighs more than the larger levels: with lods = "auto"
    the page leaves it out, so the level shown first (the last) is the lightest; named levels stay."""
    from publisher.model import Texture

    publication = make_publication()
    d2 = publication.lod("d2")
    noise = np.random.default_rng(1).integers(0, 256, (1024, 1024, 3), dtype=np.uint8)
    heavy = Lod("d2", d2.mesh.with_(texture=Texture(noise)), "quadric")
    publication = replace(publication, lods=(*publication.lods[:2], heavy))
    page = build_html(publication)["test-column.html"]
    payloads = _payloads(page)
    assert list(payloads) == ["full", "d25"]
    assert len(gzip.compress(payloads["d25"])) < len(gzip.compress(payloads["full"]))
    named = replace(publication, project=publication.project.model_copy(
        update={"html": publication.project.html.model_copy(update={"lods": ("full", "d25", "d2")})}))
    assert list(_payloads(build_html(named)["test-column.html"])) == ["full", "d25", "d2"]


def test_auto_levels_are_spread_in_log_faces():
    # the default levels of a 1 M-face scan: full, d75, d50, d25, d10, d1
    counts = [1_000_000, 750_000, 500_000, 250_000, 100_000, 10_000]
    assert log_spread(counts, 3) == [0, 4, 5]  # full, d10, d1 (not full, d50, d1)
    assert log_spread(counts, 2) == [0, 5]
    assert log_spread(counts, 6) == [0, 1, 2, 3, 4, 5]
    assert log_spread([900, 800, 700, 10], 3) == [0, 2, 3]  # nearest to the middle in log scale, once each


def test_missing_bundle_says_how_to_build_it(monkeypatch, tmp_path, publication):
    monkeypatch.setattr(bundle_module, "resource_dir", lambda name: tmp_path)
    with pytest.raises(StageError, match=r"viewer bundle .* is missing: build it with `npm ci && npm run build`"):
        bundle_module.bundle_path()


def test_colours_come_back_within_one_level():
    """Vertex colours go through meshopt's COLOR filter (YCoCg, 8 bits): every channel of every vertex
    within one level of the scan's, whatever the colours (random here)."""
    n = 40
    y, x = np.mgrid[0:n + 1, 0:n + 1]
    vertices = np.column_stack([x.ravel(), y.ravel(), np.sin(x.ravel() / 5.0)]).astype(np.float64)
    corner = (y[:-1, :-1] * (n + 1) + x[:-1, :-1]).ravel()
    faces = np.concatenate([np.column_stack([corner, corner + 1, corner + n + 2]),
                            np.column_stack([corner, corner + n + 2, corner + n + 1])]).astype(np.int32)
    colors = np.random.default_rng(5).integers(0, 256, (len(vertices), 4)).astype(np.uint8)
    mesh = Mesh(vertices=vertices, faces=faces, labels=np.zeros(len(faces), np.int32), colors=colors)
    glb = encode_lod(Lod("x", mesh, "quadric"), SEGMENTS, HtmlSettings())
    gltf, _ = glb_chunks(glb)
    colour_view = gltf["accessors"][gltf["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"]]["bufferView"]
    assert gltf["bufferViews"][colour_view]["extensions"]["KHR_meshopt_compression"]["filter"] == "COLOR"
    (part,) = read_glb(glb)
    source = np.rint(part.vertices[:, :2]).astype(int) @ np.array([1, n + 1])  # the grid's vertex numbers
    error = np.abs(part.colors.astype(int) - colors[source, :3].astype(int))
    assert error.max() <= 1 and error.mean() < 0.5


def test_texture_is_a_progressive_jpeg_of_the_baseline_pixels():
    from PIL import Image

    from publisher.builders.html.models import encode_texture
    from tests.builders.objects import checker_texture

    texture = checker_texture(512)
    jpeg = encode_texture(texture, 256, 85).data
    assert b"\xff\xc2" in jpeg and b"\xff\xc0" not in jpeg  # SOF2 (progressive DCT), no SOF0 (baseline)
    baseline = io.BytesIO()
    Image.open(io.BytesIO(jpeg)).load()
    image = Image.fromarray(np.asarray(texture.image)[..., :3]).resize((256, 128), Image.Resampling.LANCZOS)
    image.save(baseline, format="JPEG", quality=85, optimize=True, progressive=False)
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(jpeg))), np.asarray(Image.open(baseline)))


def test_the_footer_names_withheld_levels_and_why():
    """A build whose licence withholds lods/ says so on the page (levels named, with the reason); a build
    that carries them adds nothing to the footer."""
    import dataclasses

    from publisher.builders.levels import LevelsFacts, Withholding

    publication = make_publication()
    reason = "the licence https://rightsstatements.org/vocab/InC/1.0/ does not allow redistribution"
    withheld = dataclasses.replace(publication, level_files=LevelsFacts((), Withholding(reason, "set it"), ()))
    footer = build_html(withheld)["html/index.html"].decode().split('id="hp-rights"')[1].split("</footer>")[0]
    names = ", ".join(lod.name for lod in publication.lods)
    assert f"Level meshes withheld from this deliverable ({names}): {reason}" in footer and "set it" not in footer
    carried = dataclasses.replace(publication, level_files=LevelsFacts((), None, ("ply", "glb")))
    plain = build_html(carried)["html/index.html"].decode().split('id="hp-rights"')[1].split("</footer>")[0]
    assert "withheld" not in plain
