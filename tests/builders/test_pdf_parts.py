"""The PDF builder's parts on their own: camera numbers, text layer, U3D layout, level choice, templates."""

from __future__ import annotations

import dataclasses
import io
import re
import zlib
from pathlib import Path

import jinja2
import numpy as np
import pikepdf
import pytest

import u3d
from publisher.builders.pdf import model3d
from publisher.builders.pdf.camera import pdf_camera
from publisher.builders.pdf.document import licence_url
from publisher.builders.pdf.latex import _environment
from publisher.builders.pdf.model3d import build_model3d, choose_lod, position_step, quantise_colours
from publisher.builders.pdf.text import Tex, displayable, latex_escape, tex_finalize
from publisher.config import PdfSettings
from publisher.errors import StageError
from publisher.model import Lod, Segment, Texture, View
from tests.builders.conftest_pdf import SEGMENTS, column_mesh, publication
from u3d.pieces import split_compact

ALL = frozenset(range(0x110000))


def media9_c2w(coo, c2c, roo):
    """media9.sty's \\mix_calc_ciiw:w for roll 0 and a view not along z, transcribed."""
    v = -np.asarray(c2c, float) / np.linalg.norm(c2c)
    up = np.array([-v[2] * v[0], -v[2] * v[1], 1 - v[2] * v[2]])
    up /= np.linalg.norm(up)
    left = np.array([v[2] * up[1] - v[1] * up[2], v[0] * up[2] - v[2] * up[0], v[1] * up[0] - v[0] * up[1]])
    left /= np.linalg.norm(left)
    return np.concatenate([left, up, v, np.asarray(coo) - roo * v])


def test_c2w_matches_media9_construction():
    up = tuple(np.array([0.3, -0.9, 0.3]) / np.linalg.norm([0.3, -0.9, 0.3]))
    view = View("default", "Default", (0.1, -0.2, 1.5), up, 7.5)
    camera = pdf_camera(view)
    assert np.allclose(camera.c2w, media9_c2w(view.centre, view.direction, view.distance), atol=1e-12)
    assert camera.orbit == 7.5 and camera.fov == 30.0
    assert len(camera.c2w_text().split()) == 12


def test_c2w_of_a_top_view_uses_the_view_up():
    view = View("top", "Top", (0, 0, 1), (0, 0, 1), 4.0, up=(0, 1, 0))
    c = np.asarray(pdf_camera(view).c2w).reshape(4, 3)
    assert np.allclose(c[2], [0, 0, -1]) and np.allclose(c[1], [0, 1, 0]) and np.allclose(c[3], [0, 0, 5])
    assert np.allclose(np.cross(c[1], c[2]), c[0])


def test_latex_escape_leaves_no_live_special():
    text = r"# $ % & ~ _ ^ \ { } < > | \input{x} ^^5c -- `` ''"
    out = latex_escape(text)
    stripped = re.sub(r"\\(textbackslash|textasciicircum|textasciitilde|textless|textgreater|textbar|"
                      r"textasciigrave|textquotesingle|kern0pt)\{\}|\\[#$%&_{}]|\{\[\}|\{\]\}", "", out)
    assert not re.search(r"[\\#$%&_^~{}]", stripped.replace("-", "")), stripped


def test_displayable_replaces_what_the_font_lacks():
    coverage = frozenset(range(0x20, 0x7F)) | frozenset(range(0xA0, 0x180))
    assert displayable("Città 中文 x", coverage) == "Città [CJK: 2 characters not shown] x"
    assert displayable("Ἀθηνᾶ", coverage) == "[5 characters not shown]"
    assert displayable("a\x00b\x1bc\nd\u200be", ALL) == "abc de"
    assert displayable("e\u0301", ALL) == "\u00e9"


def test_finalize_escapes_everything_but_tex():
    finalize = tex_finalize(ALL)
    assert finalize("50% & more") == r"50\% \& more"
    assert finalize(Tex(r"\textbf{x}")) == r"\textbf{x}"
    with pytest.raises(ValueError):
        finalize(None)


def test_templates_are_strict_and_escape_by_default():
    env = _environment(ALL)
    assert env.from_string("<< a >> <% if b %>y<% endif %>").render(a="{#}", b=True) == r"\{\#\} y"
    with pytest.raises(jinja2.UndefinedError):
        env.from_string("<< missing >>").render()


