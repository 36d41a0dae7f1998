"""The course's kernel (tools/kernelspec.py, deltacourse/jupyter_kernel.py): encrypted, so the build log stays quiet."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

SPEC = Path(sys.prefix) / "share" / "jupyter" / "kernels" / "python3" / "kernel.json"
WARNING = "without encryption"


def _notebook(path: Path) -> Path:
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("print(6 * 7)")])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


def _execute(nb: Path, capfd, kernel: str = "python3") -> tuple[nbformat.NotebookNode, str]:
    """Run a notebook as the book's builder runs it (nbclient); returns it and what its kernel wrote to stderr."""
    executed = NotebookClient(nbformat.read(nb, 4), kernel_name=kernel, timeout=120).execute()
    return executed, capfd.readouterr().err  # the kernel writes to the stderr it inherits


@pytest.mark.skipif(not SPEC.exists(), reason="the course's kernel is installed by make")
def test_the_course_kernel_names_the_encrypting_provisioner():
    spec = json.loads(SPEC.read_text())
    assert spec["metadata"]["kernel_provisioner"]["provisioner_name"] == "deltacourse-encrypted"


@pytest.mark.skipif(not SPEC.exists(), reason="the course's kernel is installed by make")
def test_a_notebook_runs_without_the_plain_text_warning_and_a_plain_kernel_would_warn(tmp_path, capfd, monkeypatch):
    nb = _notebook(tmp_path / "nb.ipynb")
    executed, stderr = _execute(nb, capfd)
    assert WARNING not in stderr
    assert executed.cells[0].outputs[0]["text"] == "42\n"
    # the same kernel without the provisioner: the warning the course's kernel avoids
    spec = json.loads(SPEC.read_text())
    spec["metadata"].pop("kernel_provisioner")
    plain = tmp_path / "kernels" / "plain"
    plain.mkdir(parents=True)
    (plain / "kernel.json").write_text(json.dumps(spec))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path))
    executed, stderr = _execute(nb, capfd, "plain")
    assert executed.cells[0].outputs[0]["text"] == "42\n"
    assert WARNING in stderr
