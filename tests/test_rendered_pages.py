"""The book as a reader sees it.

* **Displayed code** (a code cell of a notebook that no tag hides: ``remove-input``, ``remove-cell``,
  ``hide-input``, ``hide-cell`` and the like) uses only names that displayed cells above it define, or
  Python's and IPython's built-ins: a reader who copies the code shown must be able to run it. Read from
  the notebooks themselves.
* **The course's own equation numbers**: a chapter page writes no number into an equation by hand
  (``\\tag{...}``, ``\\text{(5.6)}``); its labelled equations (MyST ``$$ ... $$ (label)``) are numbered
  chapter by chapter by the book (``book/_ext/chapter_equations.py``), and the thesis' number may stand
  beside, written ``\\text{thesis (3.5)}``.
* **What code generated** (printed text, Markdown and tables a cell displays, the panes of the
  interactive studies) shows no unformatted ``{placeholder}`` and no ``nan``; the equations of every
  chapter run (c.1), (c.2), ... without gaps, and every reference to an equation shows its number. Read
  from the built HTML book (``make book``, or ``DELTACOURSE_BOOK_HTML``); skipped for a page not built
  since its notebook last changed. ``make browser-test`` runs these after the book is built.

Every check is one test per page. ``PART_TWO`` lists, as ``"page: check"``, the pages of chapters 3 and
5-7 that do not pass a check yet; they are expected to fail (strictly: one that passes must leave the set).
"""

from __future__ import annotations

import builtins
import html
import json
import os
import re
import symtable
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
CHAPTER_PAGES = [p for p in NOTEBOOKS if re.match(r"\d\d_", p.name)]
HTML = Path(os.environ.get("DELTACOURSE_BOOK_HTML", ROOT / "_build" / "html"))

#: pages of chapters 3 and 5-7 that a later revision brings in line, as "page: check"
PART_TWO: set[str] = set()

#: names a notebook's code may use without defining them
KNOWN = set(dir(builtins)) | {"display", "get_ipython"}
#: the scopes of comprehensions, which run where they stand (a function's body runs when it is called)
IMMEDIATE = {"listcomp", "setcomp", "dictcomp", "genexpr"}


def _source(cell: dict) -> str:
    s = cell["source"]
    return "".join(s) if isinstance(s, list) else s


def _hidden(cell: dict) -> bool:
    return any(t.startswith(("remove", "hide")) for t in cell.get("metadata", {}).get("tags", []))


def _marks(page: Path, check: str) -> list:
    if f"{page.stem}: {check}" in PART_TWO:
        return [pytest.mark.xfail(strict=True, reason="a chapter page of the second revision")]
    return []


def _params(pages: list[Path], check: str) -> list:
    return [pytest.param(p, id=p.stem, marks=_marks(p, check)) for p in pages]


# ====================================================================== displayed code
def _python(src: str) -> str:
    """A cell's source as Python: IPython's magics and shell escapes turned into calls."""
    from IPython.core.inputtransformer2 import TransformerManager

    return TransformerManager().transform_cell(src)


def names_of(src: str) -> tuple[set[str], set[str], set[str]]:
    """What a cell defines at the top level, and the global names it reads: at once (its top level and its
    comprehensions) and later (in the functions it defines, which may run after other cells).

    >>> d, now, later = names_of("import numpy as np\\nx = np.ones(3)\\ndef f():\\n    return x + y\\n")
    >>> sorted(d), sorted(now), sorted(later)
    (['f', 'np', 'x'], [], ['x', 'y'])
    >>> sorted(names_of("print([a * k for a in range(3)])")[1])
    ['k', 'print', 'range']
    """
    table = symtable.symtable(_python(src), "cell", "exec")
    defined = {s.get_name() for s in table.get_symbols() if s.is_assigned() or s.is_imported() or s.is_namespace()}
    now = {s.get_name() for s in table.get_symbols() if s.is_referenced() and s.get_name() not in defined}
    later: set[str] = set()

    def walk(t, immediate: bool) -> None:
        for child in t.get_children():
            runs_now = immediate and child.get_name() in IMMEDIATE
            for s in child.get_symbols():
                if s.is_referenced() and s.is_global() and not s.is_declared_global():
                    (now if runs_now else later).add(s.get_name())
            walk(child, runs_now)

    walk(table, True)
    return defined, now - defined, later


