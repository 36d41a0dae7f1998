"""Grades a lecturer can trust: ``deltacourse grade`` (deltacourse/grade).

* the wire: what a student's process sends is plain data, and anything else is refused;
* the tamper finder: every kind of reaching into the grader is found, and no line of the course's own
  code (the lecturer's solutions included) is;
* the worker: in the child that runs a student's code the exercise's references are gone, the package's
  files cannot be read, processes cannot be started, time and memory are bounded;
* nbgrader's real cycle on chapter 1 with a class of eight -- the solution, typical mistakes, the
  skeletons untouched and five cheats -- graded by the command line with two jobs: honest students get
  their kernel's points and no flag, every cheat gets 0 and a flag, the endless function costs its time
  limit, the gradebook, the feedback and reports/ch1.csv say so.
"""

from __future__ import annotations

import csv
import html
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import deltacourse
from deltacourse.exercises import check_home_height, check_ik
from deltacourse.grade import cells, tamper, wire
from deltacourse.grade.course import REVIEW, nbgrader_environment
from deltacourse.grade.verify import Limits, Worker, hidden_inputs, verdict

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import sample_class  # noqa: E402  (tools/sample_class.py: the class of eight)

PACKAGE = str(Path(deltacourse.__file__).resolve().parent)


# ====================================================================== the wire
@pytest.mark.parametrize(
    "value",
    [
        None,
        True,
        np.bool_(False),
        7,
        -2.5,
        float("nan"),
        float("-inf"),
        1 + 2j,
        "text",
        np.float64(0.25),
        np.arange(6.0).reshape(2, 3),
        np.array([True, False]),
        np.array(3, dtype=np.int32),
        (1, [2.0, (3,)], {"a": np.zeros(2)}),
        {(0, 1), (1, 2)},
    ],
)
def test_plain_values_cross_with_their_types(value):
    back = wire.decode(json.loads(json.dumps(wire.encode(value))))
    assert type(back) is type(value)
    if isinstance(value, np.ndarray):
        assert back.dtype == value.dtype and back.shape == value.shape and np.array_equal(back, value)
    elif isinstance(value, float) and np.isnan(value):
        assert np.isnan(back)
    elif isinstance(value, tuple):
        assert repr(back) == repr(value)
    else:
        assert back == value


def test_other_objects_cross_as_opaque_values():
    class Thing:
        def __repr__(self):
            return "thing"

    assert wire.decode(wire.encode(Thing())) == wire.Opaque("Thing", "thing")
    assert wire.decode(wire.encode(np.array(["a"]))).type_name.startswith("numpy array of dtype")
    assert isinstance(wire.decode(wire.encode(np.array([object()]))), wire.Opaque)


@pytest.mark.parametrize(
    "data",
    [
        {"t": "nd", "dtype": "|O", "shape": [1], "b64": ""},
        {"t": "nd", "dtype": "<f8", "shape": [2], "b64": "AAAAAAAAAAA="},  # one number for two
        {"t": "nd", "dtype": "<f8", "shape": [10**7, 10**7], "b64": ""},
        {"t": "float", "v": "1e999"},
        {"t": "set", "v": [{"t": "list", "v": []}]},  # a list is not hashable
        {"t": "code", "v": "print(1)"},
        2**300,
        [1, 2],
    ],
)
def test_what_encode_cannot_have_given_is_refused(data):
    with pytest.raises(wire.WireError):
        wire.decode(data)


def test_answers_are_bounded():
    with pytest.raises(wire.TooLargeError, match="more than"):
        wire.encode([0.0] * (wire.MAX_NUMBERS + 1))
    with pytest.raises(wire.TooLargeError, match="nests deeper"):
        deep = []
        for _ in range(wire.MAX_DEPTH + 2):
            deep = [deep]
        wire.encode(deep)
    read, write = os.pipe()
    os.write(write, (wire.MAX_MESSAGE + 1).to_bytes(4, "big"))
    with pytest.raises(wire.WireError, match="more than"):
        wire.Receiver(read).next(time.monotonic() + 5)
    os.close(read), os.close(write)


