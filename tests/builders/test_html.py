"""Both HTML deliverables in real headless Chromium, opened from file://.

Every test fails on a console error, an uncaught error, a dialog or a request that is not
file:/data:/blob:. Screenshots go to test-artifacts/html/.
"""

from __future__ import annotations

import zipfile

import numpy as np
import pytest

from publisher.builders.html import build_html
from tests.builders.browser import (
    ARGS,
    ARTIFACTS,
    CHROMIUM,
    canvas_pixels,
    changed_fraction,
    model_fraction,
    open_page,
    opened_deliverable,
    route_local_only,
    settle,
    state,
    wait_ready,
    watch,
    write_files,
)
from tests.builders.objects import PLINTH_EDGE, SEGMENTS, make_publication

pytestmark = pytest.mark.browser


@pytest.fixture(scope="session")
def deliverables(tmp_path_factory, publication):
    """The built files of the test publication, written to a folder (as the build would)."""
    return write_files(build_html(publication), tmp_path_factory.mktemp("html-out"))


@pytest.fixture(scope="module", params=["single", "folder"])
def viewer(request, browser, deliverables):
    """An opened deliverable: the single file, or html/index.html (loading model.js and viewer.js)."""
    yield from opened_deliverable(browser, deliverables, request.param)


@pytest.fixture
def page(viewer):
    """The opened page, reset to its first state, checked for errors and requests after the test."""
    p = viewer.page
    p.evaluate("""() => { const v = window.heritageViewer; v.segments.showAll(); v.segments.setGhost(false);
        v.segments.setColourBy(false); v.measure.setActive(false); v.stage.setLighting('studio'); }""")
    for selector in ("#hp-ghost", "#hp-colour"):
        p.locator(selector).set_checked(False)
    if p.locator("#hp-measure").get_attribute("aria-pressed") == "true":
        p.locator("#hp-measure").click()
    p.select_option("#hp-lod", "auto")
    p.select_option("#hp-light", "studio")
    p.click("#hp-reset")
    settle(p)
    yield p
    viewer.assert_clean()


def shot(page, viewer, name: str) -> np.ndarray:
    return canvas_pixels(page, f"{viewer.variant}-{name}")


def test_opens_without_errors_or_requests_and_draws(page, viewer):
    pixels = shot(page, viewer, "default")
    assert 0.05 < model_fraction(pixels) < 0.9  # the model covers part of the canvas, not all of it
    assert page.title() == 'Test column "A" <script>alert(1)</script> & co'
    page.screenshot(path=str(ARTIFACTS / f"{viewer.variant}-page.png"))
    schemes = {url.split(":", 1)[0] for url in viewer.requests}
    assert schemes <= {"file", "data", "blob"}


def test_toggling_each_segment_changes_the_picture(page, viewer):
    before = shot(page, viewer, "all-parts")
    for segment in SEGMENTS:
        box = page.locator(f'#hp-parts [data-segment="{segment.id}"] .hp-seg-visible')
        box.uncheck()
        settle(page)
        assert segment.id not in state(page)["shown"]
        hidden = shot(page, viewer, f"without-{segment.id}")
        assert changed_fraction(before, hidden) > 0.005, segment.id
        box.check()
        settle(page)
        assert changed_fraction(before, canvas_pixels(page)) < 0.002, f"{segment.id} did not come back"


def _classify(pixels: np.ndarray) -> np.ndarray:
    """Per pixel: index of the nearest segment colour by direction in RGB (shading changes brightness
    only), or -1 for grey pixels (background, the status text)."""
    colours = np.array([s.colour for s in SEGMENTS], float)
    colours /= np.linalg.norm(colours, axis=1, keepdims=True)
    flat = pixels.reshape(-1, 3).astype(float)
    background = flat.max(axis=1) - flat.min(axis=1) < 40  # greys: background, overlay text
    unit = flat / np.maximum(np.linalg.norm(flat, axis=1, keepdims=True), 1e-9)
    nearest = np.argmax(unit @ colours.T, axis=1)
    nearest[background] = -1
    return nearest


