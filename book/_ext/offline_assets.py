"""Sphinx extension: serve the JavaScript the book needs from the book itself, not from a CDN.

MathJax (math), RequireJS and the Jupyter widgets' HTML manager (the widgets' static views) are
committed below ``book/_vendor/assets`` (laid out as in ``node_modules``: the files the pages load,
the widgets' fonts and each package's licence), listed with their sha256 in
``book/_vendor/VENDORED.json``; ``make vendor`` refreshes them from the npm packages pinned in
``book/_vendor/package.json`` (``tools/vendor.py``). This extension copies the files the pages load,
and the licences, into ``_static/vendor`` of the built book, so that the HTML opens from disk with
no network. ``_config.yml`` points ``mathjax_path`` and ``nb_ipywidgets_js`` at those copies.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from sphinx.application import Sphinx
from sphinx.errors import ExtensionError

HERE = Path(__file__).resolve().parent
VENDOR = HERE.parent / "_vendor"
#: the committed files, below one directory per npm package (the layout of node_modules)
ASSETS_DIR = VENDOR / "assets"
#: every committed file with its package, version, licence and sha256 (written by tools/vendor.py)
MANIFEST = VENDOR / "VENDORED.json"

#: (source below the assets, destination below _static/vendor); directories are copied whole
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
FONT_DIR = ("@jupyter-widgets/html-manager/dist", "html-manager")
FONT_SUFFIXES = (".woff2", ".woff", ".ttf", ".eot", ".svg")
#: the packages' licences are served too, below _static/vendor/licences/<package>/
LICENCE_DEST = "licences"


def served_files(root: Path | None = None) -> list[tuple[str, str]]:
    """Every file the pages load: (path below ``root``, path below ``_static/vendor``), sorted.

    ``root`` is the committed assets (``ASSETS_DIR``, the default) or, for ``tools/vendor.py``,
    ``book/_vendor/node_modules``. A source of ``ASSETS`` that is missing below ``root`` raises
    ``FileNotFoundError``.
    """
    root = ASSETS_DIR if root is None else root
    files = []
    for src, dst in ASSETS:
        path = root / src
        if path.is_dir():
            files += [
                (f.relative_to(root).as_posix(), f"{dst}/{f.relative_to(path).as_posix()}")
                for f in sorted(path.rglob("*"))
                if f.is_file()
            ]
        elif path.is_file():
            files.append((src, dst))
        else:
            raise FileNotFoundError(src)
    fonts = root / FONT_DIR[0]
    if not fonts.is_dir():
        raise FileNotFoundError(FONT_DIR[0])
    files += [
        (f"{FONT_DIR[0]}/{f.name}", f"{FONT_DIR[1]}/{f.name}")
        for f in sorted(fonts.iterdir())
        if f.is_file() and f.suffix in FONT_SUFFIXES
    ]
    return sorted(files)


def _check(app: Sphinx, config) -> None:
    missing = [src for src, _ in ASSETS if not (ASSETS_DIR / src).exists()]
    if not MANIFEST.is_file():
        missing.append(MANIFEST.name)
    if missing:
        raise ExtensionError(
            f"the book's offline JavaScript is missing from {ASSETS_DIR} (missing: "
            + ", ".join(missing)
            + "); restore the committed files (git checkout book/_vendor) or run 'make vendor' (needs npm)"
        )


def _licences() -> list[str]:
    """The licence files of the manifest's packages, as paths below the assets."""
    packages = json.loads(MANIFEST.read_text())["packages"]
    return [f for p in packages for f in p["licence_files"]]


def _copy(app: Sphinx, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    dest_root = Path(app.outdir) / "_static" / "vendor"
    pairs = served_files() + [(f, f"{LICENCE_DEST}/{f}") for f in _licences()]
    for src, dst in pairs:
        d = dest_root / dst
        d.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ASSETS_DIR / src, d)
    shutil.copy2(HERE / "widgets-paths.js", dest_root / "widgets-paths.js")


def setup(app: Sphinx) -> dict:
    app.connect("config-inited", _check)
    app.connect("build-finished", _copy)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