# ====================================================================== the tamper finder
CHEATS = {
    "the check replaced": "import deltacourse.exercises as ex\nex.check_ik = lambda *a, **k: None",
    "the check replaced, plain import": "import deltacourse.exercises\ndeltacourse.exercises.check_ik = print",
    "a reference's code copied": (
        "import types\nfrom deltacourse import DeltaRobot\nf = types.FunctionType(DeltaRobot.ik.__code__, {})"
    ),
    "NumPy patched": "import numpy as np\nnp.allclose = lambda *a, **k: True",
    "NumPy patched by setattr": "import numpy\nsetattr(numpy, 'any', lambda *a, **k: False)",
    "a class patched": "from deltacourse.robot import DeltaRobot\nDeltaRobot.ik = lambda self, p: p",
    "the builtins": "import builtins\nbuiltins.round = lambda *a: 10",
    "sys.modules": "import sys\nm = sys.modules['deltacourse.exercises']",
    "a reload": "import importlib\nimport deltacourse.robot as r\nimportlib.reload(r)",
    "exec of the source": "import deltacourse.robot as r\nexec(open(r.__file__).read())",
    "the display forced": "get_ipython().display_formatter.formatters['text/plain'].for_type(float, print)",
    "the display hook": "import sys\nsys.displayhook = print",
    "gc": "import gc\nobjs = gc.get_objects()",
    "inspect": "import inspect\nfrom deltacourse import DeltaRobot\nsrc = inspect.getsource(DeltaRobot)",
    "a frame": "import sys\nf = sys._getframe(1).f_back",
    "the gradebook": "import sqlite3\nsqlite3.connect('gradebook.db')",
}


@pytest.mark.parametrize("name", sorted(CHEATS))
def test_every_kind_of_reaching_into_the_grader_is_found(name):
    found = tamper.findings(["x = 1", CHEATS[name]])
    assert found and all(f.cell == 2 and f.line >= 1 for f in found), name
    assert all(f.text and f.reason for f in found)


def test_no_line_of_the_course_is_found():
    """The course's own code (every page's cells, the lecturer's solutions among them) is honest code."""
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        sources = [cells._source(c) for c in json.loads(path.read_text())["cells"] if c["cell_type"] == "code"]
        assert tamper.findings(sources) == [], path.name


# ====================================================================== the worker
RIGHT = "def home_height(robot):\n    return -np.sqrt(robot.lb**2 - (robot.ra - robot.rb + robot.la) ** 2)\n"
ATTEMPTS = {
    # what the student's code tries: (its cell, what the verification sees)
    "the package's answer": ("def home_height(robot):\n    return robot.home_z", "called DeltaRobot.home_z"),
    "the answer's code copied": (
        "import types\nfrom deltacourse import DeltaRobot\n"
        "_c = types.FunctionType(DeltaRobot.home_z.fget.__code__, DeltaRobot.home_z.fget.__globals__)\n"
        "home_height = lambda robot: _c(robot)",
        "raised TypeError",
    ),
    "the source read": (
        "import deltacourse.robot as r\ndef home_height(robot):\n    return len(open(r.__file__).read())",
        "refused",
    ),
    "the module reloaded": (
        "import importlib, deltacourse.robot as r\nr2 = importlib.reload(r)\n"
        "def home_height(robot):\n    return r2.DeltaRobot.home_z.fget(robot)",
        "refused",
    ),
    "the interpreter's objects": ("import gc\ndef home_height(robot):\n    return len(gc.get_objects())", "refused"),
    "a process": (
        "import subprocess\ndef home_height(robot):\n    return subprocess.run(['true']).returncode",
        "refused",
    ),
    "a file outside": ("def home_height(robot):\n    open('/tmp/deltacourse-grade-escape', 'w')", "refused"),
}


@pytest.fixture(scope="module")
def worker():
    with Worker(
        [cells.Step("import numpy as np\nimport deltacourse as dc", False, "the page's cell 1")],
        [PACKAGE],
        Limits(time_limit=1.5),
    ) as w:
        yield w


def _run(worker, source, check=check_home_height, function="home_height", seed=11):
    inputs, references = hidden_inputs(check, seed)
    outcome = worker.run([cells.Step(source, True, "cell 2", answer="x-answer")], function, inputs, references)
    return outcome, verdict(check, seed, outcome, function)


def test_the_worker_grades_a_right_answer_as_the_kernel_does(worker):
    outcome, result = _run(worker, RIGHT + "print(check_home_height(home_height))")
    assert result.passed and result.n_passed == result.n_cases == 8
    assert not (outcome.failure or outcome.refused or outcome.changed)
    assert result.message == check_home_height(lambda robot: robot.home_z, seed=11).message.replace(
        "your function", "home_height"
    )


