"""The graded assignments (tools/assignments.py): the course folder of every chapter, and nbgrader's cycle.

For every chapter: the released notebooks (nbgrader's own preprocessors with the course's configuration)
show the students' edition's skeletons and no solution, seed or model answer; every code exercise has
one autograded test cell and every open question one manually graded cell. For chapter 1, nbgrader's
real cycle in a temporary course folder with its default database: generate the assignment, three
students submit (the solution, typical mistakes, the skeletons untouched), autograde, feedback, and
the gradebook: full marks, partial marks with the check's message in the feedback, zero.
"""

from __future__ import annotations

import copy
import html
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest
from scipy.optimize import brentq
from traitlets.config import PyFileConfigLoader

from deltacourse import exercises as ex
from deltacourse.exercises.runner import grading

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


# ====================================================================== nbgrader's cycle, chapter 1
#: the typical mistakes of tests/test_exercises.py's WRONG, as a student writes them (and the package's answer)
MISTAKES = {
    "home_height": "def home_height(robot):\n    return robot.home_z  # the package's answer\n",
    "lumped_masses": (
        "def lumped_masses(robot):\n"
        "    tip = robot.m_elbow + 2 * robot.r * robot.mb\n"
        "    m_arm = robot.ma + tip\n"
        "    m_nt = robot.mc + 6 * (1 - robot.r) * robot.mb      # forgets the payload\n"
        "    ib, r_gb = robot.im + robot.la**2 * (robot.ma / 3 + tip), robot.la * (robot.ma / 2 + tip) / m_arm\n"
        "    return ib, m_nt, m_arm, r_gb\n"
    ),
    "axis_angle": (
        "def axis_angle(robot, z):\n"
        "    theta = brentq(lambda th: robot.fk([th, th, th])[2] - z, -0.5, 1.5, xtol=1e-13)\n"
        "    return np.rad2deg(theta)                             # degrees\n"
    ),
}
HINTS = {
    "home_height": "called DeltaRobot.home_z, the package's own answer to this exercise",
    "lumped_masses": "m_nt is wrong",
    "axis_angle": "this looks like degrees",
}


def _stub(function: str) -> re.Pattern:
    return re.compile(rf"^def {function}\(.*?raise NotImplementedError\(\"your code here\"\)\n", re.M | re.S)


def _nbgrader(course: Path, *args: str) -> str:
    bin_dir = str(Path(sys.executable).parent)  # the course's environment: its alembic, its kernels
    env = {**os.environ, "PATH": bin_dir + os.pathsep + os.environ.get("PATH", ""), "JUPYTER_PREFER_ENV_PATH": "1"}
    try:
        run = subprocess.run(
            [sys.executable, "-m", "nbgrader", *args], cwd=course, env=env, capture_output=True, text=True, timeout=300
        )
    except subprocess.TimeoutExpired as exc:
        log = (exc.stderr or b"").decode(errors="replace") if isinstance(exc.stderr, bytes) else exc.stderr or ""
        pytest.fail(f"nbgrader {' '.join(args)} did not finish in 300 s; its log ends:\n{log[-3000:]}")
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    return run.stderr


def _submit(course: Path, student: str, notebooks: dict) -> None:
    folder = course / "submitted" / student / f"ch{CHAPTER}"
    folder.mkdir(parents=True)
    for name, nb in notebooks.items():
        nbformat.write(nb, folder / name)


@pytest.fixture(scope="module")
def cycle(tmp_path_factory) -> dict:
    """Generate, submit (right, wrong, empty), autograde and give feedback; the lecturer grades by hand."""
    out = tmp_path_factory.mktemp("cycle")
    exercises = assignments.write_course(out, [CHAPTER], seed=SEED)[f"ch{CHAPTER}"]
    _nbgrader(out, "generate_assignment", f"ch{CHAPTER}")
    release = out / "release" / f"ch{CHAPTER}"
    released = {p.name: nbformat.read(p, as_version=4) for p in sorted(release.glob("*.ipynb"))}
    right = {name: nbformat.read(out / "source" / f"ch{CHAPTER}" / name, as_version=4) for name in released}
    first = sorted(right)[0]
    right[first].cells.append(nbformat.v4.new_code_cell("import sys\nprint('kernel prefix:', sys.prefix)"))
    wrong = copy.deepcopy(released)
    for e in exercises:
        cells = _grade_cells(wrong[e.notebook])
        if e.check:
            cell = cells[f"{e.label}-answer"]
            cell.source, n = _stub(e.function).subn(MISTAKES[e.function], cell.source)
            assert n == 1, e.label
        else:
            cells[f"{e.label}-answer"].source = "**Your answer:**\n\nIt gets faster."
    _submit(out, "right", right)
    _submit(out, "wrong", wrong)
    _submit(out, "empty", released)
    # chapter 1's cells take a second or two; a kernel that waits before a cell (ipykernel 7 under nbgrader, now
    # and then) goes on with the right result when the timeout expires
    _nbgrader(out, "autograde", f"ch{CHAPTER}", "--Execute.timeout=20")
    _nbgrader(out, "generate_feedback", f"ch{CHAPTER}")
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{out / 'gradebook.db'}") as gb:
        for e in exercises:
            if not e.check:  # the lecturer gives the right answer its points, in the formgrader or so
                grade = gb.find_grade(f"{e.label}-answer", Path(e.notebook).stem, f"ch{CHAPTER}", "right")
                grade.manual_score, grade.needs_manual_grade = e.points, False  # as the formgrader saves it
        gb.db.commit()
    return {"out": out, "exercises": exercises}


