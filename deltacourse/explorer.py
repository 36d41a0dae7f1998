"""Interactive studies that work in Jupyter *and* in the static HTML book.

A study is a function ``draw(**values)`` that draws with matplotlib and/or prints text, plus one
control per argument. :func:`explorer` shows it in one of two ways:

* **live** (in Jupyter, the default): ordinary ipywidgets; moving a control calls ``draw`` again.
* **static** (when the book is built: ``DELTACOURSE_STATIC_WIDGETS=1``, set by ``make book``): every
  combination of the controls' values is drawn once, at build time, into a pane; the panes sit in
  nested :class:`ipywidgets.Stack` widgets whose ``selected_index`` is ``jslink``-ed to the controls.
  The page's widget manager switches the panes in the browser with no kernel, so each position of
  a control shows what the package computed for that value.

Controls are :func:`slider` (a number from a list of values), :func:`choice` (a drop-down of
options) and :func:`toggle` (two or more buttons, e.g. off/on). In live mode a slider moves
continuously between its first and last value in steps of ``live_step`` when one is given.

Examples
--------
>>> def draw(a, kind):
...     print(f"a = {a:g}, kind = {kind}")
>>> box = explorer(draw, a=slider("a", [1.0, 2.0, 3.0], value=2.0), kind=choice("kind", ["x", "y"]),
...                static=True)
>>> [type(w).__name__ for w in box.children[0].children]
['SelectionSlider', 'Dropdown']
>>> pane(box, a=3.0, kind="y")
'<pre class="deltacourse-pane-text">a = 3, kind = y\\n</pre>'
"""

from __future__ import annotations

import base64
import contextlib
import html
import io
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import ipywidgets as widgets
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.transforms import Bbox

from ._checks import count, function, instance, mapping, number, positive, shown, work

STATIC_ENV = "DELTACOURSE_STATIC_WIDGETS"
MAX_PANES = 200
#: the most values of one control (a slider has fewer pixels than that)
MAX_VALUES = 1001
#: inches of canvas drawn around a pane's figure, for what sticks out of it (:func:`_png`)
MARGIN = 1.0


@dataclass(frozen=True)
class Control:
    """One control of a study: its label, the values it offers and the one it starts at.

    ``kind`` is ``"slider"``, ``"choice"`` or ``"toggle"``; ``labels`` are what the control shows for
    each value; ``live_step`` (sliders only) lets the live slider move continuously.
    """

    kind: str
    description: str
    values: tuple
    labels: tuple[str, ...]
    value: Any
    live_step: float | None = None

    @property
    def index(self) -> int:
        """Position of the starting value in :attr:`values`."""
        return _index_of(self.values, self.value)


def _index_of(values: Sequence, value: Any) -> int:
    for i, v in enumerate(values):
        if v == value or (isinstance(v, float) and isinstance(value, (int, float)) and np.isclose(v, value)):
            return i
    raise ValueError(f"{value!r} is not one of the control's values {list(values)}")


def _label(v: Any, fmt: str | None) -> str:
    if fmt is not None:
        return format(v, fmt)
    return f"{v:g}" if isinstance(v, (float, np.floating)) else str(v)


