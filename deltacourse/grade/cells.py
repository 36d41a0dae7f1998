"""The cells of a graded notebook: the hidden test cell, and what of a submission is the student's code.

An assignment notebook (``tools/assignments.py`` writes them) is a page of the book with, for each code
exercise, an *answer cell* (nbgrader's solution cell, grade id ``<label>-answer``) and a locked *test
cell* (``<label>-test``) whose hidden part calls the exercise's check with a seed that only the
lecturer's source holds. :func:`test_cell_source` writes that cell and :func:`read_test_cell` reads it
back, so the two stay one format.

For the verification (:mod:`deltacourse.grade.verify`) a submission is read as :func:`plan` says:

* the page's own cells run **as released** (the release's source, whatever the student did to them),
* the answer cells and any cell the student added are the student's code,
* the test cells are left out (their score is the kernel's; the verification computes its own).

The cells before the first answer cell are the same for every student: they run once, with the
package complete, in the process the students' code is forked from (the *prefix*). A cell the student
added among them runs after them, just before the first answer cell.

Examples
--------
>>> src = test_cell_source("check_ik", "ik", 1234, 10)
>>> read_test_cell(src)
TestCell(check='check_ik', function='ik', seed=1234)
>>> read_test_cell("print('not a test cell')") is None
True
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .._checks import identifier, instance, positive
from .._checks import seed as check_seed

__all__ = ["TestCell", "Step", "Plan", "test_cell_source", "read_test_cell", "plan", "grade_id", "is_answer", "is_test"]

_IMPORT = re.compile(r"^from deltacourse\.exercises import (check_\w+) as _check$", re.M)
_CELL = "a notebook's cell as JSON (a dict)"
_NOTEBOOK = "a notebook as JSON (a dict)"
_CALL = re.compile(r'^    _graded = _check\(globals\(\)\.get\("(\w+)"\), seed=(\d+)\)$', re.M)


@dataclass(frozen=True)
class TestCell:
    """What a hidden test cell grades: the check's name, the student's function's name and the seed."""

    check: str
    function: str
    seed: int


def test_cell_source(check: str, function: str, seed: int, points: int) -> str:
    """The autograded test cell: a visible comment, then the hidden call of the check with the seed.

    Its last line is the score, ``points * n_passed / n_cases``; nbgrader reads a number as partial
    credit. Warnings and the student's writes to stderr are held back: nbgrader scores any text on
    stderr as a failed test. This is the *kernel's* score; ``deltacourse grade`` verifies it in a
    process of its own.
    """
    identifier(check, "check", "check_")
    identifier(function, "function")
    seed = check_seed(seed, integer=True)
    positive(points, "points")
    return "\n".join(
        [
            f"# Graded: {check} on hidden cases, {points} points in proportion to the cases {function} gets right.",
            "### BEGIN HIDDEN TESTS",
            "import contextlib as _contextlib",
            "import io as _io",
            "import warnings as _warnings",
            "",
            f"from deltacourse.exercises import {check} as _check",
            "from deltacourse.exercises.runner import grading as _grading",
            "",
            "with _grading(), _warnings.catch_warnings(), _contextlib.redirect_stderr(_io.StringIO()):",
            '    _warnings.simplefilter("ignore")',
            f'    _graded = _check(globals().get("{function}"), seed={seed})',
            "print(_graded)",
            f"round({points} * _graded.n_passed / _graded.n_cases, 2)",
            "### END HIDDEN TESTS",
        ]
    )


def read_test_cell(source: str) -> TestCell | None:
    """The check, function and seed of a test cell written by :func:`test_cell_source` (None: not one)."""
    instance(source, "source", str, "a cell's source (a str)")
    check, call = _IMPORT.search(source), _CALL.search(source)
    if not check or not call:
        return None
    return TestCell(check.group(1), call.group(1), int(call.group(2)))


# ====================================================================== a submission's cells
def _source(cell) -> str:
    src = cell.get("source", "")
    return "".join(src) if isinstance(src, list) else str(src)


def _nbgrader(cell) -> dict:
    meta = cell.get("metadata", {}).get("nbgrader", {})
    return meta if isinstance(meta, dict) else {}


def grade_id(cell) -> str | None:
    """nbgrader's grade id of a cell (None for a cell that nbgrader does not know)."""
    instance(cell, "cell", dict, _CELL)
    gid = _nbgrader(cell).get("grade_id")
    return gid if isinstance(gid, str) else None


def is_answer(cell) -> bool:
    """An answer cell: nbgrader's solution cell of code."""
    instance(cell, "cell", dict, _CELL)
    return cell.get("cell_type") == "code" and bool(_nbgrader(cell).get("solution"))


