"""Build a few pages of the book on their own and measure them as the browser test does.

Usage::

    python tools/minibook.py notebooks/05_1_path_dynamics.ipynb [more notebooks or .md pages]

The pages are built (executed, interactive studies precomputed) into ``_build/minibook`` with the
book's configuration; then headless Chromium opens each at 1280 × 900 and prints its height in
screens and, for every control, whether moving it changes what its widget shows. Cross-references to
pages outside the selection are reported by Sphinx as warnings; that is expected here.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "browser"))


def build(pages: list[Path], out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    for name in ("book", "notebooks"):
        link = out / name
        if not link.exists():
            link.symlink_to(ROOT / name, target_is_directory=True)
    # executed every time (the book's cache would keep outputs of old package code here: tools/stale.py is the
    # book's alone)
    config = (ROOT / "_config.yml").read_text().replace("execute_notebooks: cache", "execute_notebooks: force", 1)
    (out / "_config.yml").write_text(config)
    docs = [str(p.resolve().relative_to(ROOT).with_suffix("")) for p in pages]
    toc = f"format: jb-book\nroot: {docs[0]}\n"
    if docs[1:]:
        toc += "chapters:\n" + "".join(f"  - file: {d}\n" for d in docs[1:])
    (out / "_toc.yml").write_text(toc)
    env = dict(os.environ, DELTACOURSE_STATIC_WIDGETS="1")
    jb = Path(sys.executable).with_name("jupyter-book")
    subprocess.run([str(jb), "build", str(out)], check=True, env=env)
    return out / "_build" / "html"


def measure(html: Path, pages: list[Path]) -> int:
    import pages as pg
    from playwright.sync_api import sync_playwright

    bad = 0
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, headless=True, args=pg.ARGS)
        for page in pages:
            target = html / page.resolve().relative_to(ROOT).with_suffix(".html")
            tab = browser.new_page(viewport=pg.WINDOW)
            tab.goto(target.as_uri(), wait_until="load")
            pg.wait_for_widgets(tab)
            height = pg.page_height(tab)
            ok = height <= pg.MAX_HEIGHT
            bad += not ok
            print(
                f"{page.name}: {height} px = {height / pg.WINDOW['height']:.1f} screens"
                f"{'' if ok else f'  TOO TALL (at most {pg.MAX_SCREENS:d})'}"
            )
            for move in pg.move_every_control(tab):
                bad += not move.changed
                print(
                    f"   widget {move.box}, {move.kind} {move.label!r} -> {move.value!r}: "
                    f"{'changes what it shows' if move.changed else 'CHANGES NOTHING'}"
                )
            tab.close()
        browser.close()
    return bad


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("pages", nargs="+", type=Path)
    parser.add_argument("--out", type=Path, default=ROOT / "_build" / "minibook")
    parser.add_argument("--no-build", action="store_true", help="measure the last build only")
    args = parser.parse_args(argv)
    args.out = args.out.resolve()
    html = args.out / "_build" / "html" if args.no_build else build(args.pages, args.out)
    bad = measure(html, args.pages)
    print("all pages fit and every control works" if not bad else f"{bad} problem(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
