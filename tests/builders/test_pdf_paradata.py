"""The PDF's "Processing and evidence" page, both engines: where ``[report] parts`` puts it and that it is
left out with the part or with ``[paradata]`` disabled; every step with its software and settings, each
segment's evidence, the deviation figures and the decisions, all as records/paradata.json has them; user
text escaped, long values kept on the page, the sources real link annotations. Read back with pdftotext
and pikepdf."""

from __future__ import annotations

import dataclasses
import json
import re
import subprocess
from pathlib import Path

import numpy as np
import pikepdf
import pytest

from publisher import records
from publisher.builders.pdf import build_pdf
from publisher.builders.pdf.latex import tex_program
from publisher.builders.pdf.paradata_page import LIST_SHOWN, MAX_VALUE, RECORD, value_text
from publisher.config import project_from_dict
from publisher.headings import headings
from publisher.model import Deviation, Lod
from publisher.publication import Publication
from publisher.report import DeviationRow
from publisher.stages.annotate import resolve_annotations
from publisher.views import project_views
from tests.builders.conftest_pdf import ARTIFACTS, SEGMENTS, column_mesh, page_text, render_pages
from tests.builders.test_pdf_annotations import _photo, notes_of

LATEX = pytest.mark.skipif(tex_program() is None, reason="no TeX with media9 installed")
ENGINES = [pytest.param("native", id="native"), pytest.param("latex", id="latex", marks=[LATEX, pytest.mark.slow])]

RTL = "\u05e9\u05dc\u05d5\u05dd"  # Hebrew "shalom"
CORPUS = rf"Recast \input{{x}} at 50 % & </script> (after 1932) {RTL}"
LONG_INPUT = "scans/campaign-2026/north_face_" + "x" * 60 + ".ply"
SOFTWARE = {"heritage-publisher": "0.9.1", "numpy": "2.0.1", "pymeshlab": "2023.12.post3"}
EVIDENCE = {
    "base": {"kind": "hypothesis", "basis": CORPUS, "decided_by": "C. Conservator", "date": "2026-01",
             "sources": [{"label": "Restoration report", "url": "https://example.org/report?a=1&b=2"},
                         {"label": "Archive record", "url": "doi:10.1234/abc.5"},
                         {"label": "Ask the office", "url": "mailto:office@example.org"}]},
    "shaft": {"kind": "surveyed", "basis": "Laser scan of the standing shaft."},
    "capital": {"kind": "restored", "basis": "The abacus corners were recut in a past restoration.",
                "decided_by": "Conservation office", "date": "2026-11"},
}


def evidence_publication(folder: Path, parts=None, enabled: bool = True, language: str = "en") -> Publication:
    """The test column with each segment's evidence, two annotations, a level measured against the full
    one, and a long input file name (a settings value without spaces)."""
    folder.mkdir(parents=True, exist_ok=True)
    photo = _photo(folder)
    raw = {"units": "m", "up_axis": "z",
           "object": {"title": "Test column", "identifier": "test-column", "licence": "CC-BY-4.0",
                      "institution": "Museo", "attribution": "Museo, CC BY 4.0", "creators": ["Ada Rossi"],
                      "date": "2025", "language": language,
                      "acquisition": {"method": "photogrammetry", "instrument": "Nikon D850", "operator": "S. Surveyor",
                                      "date": "2025-10", "notes": "212 images, GSD 0.4 mm"}},
           "inputs": [{"path": LONG_INPUT}],
           "segments": [{"id": s.id, "name": s.name, "labels": [s.code], "evidence": EVIDENCE[s.id]}
                        for s in SEGMENTS],
           "annotations": notes_of(2, photo), "paradata": {"author": "A. Author", "enabled": enabled}}
    if parts is not None:
        raw["report"] = {"parts": parts}
    project = project_from_dict(raw, source=folder / "publisher.toml")
    mesh, coarse = column_mesh(), column_mesh(24, 18)
    origin = np.zeros(3)
    views = project_views(mesh, project.views, "z", origin)
    notes = resolve_annotations(project, mesh, tuple(SEGMENTS), origin, views)
    lods = (Lod("full", mesh, "original", {"faces": mesh.n_faces}, Deviation(0, 0, 0, 0, mesh.diagonal(), 1)),
            Lod("d25", coarse, "quadric", {"ratio": 0.25}, Deviation(0.0021, 0.0034, 0.0187, 0.001, mesh.diagonal(),
                                                                    100)))
    rows = tuple(DeviationRow(lod.name, lod.method, lod.mesh.n_faces, lod.mesh.n_vertices, 1000 + lod.mesh.n_faces * 15,
                              lod.deviation.mean, lod.deviation.rms, lod.deviation.max, lod.deviation.std,
                              lod.deviation.mean_rel, lod.deviation.rms_rel, lod.deviation.max_rel,
                              lod.deviation.std_rel, False) for lod in lods[1:])
    return Publication(project=project, origin=origin, segments=tuple(SEGMENTS), views=views, lods=lods,
                       deviation=rows, software=dict(SOFTWARE), annotations=notes)


