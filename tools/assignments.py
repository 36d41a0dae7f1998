"""The graded assignments: an nbgrader course folder written from the lecturer's notebooks.

Usage (``make assignments`` calls it; the steps after it are on the book's page for lecturers)::

    python tools/assignments.py                              # every chapter, into _build/assignments
    python tools/assignments.py --chapters 1 2 --seed 4711   # some chapters, a seed of your choice

It writes the course folder ``--out`` (default ``_build/assignments``):

* ``nbgrader_config.py``: nbgrader's configuration of the course and the seed of the hidden cases;
* ``source/chN/<page>.ipynb``: one assignment per chapter, one notebook per page with exercises.

A page becomes an assignment notebook as follows. Its text and code stay as they are (outputs
cleared); under ``## Exercises`` every exercise directive becomes a heading with its points, and

* a **code exercise** (its solution cell's skeleton calls a check of :mod:`deltacourse.exercises`)
  gets an *answer cell*: the skeleton of the students' edition with the lecturer's solution in an
  nbgrader solution region, which ``nbgrader generate_assignment`` removes, so that the released cell
  is exactly the skeleton; and an autograded *test cell* whose hidden part calls the check with a seed
  that only the lecturer's source holds, inside :func:`deltacourse.exercises.runner.grading` (the
  package's own answer is unavailable to the student's function), prints the check's message and
  returns ``points * n_passed / n_cases``, which nbgrader takes as the cell's partial credit;
* an **open question** gets the skeleton of its investigation (if it has one, as an answer cell) and
  a manually graded *written answer* cell holding the lecturer's model answer in a solution region
  (released as "YOUR ANSWER HERE").

The ``{solution}`` explanations are left out. Writing again keeps the seed of an existing course
folder (``--seed`` sets another), replaces only ``source/`` and the configuration, and leaves
nbgrader's database, the releases and the submissions alone.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import re
import secrets
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

from editions import ROOT, strip_solution_directives

from deltacourse.grade.cells import test_cell_source

CODE_POINTS = 10  # an autograded code exercise
OPEN_POINTS = 5  # a manually graded open question
CHECK_CALL = re.compile(r"\b(check_\w+)\((\w+)")
EXERCISE = re.compile(r"^(?P<fence>`{3,}|:{3,})\{exercise\}[ \t]*(?P<title>.*)$")
HAS_EXERCISE = re.compile(r"^(`{3,}|:{3,})\{exercise\}", re.M)
EXERCISES_HEADING = re.compile(r"^## Exercises[ \t]*$", re.M)
SEED_LINE = re.compile(r"^GRADING_SEED = (\d+)$", re.M)
COURSE_NOTE = (
    "Write your code in the cells with a skeleton and run the check at their end as often as you like: it tries\n"
    "your function on cases you have not seen and says which one goes wrong. When your work is graded, each\n"
    "function is checked again on other hidden cases and earns its points in proportion to the cases it gets\n"
    "right; the package's own implementation of the exercise is not available to it then. Answer the questions\n"
    'in the cells that read "YOUR ANSWER HERE"; they are graded by hand.'
)


# ====================================================================== the pieces of a page
def _source(cell: dict) -> str:
    return "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]


def _tags(cell: dict) -> list:
    return list(cell.get("metadata", {}).get("tags", []))


def _skeleton(cell: dict) -> str | None:
    return cell.get("metadata", {}).get("deltacourse", {}).get("skeleton")


def exercise_seed(base: int, label: str) -> int:
    """The seed of one exercise's hidden cases: drawn from the course's seed and the exercise's label.

    >>> exercise_seed(4711, "ex-kin-1") == exercise_seed(4711, "ex-kin-1") != exercise_seed(4711, "ex-kin-2")
    True
    >>> 0 < exercise_seed(0, "ex-robot-1") < 2**31
    True
    """
    digest = hashlib.sha256(f"{base}:{label}".encode()).digest()
    return int.from_bytes(digest[:4], "big") % (2**31 - 1) + 1


def exercise_heading(markdown: str, points: int, skeleton: str | None = None) -> tuple[str, str]:
    """``(label, text)`` of an ``{exercise}`` directive: the fences and options become a heading with points.

    A code block that repeats the skeleton is left out: the answer cell under the exercise holds it.

    >>> md = "````{exercise} Longer arms\\n:label: ex-a\\n\\nWrite `f`.\\n\\n```python\\nf = 1\\n```\\n````"
    >>> label, text = exercise_heading(md, 10, skeleton="f = 1\\n")
    >>> label
    'ex-a'
    >>> print(text)
    ### Exercise: Longer arms (10 points)
    <BLANKLINE>
    Write `f`.
    """
    lines = markdown.strip("\n").split("\n")
    m = EXERCISE.match(lines[0].strip())
    if not m or lines[-1].strip() != m.group("fence"):
        raise ValueError(f"not an {{exercise}} directive: {markdown[:60]!r}")
    body, label = lines[1:-1], ""
    while body and body[0].startswith(":"):
        option = re.match(r"^:(\w+):\s*(.*)$", body.pop(0))
        if option and option.group(1) == "label":
            label = option.group(2).strip()
    if not label:
        raise ValueError(f"the exercise {m.group('title')!r} has no :label:")
    text = "\n".join(body).strip("\n")
    if skeleton:
        block = re.compile(r"\n*^```python\n(?P<code>.*?)^```$", re.M | re.S)
        text = block.sub(lambda b: "" if b.group("code").strip() == skeleton.strip() else b.group(0), text)
    s = "" if points == 1 else "s"
    return label, f"### Exercise: {m.group('title').strip()} ({points} point{s})\n\n{text.strip()}"


def answer_source(skeleton: str, solution: str) -> str:
    """The answer cell: the skeleton with the lecturer's solution in an nbgrader solution region.

    The region stands in for the skeleton's last blank line before its check (or is appended), and
    nbgrader's code stub is empty: the released cell is the skeleton, line for line. The solution's
    own call of the check is left out, so that the lecturer's source prints the verdict once, at the end.

    >>> sk = "def f(x):\\n    raise NotImplementedError\\n\\n\\nprint(check_f(f))\\n"
    >>> print(answer_source(sk, "def f(x):\\n    return x\\n\\n\\nprint(check_f(f))\\nprint(f(2))"))
    def f(x):
        raise NotImplementedError
    <BLANKLINE>
    ### BEGIN SOLUTION
    def f(x):
        return x
    <BLANKLINE>
    <BLANKLINE>
    print(f(2))
    ### END SOLUTION
    print(check_f(f))
    """
    lines = skeleton.rstrip("\n").split("\n")
    calls = [i for i, line in enumerate(lines) if CHECK_CALL.search(line) and not line.startswith((" ", "#"))]
    tail = lines[calls[0] :] if calls else []
    blanks = [i for i in range(calls[0] if calls else len(lines)) if not lines[i].strip()]
    own = [line for line in solution.rstrip("\n").split("\n") if line not in tail]
    region = ["### BEGIN SOLUTION", *own, "### END SOLUTION"]
    if calls and blanks:
        at = blanks[-1]
        return "\n".join(lines[:at] + region + lines[at + 1 :])
    return "\n".join(lines + region)


def _nbgrader(grade_id: str, *, grade: bool, solution: bool, locked: bool, points: int | None = None) -> dict:
    """A cell's nbgrader metadata (schema 3): answer cell, autograded test cell, manually graded answer."""
    meta = {"grade": grade, "grade_id": grade_id, "locked": locked, "schema_version": 3, "solution": solution}
    meta["task"] = False
    if points is not None:
        meta["points"] = points
    return {"nbgrader": meta}