def _grades(cycle: dict, student: str) -> tuple[dict, object]:
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{cycle['out'] / 'gradebook.db'}") as gb:
        sub = gb.find_submission(f"ch{CHAPTER}", student)
        grades = {g.name: (g.score, g.max_score, g.needs_manual_grade) for nb in sub.notebooks for g in nb.grades}
        return grades, (sub.score, sub.max_score, sub.needs_manual_grade)


def _feedback(cycle: dict, student: str) -> str:
    folder = cycle["out"] / "feedback" / student / f"ch{CHAPTER}"
    return html.unescape("\n".join(p.read_text() for p in sorted(folder.glob("*.html"))))


def test_the_solution_earns_full_marks_in_the_venvs_kernel(cycle):
    grades, (score, max_score, manual) = _grades(cycle, "right")
    for e in cycle["exercises"]:
        grade_id = f"{e.label}-test" if e.check else f"{e.label}-answer"
        assert grades[grade_id][:2] == (e.points, e.points), e.label
    assert score == max_score == sum(e.points for e in cycle["exercises"]) and not manual
    first = sorted({e.notebook for e in cycle["exercises"]})[0]
    graded = nbformat.read(cycle["out"] / "autograded" / "right" / f"ch{CHAPTER}" / first, as_version=4)
    printed = [o.get("text", "") for c in graded.cells if c.cell_type == "code" for o in c.outputs]
    assert f"kernel prefix: {sys.prefix}\n" in printed
    assert "Check passed" in _feedback(cycle, "right")


def test_typical_mistakes_earn_partial_marks_and_the_checks_message(cycle):
    grades, (score, max_score, manual) = _grades(cycle, "wrong")
    feedback = _feedback(cycle, "wrong")
    namespace = {"np": np, "brentq": brentq}
    for e in (e for e in cycle["exercises"] if e.check):
        exec(MISTAKES[e.function], namespace)  # noqa: S102 - the student's code, as the kernel ran it
        with grading():
            verdict = getattr(ex, e.check)(namespace[e.function], seed=e.seed)
        expected = round(e.points * verdict.n_passed / verdict.n_cases, 2)
        assert grades[f"{e.label}-test"][0] == pytest.approx(expected), e.label
        assert HINTS[e.function] in verdict.message and verdict.message in feedback
    partial = grades[f"{_label(cycle, 'lumped_masses')}-test"][0]
    assert 0 < partial < assignments.CODE_POINTS  # the hidden robots with a payload are wrong, the others right
    assert grades[f"{_label(cycle, 'home_height')}-test"][0] == 0  # the package's answer earns nothing
    assert manual and score == pytest.approx(partial) and max_score == sum(e.points for e in cycle["exercises"])


def _label(cycle: dict, function: str) -> str:
    return next(e.label for e in cycle["exercises"] if e.function == function)


def test_the_untouched_skeletons_earn_zero(cycle):
    grades, (score, max_score, manual) = _grades(cycle, "empty")
    assert all(g[0] == 0 for g in grades.values()) and score == 0 and max_score > 0
    assert not manual  # an unchanged answer cell scores 0 without a lecturer
    assert "replace the `raise NotImplementedError` of the skeleton by your code" in _feedback(cycle, "empty")


def test_the_hidden_seeds_stay_with_the_lecturer(cycle):
    seeds = [str(e.seed) for e in cycle["exercises"] if e.seed] + [str(SEED)]
    for folder in ("release", "feedback"):
        for path in (cycle["out"] / folder).rglob("*.*"):
            text = path.read_text(errors="replace")
            for seed in seeds:
                assert not re.search(rf"\b{seed}\b", text), (path, seed)
