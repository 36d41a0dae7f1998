"""Sphinx extension: serve the JavaScript the book needs from the book itself, not from a CDN.

MathJax (math), RequireJS and the Jupyter widgets' HTML manager (the widgets' static views) come
from the npm packages pinned in ``book/_vendor/package.json`` (installed by ``make``); this
extension copies the files the pages load into ``_static/vendor`` of the built book, so that the
HTML opens from disk with no network. ``_config.yml`` points ``mathjax_path`` and
``nb_ipywidgets_js`` at those copies.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from sphinx.application import Sphinx
from sphinx.errors import ExtensionError

NODE_MODULES = Path(__file__).resolve().parent.parent / "_vendor" / "node_modules"

#: (source below node_modules, destination below _static/vendor); directories are copied whole
ASSETS = [
    ("mathjax/es5/tex-mml-chtml.js", "mathjax/tex-mml-chtml.js"),
    ("mathjax/es5/input", "mathjax/input"),
    ("mathjax/es5/output/chtml", "mathjax/output/chtml"),
    ("mathjax/es5/ui", "mathjax/ui"),
    ("mathjax/es5/a11y", "mathjax/a11y"),
    ("mathjax/es5/adaptors", "mathjax/adaptors"),
    ("mathjax/es5/sre", "mathjax/sre"),
    ("requirejs/require.js", "require.js"),
    ("@jupyter-widgets/html-manager/dist/embed-amd.js", "html-manager/embed-amd.js"),
]
#: the widgets' fonts, next to their manager (book/_ext/widgets-paths.js points RequireJS there)
FONT_SUFFIXES = (".woff2", ".woff", ".ttf", ".eot", ".svg")
HERE = Path(__file__).resolve().parent


def _check(app: Sphinx, config) -> None:
    missing = [src for src, _ in ASSETS if not (NODE_MODULES / src).exists()]
    if missing:
        raise ExtensionError(
            "the book's offline JavaScript is not installed (missing: "
            + ", ".join(missing)
            + "); run 'make vendor' (npm ci in book/_vendor)"
        )


def _copy(app: Sphinx, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    dest_root = Path(app.outdir) / "_static" / "vendor"
    for src, dst in ASSETS:
        s, d = NODE_MODULES / src, dest_root / dst
        d.parent.mkdir(parents=True, exist_ok=True)
        if s.is_dir():
            shutil.copytree(s, d, dirs_exist_ok=True)
        else:
            shutil.copy2(s, d)
    for font in (NODE_MODULES / "@jupyter-widgets/html-manager/dist").iterdir():
        if font.suffix in FONT_SUFFIXES:
            shutil.copy2(font, dest_root / "html-manager" / font.name)
    shutil.copy2(HERE / "widgets-paths.js", dest_root / "widgets-paths.js")


def setup(app: Sphinx) -> dict:
    app.connect("config-inited", _check)
    app.connect("build-finished", _copy)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
