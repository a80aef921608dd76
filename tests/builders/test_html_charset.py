"""The single file is a windows-1252 page that is ASCII outside its raw blocks: metadata in any script
(accents, Greek, CJK, emoji, the characters of windows-1252's 0x80-0x9F) is written as character
references and \\u escapes, and Chromium shows exactly the original text in both deliverables (the
folder's page is UTF-8); C1 controls, which a windows-1252 page cannot show, become U+FFFD in its text
and stay in its JSON."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from publisher.builders.html import build_html
from publisher.config import project_from_dict
from publisher.model import Link, Lod, Segment
from publisher.publication import Publication
from publisher.views import standard_views
from tests.builders.browser import open_page, wait_ready, write_files
from tests.builders.objects import three_boxes

TITLE = "Ἀθηνᾶ Παρθένος · 東京国立博物館 «é» 😀"
ATTRIBUTION = "Musée d'Orsay & Ελληνικό \u0080\u0085\u009f €"
NAMES = ("Βάθρο </script>", "柱身 \u2028 ©", "Kapitäl ÿ\u0081")
FACT = ("Inschrift", "IMP·CAES · Ω ≈ ∞")


def _publication() -> Publication:
    project = project_from_dict({
        "units": "m", "up_axis": "z",
        "object": {"title": TITLE, "identifier": "unicode-object", "licence": "CC-BY-4.0",
                   "attribution": ATTRIBUTION, "institution": "Национальный музей", "creators": ["Zoë Ñúñez"],
                   "description": "Ein Würfel — 三つの箱 \u2029 fin."},
        "inputs": [{"path": "none.ply"}],
    }, source=Path("publisher.toml"), base_dir=Path("."))
    segments = tuple(Segment(code=i, id=f"s{i}", name=name, colour=(200, 60 * i, 40),
                             metadata=(FACT,) if i == 1 else (),
                             links=(Link("Ссылка ↗", "https://example.org/ü?q=ß"),) if i == 0 else ())
                     for i, name in enumerate(NAMES))
    mesh = three_boxes(4)
    return Publication(project=project, origin=np.zeros(3), segments=segments, views=standard_views(mesh, "z"),
                       lods=(Lod("full", mesh, "original"),), deviation=())


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> Path:
    return write_files(build_html(_publication()), tmp_path_factory.mktemp("charset"))


def test_the_single_file_is_ascii_outside_its_blocks(built):
    page = (built / "unicode-object.html").read_bytes()
    assert page[:1024].count(b'<meta charset="windows-1252">') == 1
    outside = re.sub(rb'(<script type="application/octet-stream"[^>]*>).*?(</script>)', rb"", page, flags=re.S)
    assert outside.isascii()
    assert b"&#7944;" in outside  # the title's first letter, as a reference
    assert b'<meta charset="utf-8">' in (built / "html" / "index.html").read_bytes()


_SHOWN = """() => ({
    title: document.title, h1: document.querySelector('h1').textContent,
    description: document.querySelector('meta[name="description"]').content,
    creator: document.querySelector('meta[name="dcterms.creator"]').content,
    holder: document.querySelector('meta[name="dcterms.rightsHolder"]').content,
    parts: [...document.querySelectorAll('#hp-parts li label')].map((l) => l.textContent.trim()),
    only: document.querySelector('#hp-parts .hp-seg-only').getAttribute('aria-label'),
    facts: [...document.querySelectorAll('#hp-info dd')].map((d) => d.textContent),
    link: [document.querySelector('#hp-info a').textContent, document.querySelector('#hp-info a').href],
    rights: document.querySelector('#hp-rights').textContent,
    config: JSON.parse(document.getElementById('hp-config').textContent),
})"""


@pytest.mark.browser
@pytest.mark.parametrize("variant", ["single", "folder"])
def test_chromium_shows_the_original_text(browser, built, variant):
    path = built / "unicode-object.html" if variant == "single" else built / "html" / "index.html"
    context, watched = open_page(browser, path.as_uri())
    wait_ready(watched.page)
    shown = watched.page.evaluate(_SHOWN)
    watched.assert_clean()
    context.close()
    assert shown["title"] == shown["h1"] == TITLE
    assert shown["description"] == "Ein Würfel — 三つの箱 \u2029 fin."
    def text(original: str) -> str:  # what the page's text shows
        return original if variant == "folder" else re.sub("[\u0080-\u009f]", "\ufffd", original)

    holder = text(ATTRIBUTION)
    assert shown["creator"] == "Zoë Ñúñez" and shown["holder"] == holder
    assert shown["parts"] == [text(name) for name in NAMES]
    assert shown["only"] == f"Show only {NAMES[0]}"
    assert FACT[1] in shown["facts"] and "Национальный музей" in shown["facts"]
    # a link's query would be percent-encoded in the page's encoding: the builder writes it as UTF-8 escapes
    assert shown["link"] == ["Ссылка ↗", "https://example.org/%C3%BC?q=%C3%9F"]
    assert holder in shown["rights"] and "\u00b7" in shown["rights"]
    assert shown["config"]["title"] == TITLE and [s["name"] for s in shown["config"]["segments"]] == list(NAMES)


@pytest.mark.browser
@pytest.mark.parametrize("content_type", ["text/html", "text/html; charset=windows-1252",
                                          "text/html; charset=utf-8"])
def test_served_over_http_the_single_file_opens_or_names_the_charset(browser, built, content_type):
    """A web server's charset header overrides the page's meta tag: without one (or with windows-1252)
    the single file opens; with another the page says which encoding it was read in, and what to do."""
    page_bytes = (built / "unicode-object.html").read_bytes()
    context = browser.new_context()
    # nothing leaves the machine: this one fictitious address is answered here, everything else refused
    def answer(route):
        if route.request.url != "http://museum.invalid/object.html":
            return route.abort()
        return route.fulfill(status=200, body=page_bytes, headers={"Content-Type": content_type})

    context.route("**/*", answer)
    page = context.new_page()
    errors = []
    page.on("pageerror", lambda err: errors.append(str(err)))
    page.goto("http://museum.invalid/object.html")
    if content_type.endswith("utf-8"):
        message = page.locator("#hp-message")
        message.wait_for(state="visible", timeout=20_000)
        assert "read as UTF-8 instead of windows-1252" in message.text_content()
        assert "html/ folder" in message.text_content()
    else:
        wait_ready(page)
        assert page.evaluate("document.characterSet") == "windows-1252"
        assert page.evaluate("document.title") == TITLE
    context.close()
    assert errors == []
