"""``deltacourse.explorer``: a study live in Jupyter (a control calls ``draw`` again) and precomputed in the book.

The notebook tests run every notebook as the book does, with the studies precomputed; the live mode, what
a student gets in Jupyter, is exercised here: every kind of control, moved as a student moves it.
"""

from __future__ import annotations

import io

import ipywidgets as widgets
import matplotlib.pyplot as plt
import numpy as np
import pytest

from deltacourse import explorer as ex


class Recorder:
    """A study that remembers every call and prints its arguments."""

    def __init__(self):
        self.calls = []

    def __call__(self, **values):
        self.calls.append(values)
        print(", ".join(f"{k}={v}" for k, v in sorted(values.items())))


def _controls(box) -> list[widgets.Widget]:
    return list(box.children[0].children)


def test_live_study_draws_the_start_values_once():
    draw = Recorder()
    box = ex.explorer(draw, static=False, a=ex.slider("a", [1.0, 2.0, 3.0]), kind=ex.choice("kind", ["x", "y"]))
    assert draw.calls == [{"a": 2.0, "kind": "x"}]
    assert isinstance(box.children[1], widgets.Output)
    assert [type(w).__name__ for w in _controls(box)] == ["SelectionSlider", "Dropdown"]


def test_live_controls_call_draw_with_the_value_they_show():
    draw = Recorder()
    box = ex.explorer(
        draw,
        static=False,
        a=ex.slider("a", [1.0, 2.0, 3.0], value=1.0),
        kind=ex.choice("kind", ["x", "y"], labels=["ex", "why"]),
        on=ex.toggle("on"),
    )
    slider, dropdown, toggle = _controls(box)
    slider.index = 2
    assert draw.calls[-1] == {"a": 3.0, "kind": "x", "on": False}
    dropdown.index = 1
    assert draw.calls[-1] == {"a": 3.0, "kind": "y", "on": False}
    assert dropdown.label == "why"
    toggle.index = 1
    assert draw.calls[-1] == {"a": 3.0, "kind": "y", "on": True}
    assert len(draw.calls) == 4  # the start, then one call per move


@pytest.mark.parametrize(
    "values, step, moved, cls",
    [([0.0, 0.5, 1.0], 0.01, 0.37, widgets.FloatSlider), ([10, 20, 30], 1, 17, widgets.IntSlider)],
)
def test_a_live_step_slider_moves_between_the_values(values, step, moved, cls):
    draw = Recorder()
    box = ex.explorer(draw, static=False, x=ex.slider("x", values, live_step=step))
    (control,) = _controls(box)
    assert isinstance(control, cls)
    assert (control.min, control.max, control.value) == (values[0], values[-1], values[1])
    control.value = moved
    assert draw.calls[-1] == {"x": pytest.approx(moved)}


def test_static_study_holds_every_pane_and_links_the_controls(monkeypatch):
    links, jslink = [], widgets.jslink
    monkeypatch.setattr(widgets, "jslink", lambda a, b: links.append((a, b)) or jslink(a, b))
    draw = Recorder()
    controls = {"a": ex.slider("a", [1.0, 2.0, 3.0]), "kind": ex.choice("kind", ["x", "y"], value="y")}
    box = ex.explorer(draw, static=True, **controls)
    assert len(draw.calls) == 6
    for a in (1.0, 2.0, 3.0):
        for kind in ("x", "y"):
            assert ex.pane(box, a=a, kind=kind) == f'<pre class="deltacourse-pane-text">a={a}, kind={kind}\n</pre>'
    outer = box.children[1]
    assert isinstance(outer, widgets.Stack) and outer.selected_index == 1  # a starts in the middle
    assert outer.children[0].selected_index == 1  # kind starts at "y"
    # the page's widget manager switches the panes: each control is jslink-ed to a stack's index
    slider, dropdown = _controls(box)
    linked = {(a[0].model_id, a[1], b[0].model_id, b[1]) for a, b in links}
    assert linked == {(slider.model_id, "index", outer.model_id, "selected_index")} | {
        (dropdown.model_id, "index", stack.model_id, "selected_index") for stack in outer.children
    }


def test_static_study_refuses_too_many_panes_and_can_leave_a_note():
    many = ex.slider("n", list(range(ex.MAX_PANES + 1)))
    with pytest.raises(ValueError, match="panes to precompute"):
        ex.explorer(Recorder(), static=True, n=many)
    draw = Recorder()
    box = ex.explorer(draw, static=True, precompute=False, note="<b>in Jupyter</b>", n=many)
    assert draw.calls == [] and box.children[0].value == "<b>in Jupyter</b>"


