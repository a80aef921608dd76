"""The PDF report from both engines, opened with pikepdf, checked with qpdf, rendered with pdftoppm."""

from __future__ import annotations

import subprocess

import numpy as np
import pikepdf
import pytest
from PIL import Image

import u3d
from publisher.builders.pdf import build_pdf, choose_engine
from publisher.builders.pdf.latex import tex_program
from publisher.config import PdfSettings
from tests.builders.conftest_pdf import ARTIFACTS, SEGMENTS, page_text, publication, read_3d, render_pages

KIND = {"native": "3D", "latex": "RichMedia"}
LATEX = pytest.mark.skipif(tex_program() is None, reason="no TeX with media9 installed")
# TeX runs as a subprocess: slow
CASES = [pytest.param((engine, encoding), id=f"{engine}-{encoding}",
                      marks=[LATEX, pytest.mark.slow] if engine == "latex" else [])
         for engine in ("native", "latex") for encoding in ("progressive", "base")]


@pytest.fixture(scope="module", params=CASES)
def built(request):
    """(engine, PDF path, result) of the test column: its segments coded progressively (the default),
    or as base meshes split into small sub-models."""
    engine, encoding = request.param
    result = build_pdf(publication(pdf={"piece_vertices": 300, "mesh_encoding": encoding}), engine)
    path = ARTIFACTS / f"column-{engine}{'' if encoding == 'progressive' else '-base'}.pdf"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(result.data)
    return engine, path, result


def test_engine_and_annotation_kind(built):
    engine, path, result = built
    assert result.engine == engine
    assert read_3d(path).kind == KIND[engine]


def test_u3d_decodes_to_the_segments_we_wrote(built):
    _, path, result = built
    f = u3d.decode(read_3d(path).u3d)
    assert f.header.file_size == len(read_3d(path).u3d)
    lod = result.document.model.lod
    for segment in SEGMENTS:
        node = f.nodes[segment.id]
        assert node.metadata["name"] == segment.name
        assert node.metadata["description"] == segment.description
        children = [m for m in f.models.values() if m.parent == segment.id] or [node]
        faces = sum(f.mesh_of(m.name).counts["faces"] for m in children)
        assert faces == int((lod.mesh.labels == segment.code).sum())
        for m in children:
            mesh = f.mesh_of(m.name)
            assert mesh.colors is not None and mesh.counts["normals"] == 0
            if result.document.model.progressive:
                assert children == [node] and mesh.progressive  # one progressive model per segment
            else:
                assert len(mesh.positions) <= 300 and not mesh.progressive
    if not result.document.model.progressive:
        assert len(f.models) > len(SEGMENTS)  # split into sub-models under each segment's group


def test_every_segment_has_a_view_showing_only_it(built):
    _, path, result = built
    info = read_3d(path)
    parts = {p.node: set(p.node_names) for p in result.document.model.parts}
    every = set().union(*parts.values())
    assert set(info.views["all"]) == every and all(v for v, _ in info.views["all"].values())
    for segment in SEGMENTS:
        only = info.views[f"only-{segment.id}"]
        assert set(only) == every, "a view lists every node, so groups need not propagate visibility"
        assert {n for n, (visible, _) in only.items() if visible} == parts[segment.id]
        ghost = info.views[f"ghost-{segment.id}"]
        assert all(visible for visible, _ in ghost.values())
        assert {n for n, (_, o) in ghost.items() if o < 1} == every - parts[segment.id]


def test_default_view_is_the_poster_camera(built):
    _, path, result = built
    info = read_3d(path)
    assert np.allclose(info.default_c2w, result.document.views[0].camera.c2w, atol=1e-6)


def test_every_link_row_points_to_an_existing_view(built):
    _, path, _ = built
    info = read_3d(path)
    assert info.links and set(info.links) <= set(info.views)
    expected = {"all"} | {f"{k}-{s.id}" for s in SEGMENTS for k in ("only", "ghost")}
    assert expected <= set(info.links)