@pytest.fixture(scope="module")
def publication(tmp_path_factory) -> Publication:
    return evidence_publication(tmp_path_factory.mktemp("paradata"))


@pytest.fixture(scope="module")
def paradata_json(publication) -> dict:
    """records/paradata.json as the records builder writes it."""
    return json.loads(records.build(publication).files["records/paradata.json"])


@pytest.fixture(scope="module", params=ENGINES)
def built(request, publication) -> tuple[str, Path]:
    """(engine, path) of the default report of :func:`evidence_publication`, its pages rendered at 60 dpi."""
    engine = request.param
    path = ARTIFACTS / f"paradata-{engine}.pdf"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(build_pdf(publication, engine).data)
    render_pages(path, path.with_suffix(""), 60)
    return engine, path


HEADING = headings("en")["paradata"]


def _pages(path: Path) -> list[str]:
    return page_text(path).split("\f")


def _paradata_pages(path: Path) -> list[int]:
    """Indexes of the pages from the page's heading up to the next part's."""
    pages = _pages(path)
    first = next(i for i, p in enumerate(pages) if p.lstrip().startswith(HEADING))
    rights = next(i for i, p in enumerate(pages) if p.lstrip().startswith(headings("en")["rights"]))
    return list(range(first, rights))


def _flat(text: str) -> str:
    """Text without its line breaks' hyphens and without whitespace: cells wrap differently per engine."""
    return re.sub(r"\s+", "", text.replace("-\n", "-"))


def _page_text(path: Path) -> str:
    pages = _pages(path)
    return "\n".join(pages[i] for i in _paradata_pages(path))


def _heads(path: Path) -> list[tuple[str, int]]:
    """(part heading, page) of the parts' English headings, each where it first stands on a line of its own."""
    en = headings("en")
    names = [en[k] for k in ("model", "segments", "annotations", "deviation", "provenance", "paradata", "rights",
                             "help")]
    out: dict[str, int] = {}
    for i, page in enumerate(_pages(path)):
        for line in page.splitlines():
            if line.strip() in names:
                out.setdefault(line.strip(), i)
    return sorted(out.items(), key=lambda item: item[1])


# -- where the page goes -----------------------------------------------------------------------------------------

def test_by_default_the_page_comes_after_acquisition_and_processing_and_before_the_rights(built):
    _, path = built
    order = [h for h, _ in _heads(path)]
    en = headings("en")
    assert en["paradata"] in order
    assert order.index(en["provenance"]) < order.index(en["paradata"]) < order.index(en["rights"])


@pytest.mark.parametrize("engine", ENGINES)
def test_the_page_comes_where_parts_put_it_and_goes_with_the_part_or_the_paradata(engine, tmp_path):
    en = headings("en")
    moved = evidence_publication(tmp_path / "moved", parts=["paradata", "model", "rights"])
    path = tmp_path / "moved.pdf"
    path.write_bytes(build_pdf(moved, engine).data)
    assert [h for h, _ in _heads(path)] == [en["paradata"], en["model"], en["rights"]]
    assert _heads(path)[0][1] == 1, "right after the cover"
    for name, pub in (("no-part", evidence_publication(tmp_path / "no-part", parts=["model", "provenance", "rights"])),
                      ("disabled", evidence_publication(tmp_path / "disabled", enabled=False))):
        path = tmp_path / f"{name}.pdf"
        path.write_bytes(build_pdf(pub, engine).data)
        text = page_text(path)
        assert HEADING not in text and en["evidence"] not in text and "hypothesis" not in text, name
        assert en["provenance"] in text and en["rights"] in text, name


# -- what it says ------------------------------------------------------------------------------------------------

def test_every_step_with_its_software_settings_and_result(built, publication, paradata_json):
    _, path = built
    text = _flat(_page_text(path))
    steps = paradata_json["processing"]
    assert [s["step"] for s in steps] == ["ingest", "segment", "annotate", "lods", "deviation"]
    found = [text.index(_flat(f"Step {n}: {s['step']}")) for n, s in enumerate(steps, 1)]
    assert found == sorted(found), "the steps in the order they ran"
    for step in steps:
        for name, version in step["software"].items():
            assert version == publication.software[name]
            assert _flat(f"{name} {version}") in text, (step["step"], name)
        for key, value in (*step["settings"].items(), *step["result"].items()):
            assert _flat(key) in text and _flat(value_text(value)) in text, (step["step"], key)


