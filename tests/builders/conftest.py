"""Fixtures for the builder tests (the test object itself is in objects.py)."""

from __future__ import annotations

import pytest

from publisher.publication import Publication
from tests.builders.browser import ARGS, CHROMIUM, require_chromium
from tests.builders.objects import make_publication


def pytest_configure(config):
    config.addinivalue_line("markers", "browser: drives real headless Chromium (Debian's, via Playwright)")


@pytest.fixture(scope="session")
def publication() -> Publication:
    """The three-box test object with three levels (full, d25, d2 textured), segments with tricky names."""
    return make_publication()


@pytest.fixture(scope="session")
def playwright():
    """One Playwright for the whole session (its sync API cannot run twice at once), shared by the
    page tests of every module."""
    require_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        yield p


@pytest.fixture(scope="session")
def browser(playwright):
    """Debian's chromium with the flags of WEB.md (Playwright gives each launch a fresh profile)."""
    instance = playwright.chromium.launch(executable_path=str(CHROMIUM), args=ARGS, headless=True)
    yield instance
    instance.close()