def undefined_names(nb: dict) -> list[str]:
    """``"cell <id>: name"`` for every name displayed code uses that no displayed cell defines (before it,
    or anywhere for a name read inside a function)."""
    cells = [c for c in nb["cells"] if c["cell_type"] == "code" and not _hidden(c)]
    scans = [names_of(_source(c)) for c in cells]
    anywhere = set().union(*(d for d, _, _ in scans)) | KNOWN
    seen, missing = set(KNOWN), []
    for cell, (defined, now, later) in zip(cells, scans):
        seen |= defined
        missing += [f"cell {cell.get('id')}: {n}" for n in sorted(now - seen)]
        missing += [f"cell {cell.get('id')}: {n} (in a function)" for n in sorted(later - anywhere)]
    return missing


def _none_found(page: Path, find, what: str) -> None:
    found = find(json.loads(page.read_text()))
    assert not found, f"{page.name}: {what}: {found}"


@pytest.mark.parametrize("page", _params(NOTEBOOKS, "displayed code"))
def test_displayed_code_defines_what_it_uses(page):
    _none_found(page, undefined_names, "displayed code uses names that only hidden cells define")


def test_hidden_definitions_are_found():
    cells = [
        {"cell_type": "code", "metadata": {"tags": ["remove-input"]}, "source": "secret = 1\n"},
        {"cell_type": "code", "metadata": {}, "source": "import numpy as np\nprint(np.pi, secret)\n"},
        {"cell_type": "code", "metadata": {"tags": ["hide-input"]}, "source": "shown = 2\n"},
        {"cell_type": "code", "metadata": {}, "source": "%matplotlib inline\nx = 1\nprint(x, len([x]))\n"},
    ]
    assert undefined_names({"cells": cells}) == ["cell None: secret"]


# ====================================================================== equation numbers in the source
DISPLAY = re.compile(r"\$\$(.*?)\$\$", re.S)
HAND_NUMBER = re.compile(r"\\tag\b|\\text\{\s*\((?:[A-Z]|\d+)\.\d+[a-z]?\)")


def hand_numbers(nb: dict) -> list[str]:
    """The displayed equations of a page's Markdown cells that carry a number written by hand.

    >>> cell = {"cell_type": "markdown", "source": "$$ a = b \\\\qquad \\\\text{(3.5)} $$\\n$$ c = d $$ (eq-c)"}
    >>> hand_numbers({"cells": [cell]})
    ['a = b \\\\qquad \\\\text{(3.5)}']
    >>> hand_numbers({"cells": [{"cell_type": "markdown", "source": "$$ c \\\\qquad \\\\text{thesis (3.5)} $$"}]})
    []
    """
    found = []
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown":
            found += [m.strip() for m in DISPLAY.findall(_source(cell)) if HAND_NUMBER.search(m)]
    return found


@pytest.mark.parametrize("page", _params(CHAPTER_PAGES, "equation numbers"))
def test_equations_carry_the_course_numbers(page):
    _none_found(page, hand_numbers, "equations numbered by hand (label them instead)")


def test_equation_labels_are_unique_and_referred_to_correctly():
    labels, refs = {}, set()
    for page in NOTEBOOKS:
        for cell in json.loads(page.read_text())["cells"]:
            if cell["cell_type"] != "markdown":
                continue
            text = _source(cell)
            for label in re.findall(r"\$\$\s*\(([\w:-]+)\)", text):
                assert label not in labels, f"equation label {label} in {labels[label]} and {page.name}"
                labels[label] = page.name
            refs |= set(re.findall(r"\{eq\}`([^`]+)`", text))
    assert not refs - set(labels), f"references to equations that no page labels: {sorted(refs - set(labels))}"