def slider(
    description: str,
    values: Sequence[float],
    value: float | None = None,
    *,
    fmt: str | None = None,
    live_step: float | None = None,
) -> Control:
    """A slider over ``values`` (numbers, increasing), starting at ``value`` (default: the middle).

    >>> slider("z [m]", [-0.5, -0.4, -0.3]).value
    -0.4
    """
    vals = tuple(_values(values, "values"))
    vals = tuple(float(number(v, "every value of a slider")) if not _is_int(v) else int(v) for v in vals)
    count(len(vals), "the number of a slider's values", 2, MAX_VALUES, "a slider shows no more")
    if any(b <= a for a, b in zip(vals, vals[1:])):
        raise ValueError(f"a slider needs at least two increasing values, got {shown(list(vals))}")
    if live_step is not None:
        live_step = positive(live_step, "live_step")
        if live_step > vals[-1] - vals[0]:
            raise ValueError(f"live_step {live_step:g} is larger than the slider's range {vals[-1] - vals[0]:g}")
    start = vals[len(vals) // 2] if value is None else vals[_index_of(vals, value)]
    return Control("slider", description, vals, tuple(_label(v, fmt) for v in vals), start, live_step)


def _values(values: Any, name: str) -> tuple:
    """The values of a control as a tuple: any iterable but a string."""
    try:
        if isinstance(values, (str, bytes)):
            raise TypeError
        return tuple(values)
    except TypeError:
        raise ValueError(f"{name} must be a sequence, got {shown(values)}") from None


def _is_int(v: Any) -> bool:
    """A Python or NumPy integer (not a bool): an IntSlider's value."""
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def choice(
    description: str, options: Sequence[Any], value: Any = None, *, labels: Sequence[str] | None = None
) -> Control:
    """A drop-down of ``options`` (shown as ``labels`` if given), starting at ``value`` (default: first).

    >>> choice("path", ["spiral", "helix"]).value
    'spiral'
    """
    opts = _values(options, "options")
    labs = tuple(labels) if labels is not None else tuple(_label(o, None) for o in opts)
    if len(labs) != len(opts) or not opts:
        raise ValueError("a choice needs options and as many labels")
    count(len(opts), "the number of a choice's options", 1, MAX_VALUES, "a menu shows no more")
    start = opts[0] if value is None else opts[_index_of(opts, value)]
    return Control("choice", description, opts, labs, start)


def toggle(
    description: str, options: Sequence[Any] = (False, True), value: Any = None, *, labels: Sequence[str] | None = None
) -> Control:
    """Buttons of which one is pressed, e.g. ``toggle("3-D model")`` for off/on.

    >>> toggle("3-D model").labels
    ('off', 'on')
    """
    opts = tuple(options)
    if labels is None:
        labels = ("off", "on") if opts == (False, True) else tuple(_label(o, None) for o in opts)
    c = choice(description, opts, value, labels=labels)
    return Control("toggle", c.description, c.values, c.labels, c.value)


def is_static() -> bool:
    """True while the book is built (``DELTACOURSE_STATIC_WIDGETS`` set to anything but 0 or empty)."""
    return os.environ.get(STATIC_ENV, "") not in ("", "0")


def render(draw: Callable[..., Any], values: dict[str, Any], dpi: int = 80) -> str:
    """Call ``draw(**values)`` and return what it printed and drew as one piece of HTML.

    Printed text becomes a ``<pre>``; every open matplotlib figure becomes an embedded PNG (and is
    closed); a string that ``draw`` returns is taken as HTML and appended.
    """
    function(draw, "draw", "draw(**values)")
    values = mapping(values, "values")
    out = io.StringIO()
    before = set(plt.get_fignums())
    with contextlib.redirect_stdout(out), plt.ioff(), _closing_on_error(before):
        returned = draw(**values)
    parts = []
    if out.getvalue():
        parts.append(f'<pre class="deltacourse-pane-text">{html.escape(out.getvalue())}</pre>')
    for num in plt.get_fignums():
        if num in before:
            continue
        fig = plt.figure(num)
        data = base64.b64encode(_png(fig, dpi)).decode("ascii")
        plt.close(fig)
        parts.append(f'<img class="deltacourse-pane-figure" alt="figure" src="data:image/png;base64,{data}"/>')
    if isinstance(returned, str):
        parts.append(returned)
    return "".join(parts)


@contextlib.contextmanager
def _closing_on_error(before: set):
    """If the block raises, close the figures it opened (those not in ``before``) before the error goes on."""
    try:
        yield
    except BaseException:
        for num in set(plt.get_fignums()) - before:
            plt.close(num)
        raise


def _png(fig, dpi: int) -> bytes:
    """The figure as a PNG cropped to what it shows, as ``savefig(bbox_inches="tight")`` crops it.

    ``savefig`` lays a figure out three times to find its tight box, and a study's panes are most of the
    book's build time. Here the figure is drawn once, on a canvas :data:`MARGIN` inches wider on every side
    (what sticks out of the figure is kept), and cropped by :func:`_crop_box`. Should a text or a legend
    lie beyond the margin, or the drawing reach the edge of the wider canvas, ``savefig``'s own tight box
    is used.
    """
    img = None if _sticks_out(fig) else _drawn_with_margin(fig, dpi)
    box = None if img is None else _crop_box(fig, img, dpi)
    buf = io.BytesIO()
    if box is None:
        fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    else:
        top, bottom, left, right = box
        plt.imsave(buf, img[top:bottom, left:right], format="png", dpi=dpi)
    return buf.getvalue()


def _crop_box(fig, img: np.ndarray, dpi: int) -> tuple[int, int, int, int] | None:
    """Rows and columns ``(top, bottom, left, right)`` of ``img`` (drawn by :func:`_drawn_with_margin`) to keep:
    every pixel that differs from the background, and the frames of the axes (so that a pane keeps its
    size when what it draws moves), padded by ``savefig.pad_inches``; None if the drawing reaches the edge."""
    background = np.round(255 * np.asarray(fig.get_facecolor())).astype(np.uint8).view(np.uint32)
    ink = img.view(np.uint32)[:, :, 0] != background  # one 32-bit word per RGBA pixel
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    n_rows, n_cols = ink.shape
    if not rows.size or min(rows[0], cols[0]) == 0 or rows[-1] == n_rows - 1 or cols[-1] == n_cols - 1:
        return None
    top, bottom, left, right = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    width, height = fig.get_size_inches()
    for ax in (ax for ax in fig.axes if ax.get_visible()):
        x0, y0, x1, y1 = (np.asarray(ax.get_position().extents) * [width, height, width, height] + MARGIN) * dpi
        top, bottom = min(top, n_rows - y1), max(bottom, n_rows - y0)  # image rows run downwards
        left, right = min(left, x0), max(right, x1)
    pad = plt.rcParams["savefig.pad_inches"] * dpi
    return (
        round(max(0, top - pad)),
        round(min(n_rows, bottom + pad)),
        round(max(0, left - pad)),
        round(min(n_cols, right + pad)),
    )


def _sticks_out(fig) -> bool:
    """Whether a text or a legend of the figure (what may be put anywhere) reaches past :data:`MARGIN`."""
    renderer = fig.canvas.get_renderer()
    width, height = fig.get_size_inches()
    placed = [*fig.texts, *fig.legends] + [a for ax in fig.axes for a in (*ax.texts, ax.title, ax.get_legend())]
    for artist in (a for a in placed if a is not None and a.get_visible()):
        x0, y0, x1, y1 = artist.get_window_extent(renderer).extents / fig.dpi
        if min(x0, y0) < -MARGIN or x1 > width + MARGIN or y1 > height + MARGIN:
            return True
    return False


def _drawn_with_margin(fig, dpi: int) -> np.ndarray | None:
    """The figure drawn once with :data:`MARGIN` inches of canvas around it: RGBA rows (None if the
    canvas does not tell the size of what it drew)."""
    width, height = fig.get_size_inches()
    for ax in fig.axes:
        ax.apply_aspect()  # the axes' final boxes, which the wider canvas keeps
    raw = io.BytesIO()
    box = Bbox.from_extents(-MARGIN, -MARGIN, width + MARGIN, height + MARGIN)
    fig.savefig(raw, format="rgba", dpi=dpi, bbox_inches=box)
    renderer = getattr(fig.canvas, "renderer", None)  # the canvas keeps the renderer it drew with
    shape = np.asarray(renderer.buffer_rgba()).shape if renderer is not None else ()
    return np.frombuffer(raw.getbuffer(), np.uint8).reshape(shape) if np.prod(shape) == raw.tell() else None


def _control_widget(c: Control, static: bool) -> widgets.Widget:
    style = {"description_width": "initial"}
    layout = widgets.Layout(width="420px") if c.kind == "slider" else widgets.Layout(width="auto")
    if c.kind == "slider" and not static and c.live_step is not None:
        cls = widgets.IntSlider if all(isinstance(v, int) for v in c.values) else widgets.FloatSlider
        return cls(
            value=c.value,
            min=c.values[0],
            max=c.values[-1],
            step=c.live_step,
            description=c.description,
            continuous_update=False,
            style=style,
            layout=layout,
        )
    options = list(zip(c.labels, range(len(c.values))))
    if c.kind == "slider":
        return widgets.SelectionSlider(
            options=options,
            index=c.index,
            description=c.description,
            continuous_update=True,
            style=style,
            layout=layout,
        )
    if c.kind == "toggle":
        return widgets.ToggleButtons(options=options, index=c.index, description=c.description, style=style)
    return widgets.Dropdown(options=options, index=c.index, description=c.description, style=style, layout=layout)


def _value(c: Control, w: widgets.Widget) -> Any:
    if isinstance(w, (widgets.FloatSlider, widgets.IntSlider)):
        return w.value
    return c.values[w.index]


def _stack(draw, names, controls, ws, fixed, dpi, progress) -> widgets.Widget:
    """Nested stacks: level k switches on control k; the leaves are the drawn panes."""
    name = names[0]
    children = []
    for v in controls[name].values:
        values = {**fixed, name: v}
        if len(names) == 1:
            children.append(widgets.HTML(render(draw, values, dpi), layout=widgets.Layout(width="100%")))
            progress()
        else:
            children.append(_stack(draw, names[1:], controls, ws, values, dpi, progress))
    stack = widgets.Stack(children=children, selected_index=controls[name].index)
    widgets.jslink((ws[name], "index"), (stack, "selected_index"))
    return stack


def explorer(
    draw: Callable[..., Any],
    *,
    static: bool | None = None,
    dpi: int = 80,
    precompute: bool = True,
    note: str = "",
    **controls: Control,
) -> widgets.VBox:
    """Show the study ``draw`` with one control per keyword; live in Jupyter, precomputed in the book.

    Parameters
    ----------
    draw : callable
        ``draw(**values)``: prints and/or draws matplotlib figures (no ``plt.show()`` needed) and may
        return an HTML string.
    static : bool, optional
        Precompute every pane (default: :func:`is_static`, i.e. while the book is built).
    dpi : int
        Resolution of the precomputed figures.
    precompute : bool
        False for a study too slow or too large to precompute: the static book then shows ``note``
        (what the study does and that it runs in Jupyter) instead of controls that could not work.
    note : str
        HTML shown in the static book when ``precompute`` is False.
    **controls : Control
        One per argument of ``draw``, from :func:`slider`, :func:`choice` or :func:`toggle`.

    Returns
    -------
    ipywidgets.VBox
        ``children[0]`` holds the controls, ``children[1]`` the output (an ``Output`` widget when live,
        nested ``Stack`` widgets when static).
    """
    function(draw, "draw", "draw(**values)")
    if not controls:
        raise ValueError("explorer needs at least one control, e.g. explorer(draw, a=slider('a', [1, 2, 3]))")
    for name, c in controls.items():
        instance(c, f"the control {name}", Control, "a Control from slider(), choice() or toggle()")
    dpi = count(dpi, "dpi", 10, 600)
    static = is_static() if static is None else static
    names = list(controls)
    ws = {n: _control_widget(c, static) for n, c in controls.items()}
    bar = widgets.HBox(list(ws.values()), layout=widgets.Layout(flex_flow="row wrap"))
    bar.add_class("deltacourse-controls")
    if static and not precompute:
        box = widgets.VBox([widgets.HTML(note or "<em>This study runs live in Jupyter (make lab).</em>")])
        box.add_class("deltacourse-explorer")
        box.controls = {}
        return box
    if static:
        total = int(np.prod([len(c.values) for c in controls.values()]))
        if total > MAX_PANES:
            raise ValueError(f"{total} panes to precompute (at most {MAX_PANES}): offer fewer values")
        shown = _stack(draw, names, controls, ws, {}, dpi, lambda: None)
        box = widgets.VBox([bar, shown])
        box.add_class("deltacourse-explorer")
        box.controls = dict(controls)
        return box
    out = widgets.Output()

    def update(*_):
        values = {n: _value(controls[n], ws[n]) for n in names}
        with out:
            out.clear_output(wait=True)
            with _closing_on_error(set(plt.get_fignums())):
                draw(**values)
            plt.show()

    for w in ws.values():
        w.observe(update, names="value")
    update()
    box = widgets.VBox([bar, out])
    box.add_class("deltacourse-explorer")
    box.controls = dict(controls)
    return box


def pane(box: widgets.VBox, **values: Any) -> str:
    """The HTML of the static pane that ``box`` (from :func:`explorer`) shows for ``values``."""
    controls = getattr(box, "controls", None)
    if not controls:
        raise ValueError("pane needs a study that explorer(..., static=True) precomputed")
    unknown = sorted(set(values) - set(controls))
    if unknown:
        raise ValueError(f"the study has no control {', '.join(unknown)} (its controls: {', '.join(controls)})")
    node = box.children[1]
    for name, c in controls.items():
        node = node.children[_index_of(c.values, values.get(name, c.value))]
    return node.value


def grid(start: float, stop: float, step: float) -> list[float]:
    """Values from ``start`` to ``stop`` (both included) in steps of ``step``, rounded to the step (at most
    :data:`MAX_VALUES` of them).

    >>> grid(-0.1, 0.1, 0.05)
    [-0.1, -0.05, 0.0, 0.05, 0.1]
    """
    start, stop, step = number(start, "start"), number(stop, "stop"), positive(step, "step")
    if stop < start:
        raise ValueError(f"stop must not lie below start, got start = {start:g}, stop = {stop:g}")
    work(
        (stop - start) / step + 1,
        "the number of values (stop - start) / step + 1",
        MAX_VALUES,
        "take a larger step: a slider shows no more",
    )
    n = int(round((stop - start) / step))
    decimals = max(0, -int(np.floor(np.log10(step))) + 2)
    return [round(start + k * step, decimals) + 0.0 for k in range(n + 1)]


__all__ = ["Control", "slider", "choice", "toggle", "explorer", "render", "pane", "grid", "is_static", "STATIC_ENV"]
