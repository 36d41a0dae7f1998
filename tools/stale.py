"""Keep the book's outputs those of the current code: what ``make book`` runs before Sphinx.

The book executes its notebooks in ``cache`` mode: an executed notebook is kept in the build's notebook
cache (``_build/.jupyter_cache``) and used again while the notebook's code cells are the same. Two things
that cache does not see are handled here.

* **A change to the package.** The hash of every component of the package (a top-level module or a
  subpackage) is kept in ``_build/.package-hashes.json``. For each component whose hash changed since
  the last build, the notebooks that import it, directly or through other components
  (``tools/package_graph.py``), lose their cached outputs and are touched, so that Sphinx reads and
  executes exactly those again. With nothing changed nothing is marked; with no record of the package
  (a first build, or a deleted record) every cached output is dropped.
* **Outputs from the notebook tests.** ``make test`` runs every notebook through nbval as the book
  executes it (``tools/nbval_book.py``) and saves each one that passed in ``_build/executed`` with
  :func:`notebook_state`: the notebook's bytes and the hashes of the components it imports. A saved
  notebook whose state is still the current one goes into the cache, so the book shows it without
  executing the notebook again; any other is thrown away.

Usage: ``python tools/stale.py [--build _build]`` (prints what it marks and takes).
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import json
import os
from pathlib import Path

import nbformat
import package_graph as graph
from jupyter_cache import get_cache
from jupyter_cache.base import CacheBundleIn

ROOT = graph.ROOT
NOTEBOOKS = ROOT / "notebooks"
BUILD = ROOT / "_build"
#: where the notebook tests save the notebooks they executed (inside the build folder)
EXECUTED = "executed"
#: the notebook cache of the book's builder (jupyter-book's default, inside the build folder)
CACHE = ".jupyter_cache"


def component_hashes() -> dict[str, str]:
    """A hash of each component's source files (their paths and contents)."""
    digests: dict[str, hashlib._Hash] = {}
    for f in graph.sources():
        h = digests.setdefault(graph.component(f), hashlib.sha256())
        h.update(str(f.relative_to(graph.PACKAGE)).encode())
        h.update(f.read_bytes())
    data = graph.PACKAGE / "data"
    if data.is_dir():  # the thesis' tables, read by robot.thesis_tables
        h = digests.setdefault("robot", hashlib.sha256())
        for f in sorted(data.iterdir()):
            h.update(f.read_bytes())
    return {c: h.hexdigest() for c, h in digests.items()}


def changed(old: dict[str, str], new: dict[str, str]) -> set[str]:
    """Components that are new, gone or edited."""
    return {c for c in old.keys() | new.keys() if old.get(c) != new.get(c)}


def stale_notebooks(edited: set[str]) -> list[Path]:
    """The notebooks that import an edited component, directly or not."""
    imports = graph.package_imports()
    out = []
    for nb in sorted(NOTEBOOKS.glob("*.ipynb")):
        if graph.closure(graph.notebook_imports(nb), imports) & edited:
            out.append(nb)
    return out


def notebook_state(notebook: Path, source: bytes, hashes: dict[str, str] | None = None) -> dict:
    """What a notebook's outputs depend on: its bytes and the hashes of the components it imports."""
    hashes = component_hashes() if hashes is None else hashes
    uses = graph.closure(graph.notebook_imports(notebook), graph.package_imports())
    return {"notebook": hashlib.sha256(source).hexdigest(), "package": {c: hashes.get(c, "") for c in sorted(uses)}}


def save_executed(notebook: Path, source: bytes, executed, seconds: float, build: Path = BUILD) -> Path:
    """Keep a notebook the tests executed, with its state (written whole or not at all)."""
    folder = build / EXECUTED
    folder.mkdir(parents=True, exist_ok=True)
    state = {**notebook_state(notebook, source), "seconds": round(seconds, 3)}
    for suffix, text in ((".ipynb", nbformat.writes(executed)), (".json", json.dumps(state, indent=1))):
        tmp = folder / f".{notebook.stem}{suffix}.tmp"
        tmp.write_text(text)
        os.replace(tmp, folder / f"{notebook.stem}{suffix}")
    return folder / f"{notebook.stem}.ipynb"


def discard_executed(notebook: Path, build: Path = BUILD) -> None:
    """Forget what the tests saved of a notebook (its cells no longer all pass)."""
    for suffix in (".json", ".ipynb"):
        (build / EXECUTED / f"{notebook.stem}{suffix}").unlink(missing_ok=True)


def take_executed(build: Path, hashes: dict[str, str]) -> list[Path]:
    """Put the saved notebooks whose state is current into the cache; returns their sources.

    Every saved notebook is used once: taken or thrown away.
    """
    folder, taken = build / EXECUTED, []
    records = sorted(folder.glob("*.json")) if folder.is_dir() else []
    cache = get_cache(build / CACHE) if records else None
    for record in records:
        src, executed = NOTEBOOKS / f"{record.stem}.ipynb", record.with_suffix(".ipynb")
        state = json.loads(record.read_text())
        seconds = state.pop("seconds", None)
        if src.exists() and executed.exists() and state == notebook_state(src, src.read_bytes(), hashes):
            bundle = CacheBundleIn(nbformat.read(executed, as_version=4), str(src), data={"execution_seconds": seconds})
            cache.cache_notebook_bundle(bundle, check_validity=False, overwrite=True)
            taken.append(src)
        record.unlink()
        executed.unlink(missing_ok=True)
    return taken


def forget_cached(build: Path, notebooks: list[Path] | None) -> None:
    """Drop the cached outputs of ``notebooks`` (all of the cache when None)."""
    if not (build / CACHE).is_dir():
        return
    cache = get_cache(build / CACHE)
    if notebooks is None:
        cache.clear_cache()
        return
    for nb in notebooks:
        with contextlib.suppress(KeyError):
            cache.remove_cache(cache.match_cache_notebook(nbformat.read(nb, as_version=4)).pk)


def main(build: Path, touch: bool = True) -> tuple[list[Path], list[Path]]:
    """Mark the stale notebooks, take the current test outputs, record the package's hashes.

    Returns ``(marked, taken)``: the notebooks that will execute again, those whose outputs came from
    the notebook tests. Both are touched (so that Sphinx reads them again) unless ``touch`` is False.
    """
    stamp = build / ".package-hashes.json"
    new = component_hashes()
    if not stamp.exists():
        marked = sorted(NOTEBOOKS.glob("*.ipynb")) if (build / ".doctrees").exists() else []
        forget_cached(build, None)
    else:
        marked = stale_notebooks(changed(json.loads(stamp.read_text()), new))
        forget_cached(build, marked)
    taken = take_executed(build, new)
    marked = [nb for nb in marked if nb not in taken]
    for nb in (marked + taken) if touch else ():
        os.utime(nb)  # newer than the doctree: Sphinx reads it again
    build.mkdir(parents=True, exist_ok=True)
    stamp.write_text(json.dumps(new, indent=1, sort_keys=True))
    return marked, taken


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build", default=str(BUILD), help="the book's build folder")
    marked, taken = main(Path(parser.parse_args().build))
    for nb in marked:
        print(f"package changed: re-executing {nb.relative_to(ROOT)}")
    if taken:
        print(f"outputs of the notebook tests: {len(taken)} notebooks")