def test_render_turns_text_figures_and_html_into_one_pane():
    def draw(k):
        print(f"k = {k}")
        plt.figure()
        plt.plot([0, k])
        return "<em>done</em>"

    before = plt.get_fignums()
    html = ex.render(draw, {"k": 2})
    assert html.startswith('<pre class="deltacourse-pane-text">k = 2\n</pre><img class="deltacourse-pane-figure"')
    assert 'src="data:image/png;base64,' in html and html.endswith("<em>done</em>")
    assert plt.get_fignums() == before  # the figure is closed


def _tight(fig, dpi):
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return plt.imread(io.BytesIO(buf.getvalue()))


def _ink_box(img):
    """The first and last row and column of an image that are not background."""
    ink = np.any(img[:, :, :3] < 1.0, axis=2)
    rows, cols = np.flatnonzero(ink.any(axis=1)), np.flatnonzero(ink.any(axis=0))
    return rows[0], rows[-1], cols[0], cols[-1]


def _ink(img):
    """The part of an image that is not background."""
    r0, r1, c0, c1 = _ink_box(img)
    return img[r0 : r1 + 1, c0 : c1 + 1]


def _border(img):
    """The blank rows and columns above, below, left and right of what an image shows."""
    r0, r1, c0, c1 = _ink_box(img)
    return np.array([r0, img.shape[0] - 1 - r1, c0, img.shape[1] - 1 - c1])


def _figures():
    fig, ax = plt.subplots(figsize=(4.8, 3.6))  # no layout: the x label sits on the figure's lower edge
    ax.plot([0, 1], [0, 2e4])
    ax.set(xlabel="x [m]", ylabel="y", title="label at the edge")
    yield "label at the edge", fig, False
    fig, ax = plt.subplots(figsize=(4, 3))  # a legend beside the axes, out of the figure
    ax.plot([0, 1], label="legend")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
    yield "legend outside", fig, False
    fig, axs = plt.subplots(1, 2, figsize=(6, 3))  # equal aspect, axes switched off: their frames count
    for ax in axs:
        ax.plot([0, 0.2], [0, 0.1], "k")
        ax.set(xlim=(-1, 1), ylim=(-1, 1), aspect="equal")
        ax.axis("off")
    fig.tight_layout()
    yield "axes off", fig, False
    fig, ax = plt.subplots(figsize=(3, 2))  # text far beyond the wider canvas: savefig's own box
    ax.plot([0, 1])
    fig.text(1.6, 0.5, "far out")
    yield "far out", fig, True


@pytest.mark.parametrize("dpi", [80, 100])
def test_a_pane_figure_is_cropped_as_savefig_crops_it(dpi, monkeypatch):
    for name, fig, falls_back in _figures():
        tight = _tight(fig, dpi)
        saved, savefig = [], fig.savefig

        def recording(*args, _saved=saved, _savefig=savefig, **kw):
            _saved.append(kw.get("bbox_inches"))
            return _savefig(*args, **kw)

        monkeypatch.setattr(fig, "savefig", recording)
        png = plt.imread(io.BytesIO(ex._png(fig, dpi)))
        assert [b == "tight" for b in saved] == [falls_back], name  # one draw: savefig's tight box only if far out
        assert abs(png.shape[0] - tight.shape[0]) <= 3 and abs(png.shape[1] - tight.shape[1]) <= 3, name
        if name != "axes off" and not falls_back:  # the blank border is the pad (the frames of axes off count)
            assert np.all(np.abs(_border(png) - plt.rcParams["savefig.pad_inches"] * dpi) <= 1), name
        a, b = _ink(png), _ink(tight)  # the same drawing, up to a shift by part of a pixel
        rows, cols = min(a.shape[0], b.shape[0]) - 1, min(a.shape[1], b.shape[1]) - 1
        assert abs(a.shape[0] - b.shape[0]) <= 1 and abs(a.shape[1] - b.shape[1]) <= 1, name
        shifted = [a[i : i + rows, j : j + cols] - b[:rows, :cols] for i in (0, 1) for j in (0, 1)]
        assert min(np.abs(d).mean() for d in shifted) < 0.02, name
        plt.close(fig)
