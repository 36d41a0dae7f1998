"""``tools/notebook_tests.py``: notebooks as tests, cell by cell, and what they computed kept for the book."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import stale  # noqa: E402  (tools/stale.py)

pytest_plugins = ["pytester"]
INTRO = ROOT / "notebooks" / "00_introduction.ipynb"


def _notebook(path: Path, *sources: str) -> Path:
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    nb.metadata.kernelspec = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


@pytest.fixture
def pytester(pytester, monkeypatch):
    monkeypatch.setenv("PYTHONPATH", str(ROOT / "tools"))  # the plugin, in a pytest of its own
    return pytester


def _run(pytester, *args):
    return pytester.runpytest_subprocess("-p", "notebook_tests", "-p", "no:cacheprovider", *args)


def test_a_failing_cell_fails_with_its_traceback_and_the_cells_below_are_skipped(pytester, tmp_path):
    nb = _notebook(tmp_path / "broken.ipynb", "x = 1", "print(x)\n1 / 0", "print('never')")
    result = _run(pytester, str(nb), f"--book-build={tmp_path / 'build'}")
    result.assert_outcomes(passed=1, failed=1, skipped=1)
    result.stdout.fnmatch_lines(["*1 / 0*", "*ZeroDivisionError*"])
    assert not (tmp_path / "build").exists()  # not one of the course's notebooks: nothing kept


def test_the_cells_run_in_order_in_one_kernel_as_the_book_runs_them(pytester, tmp_path):
    nb = _notebook(
        tmp_path / "state.ipynb",
        "import os\nx = 41",
        "x += 1\nprint(x)",
        "assert os.environ['DELTACOURSE_STATIC_WIDGETS'] == '1'",  # the studies precompute their panes
        f"assert os.getcwd() == {str(tmp_path)!r}",  # in the notebook's folder
    )
    _run(pytester, str(nb), "-n", "2").assert_outcomes(passed=4)  # on one of two workers, all of them


def test_a_course_notebook_that_passed_is_kept_with_its_state(pytester, tmp_path):
    build = tmp_path / "build"
    result = _run(pytester, str(INTRO), f"--book-build={build}")
    result.assert_outcomes(passed=sum(c.cell_type == "code" for c in nbformat.read(INTRO, 4).cells))
    record = json.loads((build / stale.EXECUTED / f"{INTRO.stem}.json").read_text())
    assert record.pop("seconds") > 0
    assert record == stale.notebook_state(INTRO, INTRO.read_bytes())
    executed = nbformat.read(build / stale.EXECUTED / f"{INTRO.stem}.ipynb", 4)
    code = [c for c in executed.cells if c.cell_type == "code"]
    assert [c.execution_count for c in code] == list(range(1, len(code) + 1))
    assert any(c.outputs for c in code) and executed.metadata.language_info.name == "python"


def test_a_kernel_that_dies_on_start_is_started_once_more(pytester):
    # as when both workers' kernels are handed the same free port: the first start fails, the second runs
    pytester.makeconftest(
        """
        import nbclient

        started = nbclient.NotebookClient.setup_kernel

        def setup_kernel(self, **kw):
            if not getattr(nbclient, "died_once", False):
                nbclient.died_once = True
                raise RuntimeError("Kernel died before replying to kernel_info")
            return started(self, **kw)

        nbclient.NotebookClient.setup_kernel = setup_kernel
        """
    )
    nb = _notebook(pytester.path / "restart.ipynb", "x = 1", "print(x + 1)")  # beside the conftest
    _run(pytester, str(nb)).assert_outcomes(passed=2)
