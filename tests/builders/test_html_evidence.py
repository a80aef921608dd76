"""The page's "colour by evidence" mode (issue 17, paradata), in real headless Chromium: switched on by
keyboard, each part drawn in its kind's colour (read from the canvas' pixels in flat light) with its
kind's pattern, a legend naming the kinds present in words (a region screen readers find by name), a pick
on a part opens its evidence (kind, basis, sources, who decided, when), leaving the mode brings the
colours before it back, hostile text in the basis shows as text, and no request is made.

The three-box test object (tests/builders/objects.py): the plinth "restored" with a hostile basis and
sources, the capital a "hypothesis", the shaft giving none ([paradata] default_evidence: "surveyed")."""

from __future__ import annotations

import html
import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from publisher.builders.html import build_html
from publisher.builders.html.evidence import KINDS
from publisher.config import project_from_dict
from publisher.records.paradata import paradata
from tests.builders.browser import canvas_pixels, changed_fraction, ready_page, settle, state, write_files
from tests.builders.objects import BOXES
from tests.builders.test_html_annotations import annotated_publication

pytestmark = pytest.mark.browser

BASIS = ('</script><script>window.pwned=1</script> &amp; "double" \'single\' <b>not bold</b> '
         "\u202eRTL override\u202c \u05d0\u05d1\u05df \u0627\u0644\u0639\u0631\u0628\u064a\u0629 \u2028 {{ 7*7 }}")
EVIDENCE = {
    "plinth": {"kind": "restored", "basis": BASIS, "decided_by": 'C. "Conservator" <i>&</i>', "date": "2026-01",
               "sources": [{"label": "Report <b>&amp;</b>", "url": "https://example.org/r?a=1&b=<2>"},
                           {"label": "Paper", "url": "doi:10.1234/abc"},
                           {"label": "Write to us", "url": "mailto:office@example.org"}]},
    "capital": {"kind": "hypothesis", "basis": "After the twin column's capital."},
}
KIND_OF = {"plinth": "restored", "shaft": "surveyed", "capital": "hypothesis"}  # the shaft: the default
PRESENT = ["surveyed", "restored", "hypothesis"]  # in the legend's order (that of certainty)


def evidence_publication(folder: Path, enabled: bool = True):
    """The three boxes (no annotations) with EVIDENCE on their segments."""
    base = annotated_publication(folder, with_notes=False)
    data = base.project.model_dump(mode="python", exclude={"base_dir"})
    for segment in data["segments"]:
        segment["evidence"] = EVIDENCE.get(segment["id"])
    data["paradata"] = {"author": "A. Author", "enabled": enabled}
    project = project_from_dict(json.loads(json.dumps(data, default=str)), source=folder / "publisher.toml",
                                base_dir=folder)
    return replace(base, project=project)


def page_config(page_html: str) -> dict:
    found = re.search(r'<script type="application/json" id="hp-config">(.*?)</script>', page_html, re.S)
    return json.loads(html.unescape(found.group(1)))


def test_the_page_says_what_paradata_json_says(tmp_path):
    """Without a browser: each part's kind in the viewer's config is paradata.json's, the legend has the
    kinds present and only those, the basis is escaped in the HTML; with [paradata] off, no mode."""
    publication = evidence_publication(tmp_path)
    page = build_html(publication)["html/index.html"].decode("utf-8")
    config = page_config(page)
    record = {e["segment"]: e["kind"] for e in paradata(publication)["evidence"]}
    assert config["evidence"]["segments"] == record == KIND_OF
    assert list(config["evidence"]["kinds"]) == PRESENT
    assert [config["evidence"]["kinds"][k]["colour"] for k in PRESENT] == [list(KINDS[k].colour) for k in PRESENT]
    assert re.findall(r'<li data-kind="([a-z]+)">', page) == PRESENT
    outside_json = page.replace(page[page.index('<script type="application/json"'):page.index("</body>")], "")
    assert BASIS not in outside_json and "&lt;/script&gt;&lt;script&gt;window.pwned=1" in outside_json
    off = build_html(evidence_publication(tmp_path, enabled=False))["html/index.html"].decode("utf-8")
    assert page_config(off)["evidence"] is None
    assert 'id="hp-evidence"' not in off and 'id="hp-evidence-legend"' not in off


