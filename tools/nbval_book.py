"""nbval runs every notebook of the course as the book runs it, and what it computed is kept for the book.

``make test`` runs pytest with ``--nbval-lax`` (``pyproject.toml``'s addopts): nbval collects each notebook
as a test file whose items are its code cells, run in order in one kernel; a cell passes when it raises
nothing (its outputs are not compared: the notebooks are committed without outputs). This plugin, enabled
with ``-p nbval_book``, adds what the book needs:

* **The book's settings.** nbval starts the notebook's own kernel (the course's ``python3``, whose
  encrypting provisioner jupyter_client honours) in the notebook's folder; here its environment gets
  ``DELTACOURSE_STATIC_WIDGETS=1`` (the studies precompute their panes, :mod:`deltacourse.explorer`) and
  each cell the book's timeout (``_config.yml``) unless ``--nbval-cell-timeout`` is given.
* **The kernel.** A kernel that dies on start (the kernels of both workers can be handed the same free
  port) is started once more. It keeps its history (execution counts, ``In[k]`` in tracebacks), as in
  the book and unlike nbval's. While a cell runs, its messages are read as they come (nbval reads them
  only after the cell's reply, and the kernel drops the ones that queue up beyond zmq's limit of about
  2000), and a kernel that dies fails the cell at once instead of at the timeout.
* **A failed cell** skips the cells below it, as the book stops at it. A cell tagged ``skip-execution``
  is skipped, as the book skips it.
* **The book's cache.** When every cell of one of the course's notebooks passed, the notebook is saved in
  ``_build/executed`` as the book's executor (nbclient) would have written it: nbval's outputs, the
  execution counts, the kernel's ``language_info`` and its widgets' state (``Widget.get_manager_state()``,
  what nbclient stores from the widgets' messages). The next ``make book`` takes it (``tools/stale.py``)
  if the notebook and the package are unchanged; a notebook with a failed cell is forgotten there.
  nbval merges a cell's output streams (as the book does when it shows them). The book executes a
  notebook itself where nbval's run differs from its own: a message nbval does not keep (``clear_output``,
  display updates), a cell nbval skips (``# NBVAL_SKIP``) or lets raise without the ``raises-exception``
  tag (``# NBVAL_RAISES_EXCEPTION``: the book stops at that cell).
* ``-n`` without ``--dist`` becomes ``--dist loadfile``: a notebook's cells run on one worker.

nbval itself stops each kernel at once (``shutdown_kernel(now=True)``) when the notebook's last cell is
done. ``--nbval-current-env`` would start a kernel without the course's provisioner: leave it out.
``--book-build DIR`` keeps the executed notebooks in ``DIR/executed`` instead of ``_build/executed``.
"""

from __future__ import annotations

import collections
import math
import os
import time
from pathlib import Path
from queue import Empty
from unittest import mock

import nbformat
import nbval.plugin
import pytest
import stale
import yaml
import zmq

KEPT = stale.NOTEBOOKS  # the folder whose notebooks are saved for the book: the course's
TIMEOUT = yaml.safe_load((stale.ROOT / "_config.yml").read_text())["execute"]["timeout"]
STATIC = {"DELTACOURSE_STATIC_WIDGETS": "1"}
KERNEL_STARTS = 2
WIDGETS = "application/vnd.jupyter.widget-state+json"
#: the kernel's widget state as a user expression (empty, and ipywidgets not imported, where no cell imported it)
STATE = "__import__('IPython').display.JSON(__import__('ipywidgets').Widget.get_manager_state()"
STATE += " if 'ipywidgets' in __import__('sys').modules else {})"
RUN = pytest.StashKey[dict]()


class CourseKernel(nbval.plugin.RunningKernel):
    """nbval's kernel, started with the book's environment (twice if need be) and read while a cell runs."""

    def __init__(self, *args, **kw) -> None:
        self.iopub = collections.deque()  # the messages read while a cell ran, which nbval has not yet
        for attempt in range(KERNEL_STARTS):
            try:
                with mock.patch.dict(os.environ, STATIC):
                    return super().__init__(*args, **kw)
            except RuntimeError as err:  # a port it was given was taken before the kernel could bind it
                if attempt + 1 == KERNEL_STARTS or "Kernel died before replying" not in str(err):
                    raise

    def execute_cell_input(self, cell_input, allow_stdin=None):
        # with the kernel's history, as the book's executor runs a cell: its execution counts and tracebacks
        return self.kc.execute(cell_input, store_history=True, allow_stdin=allow_stdin, stop_on_error=False)

    def get_message(self, stream, timeout=None):
        if stream == "iopub" and self.iopub:
            return self.iopub.popleft()
        return super().get_message(stream, timeout=timeout)

    def await_reply(self, msg_id, timeout=None) -> None:
        end = time.monotonic() + (math.inf if timeout is None else timeout)
        poller = zmq.Poller()
        for channel in (self.kc.shell_channel, self.kc.iopub_channel):
            poller.register(channel.socket, zmq.POLLIN)
        while True:
            ready = dict(poller.poll(1000 * min(1.0, max(end - time.monotonic(), 0))))
            while self.kc.iopub_channel.msg_ready():
                self.iopub.append(self.kc.get_iopub_msg())
            if self.kc.shell_channel.socket in ready:
                try:
                    return super().await_reply(msg_id, timeout=0)  # nbval's, on the replies that came
                except Empty:
                    continue
            if not self.is_alive():
                self.stop()
                raise RuntimeError("the kernel died while the cell ran")
            if time.monotonic() >= end:
                raise Empty