def _code(cell_id: str, source: str, metadata: dict | None = None) -> dict:
    return {
        "cell_type": "code",
        "execution_count": None,
        "id": cell_id,
        "metadata": metadata or {},
        "outputs": [],
        "source": source,
    }


def _markdown(cell_id: str, source: str, metadata: dict | None = None) -> dict:
    return {"cell_type": "markdown", "id": cell_id, "metadata": metadata or {}, "source": source}


# ====================================================================== a page and a chapter
def split_exercises(markdown: str) -> list[str]:
    """A Markdown text cut into pieces so that every ``{exercise}`` directive is a piece of its own.

    >>> split_exercises("## Exercises\\n\\nIntro.\\n\\n````{exercise} A\\n:label: a\\nDo.\\n````\\nAfter.")
    ['## Exercises\\n\\nIntro.', '````{exercise} A\\n:label: a\\nDo.\\n````', 'After.']
    """
    pieces, current, fence = [], [], None
    for line in markdown.split("\n"):
        m = EXERCISE.match(line.strip()) if fence is None else None
        if m:
            pieces.append("\n".join(current))
            current, fence = [line], m.group("fence")
        elif fence is not None and line.strip() == fence:
            pieces.append("\n".join(current + [line]))
            current, fence = [], None
        else:
            current.append(line)
    if fence is not None:
        raise ValueError(f"an {{exercise}} directive is not closed: {current[0]!r}")
    pieces.append("\n".join(current))
    return [piece.strip("\n") for piece in pieces if piece.strip()]


