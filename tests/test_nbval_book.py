"""``tools/nbval_book.py``: nbval runs the notebooks as the book does, and what they computed is kept for the book.

The plugin runs in a pytest of its own on two workers, over small notebooks (a failing cell, the kernel's
state from cell to cell, widgets and the book's cell tags, a cell with thousands of outputs, a cleared
output, a cell that only nbval lets raise), every worker's first kernel dying on start; a second pytest
beside it, with a short timeout per cell, runs a cell past it and a cell that kills its kernel. Each test
reads its notebook's outcomes from those two runs.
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
import yaml
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import stale  # noqa: E402  (tools/stale.py)

#: in the runs of the plugin: this folder's notebooks are the ones kept for the book; every worker's
#: first kernel dies on start, as when both workers' kernels are handed the same free port (noted in
#: "died"); each cell that runs notes its item's class, its kernel's provisioner and its timeout ("items")
CONFTEST = """
from pathlib import Path

import nbval.kernel
import nbval_book

HERE = Path(__file__).parent
nbval_book.KEPT = HERE
started = nbval.kernel.start_new_kernel


def start_new_kernel(*args, **kw):
    if not getattr(nbval.kernel, "died_once", False):
        nbval.kernel.died_once = True
        with open(HERE / "died", "a") as f:
            f.write("died\\n")
        raise RuntimeError("Kernel died before replying to kernel_info")
    return started(*args, **kw)


nbval.kernel.start_new_kernel = start_new_kernel


def pytest_runtest_call(item):
    kind = f"{type(item).__module__}.{type(item).__name__}"
    provisioner = type(item.parent.kernel.km.provisioner).__name__
    with open(HERE / "items", "a") as f:
        f.write(f"{item.path.name} {kind} {provisioner} {item.config.option.nbval_cell_timeout:g}\\n")