def test_each_segment_says_its_kind_basis_share_and_who_decided(built, paradata_json):
    _, path = built
    text = _flat(_page_text(path))
    for entry in paradata_json["evidence"]:
        spec = EVIDENCE[entry["segment"]]
        assert entry["kind"] == spec["kind"] and entry["basis"] == spec["basis"]
        row = _flat(f"{entry['name']} {entry['kind']}")
        assert row in text, f"{entry['segment']}: its name and kind, as a word, side by side"
        plain = spec["basis"].replace(RTL, "")
        assert _flat(plain) in text, entry["segment"]
        assert _flat(f"{100 * entry['area_share']:.1f} %") in text
        assert _flat(entry["decided_by"]) in text
    decisions = paradata_json["decisions"]
    assert decisions[0]["who"] == "A. Author"
    for d in decisions:
        assert _flat(d["what"]) in text and _flat(d["who"]) in text and _flat(d.get("date", "")) in text


def test_the_deviation_figures_are_paradata_jsons(built, paradata_json):
    _, path = built
    text = " ".join(_page_text(path).split())
    lines = _lines(path, _paradata_pages(path))
    deviation = paradata_json["deviation"]
    assert deviation["levels"], "a level was measured"
    for level in deviation["levels"]:
        m = next(filter(None, (re.fullmatch(rf"{level['name']} {level['method']} ([\d,]+) (\S+) (\S+) (\S+) (\S+) %",
                                            line) for line in lines)), None)
        assert m, level["name"]
        faces, mean, rms, top, rel = m.groups()
        assert int(faces.replace(",", "")) == level["faces"]
        for shown, value in ((mean, level["mean"]), (rms, level["rms"]), (top, level["max"]),
                             (rel, 100 * level["max_rel"])):
            assert float(shown) == pytest.approx(value, rel=5e-3)
    m = re.search(r"bounding-box diagonal (\S+) m", text)
    assert m and float(m.group(1)) == pytest.approx(deviation["diagonal"], rel=5e-3)
    acquisition = paradata_json["acquisition"]
    for key, value in acquisition.items():
        if value:
            assert _flat(f"{key.capitalize()} {value}") in _flat(text), key


# -- escaping, links, the page's bounds --------------------------------------------------------------------------

def test_user_text_shows_as_text(built):
    engine, path = built
    text = " ".join(_page_text(path).split())
    assert r"Recast \input{x} at 50 % & </script> (after 1932)" in text
    shown = set(text)
    assert set(RTL) <= shown or "not shown]" in text, "the Hebrew letters, or the note that the font lacks them"
    if tex_program() == "lualatex" or engine == "native":
        assert set(RTL) <= shown, "DejaVu Sans draws Hebrew"


def _word_boxes(path: Path) -> list[tuple[int, float, float, float, float, float, str]]:
    """(page, x0, y0, x1, y1 from the top, page width, word) of every word."""
    html = subprocess.run(["pdftotext", "-bbox", str(path), "-"], check=True, capture_output=True,
                          timeout=60).stdout.decode("utf-8", "replace")
    out = []
    for number, page in enumerate(html.split("<page ")[1:]):
        width = float(re.search(r'width="([\d.]+)"', page).group(1))
        for x0, y0, x1, y1, word in re.findall(r'<word xMin="([\d.]+)" yMin="([\d.]+)" xMax="([\d.]+)" '
                                               r'yMax="([\d.]+)">([^<]*)</word>', page):
            out.append((number, float(x0), float(y0), float(x1), float(y1), width, word))
    return out


def _lines(path: Path, pages: list[int]) -> list[str]:
    """The words of ``pages`` joined into lines by their height on the page (a table's row is a line)."""
    rows: dict[tuple[int, int], list[tuple[float, str]]] = {}
    for page, x0, y0, _, y1, _, word in _word_boxes(path):
        if page in pages:
            rows.setdefault((page, round((y0 + y1) / 2)), []).append((x0, word))
    return [" ".join(w for _, w in sorted(words)) for _, words in sorted(rows.items())]


