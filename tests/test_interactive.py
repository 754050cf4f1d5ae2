"""The interactive page in a real headless browser (Debian's Chromium, driven by Playwright):
it loads with no console error, renders a non-blank WebGL canvas, and the menu switches to a
reconstruction coloured by its error. Screenshots are saved beside the page.

Chromium comes from the system packages (``apt-get install chromium``; ``.ci/run`` installs
it); without it the test is skipped with that instruction.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from browser import headless_page, needs_chromium

from shaperep.harness.interactive import interactive_page
from shaperep.harness.request import RunRequest
from shaperep.harness.run import solve


@pytest.fixture(scope="module")
def page_file(tmp_path_factory, sphere3):
    folder = tmp_path_factory.mktemp("page")
    panels = []
    for method in ("lbo", "graph-laplacian"):
        basis = solve(RunRequest.create("procedural:bumpy-sphere:3", method, 30), sphere3)
        basis.save(folder / f"{method}.npz")
        panels.append({"method": method, "basis": str(folder / f"{method}.npz"),
                       "projection": "metric"})
    out = folder / "page.html"
    interactive_page(sphere3, panels, 30, "area", {"lbo": "LBO"}, out)
    return out


def test_page_is_self_contained(page_file):
    html = page_file.read_text()
    assert "<script" in html and "Plotly.newPlot" in html
    assert not re.search(r"<script[^>]*\bsrc=", html)  # plotly.js inlined: works offline


def coloured_fraction(png) -> float:
    import matplotlib.pyplot as plt

    image = plt.imread(png)[..., :3]
    return float((image.max(axis=2) - image.min(axis=2) > 0.2).mean())


def drawn_fraction(png) -> float:
    import matplotlib.pyplot as plt

    image = plt.imread(png)[..., :3]
    return float((np.abs(image - 1.0).sum(axis=2) > 0.1).mean())


@pytest.mark.slow  # (full tier: docs/performance.md, test tiers)
@needs_chromium
def test_page_renders_in_headless_chromium(page_file):
    with headless_page(page_file, 1000, 750) as (page, errors):
        page.wait_for_selector("#shaperep-mesh canvas", timeout=60000)
        page.wait_for_timeout(1000)
        original = page_file.with_name("original.png")
        page.screenshot(path=str(original))
        page.locator(".updatemenu-header-group").first.click()
        page.locator(".updatemenu-item-text", has_text="LBO").first.click()
        page.wait_for_timeout(1000)
        lbo = page_file.with_name("lbo.png")
        page.screenshot(path=str(lbo))
        title = page.locator(".gtitle").first.text_content()
    assert errors == []
    assert drawn_fraction(original) > 0.05  # the grey mesh fills part of the canvas
    assert coloured_fraction(original) < 0.01
    assert coloured_fraction(lbo) > 0.05  # now coloured by the per-vertex error
    assert "LBO, k = 30, area =" in title
