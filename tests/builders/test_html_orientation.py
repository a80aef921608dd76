"""The page's "which way is up" controls in real headless Chromium: keyboard-operated quarter turns
that re-orient the model and show the ``up_axis`` line for publisher.toml."""

from __future__ import annotations

import numpy as np
import pytest

from publisher.builders.html import build_html
from tests.builders.browser import (
    ARTIFACTS,
    canvas_pixels,
    changed_fraction,
    open_page,
    settle,
    state,
    wait_ready,
    write_files,
)

pytestmark = pytest.mark.browser

_UNIT = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1), "-x": (-1, 0, 0), "-y": (0, -1, 0), "-z": (0, 0, -1)}


@pytest.fixture(scope="module")
def page(browser, publication, tmp_path_factory):
    out = write_files(build_html(publication), tmp_path_factory.mktemp("html-orient"))
    context, watched = open_page(browser, (out / "test-column.html").as_uri())
    wait_ready(watched.page)
    yield watched.page
    watched.assert_clean()
    context.close()


def shown_line(page) -> str:
    return page.locator("#hp-up-line").inner_text()


def press(page, button: str) -> None:
    """Operate a control from the keyboard: focus it, press Enter."""
    page.locator(button).focus()
    page.keyboard.press("Enter")
    settle(page)


def up_on_screen(page, axis: str) -> list[float]:
    """Where the scan's ``axis`` points in the world after the model's turn (a unit vector)."""
    return page.evaluate("""(v) => { const p = window.heritageViewer.pivot;
        const zero = p.position.clone().set(0, 0, 0);
        return p.localToWorld(zero.clone().set(...v))
            .sub(p.localToWorld(zero.clone())).toArray(); }""", list(_UNIT[axis]))


def test_controls_have_names_and_start_as_published(page):
    assert page.get_by_role("button", name="Tilt 90° about the screen's horizontal axis").count() == 1
    assert page.get_by_role("button", name="Roll 90° about the view axis").count() == 1
    assert shown_line(page) == 'up_axis = "z"'
    assert "As published" in page.locator("#hp-orient-status").inner_text()


def test_turns_show_the_axis_that_is_now_up(page):
    before = canvas_pixels(page, "orient-before")
    press(page, "#hp-tilt")
    line = shown_line(page)
    axis = line.split('"')[1]
    assert axis in ("x", "y", "-x", "-y"), line              # the model lies on its side now
    assert state(page)["upAxis"] == axis
    assert np.allclose(up_on_screen(page, axis), [0, 0, 1], atol=1e-6)   # that scan axis points up
    assert "publisher.toml" in page.locator("#hp-orient-status").inner_text()
    page.screenshot(path=str(ARTIFACTS / "orient-tilted-page.png"))
    after = canvas_pixels(page, "orient-tilted")
    assert changed_fraction(before, after) > 0.02
    press(page, "#hp-roll")
    rolled = shown_line(page).split('"')[1]
    assert rolled not in (axis, "z") and np.allclose(up_on_screen(page, rolled), [0, 0, 1], atol=1e-6)
    for _ in range(3):                                       # four rolls make a full turn
        press(page, "#hp-roll")
    assert shown_line(page) == line
    press(page, "#hp-orient-reset")
    assert shown_line(page) == 'up_axis = "z"'
    assert changed_fraction(before, canvas_pixels(page)) < 0.01