def test_external_links_are_the_segments_links(built):
    _, path, _ = built
    with pikepdf.open(path) as pdf:
        uris = {str(a.A.URI) for p in pdf.pages for a in p.obj.get("/Annots", [])
                if a.get("/Subtype") == "/Link" and "/A" in a and a.A.get("/S") == "/URI"}
    assert {"https://example.org/cat?id=1&x=2#b", "https://doi.org/10.1234/abc",
            "https://creativecommons.org/licenses/by/4.0/"} <= uris


@pytest.mark.slow
def test_qpdf_check_passes(built):
    _, path, _ = built
    run = subprocess.run(["qpdf", "--check", str(path)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr


def test_metadata_in_info_and_xmp(built):
    _, path, _ = built
    with pikepdf.open(path) as pdf:
        assert str(pdf.docinfo["/Title"]) == "Test column"
        meta = pdf.open_metadata()
        assert meta["dc:title"] == "Test column"
        assert "Ada Rossi" in meta["dc:creator"]
        assert meta["xmpRights:WebStatement"] == "https://creativecommons.org/licenses/by/4.0/"
        assert meta["xmpRights:Marked"] == "True"
        assert "CC-BY-4.0" in meta["dc:rights"]


def test_pages_render_and_the_poster_is_not_blank(built):
    engine, path, _ = built
    dpi = 60
    pages = render_pages(path, ARTIFACTS / f"column-{engine}", dpi)
    with pikepdf.open(path) as pdf:
        assert len(pages) == len(pdf.pages) >= 5
        height_pt = float(pdf.pages[0].mediabox[3])
    info = read_3d(path)
    image = np.asarray(Image.open(pages[info.page]).convert("L"), np.float64)
    x0, y0, x1, y1 = (v * dpi / 72 for v in info.rect)
    top, bottom = int((height_pt * dpi / 72) - y1), int((height_pt * dpi / 72) - y0)
    region = image[top + 2:bottom - 2, int(x0) + 2:int(x1) - 2]
    assert region.size
    drawn = (region < 240).mean()
    assert 0.05 < drawn < 0.95, f"poster region is {100 * drawn:.1f} % non-white"
    assert region.std() > 20
    for page in pages:
        assert np.asarray(Image.open(page).convert("L")).std() > 3, f"{page.name} looks empty"


def test_page_text_has_the_document_parts(built):
    _, path, _ = built
    text = " ".join(page_text(path).split())
    for expected in ("Test column", "Museo di prova", "Segments", "Fluted shaft", "Levels of detail and deviation",
                     "Acquisition and processing", "Nikon D850", "Rights and reuse", "Viewing the 3D model",
                     "3D & Multimedia", "html/index.html", "CC-BY-4.0", "ghost"):
        assert expected in text, expected


@pytest.mark.slow
def test_permissions_with_an_owner_password():
    result = build_pdf(publication(pdf={"owner_password": "s3cret", "piece_vertices": 4096}), "native")
    path = ARTIFACTS / "column-encrypted.pdf"
    path.write_bytes(result.data)
    with pikepdf.open(path) as pdf:
        assert pdf.is_encrypted
        allow = pdf.allow
        assert allow.print_highres and not allow.extract and not allow.modify_other and not allow.modify_annotation
    assert subprocess.run(["qpdf", "--check", str(path)], capture_output=True, timeout=60).returncode == 0
    assert read_3d(path).kind == "3D"


def test_auto_engine_follows_the_installation(monkeypatch):
    from publisher.builders.pdf import latex

    monkeypatch.setattr(latex, "tex_program", lambda preference="auto": None)
    assert choose_engine(PdfSettings(engine="auto")) == ("native", None)
    monkeypatch.setattr(latex, "tex_program", lambda preference="auto": "lualatex")
    assert choose_engine(PdfSettings(engine="auto")) == ("latex", "lualatex")
    assert choose_engine(PdfSettings(engine="native")) == ("native", None)


def test_latex_engine_without_tex_is_a_clear_error(monkeypatch):
    from publisher.builders.pdf import latex
    from publisher.errors import StageError

    monkeypatch.setattr(latex, "tex_program", lambda preference="auto": None)
    with pytest.raises(StageError, match="media9"):
        choose_engine(PdfSettings(engine="latex"))
