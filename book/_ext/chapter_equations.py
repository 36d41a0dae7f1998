"""Sphinx extension: number the book's equations chapter by chapter, (1.1), (1.2), ... (4.1), (4.2), ...

A labelled equation of a page (MyST ``$$ ... $$ (label)``, referred to with ``{eq}`label```) gets the
number of its chapter and its place in that chapter: the equations of a chapter's overview page and of
its sections, in the order of the table of contents, run 1, 2, 3, ... without gaps. The chapter is read
from the page's name: ``notebooks/04_2_roadmap`` belongs to chapter 4, ``notebooks/A2_path_planning``
to the appendix A; a page outside ``notebooks`` (the front page, the notation page) keeps Sphinx's own
number. Left to itself, Sphinx numbers the equations of an unnumbered table of contents through the
whole book, (1) to (N), which a reader cannot place.

The numbers are set after Sphinx has assigned its own (``env-get-updated``), in
``env.toc_fignumbers``, which both the equation's label and every reference to it read.
"""

from __future__ import annotations

import re

from sphinx.application import Sphinx
from sphinx.environment import BuildEnvironment

PAGE = re.compile(r"^notebooks/(?:(\d\d)_|([A-Z])\d*[a-z]?_)")


def chapter_of(docname: str) -> str | None:
    """The chapter a page belongs to: ``"4"`` for ``notebooks/04_2_roadmap``, ``"A"`` for ``notebooks/A2_...``.

    >>> chapter_of("notebooks/04_2_roadmap"), chapter_of("notebooks/00_introduction")
    ('4', '0')
    >>> chapter_of("notebooks/A3b_trajectory_tables"), chapter_of("book/notation")
    ('A', None)
    """
    m = PAGE.match(docname)
    if m is None:
        return None
    return str(int(m.group(1))) if m.group(1) else m.group(2)


def _toc_order(env: BuildEnvironment) -> list[str]:
    """The pages in the order of the table of contents (depth first from the root page)."""
    order, seen = [], set()

    def walk(doc: str) -> None:
        if doc in seen:
            return
        seen.add(doc)
        order.append(doc)
        for child in env.toctree_includes.get(doc, []):
            walk(child)

    walk(env.config.root_doc)
    return order + sorted(set(env.found_docs) - seen)


def number_by_chapter(app: Sphinx, env: BuildEnvironment) -> list[str]:
    """Replace the equations' numbers of every chapter page by (chapter, place in the chapter)."""
    counters: dict[str, int] = {}
    changed = []
    for doc in _toc_order(env):
        chapter = chapter_of(doc)
        numbers = env.toc_fignumbers.get(doc, {}).get("displaymath")
        if chapter is None or not numbers:
            continue
        renumbered = {}
        for node_id, _ in sorted(numbers.items(), key=lambda item: item[1]):
            counters[chapter] = counters.get(chapter, 0) + 1
            renumbered[node_id] = (chapter, counters[chapter])
        if renumbered != numbers:
            env.toc_fignumbers[doc]["displaymath"] = renumbered
            changed.append(doc)
    return changed


def setup(app: Sphinx) -> dict:
    # after sphinx's toctree collector (priority 500), which assigns the book-wide numbers
    app.connect("env-get-updated", number_by_chapter, priority=900)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