def test_licence_urls():
    assert licence_url("CC-BY-4.0") == "https://creativecommons.org/licenses/by/4.0/"
    assert licence_url("CC-BY-NC-SA-4.0") == "https://creativecommons.org/licenses/by-nc-sa/4.0/"
    assert licence_url("CC0-1.0") == "https://creativecommons.org/publicdomain/zero/1.0/"
    assert licence_url("MIT") == "https://spdx.org/licenses/MIT.html"
    assert licence_url("MIT OR Apache-2.0") == "https://spdx.org/licenses/"  # an expression: the list
    from publisher.builders.html.rights import licence_url as page_licence_url
    assert page_licence_url is licence_url  # the page, the PDF and the bag link the same address
    uri = "https://rightsstatements.org/vocab/InC/1.0/"
    assert licence_url(uri) == uri


def test_colour_quantisation_keeps_the_range():
    c = np.array([[0, 128, 255, 7], [3, 200, 254, 255]], np.uint8)
    q = quantise_colours(c, 6)
    assert q[0, 0] == 0 and q[0, 2] == 255 and (q[:, 3] == 255).all()
    assert len(np.unique(quantise_colours(np.arange(256, dtype=np.uint8).repeat(4).reshape(-1, 4), 6)[:, 0])) == 64
    assert (quantise_colours(c, 8)[:, :3] == c[:, :3]).all()


def test_position_step_is_a_power_of_two():
    mesh = column_mesh()
    step = position_step(mesh, PdfSettings())
    assert mesh.diagonal() / 2**15 < step <= mesh.diagonal() / 2**14 and np.log2(step) == int(np.log2(step))
    assert position_step(mesh, PdfSettings(position_step="off")) is None
    assert position_step(mesh, PdfSettings(position_step=0.001)) == 2.0**-10


def test_split_compact_keeps_every_triangle():
    mesh = column_mesh()
    whole = u3d.Mesh(mesh.vertices.astype(np.float32), mesh.faces, colors=mesh.colors)
    pieces = split_compact(whole, 200)
    assert all(p.n_positions <= 200 for p in pieces) and len(pieces) > 5
    key = lambda pos, faces: sorted(map(tuple, np.sort(np.round(pos[faces], 5).reshape(len(faces), -1), axis=1)))  # noqa: E731
    got = [t for p in pieces for t in key(np.asarray(p.positions), np.asarray(p.faces))]
    assert sorted(got) == key(np.asarray(whole.positions), np.asarray(whole.faces))


def test_level_choice_under_the_size_cap():
    pub = publication()
    assert choose_lod(pub.lods, pub.segments, PdfSettings()).lod.name == "full"
    small = build_model3d(pub.lod("d25"), pub.segments, PdfSettings()).flate_size
    assert choose_lod(pub.lods, pub.segments, PdfSettings(max_u3d_bytes=small + 10)).lod.name == "d25"
    assert choose_lod(pub.lods, pub.segments, PdfSettings(lod="d25")).lod.name == "d25"
    with pytest.raises(StageError, match="full, d25") as err:
        choose_lod(pub.lods, pub.segments, PdfSettings(lod="d10"))
    assert err.value.where == "pdf.lod"


def test_segments_without_faces_are_skipped_and_unknown_labels_refused():
    pub = publication()
    extra = SEGMENTS + (Segment(code=9, id="lost", name="Lost"),)
    model = build_model3d(pub.lods[0], extra, PdfSettings())
    assert [p.node for p in model.parts] == ["base", "shaft", "capital"]
    with pytest.raises(StageError, match=r"labels \[2\]"):
        build_model3d(pub.lods[0], SEGMENTS[:2], PdfSettings())


def test_textured_level_embeds_its_texture():
    mesh = column_mesh()
    theta = np.arctan2(mesh.vertices[:, 1], mesh.vertices[:, 0]) / (2 * np.pi) + 0.5
    uv = np.stack([theta, mesh.vertices[:, 2] / 3.0], 1).astype(np.float32)[mesh.faces]
    image = (np.random.default_rng(0).integers(0, 255, (64, 128, 3))).astype(np.uint8)
    textured = mesh.with_(uvs=uv, texture=Texture(image), colors=None)
    model = build_model3d(Lod("full", textured, "original"), SEGMENTS, PdfSettings(texture_size=64))
    f = u3d.decode(model.data)
    assert model.textured and len(f.textures) == 1
    texture = next(iter(f.textures.values()))
    assert (texture.width, texture.height) == (64, 64)
    for m in f.models.values():
        assert f.mesh_of(m.name).uvs is not None


