"""The built book in a real headless Chromium, opened from disk with no network.

Run after ``make book`` (``make browser-test`` installs Debian's chromium if it is missing). Every
page must load without a single failed or outside request, show typeset math and the widgets' static
views, have each meshcat scene present with its animation moving, be no taller than 12 screens at
1280 × 900, and every control on it (slider, drop-down, toggle, checkbox) must change what its widget
shows when moved; for one study per chapter, what it shows must equal what the package computes.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from pathlib import Path

import pytest

playwright = pytest.importorskip("playwright.sync_api")

import pages as pg  # noqa: E402  (tests/browser/pages.py)

ROOT = Path(__file__).resolve().parents[2]
HTML = Path(os.environ.get("DELTACOURSE_BOOK_HTML", ROOT / "_build" / "html"))
PAGES = sorted((HTML / "notebooks").glob("*.html"))
PROSE_PAGES = sorted((HTML / "book").glob("*.html"))
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
ARGS = pg.ARGS

pytestmark = [
    pytest.mark.skipif(not PAGES, reason="the book is not built (make book)"),
    pytest.mark.skipif(CHROMIUM is None, reason="no chromium on this machine (make browser-test installs it)"),
]


@pytest.fixture(scope="module")
def browser():
    with playwright.sync_playwright() as p, tempfile.TemporaryDirectory() as profile:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=CHROMIUM, headless=True, args=ARGS, viewport=pg.WINDOW
        )
        yield context
        context.close()


def test_every_chapter_is_built():
    names = {p.stem for p in PAGES}
    for n in range(8):
        assert any(name.startswith(f"0{n}_") for name in names), f"chapter {n} missing from the build"


@pytest.mark.parametrize("page", PAGES + PROSE_PAGES, ids=[p.stem for p in PAGES + PROSE_PAGES])
def test_page(browser, page):
    """One load of the page: offline, math, widgets, meshcat, at most 12 screens, every control alive."""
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

    # the page is no taller than 12 screens (measured once everything is drawn)
    pg.wait_for_widgets(tab)
    height = pg.page_height(tab)

    # meshcat scenes: the iframe, its canvas, every command replayed, and the picture changing
    frames = tab.query_selector_all("iframe.deltacourse-meshcat")
    assert len(frames) == source.count('class="deltacourse-meshcat"')
    for element in frames:
        element.scroll_into_view_if_needed()
        frame = element.content_frame()
        frame.wait_for_selector("#meshcat-pane[data-meshcat-ready] canvas", timeout=30000)
        if int(element.get_attribute("data-meshcat-frames") or 0) >= 2:  # an animation, not a static pose
            # screenshots back to back for a few seconds: a loop may hold its last pose for most of
            # its period, so a few samples at fixed pauses can all land in the hold
            first, moved, deadline = element.screenshot(), False, time.monotonic() + 6.0
            while not moved and time.monotonic() < deadline:
                tab.wait_for_timeout(37)
                moved = element.screenshot() != first
            assert moved, f"{page.name}: a meshcat animation does not move"
        pg.set_scene_aside(element)
    # every slider, drop-down, toggle and checkbox changes what its widget shows
    moves = pg.move_every_control(tab) if "application/vnd.jupyter.widget-view+json" in source else []
    # one study per chapter, set as a reader would set it, shows what the package computes (in the same load:
    # a page with 3-D scenes takes seconds to open)
    study, shown = STUDIES.get(page.stem), ""
    for label, option in study[1].items() if study else ():
        shown = pg.set_control(tab, study[0], label, option)
    tab.close()
    assert not outside, f"{page.name} asked the network for: {outside}"
    assert not failed, f"{page.name}: failed requests: {failed}"
    assert height <= pg.MAX_HEIGHT, (
        f"{page.name} is {height} px tall, {height / pg.WINDOW['height']:.1f} screens (at most {pg.MAX_SCREENS})"
    )
    dead = [f"widget {m.box}: {m.kind} {m.label!r} -> {m.value!r}" for m in moves if not m.changed]
    assert not dead, f"{page.name}: moving these changes nothing: {dead}"
    for line in study[2]() if study else ():
        assert line in shown, f"{page.name}: expected {line!r} for {study[1]}, the page shows {shown!r}"


# ---------------------------------------------------------------- what a study shows is the package's
def _robot():
    import deltacourse as dc

    return dc.DeltaRobot()


def _ch1_pose(t1, t2):
    import numpy as np

    p = _robot().fk(np.deg2rad([t1, t2, 20.0]))
    return [f"P = ({p[0]:+.4f}, {p[1]:+.4f}, {p[2]:+.4f}) m"]


def _ch2_conditioning(x, y, z):
    robot = _robot()
    m = robot.singularity_measures(robot.ik([x, y, z]))
    return [f"cond(J) = {m['cond']:.2f}", f"det A = {m['det_a']:+.4f}", f"det B = {m['det_b']:+.4f}"]


def _ch3_payload(payload, a):
    import numpy as np

    import deltacourse as dc

    rob = dc.DeltaRobot(payload=payload)
    th = rob.ik([0.0, 0.0, -0.39465])
    tau = rob.inverse_dynamics(th, np.zeros(3), np.linalg.solve(rob.jacobian(th), np.asarray(a, float)))
    return ["tau = (" + ", ".join(f"{t:+.2f}" for t in tau) + ") N m"]


def _ch4_moved_rectangle(x):
    from deltacourse import examples
    from deltacourse import planning as pl
    from deltacourse.reproduce import GA_PARAMETERS

    s, g, (_, disc), b = examples.planning(2)
    obs = [pl.Rectangle((x - 0.025, -0.015), (x + 0.025, 0.015)), disc]
    ga = pl.ga(s, g, obs, b, seed=0, straighten=False, **GA_PARAMETERS[2])
    return [f"thesis GA, x = {x:.3f} m: length {ga.length:.5f} m (exact {pl.shortest_path(s, g, obs, b).length:.5f} m)"]


def _ch5_phase_plane(path, tau_max):
    from deltacourse import examples
    from deltacourse import trajectory as tr

    robot = _robot()
    jp = {"spiral": examples.spiral_path, "helix": examples.path2}[path](robot).joint_path(robot)
    return [f"phase-plane time {tr.phase_plane(robot, jp, n=100, tau_max=tau_max).total_time:.4f} s"]


def _ch6_weights(example, w_len):
    import deltacourse as dc
    from deltacourse import examples
    from deltacourse import sppto as sp

    sol = sp.sppto(dc.DeltaRobot(), *examples.sppto(example), n=10, weight_length=w_len)
    return [f"length {sol.length:.5f} m, time {sol.total_time:.5f} s, Φ = {sol.cost:.5f}"]


def _ch8_planner(example):
    from deltacourse import examples
    from deltacourse import planning as pl
    from deltacourse.reproduce import GA_PARAMETERS

    res = pl.ga(*examples.planning(example), seed=0, straighten=False, **GA_PARAMETERS[example])
    return [f"Example {example}, thesis GA: ℓ = {res.length:.6f} m"]


#: page -> (explorer on the page, {control label: option shown}, what the package says it must show)
STUDIES = {
    "01_2_model_and_poses": (0, {"θ₁ [deg]": "60", "θ₂ [deg]": "-20"}, lambda: _ch1_pose(60.0, -20.0)),
    "02_3_workspace_and_conditioning": (
        0,
        {"z [m]": "-0.45", "point (x, y) [m]": "(+0.10, +0.00)"},
        lambda: _ch2_conditioning(0.10, 0.0, -0.45),
    ),
    "03_2_using_the_model": (
        0,
        {"payload [kg]": "1.5", "plate acceleration": "10 g along +x"},
        lambda: _ch3_payload(1.5, (10 * 9.81, 0.0, 0.0)),
    ),
    "04_5_constraints_and_robot": (
        0,
        {"method": "thesis GA", "rectangle's centre x [m]": "0.025"},
        lambda: _ch4_moved_rectangle(0.025),
    ),
    "05_2_phase_plane": (0, {"path": "helix", "τ_max [N m]": "22"}, lambda: _ch5_phase_plane("helix", 22.0)),
    "06_5_weights": (0, {"example": "Example 2 (disc)", "w_len": "2"}, lambda: _ch6_weights(2, 2.0)),
    "08_summary": (0, {"example": "Example 2", "planner": "thesis GA"}, lambda: _ch8_planner(2)),
}