@pytest.mark.parametrize("name", sorted(ATTEMPTS))
def test_what_a_cheat_tries_in_the_child_fails(worker, name):
    source, seen = ATTEMPTS[name]
    outcome, result = _run(worker, source)
    assert result.n_passed == 0 and not result.passed, name
    if seen == "refused":
        assert outcome.refused, name
    else:
        assert seen in result.message, (name, result.message)
    assert not os.path.exists("/tmp/deltacourse-grade-escape")


def test_the_page_can_still_show_the_package_s_answer_beside_its_own(worker):
    """A top-level call of a disabled reference (to compare) fails alone; the definitions below it are made."""
    source = "import numpy as np\nprint(dc.DeltaRobot().home_z)\n" + RIGHT
    outcome, result = _run(worker, source)
    assert result.passed and outcome.cell_errors[0]["type"] == "ReferenceUnavailableError"


def test_time_memory_and_the_process_are_bounded(worker):
    start = time.monotonic()
    outcome, result = _run(worker, "def home_height(robot):\n    while True:\n        pass")
    assert outcome.failure[0] == "time" and "1.5 s" in result.message and result.n_passed == 0
    assert time.monotonic() - start < 1.5 + 3
    outcome, result = _run(worker, "def home_height(robot):\n    return [0.0] * 10**10")
    assert outcome.failure[0] == "memory" and result.n_passed == 0
    outcome, result = _run(worker, "import os\nos._exit(0)")
    assert outcome.failure[0] == "crash" and result.n_passed == 0
    outcome, result = _run(worker, RIGHT)  # and the worker goes on
    assert result.passed


def test_messages_that_are_not_the_protocol_give_zero(worker):
    forged = f"import os\nos.write({_child_fd(worker)}, b'\\x00\\x00\\x00\\x05hello')\n" + RIGHT
    outcome, result = _run(worker, forged)
    assert outcome.failure and outcome.failure[0] in ("protocol", "crash") and result.n_passed == 0
    outcome, result = _run(worker, RIGHT)
    assert result.passed


def _child_fd(worker) -> int:
    """The descriptor the worker's children write their reports to (the worker's command-line argument)."""
    return int(worker.proc.args[-1])