def _pieces(cells: list) -> list:
    """The cells, with every Markdown cell that holds an exercise cut into pieces (one cell each)."""
    out = []
    for cell in cells:
        if cell["cell_type"] != "markdown" or "{exercise}" not in _source(cell):
            out.append(cell)
            continue
        for k, piece in enumerate(split_exercises(_source(cell))):
            out.append({**cell, "id": f"{cell.get('id', 'md')}-{k}", "source": piece})
    return out


@dataclass(frozen=True)
class Exercise:
    """One exercise of an assignment, as the tests and the report read it."""

    notebook: str  # the page's file name
    label: str  # the exercise's label, e.g. "ex-kin-1"; the grade ids are "<label>-answer", "<label>-test"
    check: str | None  # the check's name for a code exercise, None for an open question
    function: str | None  # the student's function that the check gets
    points: int
    seed: int | None  # the seed of the hidden cases (code exercises)


def _exercise_cells(cells: list, base_seed: int, notebook: str) -> tuple[list, list[Exercise]]:
    """The exercise part of a page (from the ``## Exercises`` heading on) as assignment cells."""
    groups: list[list] = [[]]
    for cell in _pieces(cells):
        if cell["cell_type"] == "markdown" and EXERCISE.match(_source(cell).strip().split("\n")[0]):
            groups.append([])
        groups[-1].append(cell)
    head = _source(groups[0][0])
    cut = EXERCISES_HEADING.search(head)
    out = [_markdown(groups[0][0].get("id", "exercises"), head[: cut.end()] + "\n\n" + COURSE_NOTE)]
    out += [_plain(c) for c in groups[0][1:] if _plain(c)]
    exercises = []
    for group in groups[1:]:
        solutions = [c for c in group if c["cell_type"] == "code" and "solution" in _tags(c)]
        if len(solutions) > 1:
            raise ValueError(f"{notebook}: an exercise with {len(solutions)} solution cells")
        sol = solutions[0] if solutions else None
        skeleton = _skeleton(sol) if sol else None
        call = CHECK_CALL.search(skeleton or "")
        points = CODE_POINTS if call else OPEN_POINTS
        label, text = exercise_heading(_source(group[0]), points, skeleton if call else None)
        out.append(_markdown(group[0].get("id", label), text))
        for cell in group[1:]:
            if cell is sol:
                if skeleton:  # the student's code: graded by the test cell, or the start of an investigation
                    grade_id = f"{label}-answer" if call else f"{label}-code"
                    meta = _nbgrader(grade_id, grade=False, solution=True, locked=False)
                    out.append(_code(grade_id, answer_source(skeleton, _source(cell)), meta))
                if call:
                    check, function, seed = call.group(1), call.group(2), exercise_seed(base_seed, label)
                    meta = _nbgrader(f"{label}-test", grade=True, solution=False, locked=True, points=points)
                    out.append(_code(f"{label}-test", test_cell_source(check, function, seed, points), meta))
                    exercises.append(Exercise(notebook, label, check, function, points, seed))
            elif cell["cell_type"] == "markdown" and "{solution}" in _source(cell):
                if not call:
                    answer = _solution_text(_source(cell))
                    meta = _nbgrader(f"{label}-answer", grade=True, solution=True, locked=False, points=points)
                    region = f"**Your answer:**\n\n### BEGIN SOLUTION\n{answer}\n### END SOLUTION"
                    out.append(_markdown(f"{label}-answer", region, meta))
                    exercises.append(Exercise(notebook, label, None, None, points, None))
                rest = strip_solution_directives(_source(cell))
                if rest.strip():
                    out.append(_markdown(cell.get("id", label) + "-text", rest))
            elif _plain(cell):
                out.append(_plain(cell))
    return out, exercises


