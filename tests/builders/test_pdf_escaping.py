"""User text reaches the PDF only as text: LaTeX specials, accents, Greek, CJK and injection attempts,
on both engines (and on pdflatex, whose fonts lack Greek). Checked in the extracted page text."""

from __future__ import annotations

import uuid
from pathlib import Path

import pikepdf
import pytest

from publisher.builders.pdf import build_pdf
from publisher.builders.pdf.latex import tex_program
from publisher.model import Link, Segment
from tests.builders.conftest_pdf import ARTIFACTS, SEGMENTS, page_text, publication, render_pages

PWNED = Path("/tmp") / f"hp-pwned-{uuid.uuid4().hex}"
SPECIALS = r"# $ % & ~ _ ^ \ { }"
TITLE = f"Statua {SPECIALS} a--b Città — Ἀθηνᾶ Παρθένος 中文标题"
INJECTIONS = (r"\input{/etc/passwd}", rf"\write18{{touch {PWNED}}}", r"\catcode`\@=11", r"\end{document}",
              "^^5cinput{/etc/passwd}", "<< doc.title >>", "<% for x in y %>", "{{ 7*7 }}", "$$x$$")

# TeX runs as a subprocess: slow
TEX = [pytest.param(engine, program, marks=[pytest.mark.skipif(tex_program(program) is None,
                                                                 reason=f"no {program} with media9"), pytest.mark.slow])
       for engine, program in (("latex", "lualatex"), ("latex", "pdflatex"))]


def hostile_publication(program: str):
    segments = (
        SEGMENTS[0],
        Segment(code=1, id="shaft", name="Fusto «scanalato» & Säule_1 ~50%", description=" ".join(INJECTIONS),
                colour=(10, 200, 30), material="Marmo pentelico {#1}", period="V sec. a.C. ^ $",
                links=(Link(r"Scheda \catcode & 100% {x}", "https://example.org/a?b=1&c=%41#x"),)),
        Segment(code=2, id="capital", name="Capitello 柱頭 Ελληνικά", description="Échine et abaque, œuvre"),
    )
    return publication(
        segments=segments, title=TITLE, description="Descrizione: " + " ".join(INJECTIONS),
        institution="Soprintendenza & Co. — Ελληνικό Μουσείο", creators=["Élise Château", "Niccolò Ærø", "王小明"],
        attribution=r"© Museo {\bf bold} \\ newline", pdf={"tex_engine": program},
        acquisition={"method": r"fotogrammetria \input{/etc/passwd}", "notes": "GSD 0.1 mm; 100% overlap"})


@pytest.fixture(scope="module", params=[pytest.param(("native", "auto"), id="native"),
                                        *[pytest.param(p.values, id=p.values[1], marks=p.marks) for p in TEX]])
def hostile(request):
    engine, program = request.param
    result = build_pdf(hostile_publication(program), engine)
    path = ARTIFACTS / f"hostile-{program if engine == 'latex' else engine}.pdf"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(result.data)
    render_pages(path, path.with_suffix(""), 60)
    return result, path, " ".join(page_text(path).split())


def test_specials_and_injections_appear_as_text(hostile):
    _, _, text = hostile
    assert SPECIALS in text
    assert "a--b" in text
    def joined(t):  # long tokens may break across lines, and pdftotext drops a hyphen that ends a line
        return t.replace(" ", "").replace("-", "")

    for attempt in INJECTIONS:
        assert joined(attempt) in joined(text), attempt
    assert r"Scheda \catcode" in text and "& 100% {x}" in text  # a link label, wrapped in its table cell
    assert r"{\bf bold} \\ newline" in text


def test_injections_execute_nothing(hostile):
    _, _, text = hostile
    assert "root:" not in text
    assert not PWNED.exists()
    assert "49" not in text.split("{{ 7*7 }}")[0][-3:]


def test_accents_in_every_engine(hostile):
    _, _, text = hostile
    for word in ("Città", "Château", "Niccolò", "Ærø", "Échine", "œuvre", "«scanalato»", "Säule_1"):
        assert word in text, word


