"""``tools/stale.py``: the book shows outputs of the current code, whether it executed them or the tests did."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import nbformat
import pytest
from jupyter_cache import get_cache

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import stale  # noqa: E402  (tools/stale.py)

ROBOT = ROOT / "notebooks" / "A1_robot_and_dynamics.ipynb"  # imports robot, viz and dynamics, not planning
PLANNING = ROOT / "notebooks" / "04_2_roadmap.ipynb"  # imports planning


def _names(paths) -> set[str]:
    return {p.stem for p in paths}


def _edit_recorded(build: Path, component: str) -> None:
    stamp = build / ".package-hashes.json"
    hashes = json.loads(stamp.read_text())
    hashes[component] = "edited"
    stamp.write_text(json.dumps(hashes))


def _executed(path: Path, text: str):
    """The notebook as if executed: its first code cell printed ``text``."""
    nb = nbformat.read(path, as_version=4)
    cell = next(c for c in nb.cells if c.cell_type == "code")
    cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text=text)]
    return nb


def _cached_output(build: Path, path: Path) -> str | None:
    """What the book would show as the first code cell's output of ``path`` (None: it would execute it)."""
    cache = get_cache(build / stale.CACHE)
    try:
        _, merged = cache.merge_match_into_notebook(nbformat.read(path, as_version=4))
    except KeyError:
        return None
    return next(c for c in merged.cells if c.cell_type == "code").outputs[0]["text"]


def _save(build: Path, path: Path, text: str, source: bytes | None = None) -> None:
    source = path.read_bytes() if source is None else source
    stale.save_executed(path, source, _executed(path, text), 1.0, build=build)


def test_a_first_build_marks_nothing_and_records_the_package(tmp_path):
    assert stale.main(tmp_path, touch=False) == ([], [])
    recorded = json.loads((tmp_path / ".package-hashes.json").read_text())
    assert {"robot", "planning", "trajectory", "sppto", "viz"} <= set(recorded)


def test_an_unchanged_package_marks_nothing(tmp_path):
    stale.main(tmp_path, touch=False)
    assert stale.main(tmp_path, touch=False) == ([], [])


def test_a_changed_module_marks_the_notebooks_that_use_it_and_only_those(tmp_path):
    stale.main(tmp_path, touch=False)
    _edit_recorded(tmp_path, "planning")
    marked = _names(stale.main(tmp_path, touch=False)[0])
    assert {"04_2_roadmap", "04_3_genetic_algorithm", "06_1_one_problem"} <= marked  # planning, and sppto on it
    assert not marked & {"02_3_workspace_and_conditioning", "A1_robot_and_dynamics"}  # robot, viz, dynamics only


def test_a_change_low_in_the_layers_reaches_every_notebook_above_it(tmp_path):
    stale.main(tmp_path, touch=False)
    _edit_recorded(tmp_path, "kinematics")
    marked = _names(stale.main(tmp_path, touch=False)[0])
    everything = {p.stem for p in (ROOT / "notebooks").glob("*.ipynb")}
    using_package = {p.stem for p in (ROOT / "notebooks").glob("*.ipynb") if stale.graph.notebook_imports(p)}
    assert marked == using_package and using_package <= everything


def test_a_build_without_a_record_marks_every_notebook(tmp_path):
    (tmp_path / ".doctrees").mkdir()
    assert len(stale.main(tmp_path, touch=False)[0]) == len(list((ROOT / "notebooks").glob("*.ipynb")))


def test_outputs_of_the_tests_go_to_the_book_once(tmp_path):
    _save(tmp_path, PLANNING, "from the tests\n")
    marked, taken = stale.main(tmp_path, touch=False)
    assert (marked, taken) == ([], [PLANNING])
    assert _cached_output(tmp_path, PLANNING) == "from the tests\n"
    assert not list((tmp_path / stale.EXECUTED).iterdir())  # used up
    assert stale.main(tmp_path, touch=False) == ([], [])


@pytest.mark.parametrize("what", ["package", "notebook"])
def test_outputs_of_the_tests_from_other_code_are_thrown_away(tmp_path, what):
    if what == "package":  # the tests ran with another planning module than the book has now
        _save(tmp_path, PLANNING, "old code\n")
        record = tmp_path / stale.EXECUTED / f"{PLANNING.stem}.json"
        state = json.loads(record.read_text())
        state["package"]["planning"] = "edited"
        record.write_text(json.dumps(state))
    else:  # the notebook was edited after the tests ran it
        _save(tmp_path, PLANNING, "old notebook\n", source=PLANNING.read_bytes() + b" ")
    assert stale.main(tmp_path, touch=False) == ([], [])
    assert _cached_output(tmp_path, PLANNING) is None
    assert not list((tmp_path / stale.EXECUTED).iterdir())


def test_a_changed_module_drops_the_cached_outputs_of_its_notebooks_only(tmp_path):
    _save(tmp_path, PLANNING, "planning\n")
    _save(tmp_path, ROBOT, "robot\n")
    stale.main(tmp_path, touch=False)
    _edit_recorded(tmp_path, "planning")
    marked, taken = stale.main(tmp_path, touch=False)
    assert PLANNING in marked and ROBOT not in marked and taken == []
    assert _cached_output(tmp_path, PLANNING) is None
    assert _cached_output(tmp_path, ROBOT) == "robot\n"


def test_without_a_record_of_the_package_every_cached_output_goes(tmp_path):
    _save(tmp_path, ROBOT, "robot\n")
    stale.main(tmp_path, touch=False)
    (tmp_path / ".package-hashes.json").unlink()
    stale.main(tmp_path, touch=False)
    assert _cached_output(tmp_path, ROBOT) is None


def test_a_failed_notebook_forgets_what_the_tests_saved(tmp_path):
    _save(tmp_path, ROBOT, "robot\n")
    stale.discard_executed(ROBOT, build=tmp_path)
    assert not list((tmp_path / stale.EXECUTED).iterdir())
