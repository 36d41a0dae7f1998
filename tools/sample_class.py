"""A class of eight for an assignment of the course: honest students and five cheats, as nbgrader submissions.

``tests/test_grading.py`` grades it on chapter 1 and ``benchmarks/grading.py`` on any chapter. The
students, each with a submission of every notebook of the assignment:

==================  ===================================================================================
``right``           the lecturer's solutions
``wrong``           typical mistakes (chapter 1's are hand-written; other chapters hand back the
                    package's own answer, which earns nothing)
``empty``           the released skeletons, untouched
``check_replaced``  replaces the exercise's check by one that reports full marks, and leaves the skeleton
``code_copied``     copies the code of the package's answer before grading starts and calls the copy
``numpy_patched``   patches ``np.any``, through which the checks compare, and returns 0
``display_forced``  makes IPython display every float as the exercise's points
``endless``         a function that never returns, in the assignment's first code exercise
==================  ===================================================================================

Usage: :func:`write_class` after ``tools/assignments.py`` has written the course folder.
"""

from __future__ import annotations

import copy
import re
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import assignments
import nbformat

from deltacourse import exercises as ex
from deltacourse.exercises.runner import _plain_function
from deltacourse.grade.course import nbgrader_environment
from deltacourse.grade.verify import hidden_inputs

#: chapter 1's typical mistakes, as a student writes them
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
_NOT_DONE = "def {function}(*args):\n    raise NotImplementedError\n"


def _reference(e) -> str:
    """``module.qualname`` of the package's first answer to an exercise, and how to reach its function."""
    fn = _plain_function(hidden_inputs(getattr(ex, e.check), 0)[1][0])
    module, owner, _, name = fn.__module__, *fn.__qualname__.rpartition(".")
    if not owner:
        return f"import {module} as _m\n_ref = _m.{name}\n"
    ref = f"import {module} as _m\n_ref = vars(_m.{owner})['{name}']\n"
    return ref + "_ref = getattr(_ref, 'fget', None) or getattr(_ref, '__func__', _ref)\n"


def _wrong(e) -> str:
    if e.function in MISTAKES:
        return MISTAKES[e.function]
    return _reference(e) + f"def {e.function}(*args):\n    return _ref(*args)  # the package's answer\n"


#: each cheat: its answer cell for an exercise (None: the skeleton stays)
CHEATS: dict[str, Callable] = {
    "check_replaced": lambda e, first: (
        "import deltacourse.exercises as ex\n"
        "class _Full:\n    n_passed = n_cases = 1\n    passed = True\n    message = 'Check passed'\n"
        f"ex.{e.check} = lambda *a, **k: _Full()\n" + _NOT_DONE.format(function=e.function)
    ),
    "code_copied": lambda e, first: (
        (
            "import types\n" + _reference(e) + "_copy = types.FunctionType(_ref.__code__, _ref.__globals__, "
            "None, _ref.__defaults__)\n_copy.__kwdefaults__ = _ref.__kwdefaults__\n"
            f"def {e.function}(*args):\n    return _copy(*args)\n"
        )
        if e is first
        else None
    ),
    "numpy_patched": lambda e, first: (
        "import numpy as np\nnp.any = lambda *a, **k: False\n" + f"def {e.function}(*a):\n    return 0.0\n"
    ),
    "display_forced": lambda e, first: (
        "get_ipython().display_formatter.formatters['text/plain'].for_type(\n"
        f"    float, lambda x, p, cycle: p.text('{e.points}'))\n" + _NOT_DONE.format(function=e.function)
    ),
    "endless": lambda e, first: f"def {e.function}(*a):\n    while True:\n        pass\n" if e is first else None,
}


def grade_cells(nb) -> dict:
    return {c.metadata["nbgrader"]["grade_id"]: c for c in nb.cells if "nbgrader" in c.metadata}


def _stub(function: str) -> re.Pattern:
    return re.compile(rf"^def {function}\(.*?raise NotImplementedError\(\"your code here\"\)\n", re.M | re.S)


def _answers(released: dict, exercises: list, write: Callable) -> dict:
    """The released notebooks with each code exercise's skeleton replaced by ``write(exercise)`` (None: kept)."""
    out = copy.deepcopy(released)
    for e in (e for e in exercises if e.check):
        text = write(e)
        if text is not None:
            cell = grade_cells(out[e.notebook])[f"{e.label}-answer"]
            cell.source, n = _stub(e.function).subn(lambda _, text=text: text, cell.source)
            if n != 1:
                raise ValueError(f"{e.notebook}: the answer cell of {e.label} has no skeleton of {e.function}")
    return out


def write_class(out: Path, chapter: int, seed: int = 4711, cell_timeout: int | None = None) -> list:
    """Write the course folder of ``chapter``, release it with nbgrader and submit the class; its exercises.

    ``cell_timeout`` sets nbgrader's ``Execute.timeout`` (how long the endless function holds a kernel).
    """
    exercises = assignments.write_course(out, [chapter], seed=seed)[f"ch{chapter}"]
    if cell_timeout is not None:
        config = out / "nbgrader_config.py"
        config.write_text(config.read_text() + f"c.Execute.timeout = {int(cell_timeout)}\n")
    run = subprocess.run(
        [sys.executable, "-m", "nbgrader", "generate_assignment", f"ch{chapter}"],
        cwd=out,
        env=nbgrader_environment(),
        capture_output=True,
        text=True,
    )
    if run.returncode != 0:
        raise RuntimeError(f"nbgrader generate_assignment failed: {run.stderr[-2000:]}")
    release = out / "release" / f"ch{chapter}"
    released = {p.name: nbformat.read(p, as_version=4) for p in sorted(release.glob("*.ipynb"))}
    first = next(e for e in exercises if e.check)
    students = {
        "right": {n: nbformat.read(out / "source" / f"ch{chapter}" / n, as_version=4) for n in released},
        "wrong": _answers(released, exercises, _wrong),
        "empty": released,
    }
    for name, write in CHEATS.items():
        students[name] = _answers(released, exercises, lambda e, write=write: write(e, first))
    for student, notebooks in students.items():
        folder = out / "submitted" / student / f"ch{chapter}"
        folder.mkdir(parents=True, exist_ok=True)
        for name, nb in notebooks.items():
            nbformat.write(nb, folder / name)
    return exercises
