"""The two editions of the course: the lecturer's (solutions in place) and the students' (without).

Usage (the Makefile calls it)::

    python tools/editions.py notebooks --out student/notebooks   # notebooks to hand out
    python tools/editions.py book --out _build/student-src       # a book source without solutions

A notebook becomes a student notebook by

* removing every code cell tagged ``solution``; where the cell carries a skeleton in
  ``metadata["deltacourse"]["skeleton"]`` (the function to write and the call of its check), a code
  cell with that skeleton takes its place, tagged ``exercise``;
* removing every ``{solution}`` directive from the Markdown cells (a cell left empty is dropped);
* clearing all outputs.
"""

from __future__ import annotations

import argparse
import copy
import json
import re
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_OPEN = re.compile(r"^(?P<fence>`{3,}|:{3,})\{solution\}")


def strip_solution_directives(markdown: str) -> str:
    """Remove every ``{solution}`` directive (backtick or colon fence) from a Markdown text.

    >>> text = "Try it.\\n````{solution} ex-1\\n:class: dropdown\\nAnswer\\n````\\nAfter."
    >>> strip_solution_directives(text)
    'Try it.\\nAfter.'
    """
    out, skip_until = [], None
    for line in markdown.split("\n"):
        if skip_until is None:
            m = _OPEN.match(line.strip())
            if m:
                skip_until = m.group("fence")
                continue
            out.append(line)
        elif line.strip() == skip_until:
            skip_until = None
    return "\n".join(out).strip("\n")


def student_notebook(nb: dict, keep_outputs: bool = False) -> dict:
    """Return a copy of a notebook (as JSON dict) with the solutions removed.

    Outputs are cleared unless ``keep_outputs`` (used to build the students' book from the
    lecturer's executed notebooks without running them again).
    """
    nb = copy.deepcopy(nb)
    cells = []
    for cell in nb["cells"]:
        source = "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]
        tags = cell.get("metadata", {}).get("tags", [])
        if cell["cell_type"] == "code" and "solution" in tags:
            skeleton = cell.get("metadata", {}).get("deltacourse", {}).get("skeleton")
            if skeleton:
                cells.append(
                    {
                        "cell_type": "code",
                        "id": cell.get("id", "") + "-exercise",
                        "metadata": {"tags": ["exercise"]},
                        "execution_count": None,
                        "outputs": [],
                        "source": skeleton,
                    }
                )
            continue
        if cell["cell_type"] == "markdown" and "{solution}" in source:
            source = strip_solution_directives(source)
            if not source.strip():
                continue
            cell["source"] = source
        if cell["cell_type"] == "code" and not keep_outputs:
            cell["outputs"] = []
            cell["execution_count"] = None
        cells.append(cell)
    nb["cells"] = cells
    return nb


def write_student_notebooks(src: Path, out: Path, keep_outputs: bool = False) -> list[Path]:
    """Write the student edition of every notebook in ``src`` into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for path in sorted(src.glob("*.ipynb")):
        nb = student_notebook(json.loads(path.read_text()), keep_outputs=keep_outputs)
        target = out / path.name
        target.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n")
        written.append(target)
    return written


def _executed_notebooks() -> Path | None:
    """The lecturer build's executed notebooks, if they are there and newer than every source."""
    executed = ROOT / "_build" / "jupyter_execute" / "notebooks"
    sources = sorted((ROOT / "notebooks").glob("*.ipynb"))
    for src in sources:
        done = executed / src.name
        if not done.exists() or done.stat().st_mtime < src.stat().st_mtime:
            return None
    return executed if sources else None


def write_student_book_source(out: Path) -> Path:
    """A copy of the book's source with student notebooks and solutions hidden by sphinx-exercise.

    When the lecturer's book has just been built, its executed notebooks are reused (solutions
    removed, outputs kept) and the students' book is built without executing them again.
    """
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    # with the committed JavaScript of book/_vendor/assets, which book/_ext/offline_assets.py serves
    # (npm's node_modules is needed only to refresh it)
    shutil.copytree(ROOT / "book", out / "book", ignore=shutil.ignore_patterns("node_modules"))
    shutil.copy2(ROOT / "_toc.yml", out / "_toc.yml")
    config = (ROOT / "_config.yml").read_text()
    config = config.replace('title: "', 'title: "(Student edition) ', 1)
    config = config.replace("  config:\n", "  config:\n    hide_solutions: true\n", 1)
    executed = _executed_notebooks()
    if executed is not None:
        config = re.sub(r"execute_notebooks: \w+", 'execute_notebooks: "off"', config, count=1)
        write_student_notebooks(executed, out / "notebooks", keep_outputs=True)
    else:
        write_student_notebooks(ROOT / "notebooks", out / "notebooks")
    (out / "_config.yml").write_text(config)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    p_nb = sub.add_parser("notebooks", help="student notebooks without solutions")
    p_nb.add_argument("--out", type=Path, default=ROOT / "student" / "notebooks")
    p_book = sub.add_parser("book", help="book source of the student edition")
    p_book.add_argument("--out", type=Path, default=ROOT / "_build" / "student-src")
    args = parser.parse_args(argv)
    if args.what == "notebooks":
        paths = write_student_notebooks(ROOT / "notebooks", args.out)
        print(f"wrote {len(paths)} student notebooks to {args.out}")
    else:
        src = write_student_book_source(args.out)
        how = "reusing the lecturer build's outputs" if _executed_notebooks() else "to be executed"
        print(f"student book source in {src} ({how})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