def _solution_text(markdown: str) -> str:
    """The body of the (first) ``{solution}`` directive of a Markdown cell, without fences and options."""
    lines = markdown.strip("\n").split("\n")
    start = next(i for i, line in enumerate(lines) if "{solution}" in line)
    fence = re.match(r"^\s*(`{3,}|:{3,})", lines[start]).group(1)
    end = next(i for i in range(start + 1, len(lines)) if lines[i].strip() == fence)
    body = [line for line in lines[start + 1 : end] if not re.match(r"^:\w+:", line)]
    return "\n".join(body).strip("\n")


def _plain(cell: dict) -> dict | None:
    """A cell of the page as it stands in the assignment: outputs cleared, solutions out (None: left out)."""
    cell = copy.deepcopy(cell)
    if cell["cell_type"] == "code":
        if "solution" in _tags(cell):  # a solution outside an exercise: its skeleton, as in the students' edition
            if not _skeleton(cell):
                return None
            cell["source"] = _skeleton(cell)
            cell["metadata"] = {"tags": ["exercise"]}
        cell["outputs"], cell["execution_count"] = [], None
    elif cell["cell_type"] == "markdown" and "{solution}" in _source(cell):
        cell["source"] = strip_solution_directives(_source(cell))
        if not cell["source"].strip():
            return None
    return cell


def assignment_notebook(nb: dict, base_seed: int, notebook: str) -> tuple[dict, list[Exercise]]:
    """The assignment version of one page (``nb`` as JSON) and its exercises."""
    cells = nb["cells"]
    start = next(
        (i for i, c in enumerate(cells) if c["cell_type"] == "markdown" and EXERCISES_HEADING.search(_source(c))),
        None,
    )
    if start is None:
        raise ValueError(f"{notebook} has no '## Exercises' heading")
    before = [c for c in map(_plain, cells[:start]) if c]
    part, exercises = _exercise_cells(cells[start:], base_seed, notebook)
    out = copy.deepcopy(nb)
    out["cells"] = before + part
    out["nbformat"], out["nbformat_minor"] = 4, max(5, nb.get("nbformat_minor", 5))
    return out, exercises


def pages(chapter: int, notebooks: Path = ROOT / "notebooks") -> list[Path]:
    """The chapter's pages that have exercises, in order."""
    found = []
    for path in sorted(notebooks.glob(f"{chapter:02d}_*.ipynb")):
        cells = json.loads(path.read_text())["cells"]
        if any(c["cell_type"] == "markdown" and HAS_EXERCISE.search(_source(c)) for c in cells):
            found.append(path)
    return found


def chapters(notebooks: Path = ROOT / "notebooks") -> list[int]:
    """The chapters (numbered pages ``NN_*``, not the appendix) with at least one exercise."""
    numbers = sorted({int(p.name[:2]) for p in notebooks.glob("[0-9][0-9]_*.ipynb")})
    return [n for n in numbers if pages(n, notebooks)]