def is_test(cell) -> bool:
    """A test cell: an nbgrader grade cell of code that is not a solution (its source is nbgrader's)."""
    instance(cell, "cell", dict, _CELL)
    meta = _nbgrader(cell)
    return cell.get("cell_type") == "code" and bool(meta.get("grade")) and not meta.get("solution")


@dataclass(frozen=True)
class Step:
    """One cell that the verification runs: its source, whose it is, and where it stands in the submission."""

    source: str
    student: bool  # the student's code (an answer cell or an added cell), else the page's own, as released
    where: str  # "cell 12" (the submission's numbering of code cells, from 1) or "the page's cell 12"
    answer: str | None = None  # the grade id of an answer cell


@dataclass(frozen=True)
class Plan:
    """What runs for a submission: the prefix (the same for every student) and the rest, in order."""

    prefix: tuple[Step, ...]
    rest: tuple[Step, ...]

    def upto(self, answer: str) -> tuple[Step, ...]:
        """The steps after the prefix up to and including the answer cell ``answer`` (all if it is missing)."""
        out = []
        for step in self.rest:
            out.append(step)
            if step.answer == answer:
                break
        return tuple(out)


def plan(release: dict, submission: dict) -> Plan:
    """How a submission runs for the verification (see the module's docstring); both notebooks as JSON.

    Cells of the submission are matched to the release's by nbgrader's grade id, then by cell id, then by
    source; what matches nothing is a cell the student added, placed after the release's cell that comes
    before it in the submission.

    A page's cell that the student edited runs as released; a cell the student added runs just before the
    first answer cell:

    >>> code = lambda src, id, **meta: {"cell_type": "code", "id": id, "source": src, "metadata": meta}
    >>> answer = {"nbgrader": {"grade_id": "ex-answer", "solution": True}}
    >>> test = {"nbgrader": {"grade_id": "ex-test", "grade": True}}
    >>> release = {"cells": [code("a = 1", "c1"), code("def f(): ...", "c2", **answer), code("...", "c3", **test)]}
    >>> submission = {"cells": [code("a = 2", "c1"), code("b = 3", "new"), code("def f(): return a", "c2", **answer),
    ...                         code("print(f())", "c3", **test)]}
    >>> p = plan(release, submission)
    >>> [s.source for s in p.prefix], [(s.source, s.student, s.where) for s in p.rest]
    (['a = 1'], [('b = 3', True, 'cell 2'), ('def f(): return a', True, 'cell 3')])
    """
    instance(release, "release", dict, _NOTEBOOK)
    instance(submission, "submission", dict, _NOTEBOOK)
    rcells = [c for c in release.get("cells", []) if c.get("cell_type") == "code"]
    scells = [c for c in submission.get("cells", []) if c.get("cell_type") == "code"]
    by_gid = {grade_id(c): i for i, c in enumerate(rcells) if grade_id(c)}
    by_id = {c.get("id"): i for i, c in enumerate(rcells) if c.get("id") and not grade_id(c)}
    unmatched = {i for i, c in enumerate(rcells) if not grade_id(c)}
    answers: dict[int, tuple[str, str]] = {}  # release index -> (the student's source, where)
    added: dict[int, list[Step]] = {}  # release index (-1: before the first) -> cells added after it
    last = -1
    for k, cell in enumerate(scells, start=1):
        where, gid = f"cell {k}", grade_id(cell)
        if gid in by_gid:
            last = by_gid[gid]
            if is_answer(rcells[last]):
                answers[last] = (_source(cell), where)
            continue
        if gid is None and cell.get("id") in by_id and by_id[cell.get("id")] in unmatched:
            last = by_id[cell.get("id")]
            unmatched.discard(last)
            continue
        same = [i for i in sorted(unmatched) if _source(rcells[i]) == _source(cell)]
        if gid is None and same:
            last = min(same, key=lambda i: (i < last, abs(i - last)))
            unmatched.discard(last)
            continue
        added.setdefault(last, []).append(Step(_source(cell), True, where))
    steps: list[Step] = list(added.get(-1, []))
    first_answer = None
    for i, cell in enumerate(rcells):
        if is_test(cell):
            pass
        elif is_answer(cell):
            gid = grade_id(cell)
            src, where = answers.get(i, (_source(cell), f"the released answer cell {gid}"))
            first_answer = len(steps) if first_answer is None else first_answer
            steps.append(Step(src, True, where, answer=gid))
        else:
            steps.append(Step(_source(cell), False, f"the page's cell {i + 1}"))
        steps += added.get(i, [])
    cut = first_answer if first_answer is not None else len(steps)
    prefix = [s for s in steps[:cut] if not s.student]
    rest = [s for s in steps[:cut] if s.student] + steps[cut:]
    return Plan(tuple(prefix), tuple(rest))
