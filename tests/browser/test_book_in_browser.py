"""The built book in a real headless Chromium, opened from disk with no network.

Run after ``make book`` (``make browser-test`` does both and installs Debian's chromium if it is
missing). Every chapter page must load without a single failed or outside request, show typeset
math and the widgets' static views, and have each meshcat scene present with its animation moving.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

import pytest

playwright = pytest.importorskip("playwright.sync_api")

ROOT = Path(__file__).resolve().parents[2]
HTML = Path(os.environ.get("DELTACOURSE_BOOK_HTML", ROOT / "_build" / "html"))
PAGES = sorted((HTML / "notebooks").glob("*.html"))
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
    "--use-angle=swiftshader",
]

pytestmark = [
    pytest.mark.skipif(not PAGES, reason="the book is not built (make book)"),
    pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine (make browser-test installs it)"),
]


@pytest.fixture(scope="module")
def browser():
    with playwright.sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=ARGS, viewport={"width": 1200, "height": 900}
        )
        yield context
        context.close()


def test_every_chapter_is_built():
    names = {p.stem for p in PAGES}
    for n in range(8):
        assert any(name.startswith(f"0{n}_") for name in names), f"chapter {n} missing from the build"


@pytest.mark.parametrize("page", PAGES, ids=[p.stem for p in PAGES])
def test_page_offline(browser, page):
    failed, outside = [], []
    tab = browser.new_page()

    def on_request(route):
        url = route.request.url
        if url.startswith(("file:", "data:", "blob:", "about:")):
            route.continue_()
        else:
            outside.append(url)
            route.abort()

    tab.route("**/*", on_request)
    tab.on("requestfailed", lambda r: failed.append(f"{r.url} ({r.failure})"))
    tab.goto(page.as_uri(), wait_until="load")
    source = page.read_text()

    # math: MathJax typesets every \( \) and \[ \] into mjx-container elements
    if "\\(" in source or "\\[" in source or 'class="math' in source:
        tab.wait_for_function("document.querySelectorAll('mjx-container').length > 0", timeout=30000)
        assert tab.evaluate("document.querySelectorAll('mjx-container').length") > 0

    # widgets: their static views, drawn by the vendored HTML manager
    if "application/vnd.jupyter.widget-view+json" in source:
        tab.wait_for_function("document.querySelectorAll('.jupyter-widgets').length > 0", timeout=30000)

    # meshcat scenes: the iframe, its canvas, every command replayed, and the picture changing
    frames = tab.query_selector_all("iframe.deltacourse-meshcat")
    assert len(frames) == source.count('class="deltacourse-meshcat"')
    for element in frames:
        element.scroll_into_view_if_needed()
        frame = element.content_frame()
        frame.wait_for_selector("#meshcat-pane[data-meshcat-ready] canvas", timeout=30000)
        if int(element.get_attribute("data-meshcat-frames") or 0) < 2:
            continue  # a static pose
        # screenshots back to back for a few seconds: a loop may hold its last pose for most of
        # its period, so a few samples at fixed pauses can all land in the hold
        first, moved, deadline = element.screenshot(), False, time.monotonic() + 6.0
        while not moved and time.monotonic() < deadline:
            tab.wait_for_timeout(37)
            moved = element.screenshot() != first
        assert moved, f"{page.name}: a meshcat animation does not move"

    tab.close()
    assert not outside, f"{page.name} asked the network for: {outside}"
    assert not failed, f"{page.name}: failed requests: {failed}"
