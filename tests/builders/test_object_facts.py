"""The object's facts: the HTML page's About panel and the PDF's title and acquisition tables list the same
(label, value) pairs in the same order, from one place (publisher.object_facts)."""

from __future__ import annotations

import html
import re

from publisher.builders.html import build_html
from publisher.builders.pdf import prepare_document
from publisher.object_facts import ACQUISITION, object_facts
from tests.builders.conftest_pdf import project, publication


def _about(page: str) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """The About panel's (dt, dd) pairs before and after its acquisition heading, unescaped."""
    section = page[page.index('<section id="hp-info-object">'):]
    section = section[: section.index("</section>")]
    before, _, after = section.partition(f"<h3>{ACQUISITION}</h3>")
    pairs = [re.findall(r"<dt>(.*?)</dt><dd>(.*?)</dd>", part, re.DOTALL) for part in (before, after)]
    return tuple([(html.unescape(k), html.unescape(v)) for k, v in found] for found in pairs)


def test_the_page_and_the_pdf_list_the_same_facts():
    pub = publication()
    doc = prepare_document(pub)
    object_pairs, acquisition_pairs = _about(build_html(pub)["html/index.html"].decode("utf-8"))
    assert object_pairs == [(f.label, f.value) for f in doc.title_facts] + [("Units", "m")]
    assert acquisition_pairs == [(f.label, f.value) for f in doc.acquisition]
    assert [label for label, _ in acquisition_pairs] == ["Method", "Instrument", "Date", "Notes"]
    assert ("Creators", "Ada Rossi; Jean Dupont") in object_pairs


def test_empty_values_are_left_out_and_no_acquisition_no_heading():
    facts = object_facts(project(acquisition={}, institution="", creators=[]).object)
    assert facts.acquisition == ()
    assert [label for label, _ in facts.object] == ["Identifier", "Date", "Licence", "Attribution"]
    page = build_html(publication(acquisition={}))["html/index.html"].decode("utf-8")
    assert f"<h3>{ACQUISITION}</h3>" not in page