# ====================================================================== the course folder
CONFIG = '''"""nbgrader's configuration of the course's graded assignments (written by tools/assignments.py).

Run nbgrader in this folder with the course's environment first on PATH (its alembic, its python3 kernel);
the lecturers' page of the book (book/lecturers.md) has the steps.
"""

from nbconvert.preprocessors import CSSHTMLHeaderPreprocessor
from nbgrader.preprocessors import ClearHiddenTests, GetGrades

c = get_config()  # noqa: F821 - nbgrader provides it when it reads this file

c.CourseDirectory.course_id = "deltacourse"
# the released answer cell is the skeleton line for line: the solution region stands in for a blank line
c.ClearSolutions.code_stub = {{"python": ""}}
c.ClearSolutions.text_stub = "YOUR ANSWER HERE"
# every page runs as a whole; its longest cell takes seconds. A kernel that now and then waits before a cell
# (ipykernel 7 with nbgrader) goes on when the timeout expires, with the right result
c.Execute.timeout = 120
# a student's kernel is stopped at once when the notebook has run, instead of being asked to wind down
c.Execute.shutdown_kernel = "immediate"
# the feedback shows the test cells' output (the check's message, the points), not their hidden seed
c.GenerateFeedback.preprocessors = [GetGrades, ClearHiddenTests, CSSHTMLHeaderPreprocessor]

# the seed of the hidden cases: each exercise's seed is drawn from it and its label; keep it secret
# (a new one: python tools/assignments.py --seed N)
GRADING_SEED = {seed}
'''


def existing_seed(out: Path) -> int | None:
    """The seed of the course folder ``out`` if it has a configuration written by this tool."""
    config = out / "nbgrader_config.py"
    m = SEED_LINE.search(config.read_text()) if config.exists() else None
    return int(m.group(1)) if m else None


def write_course(
    out: Path, chapter_numbers: list[int] | None = None, seed: int | None = None, notebooks: Path = ROOT / "notebooks"
) -> dict[str, list[Exercise]]:
    """Write the course folder: configuration and ``source/chN``; returns each assignment's exercises."""
    base = seed if seed is not None else existing_seed(out)
    base = base if base is not None else secrets.randbelow(2**31 - 2) + 1
    out.mkdir(parents=True, exist_ok=True)
    (out / "nbgrader_config.py").write_text(CONFIG.format(seed=base))
    written: dict[str, list[Exercise]] = {}
    for chapter in chapter_numbers or chapters(notebooks):
        found = pages(chapter, notebooks)
        if not found:
            raise ValueError(f"chapter {chapter} has no page with exercises")
        name = f"ch{chapter}"
        target = out / "source" / name
        if target.exists():
            shutil.rmtree(target)
        target.mkdir(parents=True)
        written[name] = []
        for path in found:
            nb, exercises = assignment_notebook(json.loads(path.read_text()), base, path.name)
            (target / path.name).write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n")
            written[name] += exercises
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "_build" / "assignments", help="the course folder")
    parser.add_argument("--chapters", type=int, nargs="+", help="default: every chapter with exercises")
    parser.add_argument("--seed", type=int, help="seed of the hidden cases (default: the folder's, else a new one)")
    args = parser.parse_args(argv)
    written = write_course(args.out, args.chapters, args.seed)
    for name, exercises in written.items():
        code = [e for e in exercises if e.check]
        points = sum(e.points for e in exercises)
        n_notebooks = len({e.notebook for e in exercises})
        print(
            f"{name}: {n_notebooks} notebook{'s' * (n_notebooks != 1)}, {len(code)} autograded exercises, "
            f"{len(exercises) - len(code)} graded by hand, {points} points"
        )
    print(f"course folder: {args.out} (nbgrader_config.py, source/); next steps: book/lecturers.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