def test_sources_are_link_annotations_over_their_labels(built, paradata_json):
    _, path = built
    pages = _paradata_pages(path)
    boxes = [b for b in _word_boxes(path) if b[0] in pages]
    links = []
    with pikepdf.open(path) as pdf:
        for index in pages:
            page = pdf.pages[index]
            top = float(page.MediaBox[3])
            for annot in page.obj.get("/Annots", []):
                action = annot.get("/A")
                if annot.get("/Subtype") == "/Link" and action is not None and action.get("/S") == "/URI":
                    x0, y0, x1, y1 = (float(v) for v in annot.Rect)
                    links.append((index, str(action.URI), (x0, top - y1, x1, top - y0)))
    base = next(e for e in paradata_json["evidence"] if e["segment"] == "base")
    expected = {"https://example.org/report?a=1&b=2": "Restoration", "https://doi.org/10.1234/abc.5": "Archive",
                "mailto:office@example.org": "Ask"}
    assert [s["url"] for s in base["sources"]] == ["https://example.org/report?a=1&b=2", "doi:10.1234/abc.5",
                                                   "mailto:office@example.org"]
    for url, word in expected.items():
        rects = [(i, r) for i, u, r in links if u == url]
        assert rects, url
        words = [(p, x0, y0, x1, y1) for p, x0, y0, x1, y1, _, w in boxes if w == word]
        assert any(p == i and r[0] - 2 <= (x0 + x1) / 2 <= r[2] + 2 and r[1] - 2 <= (y0 + y1) / 2 <= r[3] + 2
                   for i, r in rects for p, x0, y0, x1, y1 in words), f"{url}: the link lies over {word!r}"
    assert {u for _, u, _ in links} <= set(expected), "no other link on the page"


def test_long_values_wrap_inside_the_margins(built):
    _, path = built
    pages = _paradata_pages(path)
    boxes = [b for b in _word_boxes(path) if b[0] in pages]
    assert any("xxxxxxxxxx" in w for *_, w in boxes), "the long file name is on the page"
    margin = 12 * 72 / 25.4  # the pages' margins are 18 mm
    for page, x0, _, x1, _, width, word in boxes:
        assert x0 >= margin and x1 <= width - margin, (page, word, x0, x1)


# -- languages, summaries, PDF/A ---------------------------------------------------------------------------------

@pytest.mark.parametrize("engine", ENGINES)
def test_the_page_speaks_the_documents_language(engine, tmp_path):
    pub = evidence_publication(tmp_path, parts=["model", "paradata"], language="de")
    path = tmp_path / "de.pdf"
    path.write_bytes(build_pdf(pub, engine).data)
    text = page_text(path)
    de = headings("de")
    for key in ("paradata", "acquisition", "steps", "deviation_figures", "evidence", "decisions", "software",
                "settings", "result"):
        assert de[key] in text, key
    assert f"{de['step']} 1: ingest" in text
    assert HEADING not in text and headings("en")["evidence"] not in text


def test_long_lists_and_mappings_are_summarised_and_long_values_cut():
    assert value_text([{"method": "quadric", "ratio": 0.75, "faces": None}, {"method": "qem", "faces": 1200}]) == \
        "method quadric, ratio 0.75; faces 1,200, method qem", "keys sorted as in paradata.json"
    assert value_text({"a": True, "b": {"c": 0.5}, "d": [], "e": None}) == "a yes, b (c 0.5), d none"
    many = value_text([f"scan-{i}.ply" for i in range(LIST_SHOWN + 5)])
    assert many == (f"{LIST_SHOWN + 5} items: scan-0.ply, scan-1.ply, scan-2.ply, \u2026 {LIST_SHOWN + 2} more in "
                    f"{RECORD}")
    moved = value_text({f"note-{i}": i / 1000 for i in range(200)})
    assert moved.startswith("200 entries: note-0 0, note-1 0.001, note-10 0.01, \u2026 197 more in"), "sorted"
    long = value_text("word " * (MAX_VALUE // 2))
    assert len(long) < MAX_VALUE + 80 and long.endswith(f"characters more in {RECORD})")
    assert value_text(LIST_SHOWN * ["x"]) == ", ".join(LIST_SHOWN * ["x"]), "a list of LIST_SHOWN shown whole"


@pytest.mark.parametrize("engine", ENGINES)
def test_the_page_keeps_the_file_pdfa_4e(engine, publication, tmp_path):
    from tests.builders.test_pdf_pdfa import verapdf

    project = publication.project
    archival = project.model_copy(update={"pdf": project.pdf.model_copy(update={"profile": "pdf/a-4e"})})
    path = tmp_path / f"paradata-a4e-{engine}.pdf"
    path.write_bytes(build_pdf(dataclasses.replace(publication, project=archival), engine).data)
    assert HEADING in page_text(path)
    verdict, failures = verapdf(path)[str(path)]
    assert verdict == "compliant", failures