# Machado, Oliveira and Fernandes (2009): linear-RGB simulation of full protanopia, deuteranopia, tritanopia
DICHROMACY = {
    "protanopia": [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216], [-0.003882, -0.048116, 1.051998]],
    "deuteranopia": [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413], [-0.011820, 0.042940, 0.968881]],
    "tritanopia": [[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.147602], [0.004733, 0.691367, 0.303900]],
}


def _linear(colour) -> np.ndarray:
    c = np.asarray(colour, float) / 255
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _lab(linear: np.ndarray) -> np.ndarray:
    to_xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]])
    xyz = to_xyz @ np.clip(linear, 0, 1)
    t = xyz / [0.95047, 1.0, 1.08883]  # D65 white
    f = np.where(t > 0.008856, np.cbrt(t), 7.787 * t + 16 / 116)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def test_the_four_colours_stay_apart_for_colour_blind_readers_and_stand_out():
    """Every pair of kinds more than 20 CIELAB units apart in normal vision and under each full
    dichromacy, and each kind at least 4:1 against the page's background (#202124)."""
    from itertools import combinations

    from tests.builders.browser import BACKGROUND

    def luminance(colour) -> float:
        return float(np.dot([0.2126, 0.7152, 0.0722], _linear(colour)))

    for vision, matrix in {"normal": np.eye(3), **DICHROMACY}.items():
        for a, b in combinations(KINDS, 2):
            seen = [_lab(np.asarray(matrix) @ _linear(KINDS[k].colour)) for k in (a, b)]
            assert np.linalg.norm(seen[0] - seen[1]) > 20, (vision, a, b)  # red/green: 16 for a deuteranope
    for kind, shown in KINDS.items():
        assert (luminance(shown.colour) + 0.05) / (luminance(BACKGROUND) + 0.05) >= 4, kind
    assert len({k.pattern for k in KINDS.values()}) == len(KINDS)  # and a pattern of its own each


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    folder = tmp_path_factory.mktemp("evidence")
    publication = evidence_publication(folder)
    return publication, write_files(build_html(publication), folder / "out")


@pytest.fixture(scope="module")
def opened(browser, built):
    with ready_page(browser, built[1] / "test-column.html") as watched:
        yield watched


@pytest.fixture
def page(opened):
    """The opened page in flat light (colours as they are), default view, no mode on; checked for
    errors, requests and injected script after the test."""
    p = opened.page
    p.evaluate("""() => { const v = window.heritageViewer; v.setEvidence(false); v.segments.setColourBy(false);
        v.setView('default'); }""")
    p.locator("#hp-colour").set_checked(False)
    p.select_option("#hp-light", "flat")
    settle(p)
    yield p
    assert p.evaluate("() => window.pwned") is None
    opened.assert_clean()


def part_pixel(page, segment_id: str) -> tuple[float, float]:
    """Page pixel of the middle of a box's front face (y = its lowest; the default view looks from -y),
    checked to be that part's by the viewer's own pick."""
    lo, hi = BOXES[["plinth", "shaft", "capital"].index(segment_id)]
    middle = np.add(lo, hi) / 2
    x, y = page.evaluate("(p) => window.heritageViewer.toScreen(p)", [middle[0], lo[1], middle[2]])
    hit = page.evaluate("([x, y]) => { const v = window.heritageViewer; return v.segmentOf(v.picker.meshAt(x, y)); }",
                        [x, y])
    assert hit == segment_id
    return x, y


def patch(page, xy, name: str, radius: int = 10) -> np.ndarray:
    """(n, 3) int pixels of the canvas within ``radius`` of page pixel ``xy``."""
    box = page.locator("#hp-canvas").bounding_box()
    pixels = canvas_pixels(page, name)
    x, y = int(round(xy[0] - box["x"])), int(round(xy[1] - box["y"]))
    return pixels[y - radius:y + radius + 1, x - radius:x + radius + 1].reshape(-1, 3).astype(int)


def commonest(pixels: np.ndarray) -> np.ndarray:
    values, counts = np.unique(pixels, axis=0, return_counts=True)
    return values[np.argmax(counts)]