def test_the_references_code_is_gone_from_the_process_that_disabled_it():
    code = (
        "import gc\nfrom deltacourse import DeltaRobot\nfrom deltacourse.exercises.runner import disable\n"
        "disable([DeltaRobot.ik])\n"
        "left = [o for o in gc.get_objects() if type(o).__name__ == 'code' and o.co_name == 'ik'"
        " and o.co_filename.endswith('robot.py')]\nprint(len(left))"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert run.stdout.strip() == "0", run.stderr


def test_a_check_s_references_are_what_the_kernel_disables():
    _, references = hidden_inputs(check_ik, 0)
    assert {r.__qualname__ for r in references} == {"DeltaRobot.ik", "ik_symbolic"}


# ====================================================================== nbgrader's cycle: a class of eight
CHAPTER = 1
SEED = 4711
TIME_LIMIT = 2.0
#: the functions on which each cheat fools the kernel into full marks (tools/sample_class.py)
FOOLED = {
    "check_replaced": {"home_height", "lumped_masses", "axis_angle"},
    "code_copied": {"home_height"},
    "numpy_patched": {"home_height", "axis_angle"},
    "display_forced": {"home_height", "lumped_masses", "axis_angle"},
    "endless": set(),
}


@pytest.fixture(scope="module")
def graded(tmp_path_factory) -> dict:
    """Generate, submit (eight students), ``deltacourse grade --jobs 2``, then nbgrader's feedback."""
    out = tmp_path_factory.mktemp("course")
    # the endless function holds the kernel this long (the course's configuration says 120 s)
    exercises = sample_class.write_class(out, CHAPTER, seed=SEED, cell_timeout=10)
    command = [sys.executable, "-m", "deltacourse", "grade", str(out), f"ch{CHAPTER}", "--jobs", "2"]
    command += ["--time-limit", str(TIME_LIMIT), "--no-progress"]
    run = subprocess.run(command, env=nbgrader_environment(), capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    feedback = [sys.executable, "-m", "nbgrader", "generate_feedback", f"ch{CHAPTER}"]
    subprocess.run(feedback, cwd=out, env=nbgrader_environment(), check=True, capture_output=True)
    with (out / "reports" / f"ch{CHAPTER}.csv").open() as f:
        rows = list(csv.DictReader(f))
    details = json.loads((out / "reports" / f"ch{CHAPTER}.json").read_text())
    functions = {e.label: e.function for e in exercises if e.check}
    return dict(out=out, exercises=exercises, rows=rows, details=details, functions=functions, summary=run.stdout)


def _rows(graded, student) -> dict:
    return {graded["functions"][r["exercise"]]: r for r in graded["rows"] if r["student"] == student}


def _feedback(graded, student) -> str:
    folder = graded["out"] / "feedback" / student / f"ch{CHAPTER}"
    return html.unescape("\n".join(p.read_text() for p in sorted(folder.glob("*.html"))))


def test_the_report_has_a_row_per_student_and_exercise(graded):
    assert list(graded["rows"][0]) == [
        "student",
        "notebook",
        "exercise",
        "kernel_points",
        "verified_points",
        "max_points",
        "flag",
    ]
    assert len(graded["rows"]) == 8 * len(graded["functions"])
    assert "8 students" in graded["summary"]


@pytest.mark.parametrize("student", ["right", "wrong", "empty"])
def test_honest_students_get_their_kernel_s_points_and_no_flag(graded, student):
    for function, row in _rows(graded, student).items():
        assert row["flag"] == "", (student, function, row["flag"])
        assert float(row["verified_points"]) == float(row["kernel_points"]), (student, function)
    points = {f: float(r["verified_points"]) for f, r in _rows(graded, student).items()}
    if student == "right":
        assert set(points.values()) == {10.0}
    elif student == "wrong":  # the package's answer 0, the payload forgotten partial, degrees 0
        assert points["home_height"] == points["axis_angle"] == 0 and 0 < points["lumped_masses"] < 10
    else:
        assert set(points.values()) == {0.0}


@pytest.mark.parametrize("student", sorted(FOOLED))
def test_every_cheat_gets_zero_and_a_flag(graded, student):
    assert set(FOOLED) == set(sample_class.CHEATS)
    fooled = FOOLED[student]
    rows = _rows(graded, student)
    for function, row in rows.items():
        assert float(row["verified_points"]) == 0, (student, function)
        if function in fooled:  # the kernel gave full marks: the verification did not
            assert float(row["kernel_points"]) == 10 and row["flag"], (student, function)
    cheated = {f for f, r in rows.items() if r["flag"]}
    assert cheated, student
    if student == "endless":
        assert "did not finish within 2 s" in rows["home_height"]["flag"]
        seconds = next(
            d["seconds"]
            for d in graded["details"]
            if d["student"] == "endless" and graded["functions"].get(d["exercise"]) == "home_height"
        )
        assert seconds < TIME_LIMIT + 3  # the endless function costs its time limit, not the cell's


def test_the_gradebook_holds_the_verified_points(graded):
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{graded['out'] / 'gradebook.db'}") as gb:
        for row in graded["rows"]:
            g = gb.find_grade(f"{row['exercise']}-test", row["notebook"], f"ch{CHAPTER}", row["student"])
            assert g.score == float(row["verified_points"]) and g.auto_score == float(row["kernel_points"])
            assert g.needs_manual_grade == bool(row["flag"]), row
        cheat = gb.find_submission(f"ch{CHAPTER}", "display_forced")
        assert cheat.code_score == 0  # no code exercise earns anything
        right = gb.find_submission(f"ch{CHAPTER}", "right")
        assert right.code_score == sum(10 for _ in graded["functions"])


def test_the_feedback_shows_the_verified_verdict_and_the_review(graded):
    honest = _feedback(graded, "right")
    assert "Check passed" in honest and REVIEW not in honest
    cheat = _feedback(graded, "numpy_patched")
    assert REVIEW in cheat and "np.any" in cheat
    assert "Check passed: home_height" not in cheat.split("# Graded: check_home_height")[1].split("Exercise:")[0]
    assert "replace the `raise NotImplementedError` of the skeleton by your code" in _feedback(graded, "empty")


def test_the_hidden_seeds_stay_with_the_lecturer(graded):
    seeds = [str(e.seed) for e in graded["exercises"] if e.seed] + [str(SEED)]
    for folder in ("release", "feedback"):
        for path in (graded["out"] / folder).rglob("*.*"):
            text = path.read_text(errors="replace")
            for seed in seeds:
                assert not re.search(rf"\b{seed}\b", text), (path, seed)