"""
#: the same widget ids in every run of a notebook, so that two runs compare byte for byte
SAME_IDS = "import itertools\nimport uuid\n\nids = itertools.count(1)\nuuid.uuid4 = lambda: uuid.UUID(int=next(ids))"
#: widgets, a figure, a result, and cells with the tags the book's executor reads
BOOK = [
    SAME_IDS,
    "import ipywidgets as w\n\nslider, text = w.IntSlider(3), w.IntText()\nw.jslink((slider, 'value'), (text, 'value'))"
    "\nslider.value = 5\nw.VBox([slider, text, w.Image(value=bytes(range(256)), format='png')])",
    "import matplotlib.pyplot as plt\n\nplt.plot([0, 1], [1, 0])\nplt.show()\nprint(text.value)",
    "6 * 7",
    ("text.value = 0", ["skip-execution"]),
    ("1 / 0", ["raises-exception"]),
    "print(text.value)",
]
MANY = 4000  # outputs of one cell: twice what the kernel queues for a reader who waits for the reply
MANY_OUTPUTS = (
    f"from IPython.display import HTML, display\n\nfor i in range({MANY}):\n    display(HTML(f'{{i}}' + 'x' * 2000))"
)
CLEARED = "from IPython.display import clear_output\n\nprint(1)\nclear_output()\nprint(2)"


def _notebook(path: Path, *cells: str | tuple[str, list[str]]) -> Path:
    """A notebook of code cells, each given by its source or by its source and tags."""
    cells = [(c, []) if isinstance(c, str) else c for c in cells]
    nb = nbformat.v4.new_notebook(
        cells=[nbformat.v4.new_code_cell(s, metadata={"tags": t} if t else {}) for s, t in cells]
    )
    nb.metadata.kernelspec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


def _pytest(folder: Path, build: Path, notebooks: list[Path], *options: str) -> subprocess.Popen:
    (folder / "pytest.ini").write_text("[pytest]\n")  # not the course's settings
    options = ("-c", str(folder / "pytest.ini"), "--rootdir", "/", "-p", "no:cacheprovider", *options)
    options += ("--nbval-lax", "-p", "nbval_book", f"--book-build={build}", f"--junitxml={folder / 'junit.xml'}")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "tools")}  # the plugin
    cmd = [sys.executable, "-m", "pytest", *options, *map(str, notebooks)]
    return subprocess.Popen(cmd, cwd=folder, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _outcomes(folder: Path, notebooks: list[Path]) -> dict:
    """(the notebook's file name, "Cell k") -> outcome; junit names a notebook by its dotted path."""
    outcomes = {}
    for case in ElementTree.parse(folder / "junit.xml").getroot().iter("testcase"):
        notebook = next(nb.name for nb in notebooks if case.get("classname").endswith(nb.name))
        outcomes[notebook, case.get("name")] = next(
            (c.tag for c in case if c.tag in ("failure", "error", "skipped")), "passed"
        )
    return outcomes


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> dict:
    """The two runs of the plugin; returns their folders, book builds, outputs and the outcome of every cell."""
    folder, build = tmp_path_factory.mktemp("plugin"), tmp_path_factory.mktemp("book")
    (folder / "conftest.py").write_text(CONFTEST)
    notebooks = [
        _notebook(folder / "broken.ipynb", "x = 1", "print(x)\n1 / 0", "print('never')"),
        _notebook(
            folder / "state.ipynb",
            "import os\nx = 41",
            "x += 1\nprint(x)",
            "assert os.environ['DELTACOURSE_STATIC_WIDGETS'] == '1'",  # the studies precompute their panes
            f"assert os.getcwd() == {str(folder)!r}",  # in the notebook's folder
        ),
        _notebook(folder / "book.ipynb", *BOOK),
        _notebook(folder / "raises.ipynb", "# NBVAL_RAISES_EXCEPTION\n1 / 0"),  # nbval lets it raise, the book stops
        _notebook(folder / "many.ipynb", MANY_OUTPUTS),
        _notebook(folder / "clear.ipynb", CLEARED),  # nbval keeps no clear_output: the book would show only 2
    ]
    for nb in (nb for nb in notebooks if nb.stem in ("broken", "raises", "clear")):  # what an earlier run kept
        stale.save_executed(nb, nb.read_bytes(), nbformat.read(nb, 4), 1.0, build=build)
    short, short_build = tmp_path_factory.mktemp("short"), tmp_path_factory.mktemp("short-book")
    timed = [
        _notebook(short / "slow.ipynb", "import time", "time.sleep(60)", "print('after')"),
        _notebook(short / "dies.ipynb", "import os", "os.kill(os.getpid(), 9)", "print('never')"),
    ]
    runs = [_pytest(folder, build, notebooks, "-n", "2"), _pytest(short, short_build, timed, "--nbval-cell-timeout=3")]
    output, short_output = (r.communicate(timeout=600)[0] for r in runs)
    return {
        "folder": folder,
        "build": build,
        "output": output,
        "outcomes": _outcomes(folder, notebooks) | _outcomes(short, timed),
        "short_output": short_output,
    }


def _cells(run: dict, notebook: str) -> list[str]:
    cells = {int(cell.split()[-1]): v for (nb, cell), v in run["outcomes"].items() if nb == notebook}
    return [cells[k] for k in sorted(cells)]


def _kept(run: dict, notebook: str) -> nbformat.NotebookNode:
    return nbformat.read(run["build"] / stale.EXECUTED / notebook, 4)


def test_nbval_runs_every_cell_in_the_courses_kernel_with_the_books_timeout(run):
    timeout = yaml.safe_load((ROOT / "_config.yml").read_text())["execute"]["timeout"]
    ran = {tuple(line.split()[1:]) for line in (run["folder"] / "items").read_text().splitlines()}
    assert ran == {("nbval.plugin.IPyNbCell", "EncryptedLocalProvisioner", f"{timeout:g}")}


def test_a_failing_cell_fails_its_item_the_cells_below_are_skipped_and_the_notebook_is_not_kept(run):
    assert _cells(run, "broken.ipynb") == ["passed", "failure", "skipped"]
    assert "1 / 0" in run["output"] and "ZeroDivisionError" in run["output"]
    assert not list((run["build"] / stale.EXECUTED).glob("broken.*"))  # what an earlier run kept is gone


def test_the_cells_run_in_order_in_one_kernel_as_the_book_runs_them(run):
    assert _cells(run, "state.ipynb") == ["passed"] * 4  # on one of the two workers, all of them


def test_a_notebook_that_passed_is_kept_with_its_state(run):
    state = run["folder"] / "state.ipynb"
    record = json.loads((run["build"] / stale.EXECUTED / "state.json").read_text())
    assert record.pop("seconds") > 0
    assert record == stale.notebook_state(state, state.read_bytes())
    kept = _kept(run, "state.ipynb")
    assert [c.execution_count for c in kept.cells] == [1, 2, 3, 4]
    assert kept.cells[1].outputs == [nbformat.v4.new_output("stream", name="stdout", text="42\n")]
    assert kept.metadata.language_info.name == "python"


def test_a_kept_notebook_is_byte_for_byte_the_one_the_books_executor_writes(run):
    assert _cells(run, "book.ipynb") == ["passed"] * 4 + ["skipped"] + ["passed"] * 2  # skip-execution
    kept = _kept(run, "book.ipynb")
    assert len(kept.metadata.widgets["application/vnd.jupyter.widget-state+json"]["state"]) >= 8
    nb = nbformat.read(run["folder"] / "book.ipynb", 4)
    book = NotebookClient(nb, timeout=60, record_timing=False, resources={"metadata": {"path": str(run["folder"])}})
    book.execute()  # as the book's builder executes it (jupyter-cache)
    assert nbformat.writes(kept) == nbformat.writes(book.nb)


def test_a_kernel_that_dies_on_start_is_started_once_more(run):
    # every worker's first kernel died: the notebooks it ran still passed, all of them
    assert 1 <= len((run["folder"] / "died").read_text().split()) <= 2
    assert {run["outcomes"][nb, "Cell 0"] for nb in ("state.ipynb", "book.ipynb", "many.ipynb")} == {"passed"}


def test_a_kernel_that_dies_in_a_cell_fails_it_at_once(run):
    assert _cells(run, "dies.ipynb") == ["passed", "failure", "skipped"]
    assert "the kernel died while the cell ran" in run["short_output"]  # not at the timeout


def test_a_cell_with_thousands_of_outputs_keeps_them_all(run):
    assert _cells(run, "many.ipynb") == ["passed"]
    assert len(_kept(run, "many.ipynb").cells[0].outputs) == MANY


def test_a_cell_past_its_timeout_fails_and_the_cells_below_are_skipped(run):
    assert _cells(run, "slow.ipynb") == ["passed", "failure", "skipped"]
    assert "Timeout of 3 seconds exceeded" in run["short_output"]


@pytest.mark.parametrize("notebook", ["clear", "raises"])
def test_a_notebook_that_nbval_runs_otherwise_than_the_book_is_left_to_the_book(run, notebook):
    assert _cells(run, f"{notebook}.ipynb") == ["passed"]
    assert not list((run["build"] / stale.EXECUTED).glob(f"{notebook}.*"))  # what an earlier run kept is gone too
