"""Sphinx extension: let Sphinx read the book's pages -- and so execute its notebooks -- in parallel.

Sphinx reads in parallel (``-j N``, passed by ``tools/jb.py``) only when every extension declares itself
safe for it. Two of Jupyter Book's extensions do not declare it: ``sphinx_multitoc_numbering``, whose one
change (the numbering of sections across toctrees) runs in the main process after all pages are read, and
``sphinx_jupyterbook_latex``, whose transforms act only when the builder is LaTeX. Both are safe for
reading HTML pages in parallel; this extension says so for them when an HTML build starts.
"""

from __future__ import annotations

from sphinx.application import Sphinx

#: extensions that are safe for parallel reading of an HTML build but do not declare it
UNDECLARED = ("sphinx_multitoc_numbering", "sphinx_jupyterbook_latex")


def _declare(app: Sphinx) -> None:
    if app.builder.format != "html":
        return
    for name in UNDECLARED:
        ext = app.extensions.get(name)
        if ext is not None and getattr(ext, "parallel_read_safe", None) is None:
            ext.parallel_read_safe = True


def setup(app: Sphinx) -> dict:
    app.connect("builder-inited", _declare)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
