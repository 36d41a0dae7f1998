"""What a reader sees on a built page, measured in headless Chromium (used by the browser test
and by ``tools/minibook.py``).

* :func:`page_height` -- the page's height in CSS pixels at the book's reading window (1280 × 900);
* :func:`set_scene_aside` -- a meshcat scene that has been checked stops drawing;
* :func:`controls` / :func:`exercise_controls` -- every slider, drop-down, toggle and checkbox of the
  page's widgets, moved one after the other; for each, what the widget box around it showed before
  and after.
"""

from __future__ import annotations

from dataclasses import dataclass

WINDOW = {"width": 1280, "height": 900}
MAX_SCREENS = 12
MAX_HEIGHT = MAX_SCREENS * WINDOW["height"]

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

#: what a widget box shows: the visible text and pictures below it, without the controls' own labels
SHOWN = """box => {
  const parts = [];
  for (const el of box.querySelectorAll('.widget-html-content, .jp-OutputArea-output, img, pre')) {
    if (el.offsetParent === null || el.closest('.widget-hbox.deltacourse-controls')) continue;
    if (el.tagName === 'IMG') parts.push('img:' + el.src.length + ':' + el.src.slice(-64));
    else parts.push(el.innerText);
  }
  return parts.join('\\n');
}"""

#: the top-level widget boxes of the page (a box inside another is moved with its parent)
BOXES = """() => Array.from(document.querySelectorAll('.jupyter-widgets.widget-container'))
  .filter(b => !b.parentElement.closest('.jupyter-widgets.widget-container'))"""


@dataclass(frozen=True)
class Move:
    """One control moved: which (kind, label), what its widget box showed before and after."""

    box: int
    kind: str
    label: str
    before: str
    after: str
    value: str

    @property
    def changed(self) -> bool:
        return self.before != self.after


def page_height(tab) -> int:
    """Height of the loaded page in CSS pixels."""
    return int(tab.evaluate("Math.max(document.documentElement.scrollHeight, document.body.scrollHeight)"))


def wait_for_widgets(tab, timeout: float = 30000) -> None:
    """Wait until the widgets' manager has drawn every widget view of the page."""
    if tab.evaluate("document.querySelectorAll('script[type=\"application/vnd.jupyter.widget-view+json\"]').length"):
        tab.wait_for_function("document.querySelectorAll('.jupyter-widgets').length > 0", timeout=timeout)
        tab.wait_for_timeout(300)


def set_scene_aside(frame) -> None:
    """Replace a checked meshcat scene by an empty box of its size: its WebGL, drawn in software, would
    otherwise take the cores from the checks after it (moving a control on a page with two playing scenes
    takes seconds)."""
    frame.evaluate(
        "e => { const d = document.createElement('div'); d.className = e.className;"
        " d.style.height = e.offsetHeight + 'px'; e.replaceWith(d); }"
    )


def _label(control) -> str:
    text = control.evaluate("c => (c.querySelector('.widget-label') || {}).innerText || ''")
    return text.replace("\xa0", " ").strip()


def _readout(control, kind: str) -> str:
    """What the control shows as its value (the widgets write spaces as no-break spaces)."""
    return _shown_value(control, kind).replace("\xa0", " ")


def _shown_value(control, kind: str) -> str:
    if kind == "slider":
        return control.evaluate("c => (c.querySelector('.widget-readout') || {}).innerText || ''").strip()
    if kind == "dropdown":
        return control.evaluate("c => c.querySelector('select').selectedOptions[0].innerText")
    if kind == "toggle":
        return control.evaluate("c => (c.querySelector('.mod-active') || {}).innerText || ''").strip()
    return str(control.evaluate("c => c.querySelector('input').checked"))


def _move(tab, control, kind: str) -> None:
    if kind == "slider":
        handle = control.query_selector(".noUi-handle")
        handle.focus()
        at_end = handle.get_attribute("aria-valuenow") == handle.get_attribute("aria-valuemax")
        tab.keyboard.press("Home" if at_end else "ArrowRight")
    elif kind == "dropdown":
        select = control.query_selector("select")
        n = select.evaluate("s => s.options.length")
        i = select.evaluate("s => s.selectedIndex")
        select.select_option(index=(i + 1) % n)
    elif kind == "toggle":
        buttons = control.query_selector_all("button")
        active = [k for k, b in enumerate(buttons) if "mod-active" in (b.get_attribute("class") or "")]
        buttons[((active[0] if active else -1) + 1) % len(buttons)].click()
    else:
        control.query_selector("input").click()
    tab.wait_for_timeout(80)


KINDS = {
    "slider": ".widget-slider",
    "dropdown": ".widget-dropdown",
    "toggle": ".widget-toggle-buttons",
    "checkbox": ".widget-checkbox",
}


def move_every_control(tab) -> list[Move]:
    """Move each control of each widget box once and record what the box showed before and after."""
    moves = []
    for b, box in enumerate(tab.evaluate_handle(BOXES).get_properties().values()):
        box = box.as_element()
        if box is None:
            continue
        box.scroll_into_view_if_needed()
        for kind, selector in KINDS.items():
            for control in box.query_selector_all(selector):
                before = box.evaluate(SHOWN)
                _move(tab, control, kind)
                moves.append(Move(b, kind, _label(control), before, box.evaluate(SHOWN), _readout(control, kind)))
    return moves


def set_control(tab, explorer: int, label: str, value_label: str) -> str:
    """Set the control called ``label`` of the page's explorer number ``explorer`` (counted from 0)
    to the option shown as ``value_label``; return what the explorer shows then."""
    box = tab.query_selector_all(".deltacourse-explorer")[explorer]
    box.scroll_into_view_if_needed()
    for kind, selector in KINDS.items():
        for control in box.query_selector_all(selector):
            if _label(control) != label:
                continue
            for _ in range(400):
                if _readout(control, kind) == value_label:
                    return box.evaluate(SHOWN)
                _move(tab, control, kind)
            raise ValueError(f"{label!r} never shows {value_label!r}")
    raise ValueError(f"no control {label!r} in explorer {explorer}")