@pytest.mark.parametrize("segment", SEGMENTS, ids=[s.id for s in SEGMENTS])
def test_isolate_shows_only_that_segment(page, viewer, segment):
    page.locator("#hp-colour").check()
    page.select_option("#hp-light", "flat")
    page.locator(f'#hp-parts [data-segment="{segment.id}"] .hp-seg-only').click()
    settle(page)
    assert state(page)["shown"] == [segment.id]
    assert [page.locator(f'#hp-parts [data-segment="{s.id}"] .hp-seg-visible').is_checked()
            for s in SEGMENTS] == [s.id == segment.id for s in SEGMENTS]
    labels = _classify(shot(page, viewer, f"only-{segment.id}"))
    drawn = labels[labels >= 0]
    code = SEGMENTS.index(segment)
    assert len(drawn) > 500
    assert (drawn == code).mean() > 0.97, np.bincount(drawn, minlength=3)


def test_ghosting_draws_hidden_parts_faintly(page, viewer):
    only = page.locator('#hp-parts [data-segment="shaft"] .hp-seg-only')
    only.click()
    settle(page)
    solo = canvas_pixels(page)
    page.locator("#hp-ghost").check()
    settle(page)
    ghosted = shot(page, viewer, "ghosted")
    assert state(page)["shown"] == ["shaft"]
    assert changed_fraction(solo, ghosted) > 0.01


def test_measuring_a_known_edge_returns_its_length(page, viewer):
    page.locator("#hp-measure").click()
    assert page.locator("#hp-measure").get_attribute("aria-pressed") == "true"
    inner = np.array([0.0, 0.0, 0.1])  # the plinth's centre: click a little inside each corner
    for corner in PLINTH_EDGE:
        target = np.asarray(corner) + 0.02 * (inner - np.asarray(corner))
        x, y = page.evaluate("(p) => window.heritageViewer.toScreen(p)", target.tolist())
        page.mouse.click(x, y)
    settle(page)
    distance = state(page)["distance"]
    assert distance == pytest.approx(1.0, abs=1e-4)
    assert page.locator("#hp-readout").inner_text() == "Distance: 1.000 m"
    shot(page, viewer, "measured")


@pytest.mark.parametrize("level", ["full", "d25", "d2"])
def test_every_level_loads(page, viewer, level):
    page.select_option("#hp-lod", level)
    page.wait_for_function("(name) => window.heritageViewer.state().level === name", arg=level)
    settle(page)
    current = state(page)
    assert level in current["loaded"] and current["timings"]["levels"][level]["faces"] > 0
    assert model_fraction(shot(page, viewer, f"level-{level}")) > 0.05
    assert level in page.locator("#hp-lod-status").inner_text() or level == "full"


def test_automatic_level_follows_the_screen_size(page, viewer):
    assert state(page)["level"] == "full"  # the whole model on a 600 px high canvas asks for every face
    page.locator("#hp-canvas").focus()
    for _ in range(20):  # zoom out as far as the controls allow (8 x the default distance)
        page.keyboard.press("-")
    page.set_viewport_size({"width": 600, "height": 400})  # and a smaller window
    try:
        page.wait_for_function("() => window.heritageViewer.state().level !== 'full'")
        settle(page)
        assert state(page)["level"] in ("d25", "d2")
        assert model_fraction(shot(page, viewer, "zoomed-out")) > 0.002  # small, but drawn
    finally:
        page.set_viewport_size({"width": 1000, "height": 700})
    page.locator("#hp-canvas").focus()
    page.keyboard.press("0")
    page.wait_for_function("() => window.heritageViewer.state().level === 'full'")


