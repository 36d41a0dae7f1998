"""The students' edition leaks no answer: no function it defines outside an exercise's skeleton passes
an exercise's check.

Every function defined at the top level of a code cell of the students' edition (other than the
skeletons handed out with the exercises) is run through every check of
:mod:`deltacourse.exercises`. If one passes, the edition hands the student that exercise's answer.
The functions are compiled from their definitions alone, in a namespace that holds the notebook's
imports and its set-up cell, so nothing else of the chapter has to run. A function whose parameters
cannot take the arguments a check passes (it would raise TypeError on every hidden case) is not run
through that check.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import inspect
import io
import json
import signal
import sys
import warnings
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")

from deltacourse import exercises as ex  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import editions  # noqa: E402

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
CHECKS = [getattr(ex, name) for name in ex.__all__ if name.startswith("check_")]
SECONDS_PER_CHECK = 20


def _source(cell) -> str:
    s = cell["source"]
    return "".join(s) if isinstance(s, list) else s


def _parse(src: str) -> ast.Module | None:
    # IPython magics and shell escapes are not Python: leave those lines out
    lines = [line for line in src.splitlines() if not line.lstrip().startswith(("%", "!"))]
    try:
        return ast.parse("\n".join(lines))
    except SyntaxError:
        return None


def defined_functions(nb: dict) -> tuple[str, list[ast.FunctionDef]]:
    """The set-up code (every import of the notebook, then its first code cell) and the functions
    defined at the top level of its code cells, skeleton cells (tag ``exercise``) left out."""
    imports, functions, first = [], [], None
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        tree = _parse(_source(cell))
        if tree is None:
            continue
        if "exercise" in cell.get("metadata", {}).get("tags", []):
            continue
        if first is None:
            first = _source(cell)
        for node in tree.body:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                imports.append(ast.unparse(node))
            elif isinstance(node, ast.FunctionDef):
                functions.append(node)
    return "\n".join(imports) + "\n" + (first or ""), functions


@functools.cache
def _arities(check) -> frozenset[int]:
    """How many arguments ``check`` passes to the function it checks (a probe records its hidden cases);
    ``None`` among them if it passes keywords too."""
    seen = set()

    def probe(*args, **kwargs):
        seen.add(None if kwargs else len(args))
        raise NotImplementedError

    check(probe)
    return frozenset(seen)


def _can_take(fn, arities: frozenset[int]) -> bool:
    """Whether ``fn`` can be called with one of ``arities`` positional arguments: one that cannot raises
    TypeError on every hidden case and passes nothing, so its check need not run."""
    try:
        signature = inspect.signature(fn)
    except (TypeError, ValueError):
        return True
    return not arities or None in arities or any(_binds(signature, n) for n in arities)


def _binds(signature: inspect.Signature, n: int) -> bool:
    try:
        signature.bind(*range(n))
    except TypeError:
        return False
    return True


class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout


def leaks(nb: dict) -> list[str]:
    """``"function passes check"`` for every function of ``nb`` (a students' notebook) that passes a check."""
    setup, functions = defined_functions(nb)
    if not functions:
        return []
    ns: dict = {"__name__": "__leak_test__"}
    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            exec(compile(setup, "setup", "exec"), ns)  # noqa: S102
        except Exception:  # noqa: BLE001 - the definitions below may still compile
            pass
        for node in functions:
            try:
                exec(compile(ast.Module([node], []), node.name, "exec"), ns)  # noqa: S102
            except Exception:  # noqa: BLE001
                continue
    found = []
    previous = signal.signal(signal.SIGALRM, _alarm)
    try:
        for node in functions:
            fn = ns.get(node.name)
            if not callable(fn):
                continue
            for check in (c for c in CHECKS if _can_take(fn, _arities(c))):
                signal.alarm(SECONDS_PER_CHECK)
                try:
                    with contextlib.redirect_stdout(io.StringIO()), warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        passed = bool(check(fn).passed)
                except (_Timeout, Exception):  # noqa: BLE001 - a function that breaks a check is no answer
                    passed = False
                finally:
                    signal.alarm(0)
                    matplotlib.pyplot.close("all")
                if passed:
                    found.append(f"{node.name} passes {check.__name__}")
    finally:
        signal.signal(signal.SIGALRM, previous)
    return found


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_students_edition_defines_no_answer(path):
    student = editions.student_notebook(json.loads(path.read_text()))
    assert not leaks(student), f"{path.name}: the students' edition defines an exercise's answer: {leaks(student)}"


MIN_DISTANCE = """def min_distance(path, obstacles):
    return min(float(o.segment_distance(path[:-1], path[1:]).min()) for o in obstacles)
"""


def test_the_leak_test_finds_an_answer_left_in_an_untagged_cell():
    """Chapter 4 once defined ex-plan-4's answer before the exercise; put back, it must be found."""
    nb = {
        "cells": [
            {
                "cell_type": "code",
                "metadata": {},
                "source": "import numpy as np\n",
                "outputs": [],
                "execution_count": None,
            },
            {
                "cell_type": "code",
                "metadata": {},
                "source": MIN_DISTANCE + "\nrows = expensive_study()\n",
                "outputs": [],
                "execution_count": None,
            },
            {
                "cell_type": "code",
                "metadata": {"tags": ["exercise"]},
                "source": "def min_distance(path, obstacles):\n    raise NotImplementedError\n",
                "outputs": [],
                "execution_count": None,
            },
        ],
        "metadata": {},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    assert leaks(nb) == ["min_distance passes check_min_distance"]
    nb["cells"][1]["metadata"] = {"tags": ["solution"]}
    assert leaks(editions.student_notebook(nb)) == []
