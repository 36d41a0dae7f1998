"""Every notebook of the course as a test, executed once for the tests and the book (a pytest plugin).

``pytest notebooks`` (``make test`` does it) collects each notebook as a test file whose items are its
code cells, run in order in one kernel, as a reader runs them: a cell passes when it raises nothing.
The notebook runs exactly as the book executes it -- the notebook's own kernel, the notebooks' folder as
working directory, the interactive studies precomputing their panes (``DELTACOURSE_STATIC_WIDGETS=1``,
:mod:`deltacourse.explorer`), the widgets' state recorded -- through nbclient, the executor of the book's
builder. When every cell of a notebook passed, the executed notebook is saved in ``_build/executed``
with a record of the package code it ran (:func:`stale.notebook_state`); the next ``make book`` takes
those outputs instead of executing the notebook again, if the notebook and the package are still the
same (``tools/stale.py``).

The live mode of the studies (what a student gets in Jupyter: a control calls ``draw`` again) differs
from this mode only inside :func:`deltacourse.explorer.explorer`; ``tests/test_explorer.py`` runs it.

Enabled with ``-p notebook_tests`` (``pyproject.toml``); ``--book-build DIR`` keeps the executed notebooks
in ``DIR/executed`` instead of ``_build/executed``.
"""

from __future__ import annotations

import contextlib
import os
import re
import time
from pathlib import Path

import nbformat
import pytest
import stale
import yaml
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError
from nbclient.util import ensure_async, run_sync

ROOT = stale.ROOT
#: the book's execution settings (its timeout per cell)
EXECUTE = yaml.safe_load((ROOT / "_config.yml").read_text())["execute"]
STATIC = {"DELTACOURSE_STATIC_WIDGETS": "1"}
#: tries to start a notebook's kernel: the kernel manager picks free ports and the kernel then binds them, so
#: the kernels that both workers start at the same moment can be handed the same port (the second one dies)
KERNEL_STARTS = 2
_ANSI = re.compile(r"\x1b\[[0-9;]*m")


def pytest_addoption(parser) -> None:
    parser.getgroup("notebooks").addoption(
        "--book-build",
        default=str(stale.BUILD),
        help="the book's build folder, where the executed notebooks are kept (default: _build)",
    )


def pytest_configure(config) -> None:
    # a notebook's cells share one kernel, so they must run on one worker: pytest-xdist's plain -n (which
    # hands out single tests) becomes --dist loadfile (one file per worker); other --dist modes are kept
    if getattr(config.option, "dist", "no") == "load":
        config.option.dist = "loadfile"


def pytest_collect_file(file_path: Path, parent):
    if file_path.suffix == ".ipynb" and ".ipynb_checkpoints" not in file_path.parts:
        return NotebookFile.from_parent(parent, path=file_path)
    return None


class NotebookFile(pytest.File):
    """One notebook: a kernel for its cells, the executed notebook saved when all of them passed."""

    def collect(self):
        self.source = self.path.read_bytes()
        self.nb = nbformat.reads(self.source.decode(), as_version=4)
        code = [i for i, cell in enumerate(self.nb.cells) if cell.cell_type == "code"]
        self.passed: set[int] = set()
        self.failed: int | None = None
        for k, index in enumerate(code):
            yield NotebookCell.from_parent(self, name=f"Cell {k}", index=index)
        self.n_cells = len(code)

    def setup(self) -> None:
        self.started = time.perf_counter()
        self.client = NotebookClient(
            self.nb,
            timeout=EXECUTE["timeout"],
            allow_errors=False,
            record_timing=False,
            # the kernel is no longer needed once its cells ran: stopped at once, not asked to wind down
            shutdown_kernel="immediate",
            resources={"metadata": {"path": str(self.path.parent)}},
        )
        self._kernel = contextlib.ExitStack()
        for attempt in range(KERNEL_STARTS):
            try:
                self._kernel.enter_context(self.client.setup_kernel(env={**os.environ, **STATIC}))
                break
            except RuntimeError as err:  # a port the kernel was given was taken before it could listen on it
                if attempt + 1 == KERNEL_STARTS or "Kernel died before replying" not in str(err):
                    raise
        self.nb.metadata["language_info"] = run_sync(_language_info)(self.client)

    def teardown(self) -> None:
        try:
            if self._kept() and len(self.passed) == self.n_cells:
                self.client.set_widgets_metadata()
                seconds = time.perf_counter() - self.started
                stale.save_executed(self.path, self.source, self.nb, seconds, build=self._build())
            elif self._kept() and self.failed is not None:
                stale.discard_executed(self.path, build=self._build())
        finally:
            self._kernel.close()  # shuts the kernel down

    def _build(self) -> Path:
        return Path(self.config.getoption("book_build"))

    def _kept(self) -> bool:
        """Whether this notebook's execution is kept for the book: whether it is one of the course's."""
        return self.path.parent == stale.NOTEBOOKS


async def _language_info(client: NotebookClient) -> dict:
    """What the kernel says of its language (the book's pages name it), as nbclient records it."""
    reply = await client.async_wait_for_reply(await ensure_async(client.kc.kernel_info()))
    return reply["content"]["language_info"]


class NotebookCell(pytest.Item):
    """One code cell, executed in its notebook's kernel after the cells above it."""

    def __init__(self, *, index: int, **kw) -> None:
        super().__init__(**kw)
        self.index = index

    def runtest(self) -> None:
        nbfile: NotebookFile = self.parent
        if nbfile.failed is not None:
            pytest.skip(f"an earlier cell of the notebook failed (cell index {nbfile.failed})")
        cell = nbfile.nb.cells[self.index]
        try:
            nbfile.client.execute_cell(cell, self.index, execution_count=nbfile.client.code_cells_executed + 1)
        except BaseException:  # an error in the cell, a timeout, a dead kernel: the cells below cannot run
            nbfile.failed = self.index
            raise
        nbfile.passed.add(self.index)

    def repr_failure(self, excinfo, style=None):
        if isinstance(excinfo.value, CellExecutionError):
            return _ANSI.sub("", str(excinfo.value))
        return super().repr_failure(excinfo, style=style)

    def reportinfo(self):
        return self.path, None, f"{self.path.name}::{self.name}"