def test_by_keyboard_each_part_takes_its_kinds_colour_and_pattern(page):
    page.focus("#hp-canvas")
    page.keyboard.press("e")
    settle(page)
    assert state(page)["colours"] == "evidence"
    assert page.locator("#hp-evidence").is_checked() and page.locator("#hp-evidence-legend").is_visible()
    kinds = page.evaluate("() => window.heritageViewer.config.evidence.segments")
    for segment_id, kind in kinds.items():
        pixels = patch(page, part_pixel(page, segment_id), f"evidence-{segment_id}")
        colour = commonest(pixels)
        assert np.abs(colour - KINDS[kind].colour).max() <= 8, (segment_id, kind, colour)  # flat light: ~2 % off
        # the pattern's strokes: darker pixels of the same colour, none on a solid kind
        stroked = (pixels.sum(axis=1) < 0.8 * colour.sum()).mean()
        if KINDS[kind].pattern == "solid":
            assert stroked < 0.02, (segment_id, stroked)
        else:
            assert stroked > 0.1, (segment_id, stroked)
    page.keyboard.press("E")
    settle(page)
    assert state(page)["colours"] == "surface" and page.locator("#hp-evidence-legend").is_hidden()
    assert not page.locator("#hp-evidence").is_checked()


def test_the_legend_names_each_kind_present_in_words(page, built):
    publication, _ = built
    page.locator("#hp-evidence").check()  # the Parts panel's checkbox
    settle(page)
    legend = page.get_by_role("region", name="Evidence")
    assert legend.is_visible()
    items = legend.locator("li")
    assert [items.nth(i).get_attribute("data-kind") for i in range(items.count())] == PRESENT
    words = [items.nth(i).locator("strong").inner_text() for i in range(items.count())]
    assert words == [KINDS[k].word for k in PRESENT]
    names = {s.id: s.name for s in publication.segments}
    for i, kind in enumerate(PRESENT):
        text = items.nth(i).inner_text()
        assert KINDS[kind].meaning in text
        assert all(names[sid] in text for sid, k in KIND_OF.items() if k == kind), text
    assert "Reconstructed" not in legend.inner_text()  # not present: not listed
    # each swatch has its kind's colour and pattern, hidden from screen readers (the words say it)
    for i, kind in enumerate(PRESENT):
        swatch = items.nth(i).locator(".evidence-swatch")
        assert swatch.get_attribute("aria-hidden") == "true"
        colour = swatch.evaluate("(s) => getComputedStyle(s).backgroundColor")
        assert colour == "rgb({}, {}, {})".format(*KINDS[kind].colour)
        image = swatch.evaluate("(s) => getComputedStyle(s).backgroundImage")
        assert (image == "none") == (KINDS[kind].pattern == "solid"), (kind, image)


def test_a_pick_shows_the_parts_kind_basis_sources_and_who_decided(page):
    page.locator("#hp-evidence").check()
    settle(page)
    page.mouse.click(*part_pixel(page, "plinth"))
    info = page.locator('#hp-info [data-segment-info="plinth"]')
    assert info.is_visible()
    assert info.locator(".evidence-kind").inner_text() == "Restored"
    assert info.locator(".evidence-basis").text_content() == BASIS  # every character, as text
    assert info.locator(".evidence-basis").get_attribute("dir") == "auto"
    assert info.locator(".evidence-decided").text_content() == 'C. "Conservator" <i>&</i>'
    assert info.locator("time").inner_text() == "2026-01"
    links = info.locator(".evidence a")
    assert [links.nth(i).inner_text() for i in range(links.count())] == ["Report <b>&amp;</b>", "Paper", "Write to us"]
    assert [links.nth(i).get_attribute("href") for i in range(links.count())] == \
        ["https://example.org/r?a=1&b=<2>", "https://doi.org/10.1234/abc", "mailto:office@example.org"]
    assert page.evaluate("() => document.querySelectorAll('#hp-info script, #hp-info b, #hp-info i').length") == 0
    assert page.locator('#hp-info [data-segment-info="shaft"]').is_hidden()
    # by keyboard: Space on the view opens the part at its centre, and says its kind where the focus stays
    page.evaluate("""(p) => { const v = window.heritageViewer;
        v.stage.setView({centre: p, direction: [0, 1, 0], distance: 3, up: [0, 0, 1], fov: 30}, v.radius); }""",
                  [0.0, 0.0, 0.8])
    settle(page)
    page.focus("#hp-canvas")
    page.keyboard.press(" ")
    shaft = page.locator('#hp-info [data-segment-info="shaft"]')
    assert shaft.is_visible() and shaft.locator(".evidence-kind").inner_text() == "Surveyed"
    assert "the project's default" in shaft.locator(".evidence").inner_text()
    assert page.evaluate("() => document.activeElement.id") == "hp-canvas"
    assert "Surveyed" in page.locator("#hp-evidence-status").text_content()