def test_views_lighting_and_keyboard_change_the_picture(page, viewer):
    before = canvas_pixels(page)
    page.select_option("#hp-view", "top")
    settle(page)
    assert changed_fraction(before, shot(page, viewer, "view-top")) > 0.02
    page.click("#hp-reset")
    page.select_option("#hp-light", "raking")
    settle(page)
    assert changed_fraction(before, shot(page, viewer, "light-raking")) > 0.02
    page.select_option("#hp-light", "studio")
    page.locator("#hp-canvas").focus()
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("ArrowLeft")
    settle(page)
    assert changed_fraction(before, canvas_pixels(page)) > 0.02
    page.keyboard.press("0")
    settle(page)
    assert changed_fraction(before, canvas_pixels(page)) < 0.002


def test_screenshot_carries_the_licence(page, viewer):
    from PIL import Image

    with page.expect_download() as download:
        page.click("#hp-shot")
    path = ARTIFACTS / f"{viewer.variant}-screenshot-download.png"
    download.value.save_as(path)
    assert download.value.suggested_filename == "test-column-view.png"
    image = np.asarray(Image.open(path).convert("RGB"))
    canvas = page.evaluate("() => [window.heritageViewer.stage.canvas.width,"
                           " window.heritageViewer.stage.canvas.height]")
    assert image.shape[1] == canvas[0] and image.shape[0] > canvas[1]  # the rights band below the picture
    band = image[canvas[1]:]
    assert (band.max(axis=2) > 200).any()  # white text in the band


def test_metadata_links_and_rights(page, viewer):
    assert page.locator("#hp-parts b").count() == 0  # names are text, never markup
    names = page.locator("#hp-parts label").all_inner_texts()
    assert names[0].strip() == "Plinth </script><b>&amp;"
    page.locator('#hp-parts [data-segment="plinth"] .hp-seg-about').click()
    section = page.locator('#hp-info [data-segment-info="plinth"]')
    assert section.is_visible()
    links = section.locator("a")
    assert links.count() == 2
    for i in range(2):
        assert links.nth(i).get_attribute("target") == "_blank"
        assert "noopener" in links.nth(i).get_attribute("rel")
    assert links.nth(0).get_attribute("href") == "https://example.org/cat?id=1&x=<2>"
    assert links.nth(1).get_attribute("href") == "https://doi.org/10.1234/abc"
    rights = page.locator("#hp-rights")
    assert rights.is_visible() and "CC-BY-4.0" in rights.inner_text()
    assert "Test Museum </title> & friends" in rights.inner_text()
    licence = page.locator('meta[name="dcterms.license"]').get_attribute("content")
    assert licence == "https://creativecommons.org/licenses/by/4.0/"
    assert page.locator("a[download]").count() == 0


def test_content_security_policy_blocks_requests(page, viewer):
    policy = page.locator('meta[http-equiv="Content-Security-Policy"]').get_attribute("content")
    assert "default-src 'none'" in policy
    outcome = page.evaluate("""() => fetch('https://example.org/x.png').then(() => 'fetched', (e) => 'blocked')""")
    assert outcome == "blocked"
    # the refusal is a console error by design: take it off the record, and check nothing left
    viewer.errors[:] = [e for e in viewer.errors if "Content Security Policy" not in e
                        and "Failed to fetch" not in e]
    assert not [url for url in viewer.requests if url.startswith("https:")]


def test_phone_layout(browser, deliverables):
    context = browser.new_context(viewport={"width": 390, "height": 760}, device_scale_factor=2,
                                  is_mobile=True, has_touch=True)
    route_local_only(context)
    watched = watch(context)
    page = watched.page
    page.goto((deliverables / "test-column.html").as_uri())
    wait_ready(page)
    assert page.evaluate("() => document.documentElement.scrollWidth") <= 390
    assert model_fraction(canvas_pixels(page, "phone-canvas")) > 0.05
    assert not page.locator("#hp-parts").is_visible()
    page.click('[data-panel="hp-parts"]')
    assert page.locator("#hp-parts").is_visible()
    page.screenshot(path=str(ARTIFACTS / "phone-parts.png"))
    assert page.locator("#hp-rights").is_visible()
    watched.assert_clean()
    context.close()