def _embedded_u3d(pdf: bytes) -> list[bytes]:
    """The PDF's U3D streams, read back with pikepdf (streams whose data starts with the U3D header)."""
    found = []
    with pikepdf.open(io.BytesIO(pdf)) as doc:
        for obj in doc.objects:
            if isinstance(obj, pikepdf.Stream) and obj.get("/Subtype") != "/Image":
                data = obj.read_bytes()
                if data[:4] == b"U3D\0":
                    found.append(data)
    return found


@pytest.mark.parametrize("report", [True, False])
def test_the_pdf_builder_says_what_it_embedded_and_what_ran(report):
    """The builder's facts are what the file holds: the level whose U3D is embedded (read back from the
    PDF), the engine that ran, and every surface level's U3D size only when the report asks for them."""
    from publisher.builders import pdf as pdf_builder

    pub = publication(pdf={"engine": "native", "lod": "d25"})
    pub = dataclasses.replace(pub, project=pub.project.model_copy(
        update={"outputs": pub.project.outputs.model_copy(update={"report": report})}))
    built = pdf_builder.build(pub)
    assert built.name == "pdf" and list(built.files) == ["test-column.pdf"]
    data = built.files["test-column.pdf"]
    facts = built.facts
    assert (facts.level, facts.engine, facts.program, facts.pdf) == ("d25", "native", None, len(data))
    assert built.software["pdf engine"] == "native" and "pikepdf" in built.software
    sizes = {s.level: s for s in facts.u3d}
    assert set(sizes) == ({"full", "d25"} if report else {"d25"})
    (embedded,) = _embedded_u3d(data)
    assert sizes["d25"].raw == len(embedded) and sizes["d25"].flate == len(zlib.compress(embedded, 6))
    if report:
        assert sizes["full"].raw > sizes["d25"].raw


def _facts(doc, label):
    return next(f.value for f in doc.processing if f.label == label)


def test_provenance_lists_the_input_files_of_every_segment():
    """With one input per segment ([[segments]] input = ...) the provenance page names those files
    (it printed an empty "Input files")."""
    from publisher.builders.pdf import prepare_document
    from publisher.config import project_from_dict

    segments = [{"id": s.id, "name": s.name, "input": f"{s.id}.ply"} for s in SEGMENTS]
    per_segment = project_from_dict({"units": "m", "object": {"title": "T", "identifier": "t", "licence": "MIT"},
                                     "segments": segments}, source=Path("publisher.toml"))
    pub = dataclasses.replace(publication(), project=per_segment)
    assert _facts(prepare_document(pub), "Input files") == "base.ply, shaft.ply, capital.ply"
    assert _facts(prepare_document(publication()), "Input files") == "column.ply"


def test_the_provenance_software_is_what_the_builder_ran():
    from publisher.builders.pdf import build_pdf

    result = build_pdf(publication(pdf={"engine": "native"}))
    listed = _facts(result.document, "Software")
    assert "heritage-publisher test" in listed and "pdf engine native" in listed and "pikepdf" in listed


def _rights_text(pub) -> str:
    from publisher.builders.pdf import prepare_document

    return " ".join(prepare_document(pub).rights)


def test_the_rights_page_says_what_this_build_delivered():
    """Withheld levels are named as withheld, with the reason; delivered ones in the formats carried."""
    from publisher.builders.levels import LevelsFacts, Withholding

    pub = publication()
    carried = dataclasses.replace(pub, level_files=LevelsFacts((), None, ("ply", "glb")))
    assert "delivered beside this file as binary PLY and glTF binary (lods/)" in _rights_text(carried)
    ply_only = dataclasses.replace(pub, level_files=LevelsFacts((), None, ("ply",)))
    assert "as binary PLY (lods/), with the deviation report" in _rights_text(ply_only)
    reason = "the licence https://rightsstatements.org/vocab/InC/1.0/ does not allow redistribution"
    withheld = dataclasses.replace(pub, level_files=LevelsFacts((), Withholding(reason, "set ..."), ()))
    text = _rights_text(withheld)
    assert f"The level meshes (full, d25) are withheld from this deliverable: {reason}" in text
    assert "delivered beside this file as" not in text and "set ..." not in text


