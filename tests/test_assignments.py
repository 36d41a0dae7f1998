"""The graded assignments (tools/assignments.py): the course folder of every chapter.

For every chapter: the released notebooks (nbgrader's own preprocessors with the course's configuration)
show the students' edition's skeletons and no solution, seed or model answer; every code exercise has
one autograded test cell and every open question one manually graded cell. nbgrader's real cycle, with
the verification of ``deltacourse grade``, is tests/test_grading.py.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from traitlets.config import PyFileConfigLoader

from deltacourse import exercises as ex

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import assignments  # noqa: E402

SEED = 4711
CHAPTER = 1  # the cycle runs the assignment of this chapter


def _source(cell) -> str:
    return "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]


def _released(course: Path, path: Path):
    """A source notebook as nbgrader's generate_assignment releases it, with the course's configuration."""
    from nbgrader.preprocessors import ClearHiddenTests, ClearSolutions  # nbgrader loads in a second: here only

    config = PyFileConfigLoader("nbgrader_config.py", path=str(course)).load_config()
    nb = nbformat.read(path, as_version=4)
    for pp in (ClearSolutions(config=config), ClearHiddenTests(config=config)):
        nb, _ = pp.preprocess(nb, {})
    return nb


def _grade_cells(nb) -> dict:
    return {c.metadata["nbgrader"]["grade_id"]: c for c in nb.cells if "nbgrader" in c.metadata}


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("course")
    return out, assignments.write_course(out, seed=SEED)


# ====================================================================== every chapter's assignment
def test_every_chapter_with_exercises_is_an_assignment(course):
    out, written = course
    assert sorted(written) == [f"ch{n}" for n in assignments.chapters()]
    for chapter, checks in ex.CHECKS.items():
        graded = {e.check for e in written[f"ch{chapter}"] if e.check}
        assert {c.__name__ for c in checks} <= graded, chapter
    for name, exercises in written.items():
        assert exercises, name
        assert len({e.label for e in exercises}) == len(exercises)
        for e in exercises:
            assert (e.points == assignments.CODE_POINTS) if e.check else (e.points == assignments.OPEN_POINTS)
            assert (out / "source" / name / e.notebook).exists()
    assert f"GRADING_SEED = {SEED}" in (out / "nbgrader_config.py").read_text()


def test_graded_cells_of_every_notebook(course):
    out, written = course
    for name, exercises in written.items():
        for notebook in {e.notebook for e in exercises}:
            nb = nbformat.read(out / "source" / name / notebook, as_version=4)
            cells = _grade_cells(nb)
            for e in (e for e in exercises if e.notebook == notebook):
                if e.check:
                    test, answer = cells[f"{e.label}-test"], cells[f"{e.label}-answer"]
                    assert test.metadata.nbgrader["grade"] and test.metadata.nbgrader["locked"]
                    assert test.metadata.nbgrader["points"] == e.points
                    assert answer.metadata.nbgrader["solution"] and not answer.metadata.nbgrader["grade"]
                    src = test.source
                    visible = src.split("### BEGIN HIDDEN TESTS")[0]
                    assert visible.startswith(f"# Graded: {e.check} on hidden cases") and "seed" not in visible
                    assert f'_check(globals().get("{e.function}"), seed={e.seed})' in src
                    assert e.check in ex.__all__ and e.seed != 0
                    compile(src, f"{notebook}:{e.label}-test", "exec")
                    compile(answer.source, f"{notebook}:{e.label}-answer", "exec")
                else:
                    cell = cells[f"{e.label}-answer"]
                    assert cell.cell_type == "markdown" and cell.metadata.nbgrader["points"] == e.points
                    assert cell.metadata.nbgrader["grade"] and cell.metadata.nbgrader["solution"]
            nbformat.validate(nb)


def test_released_notebooks_show_the_skeletons_and_no_solution(course):
    out, written = course
    for name, exercises in written.items():
        seeds = [str(e.seed) for e in exercises if e.seed] + [str(SEED)]
        for path in sorted((out / "source" / name).glob("*.ipynb")):
            lecturer = json.loads((ROOT / "notebooks" / path.name).read_text())
            solutions = [c for c in lecturer["cells"] if "solution" in c["metadata"].get("tags", [])]
            skeletons = [c["metadata"]["deltacourse"]["skeleton"] for c in solutions if "deltacourse" in c["metadata"]]
            released = _released(out, path)
            start = next(i for i, c in enumerate(released.cells) if "## Exercises" in c.source)
            text = "\n".join(c.source for c in released.cells[start:])  # what the page's text does not show
            answers = [c for gid, c in _grade_cells(released).items() if gid.endswith(("-answer", "-code"))]
            code = [c.source.rstrip("\n") for c in answers if c.cell_type == "code"]
            assert code == [s.rstrip("\n") for s in skeletons], path.name
            for c in answers:
                if c.cell_type == "markdown":
                    assert c.source.endswith("YOUR ANSWER HERE")
            assert "BEGIN SOLUTION" not in text and "HIDDEN TESTS" not in text and "{solution}" not in text
            for seed in seeds:
                assert not re.search(rf"\b{seed}\b", text), (path.name, seed)
            for sol in solutions:
                skeleton = sol["metadata"].get("deltacourse", {}).get("skeleton", "")
                for line in _source(sol).splitlines():
                    line = line.strip()
                    if len(line) >= 20 and not line.startswith("#") and line not in skeleton:
                        assert line not in text, f"{path.name} releases the solution line {line!r}"


def test_writing_again_keeps_the_seed_and_the_gradebook(tmp_path):
    first = assignments.write_course(tmp_path, [CHAPTER])
    (tmp_path / "gradebook.db").write_text("kept")
    (tmp_path / "release").mkdir()
    again = assignments.write_course(tmp_path, [CHAPTER])
    assert [e.seed for e in first["ch1"]] == [e.seed for e in again["ch1"]]
    assert (tmp_path / "gradebook.db").read_text() == "kept" and (tmp_path / "release").is_dir()
    other = assignments.write_course(tmp_path, [CHAPTER], seed=SEED + 1)
    assert assignments.existing_seed(tmp_path) == SEED + 1
    assert {e.seed for e in other["ch1"] if e.seed}.isdisjoint({e.seed for e in first["ch1"]})


def test_make_assignments_writes_the_course_folder(tmp_path):
    run = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "assignments.py"), "--out", str(tmp_path), "--chapters", "1", "2"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    assert "ch1: 2 notebooks, 3 autograded exercises" in run.stdout
    assert sorted(p.name for p in (tmp_path / "source").iterdir()) == ["ch1", "ch2"]