def pytest_addoption(parser) -> None:
    parser.getgroup("nbval").addoption(
        "--book-build", default=str(stale.BUILD), help="the book's build folder, for the executed notebooks"
    )


def pytest_configure(config) -> None:
    nbval.plugin.RunningKernel = CourseKernel  # what nbval starts for each notebook
    if not any(arg.startswith("--nbval-cell-timeout") for arg in config.invocation_params.args):
        config.option.nbval_cell_timeout = TIMEOUT
    if getattr(config.option, "dist", "no") == "load":  # plain -n would hand out single cells
        config.option.dist = "loadfile"


def _run(item) -> dict:
    """The run of an item's notebook so far: its bytes, start, first failed cell and outputs by cell."""
    if RUN not in item.parent.stash:
        source = item.path.read_bytes()
        same = nbformat.reads(source.decode(), 4) == item.parent.nb  # the bytes of what nbval runs
        item.parent.stash[RUN] = {"source": source, "start": time.perf_counter(), "keep": same, "outputs": {}}
    return item.parent.stash[RUN]


def _skipped(cell) -> bool:
    """Whether the book's executor (nbclient) leaves a code cell out."""
    return not cell.source.strip() or "skip-execution" in cell.metadata.get("tags", [])


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item) -> None:
    if isinstance(item, nbval.plugin.IPyNbCell) and "failed" in _run(item):
        pytest.skip(f"a cell above failed (Cell {_run(item)['failed']})")
    if isinstance(item, nbval.plugin.IPyNbCell) and _skipped(item.cell):
        pytest.skip("the book does not execute this cell")


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    report = yield
    if isinstance(item, nbval.plugin.IPyNbCell) and not report.skipped:
        run = _run(item)
        if report.failed:
            run.setdefault("failed", item.cell_num)
        elif report.when == "call":
            run["outputs"][item.cell_num] = item.test_outputs
            run["keep"] &= "unhandled iopub msg" not in report.capstdout  # nbval dropped a message
            raised = any(out.output_type == "error" for out in item.test_outputs)
            run["keep"] &= not raised or "raises-exception" in item.cell.metadata.get("tags", [])
    return report


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item, nextitem):
    try:  # after a notebook's last item, before nbval stops its kernel
        if isinstance(item, nbval.plugin.IPyNbCell) and getattr(nextitem, "parent", None) is not item.parent:
            _keep(item)
    finally:
        yield


def _keep(item) -> None:
    """Save a course notebook that passed whole for the book, or forget the one saved before."""
    if item.path.parent != KEPT:
        return
    run, build = _run(item), Path(item.config.getoption("book_build"))
    if "failed" in run or not run["keep"]:
        return stale.discard_executed(item.path, build=build)
    nb = nbformat.reads(run["source"].decode(), 4)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    if len(run["outputs"]) < sum(not _skipped(cell) for cell in code):
        return  # cells were left out (-k, NBVAL_SKIP): the book executes the notebook itself
    count = 0
    for k, cell in enumerate(code):
        if not _skipped(cell):
            count += 1
            cell.execution_count, cell.outputs = count, nbformat.from_dict(run["outputs"][k])
    kc = item.parent.kernel.kc
    nb.metadata.language_info = kc.kernel_info(reply=True, timeout=60)["content"]["language_info"]
    reply = kc.execute("", silent=True, store_history=False, user_expressions={"s": STATE}, reply=True, timeout=60)
    state = reply["content"]["user_expressions"]["s"]["data"]["application/json"]
    if state.get("state"):
        nb.metadata.widgets = {WIDGETS: state}
    stale.save_executed(item.path, run["source"], nb, time.perf_counter() - run["start"], build=build)