def test_without_scripts_the_page_says_what_to_do(browser, deliverables):
    context = browser.new_context(java_script_enabled=False, viewport={"width": 1000, "height": 700})
    route_local_only(context)
    watched = watch(context)
    watched.page.goto((deliverables / "test-column.html").as_uri())
    text = watched.page.locator(".noscript").inner_text()
    assert "needs JavaScript" in text and "Save the file" in text
    assert watched.page.locator("#hp-rights").is_visible()
    watched.page.screenshot(path=str(ARTIFACTS / "noscript.png"))
    watched.assert_clean()
    context.close()


def test_without_webgl_the_page_says_so(playwright, deliverables):
    browser = playwright.chromium.launch(executable_path=str(CHROMIUM), headless=True,
                                         args=[*ARGS, "--disable-webgl", "--disable-3d-apis"])
    context = browser.new_context(viewport={"width": 1000, "height": 700})
    route_local_only(context)
    watched = watch(context)
    watched.page.goto((deliverables / "test-column.html").as_uri())
    message = watched.page.locator("#hp-message")
    message.wait_for(state="visible")
    assert "WebGL" in message.inner_text()
    watched.page.screenshot(path=str(ARTIFACTS / "no-webgl.png"))
    watched.assert_clean()
    browser.close()


def test_email_zip_page_opens(browser, deliverables, tmp_path):
    with zipfile.ZipFile(deliverables / "test-column-email.zip") as archive:
        assert archive.namelist() == ["test-column.html"]
        archive.extractall(tmp_path)
    context, watched = open_page(browser, (tmp_path / "test-column.html").as_uri())
    wait_ready(watched.page)
    assert model_fraction(canvas_pixels(watched.page)) > 0.05
    watched.assert_clean()
    context.close()


def test_watermark_is_drawn(browser, tmp_path):
    files = build_html(make_publication({"watermark": "PREVIEW <not> for publication"}))
    (tmp_path / "w.html").write_bytes(files["test-column.html"])
    context, watched = open_page(browser, (tmp_path / "w.html").as_uri())
    wait_ready(watched.page)
    mark = watched.page.locator("#hp-watermark")
    assert mark.is_visible() and mark.inner_text() == "PREVIEW <not> for publication"
    watched.page.screenshot(path=str(ARTIFACTS / "watermark.png"))
    watched.assert_clean()
    context.close()


@pytest.mark.slow
def test_pipeline_build_writes_both_deliverables(browser, tmp_path, small_column_ply):
    from tests.conftest import cli, write_project

    project = write_project(tmp_path / "project", small_column_ply, depth=7,
                            extra="[texture]\nenabled = false\n[pdf]\nenabled = false\n")
    result = cli("build", project, "-o", tmp_path / "out", "--quiet")
    assert result.code == 0, result.err
    out = tmp_path / "out"
    for name in ("html/index.html", "html/viewer.js", "html/model.js", "test-column.html", "test-column-email.zip"):
        assert (out / name).is_file(), name
    for page_path in (out / "test-column.html", out / "html" / "index.html"):
        context, watched = open_page(browser, page_path.as_uri())
        wait_ready(watched.page)
        assert model_fraction(canvas_pixels(watched.page, f"pipeline-{page_path.stem}")) > 0.03
        watched.assert_clean()
        context.close()


def test_uncompressed_single_file_opens(browser, tmp_path):
    """html.compress_payload = false: plain base64 levels and the viewer as plain inline code."""
    files = build_html(make_publication({"compress_payload": False}))
    (tmp_path / "plain.html").write_bytes(files["test-column.html"])
    assert b'id="hp-viewer"' not in files["test-column.html"]
    context, watched = open_page(browser, (tmp_path / "plain.html").as_uri())
    wait_ready(watched.page)
    assert model_fraction(canvas_pixels(watched.page)) > 0.05
    watched.assert_clean()
    context.close()