def _triangles(positions, faces, step):
    """Each face as its three corners on the grid of ``step`` (corners rotated to the smallest first), sorted."""
    grid = np.rint(np.asarray(positions, np.float64)[faces] / step).astype(np.int64)  # (m, 3, 3)
    keys = grid @ np.array([1, 1 << 21, 1 << 42])
    first = np.argmin(keys, axis=1)
    rolled = np.stack([np.roll(g, -k, axis=0) for g, k in zip(grid, first)]).reshape(len(grid), 9)
    return rolled[np.lexsort(rolled.T[::-1])]


@pytest.mark.parametrize("encoding", ["progressive", "base"])
def test_colourless_segments_are_coded_progressively(encoding):
    """Without colours, each segment is one progressive model (no sub-models: indices are not
    stored as arrays); decoded, it draws the segment's faces on the position grid."""
    mesh = column_mesh(96, 60).with_(colors=None)
    settings = PdfSettings(mesh_encoding=encoding, piece_vertices=512)
    model = build_model3d(Lod("full", mesh, "original"), SEGMENTS, settings)
    decoded = u3d.decode(model.data)
    if encoding == "base":
        assert model.progressive == 0 and any(len(p.models) > 1 for p in model.parts)
        return
    assert model.progressive == len(model.parts) == 3
    assert all(p.models == (p.node,) for p in model.parts)
    for segment, part in zip(SEGMENTS, model.parts):
        node = decoded.models[part.node]
        found = decoded.meshes[node.resource]
        assert found.progressive and found.declaration.position_iq == pytest.approx(model.step)
        faces = mesh.faces[mesh.labels == segment.code]
        assert len(found.faces) == part.faces == len(faces)
        assert np.array_equal(_triangles(found.positions, found.faces, model.step),
                              _triangles(mesh.vertices, faces, model.step))
    smaller = build_model3d(Lod("full", mesh, "original"), SEGMENTS, PdfSettings(mesh_encoding="base"))
    assert model.flate_size < smaller.flate_size / 2


def test_large_progressive_segments_are_cut_into_pieces(monkeypatch):
    """Past PROGRESSIVE_PIECE_VERTICES positions, split positions would be plain 32-bit values: a
    segment is then a group of progressive pieces, each within the limit, drawing all its faces."""
    monkeypatch.setattr(model3d, "PROGRESSIVE_PIECE_VERTICES", 700)
    mesh = column_mesh(96, 60).with_(colors=None)
    model = build_model3d(Lod("full", mesh, "original"), SEGMENTS, PdfSettings())
    decoded = u3d.decode(model.data)
    assert model.progressive == len(model.parts) == 3
    assert any(len(p.models) > 1 for p in model.parts)
    for segment, part in zip(SEGMENTS, model.parts):
        faces = mesh.faces[mesh.labels == segment.code]
        found = [decoded.meshes[decoded.models[name].resource] for name in part.models]
        assert all(f.progressive and len(f.positions) <= 700 for f in found)
        assert sum(len(f.faces) for f in found) == part.faces == len(faces)
        drawn = np.concatenate([_triangles(f.positions, f.faces, model.step) for f in found])
        assert np.array_equal(drawn[np.lexsort(drawn.T[::-1])], _triangles(mesh.vertices, faces, model.step))


@pytest.mark.parametrize("layout", ["sdk", "single"])
def test_u3d_layout_setting_reaches_the_encoder(layout):
    """u3d_layout "sdk" (default) writes priority updates and no base mesh for progressive segments;
    "single" a base mesh per segment and no priority updates; both decode to the same faces."""
    from u3d.blocks import read_blocks
    from u3d.records import BaseMesh, PriorityUpdate

    mesh = column_mesh(96, 60).with_(colors=None)
    model = build_model3d(Lod("full", mesh, "original"), SEGMENTS, PdfSettings(u3d_layout=layout))
    kinds = [type(rec) for rec, _ in read_blocks(model.data)]
    assert (PriorityUpdate in kinds) == (layout == "sdk")
    assert kinds.count(BaseMesh) == (0 if layout == "sdk" else len(SEGMENTS))
    decoded = u3d.decode(model.data)
    for segment, part in zip(SEGMENTS, model.parts):
        found = decoded.meshes[decoded.models[part.node].resource]
        assert (found.declaration.min_resolution == 0) == (layout == "sdk")
        faces = mesh.faces[mesh.labels == segment.code]
        assert np.array_equal(_triangles(found.positions, found.faces, model.step),
                              _triangles(mesh.vertices, faces, model.step))