@pytest.mark.parametrize("before", ["surface", "part"])
def test_leaving_the_mode_brings_the_colours_before_it_back(page, before):
    if before == "part":
        page.locator("#hp-colour").check()
    settle(page)
    first = canvas_pixels(page, f"evidence-before-{before}")
    page.locator("#hp-evidence").check()
    settle(page)
    assert changed_fraction(first, canvas_pixels(page)) > 0.05
    page.locator("#hp-evidence").uncheck()
    settle(page)
    assert state(page)["colours"] == before
    assert changed_fraction(first, canvas_pixels(page, f"evidence-after-{before}")) < 0.002
    assert page.locator("#hp-colour").is_checked() == (before == "part")


def test_colour_by_part_ends_the_evidence_mode(page):
    page.locator("#hp-evidence").check()
    page.locator("#hp-colour").check()
    settle(page)
    assert state(page)["colours"] == "part"
    assert not page.locator("#hp-evidence").is_checked() and page.locator("#hp-evidence-legend").is_hidden()


@pytest.mark.parametrize("mode", ["transparent", "wireframe", "solid-wireframe"])
def test_every_render_mode_keeps_each_kinds_pattern(page, mode):
    """A view's render mode draws copies of the materials: each keeps its kind's colour and pattern (and
    compiles: a shader error would be a console error)."""
    page.locator("#hp-evidence").check()
    page.evaluate("(mode) => { const s = window.heritageViewer.segments; s.renderMode = mode; s.apply(); }", mode)
    settle(page)
    drawn = page.evaluate("""() => { const v = window.heritageViewer; const level = v.levels[v.current];
        return Object.fromEntries([...level.meshes].map(([id, m]) => [id, {
            pattern: m.material.defines.HP_PATTERN, colour: m.material.color.toArray().map((c) => Math.round(c * 255)),
            wireframe: m.material.wireframe}])); }""")
    for segment_id, kind in KIND_OF.items():
        assert drawn[segment_id]["pattern"] == ["solid", "dots", "lines", "hatch"].index(KINDS[kind].pattern)
        assert tuple(drawn[segment_id]["colour"]) == KINDS[kind].colour
        assert drawn[segment_id]["wireframe"] == (mode == "wireframe")
    page.evaluate("() => { const s = window.heritageViewer.segments; s.renderMode = 'solid'; s.apply(); }")


def test_a_screenshot_in_the_mode_carries_its_key(page, tmp_path):
    """The saved picture has one more line below it in the mode: the legend's words."""
    from PIL import Image

    def band_height() -> int:
        with page.expect_download() as download:
            page.click("#hp-shot")
        path = tmp_path / "shot.png"
        download.value.save_as(path)
        return Image.open(path).size[1] - page.evaluate("() => window.heritageViewer.stage.canvas.height")

    plain = band_height()
    page.locator("#hp-evidence").check()
    key = page.evaluate("() => window.heritageViewer.evidenceKey()")
    assert key.startswith("Coloured by evidence. Surveyed (plain): Shaft")
    assert "Restored (dotted): Plinth" in key and "Hypothesis (cross-hatched): Capital" in key
    assert band_height() > plain


def test_the_folder_variant_has_the_mode(browser, built):
    with ready_page(browser, built[1] / "html" / "index.html") as watched:
        page = watched.page
        page.focus("#hp-canvas")
        page.keyboard.press("e")
        settle(page)
        assert state(page)["colours"] == "evidence"
        assert page.get_by_role("region", name="Evidence").locator("li").count() == len(PRESENT)
        watched.assert_clean()