# ====================================================================== the built pages
def _built(page: Path) -> Path:
    built = HTML / "notebooks" / f"{page.stem}.html"
    if not built.exists():
        pytest.skip("the book is not built (make book)")
    if built.stat().st_mtime < page.stat().st_mtime:
        pytest.skip("the page was not built since its notebook changed")
    return built


NAN = re.compile(r"(?<![\w.])nan(?![\w(])", re.I)
PLACEHOLDER = re.compile(r"\{[A-Za-z_][\w.]*(?:\[[^\]{}]*\])*(?:![rsa])?(?::[^{}\s]*)?\}")
PANE = re.compile(r'<pre class="deltacourse-pane-text">(.*?)</pre>', re.S)


def generated_text(page_html: str) -> list[str]:
    """The text of a built page that code generated: every cell's output (math left out) and the text
    panes of its interactive studies."""
    from bs4 import BeautifulSoup

    soup = BeautifulSoup(page_html, "html.parser")
    texts = []
    for state in soup.find_all("script", type="application/vnd.jupyter.widget-state+json"):
        texts += [html.unescape(t) for t in PANE.findall(state.string or "")]
    for out in soup.select("div.cell_output"):
        for junk in out.find_all(["script", "style", "iframe"]) + out.select(".math"):
            junk.decompose()
        texts.append(out.get_text(" "))
    return texts


def _html_params(check: str) -> list:
    return _params(NOTEBOOKS, check)


@pytest.mark.parametrize("page", _html_params("generated text"))
def test_generated_text_is_formatted(page):
    bad = []
    for text in generated_text(_built(page).read_text()):
        for pattern in (PLACEHOLDER, NAN):
            bad += [text[max(0, m.start() - 40) : m.end() + 20] for m in pattern.finditer(text)]
    assert not bad, f"{page.name} shows unformatted text: {bad}"


def test_the_text_check_finds_a_placeholder_and_a_nan():
    page = (
        '<div class="cell_output"><p>reach 0.1 % ({n01} of 5) at <span class="math">\\(x_{k}\\)</span></p></div>'
        '<div class="cell_output"><pre>| PRM | 2 | nan |</pre><pre>{"a": 1} nanmax np.nan()</pre></div>'
    )
    texts = generated_text(page)
    assert [m.group(0) for t in texts for m in PLACEHOLDER.finditer(t)] == ["{n01}"]
    assert [m.group(0) for t in texts for m in NAN.finditer(t)] == ["nan"]


def _chapters() -> dict[str, list[Path]]:
    """The chapter pages in the order of the table of contents, chapter by chapter."""
    import importlib.util

    import yaml

    spec = importlib.util.spec_from_file_location("chapter_equations", ROOT / "book" / "_ext" / "chapter_equations.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    chapter_of = module.chapter_of

    def files(node) -> list[str]:
        if isinstance(node, dict):
            out = [node["file"]] if "file" in node else []
            return out + [f for key in ("sections", "chapters", "parts") for f in files(node.get(key, []))]
        return [f for item in node for f in files(item)] if isinstance(node, list) else []

    order: dict[str, list[Path]] = {}
    for doc in files(yaml.safe_load((ROOT / "_toc.yml").read_text())):
        chapter = chapter_of(doc)
        if chapter is not None:
            order.setdefault(chapter, []).append(ROOT / f"{doc}.ipynb")
    return order


@pytest.mark.parametrize("chapter", sorted(_chapters()))
def test_equation_numbers_run_without_gaps(chapter):
    from bs4 import BeautifulSoup

    numbers = []
    for page in _chapters()[chapter]:
        soup = BeautifulSoup(_built(page).read_text(), "html.parser")
        numbers += [s.get_text() for s in soup.select("span.eqno")]
        for ref in soup.select('a.reference[href*="#equation-"]'):
            assert re.fullmatch(r"\(\w+\.\d+\)", ref.get_text()), f"{page.name}: an equation reference {ref}"
    expected = [f"({chapter}.{k})" for k in range(1, len(numbers) + 1)]
    assert [re.sub(r"\s|#", "", n) for n in numbers] == expected