def test_greek_is_typeset_where_the_font_has_it(hostile):
    result, _, text = hostile
    if result.program == "pdflatex":
        assert "Ἀθηνᾶ" not in text and "[8 characters not shown]" in text  # "Ἀθηνᾶ Παρθένος" minus the space
    else:
        for word in ("Ἀθηνᾶ", "Παρθένος", "Ελληνικό", "Μουσείο"):
            assert word in text, word


def test_cjk_gets_a_visible_fallback(hostile):
    _, _, text = hostile
    assert "中" not in text and "柱" not in text
    assert "[CJK: 4 characters not shown]" in text and "[CJK: 2 characters not shown]" in text
    assert "original text is in the document's metadata" in text


def test_metadata_keeps_the_original_unicode(hostile):
    _, path, _ = hostile
    with pikepdf.open(path) as pdf:
        assert str(pdf.docinfo["/Title"]) == TITLE
        meta = pdf.open_metadata()
        assert meta["dc:title"] == TITLE
        assert "王小明" in meta["dc:creator"]
        assert meta["dc:description"].startswith("Descrizione: \\input{/etc/passwd}")


def test_link_targets_survive_unchanged(hostile):
    _, path, _ = hostile
    with pikepdf.open(path) as pdf:
        uris = {str(a.A.URI) for p in pdf.pages for a in p.obj.get("/Annots", [])
                if a.get("/Subtype") == "/Link" and "/A" in a and a.A.get("/S") == "/URI"}
    assert "https://example.org/a?b=1&c=%41#x" in uris


LONG_WORD = "Inventarnummer_" + "".join(f"{i:03d}" for i in range(40))  # 135 characters, no break point
LONG_URL = "https://example.org/" + "/".join(f"collezione{i}" for i in range(12)) + "?scheda=" + "9" * 40


def long_publication(program: str):
    segments = (
        Segment(code=0, id="base", name=LONG_WORD, description=f"See {LONG_URL} and {LONG_WORD}.",
                colour=(200, 80, 40), material="Marmo" + "x" * 60, period="1" * 50,
                links=(Link(LONG_URL, LONG_URL),)),
        *SEGMENTS[1:],
    )
    return publication(segments=segments, title="Statua " + LONG_WORD, institution=LONG_WORD,
                       creators=[LONG_WORD], attribution=LONG_URL, pdf={"tex_engine": program},
                       acquisition={"method": LONG_WORD, "notes": LONG_URL})


def word_boxes(pdf_path: Path) -> list[tuple[int, float, float, str]]:
    """(page, x_max, page width, word) of every word pdftotext finds."""
    import re
    import subprocess

    html = subprocess.run(["pdftotext", "-bbox", str(pdf_path), "-"], check=True, capture_output=True,
                          timeout=60).stdout.decode("utf-8", "replace")
    boxes = []
    for number, page in enumerate(html.split("<page ")[1:]):
        width = float(re.search(r'width="([\d.]+)"', page).group(1))
        for x_max, word in re.findall(r'<word xMin="[\d.]+" yMin="[\d.]+" xMax="([\d.]+)" yMax="[\d.]+">'
                                      r"([^<]*)</word>", page):
            boxes.append((number, float(x_max), width, word))
    return boxes


@pytest.mark.parametrize("engine,program", [pytest.param("native", "auto", id="native"),
                                            *[pytest.param(*p.values, id=p.values[1], marks=p.marks) for p in TEX]])
def test_long_unbreakable_strings_stay_on_the_page(engine, program):
    result = build_pdf(long_publication(program), engine)
    path = ARTIFACTS / f"long-{program if engine == 'latex' else engine}.pdf"
    path.write_bytes(result.data)
    render_pages(path, path.with_suffix(""), 60)
    boxes = word_boxes(path)
    outside = [(page, round(x), word[:30]) for page, x, width, word in boxes if x > width - 20]
    assert not outside, outside  # every word ends inside the right margin (20 pt)
    text = "".join(word for *_, word in boxes)
    assert LONG_WORD in text.replace("-", "")  # broken across lines, still all there