def test_lengths_of_an_unknown_scale_say_units():
    from publisher.builders.pdf import prepare_document

    pub = publication()
    for units, label in (("m", "(m)"), ("unknown", "(units)")):
        doc = prepare_document(dataclasses.replace(pub, project=pub.project.model_copy(update={"units": units})))
        assert f"Mean {label}" in doc.deviation.headers
        assert doc.deviation.note.endswith(f" {label[1:-1]}).")


@pytest.mark.parametrize("engine", ["native", pytest.param("latex", marks=pytest.mark.slow)])
def test_the_3d_annotation_declares_the_scan_units(engine):
    """Acrobat's measuring tool reads in the scan's units: a 3D units dictionary on the 3D (native) or
    RichMedia (media9) annotation; none when the units are unknown."""
    from publisher.builders.pdf import build_pdf
    from publisher.builders.pdf.latex import latex_available

    if engine == "latex" and not latex_available():
        pytest.skip("no TeX with media9")
    pub = publication(pdf={"engine": engine})
    unknown = dataclasses.replace(pub, project=pub.project.model_copy(update={"units": "unknown"}))
    for case, expected in ((pub, "m"), (unknown, None)):
        with pikepdf.open(io.BytesIO(build_pdf(case).data)) as pdf:
            annots = [a for page in pdf.pages for a in page.obj.get("/Annots", [])
                      if a.get("/Subtype") in ("/3D", "/RichMedia")]
            assert annots
            for annot in annots:
                units = annot.get("/3DU")
                if expected is None:
                    assert units is None
                else:
                    assert str(units.TU) == expected and int(units.TSm) == 1 and int(units.TSn) == 1


def _rotation(axis: int, degrees: float) -> np.ndarray:
    """The right-handed rotation by ``degrees`` about x (0), y (1) or z (2)."""
    c, s = np.cos(np.radians(degrees)), np.sin(np.radians(degrees))
    i, j = (axis + 1) % 3, (axis + 2) % 3  # x: (y, z), y: (z, x), z: (x, y)
    r = np.eye(3)
    r[i, i], r[i, j], r[j, i], r[j, j] = c, -s, s, c
    return r


def test_a_cross_section_orientation_turns_the_plane_onto_the_normal():
    from publisher.builders.pdf.views3d import cross_section_orientation

    rng = np.random.default_rng(3)
    for normal in [*np.eye(3), *-np.eye(3), *rng.normal(size=(40, 3))]:
        normal = normal / np.linalg.norm(normal)
        angles = cross_section_orientation(normal)
        start = angles.index(None)
        turned = np.eye(3)[start]
        for axis, angle in enumerate(angles):  # applied in x, y, z order
            if angle is not None:
                turned = _rotation(axis, angle) @ turned
        assert np.allclose(turned, normal, atol=1e-9), (normal, angles)


@pytest.mark.parametrize("engine", ["native", pytest.param("latex", marks=pytest.mark.slow)])
def test_each_section_is_a_3d_view_with_its_cross_section(engine):
    from publisher.builders.pdf import build_pdf
    from publisher.builders.pdf.latex import latex_available
    from publisher.config import SectionSpec
    from publisher.sections import section_of

    if engine == "latex" and not latex_available():
        pytest.skip("no TeX with media9")
    pub = publication(pdf={"engine": engine})
    spec = SectionSpec(id="front-cut", title="Vertical section", point=(0, 0, 1.5), normal=(0, -1, 0))
    pub = dataclasses.replace(pub, sections=(section_of(spec, pub.origin, np.array([0.0, 0.0, 1.0])),))
    with pikepdf.open(io.BytesIO(build_pdf(pub).data)) as pdf:
        views = []
        for page in pdf.pages:
            for annot in page.obj.get("/Annots", []):
                if annot.get("/Subtype") == "/3D":
                    views += list(annot["/3DD"].VA)
                elif annot.get("/Subtype") == "/RichMedia":
                    views += list(annot.RichMediaContent.Views)
        view = next(v for v in views if str(v.IN) == "section-front-cut")
        cut = view.SA[0]
        assert cut.Type == "/3DCrossSection" and [float(c) for c in cut.C] == [0.0, 0.0, 1.5]
        orientation = list(cut.O)
        assert orientation[1] is None and float(orientation[0]) == 0 and abs(float(orientation[2])) == 180
        assert str(view.XN) == "Section: Vertical section"
        from tests.builders.conftest_pdf import _goto_views

        targets = [v for page in pdf.pages for a in page.obj.get("/Annots", []) if "/A" in a
                   for v in _goto_views(a.A)]
        assert "section-front-cut" in targets  # the views table links it
