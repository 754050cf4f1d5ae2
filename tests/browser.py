"""Headless Chromium for the page tests (tests/test_interactive.py, tests/test_benchmark.py):
Debian's ``chromium`` driven by Playwright, software GL, the page's console errors collected."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
needs_chromium = pytest.mark.skipif(CHROMIUM is None,
                                    reason="no Chromium: apt-get install chromium")


@contextmanager
def headless_page(page_file: Path, width: int, height: int) -> Iterator[tuple[object, list]]:
    """(page, errors): ``page_file`` opened in headless Chromium at width × height; ``errors``
    collects the console errors and uncaught exceptions until the browser closes."""
    playwright = pytest.importorskip("playwright.sync_api")
    errors: list[str] = []
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(page_file.as_uri())
            yield page, errors
        finally:
            browser.close()
