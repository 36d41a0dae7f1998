"""``tools/notebook_tests.py``: notebooks as tests, cell by cell, and what they computed kept for the book.

The plugin runs once, in a pytest of its own on two workers, over three small notebooks (a failing cell,
the kernel's state from cell to cell, a kernel that dies on start) and a notebook of the course; each
test reads its notebook's outcomes from that run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from xml.etree import ElementTree

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import stale  # noqa: E402  (tools/stale.py)

INTRO = ROOT / "notebooks" / "00_introduction.ipynb"


def _notebook(path: Path, *sources: str) -> Path:
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    nb.metadata.kernelspec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


#: makes the first kernel start of every worker fail, as when both workers' kernels are handed the same
#: free port, and notes each time it does
DYING = """
import nbclient
from pathlib import Path

started = nbclient.NotebookClient.setup_kernel


def setup_kernel(self, **kw):
    if not getattr(nbclient, "died_once", False):
        nbclient.died_once = True
        with open(Path(__file__).parent / "died", "a") as f:
            f.write("died\\n")
        raise RuntimeError("Kernel died before replying to kernel_info")
    return started(self, **kw)


nbclient.NotebookClient.setup_kernel = setup_kernel
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    """One pytest of its own, on two workers, with the plugin: three small notebooks and a course notebook.

    Returns the folder of the small notebooks, the book's build folder, pytest's output and the outcome of
    every cell (``("broken.ipynb", "Cell 1"): "failure"``).
    """
    folder, build = tmp_path_factory.mktemp("plugin"), tmp_path_factory.mktemp("book")
    (folder / "conftest.py").write_text(DYING)
    _notebook(folder / "broken.ipynb", "x = 1", "print(x)\n1 / 0", "print('never')")
    _notebook(
        folder / "state.ipynb",
        "import os\nx = 41",
        "x += 1\nprint(x)",
        "assert os.environ['DELTACOURSE_STATIC_WIDGETS'] == '1'",  # the studies precompute their panes
        f"assert os.getcwd() == {str(folder)!r}",  # in the notebook's folder
    )
    _notebook(folder / "restart.ipynb", "x = 1", "print(x + 1)")
    (folder / "pytest.ini").write_text("[pytest]\n")  # not the course's settings
    junit = folder / "junit.xml"
    notebooks = [folder / "broken.ipynb", folder / "state.ipynb", folder / "restart.ipynb", INTRO]
    options = ["-c", str(folder / "pytest.ini"), "--rootdir", "/", "-p", "notebook_tests", "-p", "no:cacheprovider"]
    options += ["-n", "2", f"--book-build={build}", f"--junitxml={junit}"]
    cmd = [sys.executable, "-m", "pytest", *options, *map(str, notebooks)]
    env = {**os.environ, "PYTHONPATH": str(ROOT / "tools")}  # the plugin
    done = subprocess.run(cmd, cwd=folder, env=env, capture_output=True, text=True, timeout=600)
    outcomes = {}  # (the notebook's file name, "Cell k") -> outcome; junit names a notebook by its dotted path
    for case in ElementTree.parse(junit).getroot().iter("testcase"):
        notebook = next(nb.name for nb in notebooks if case.get("classname").endswith(nb.name))
        outcomes[notebook, case.get("name")] = next(
            (c.tag for c in case if c.tag in ("failure", "error", "skipped")), "passed"
        )
    return {"folder": folder, "build": build, "output": done.stdout, "outcomes": outcomes}


def _cells(run: dict, notebook: str) -> list[str]:
    cells = {int(cell.split()[-1]): v for (nb, cell), v in run["outcomes"].items() if nb == notebook}
    return [cells[k] for k in sorted(cells)]


def test_a_failing_cell_fails_with_its_traceback_and_the_cells_below_are_skipped(run):
    assert _cells(run, "broken.ipynb") == ["passed", "failure", "skipped"]
    assert "1 / 0" in run["output"] and "ZeroDivisionError" in run["output"]
    assert not list((run["build"] / stale.EXECUTED).glob("broken.*"))  # not one of the course's: nothing kept


def test_the_cells_run_in_order_in_one_kernel_as_the_book_runs_them(run):
    assert _cells(run, "state.ipynb") == ["passed"] * 4  # on one of the two workers, all of them


def test_a_course_notebook_that_passed_is_kept_with_its_state(run):
    assert _cells(run, INTRO.name) == ["passed"] * sum(c.cell_type == "code" for c in nbformat.read(INTRO, 4).cells)
    build = run["build"]
    record = json.loads((build / stale.EXECUTED / f"{INTRO.stem}.json").read_text())
    assert record.pop("seconds") > 0
    assert record == stale.notebook_state(INTRO, INTRO.read_bytes())
    executed = nbformat.read(build / stale.EXECUTED / f"{INTRO.stem}.ipynb", 4)
    code = [c for c in executed.cells if c.cell_type == "code"]
    assert [c.execution_count for c in code] == list(range(1, len(code) + 1))
    assert any(c.outputs for c in code) and executed.metadata.language_info.name == "python"


def test_a_kernel_that_dies_on_start_is_started_once_more(run):
    # every worker's first kernel died: the notebooks it ran still passed, all of them
    assert 1 <= len((run["folder"] / "died").read_text().split()) <= 2
    assert _cells(run, "restart.ipynb") == ["passed"] * 2
    assert set(run["outcomes"].values()) == {"passed", "failure", "skipped"}
