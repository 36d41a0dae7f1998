"""``deltacourse grade COURSE_DIR ASSIGNMENT``: nbgrader's autograde, then the verification, in the gradebook.

For an nbgrader course folder written by ``make assignments`` (``tools/assignments.py``), :func:`grade`

1. runs nbgrader's ``autograde`` for the submissions (``--jobs`` processes, each a share of the class):
   the notebooks run in the course's kernel, the test cells give the *kernel's* points, the written
   answers wait for the lecturer, as nbgrader always does;
2. verifies every code exercise of every submission (:mod:`deltacourse.grade.verify`): the hidden cases
   and the verdict in this process, the student's function in a forked child of a worker that holds the
   page's own cells (``--jobs`` workers per notebook);
3. reads the student's code for reaching into the grader (:mod:`deltacourse.grade.tamper`) and compares
   the kernel's points with the verified ones;
4. writes the verified points into nbgrader's gradebook as the test cell's score (a lecturer's score in
   nbgrader's terms, so the formgrader and ``nbgrader export`` show it), sends a flagged exercise to the
   lecturer's review (``needs_manual_grade``) with the reason as the answer cell's comment, puts the
   verified verdict in the test cell's output of the autograded notebook (what ``generate_feedback``
   shows), and writes ``COURSE_DIR/reports/ASSIGNMENT.csv``: one row per student and exercise,
   ``student, notebook, exercise, kernel_points, verified_points, max_points, flag`` (and a JSON file
   with the messages and timings beside it).
"""

from __future__ import annotations

import concurrent.futures
import csv
import json
import math
import os
import queue
import re
import stat
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import nbformat
from nbgrader.api import Gradebook, MissingEntry
from nbgrader.coursedir import CourseDirectory
from tqdm.auto import tqdm
from traitlets.config import PyFileConfigLoader

import deltacourse

from .. import exercises
from .._checks import count, instance
from .._checks import flag as check_flag
from . import cells, tamper
from .verify import LIMITS, Limits, Outcome, Worker, hidden_inputs, verdict

__all__ = ["Row", "Report", "grade", "REVIEW", "nbgrader_environment"]

#: the first words of the comment on an exercise that goes to the lecturer
REVIEW = "For review by the lecturer:"
_ASSIGNMENT = re.compile(r"^[A-Za-z0-9][\w.-]{0,99}$")


@dataclass(frozen=True)
class Row:
    """One student's one exercise: the kernel's points, the verified points and why it is flagged."""

    student: str
    notebook: str
    exercise: str
    kernel_points: float | None
    verified_points: float
    max_points: float
    flag: str
    message: str = ""
    seconds: float = 0.0


@dataclass(frozen=True)
class Report:
    """What :func:`grade` did: the rows, the time of each phase and where the reports are."""

    assignment: str
    rows: tuple[Row, ...]
    autograde_seconds: float
    verify_seconds: float
    csv: Path
    json: Path
    students: tuple[str, ...] = field(default=())

    def summary(self) -> str:
        flagged = [r for r in self.rows if r.flag]
        lines = [
            f"{self.assignment}: {len(self.students)} students, {len(self.rows)} exercises verified, "
            f"{len(flagged)} flagged for review; autograde {self.autograde_seconds:.1f} s, "
            f"verification {self.verify_seconds:.1f} s",
        ]
        lines += [f"  {r.student} / {r.notebook} / {r.exercise}: {r.flag}" for r in flagged]
        lines += [f"wrote {self.csv}", f"wrote {self.json}"]
        return "\n".join(lines)


# ====================================================================== the course folder
def _course(course_dir: Path, assignment: str) -> CourseDirectory:
    if not isinstance(assignment, str) or not _ASSIGNMENT.match(assignment):
        raise ValueError(f"assignment must be an assignment's name such as 'ch2', got {assignment!r}")
    course_dir = Path(course_dir)
    config_file = course_dir / "nbgrader_config.py"
    if not config_file.is_file():
        raise ValueError(
            f"course_dir {str(course_dir)!r} is not an nbgrader course folder (no nbgrader_config.py): "
            "make one with `make assignments`"
        )
    config = PyFileConfigLoader(config_file.name, path=str(course_dir)).load_config()
    coursedir = CourseDirectory(config=config, root=str(course_dir.resolve()))
    for step, hint in (("source", "make assignments"), ("release", f"nbgrader generate_assignment {assignment}")):
        folder = Path(coursedir.format_path(getattr(coursedir, f"{step}_directory"), ".", assignment))
        if not folder.is_dir():
            raise ValueError(f"the course folder has no {step} of {assignment!r} ({folder}): run `{hint}` first")
    return coursedir


def _folder(coursedir: CourseDirectory, step: str, student: str, assignment: str) -> Path:
    return Path(coursedir.format_path(getattr(coursedir, f"{step}_directory"), student, assignment))


def _submitted(coursedir: CourseDirectory, assignment: str, students: list[str] | None) -> list[str]:
    root = Path(coursedir.format_path(coursedir.submitted_directory, "x", assignment)).parent.parent
    found = sorted(p.parent.name for p in root.glob(f"*/{assignment}") if p.is_dir()) if root.is_dir() else []
    if students:
        missing = sorted(set(students) - set(found))
        if missing:
            raise ValueError(f"student: no submission of {assignment!r} from {missing}")
        found = [s for s in found if s in set(students)]
    if not found:
        raise ValueError(f"no submissions of {assignment!r} in {root}: collect them first (book/lecturers.md)")
    return found


@dataclass(frozen=True)
class _Exercise:
    notebook: str  # the notebook's name without .ipynb, as nbgrader names it
    label: str
    check: str
    function: str
    seed: int


def _exercises(coursedir: CourseDirectory, assignment: str) -> list[_Exercise]:
    out = []
    for path in sorted(_folder(coursedir, "source", ".", assignment).glob("*.ipynb")):
        nb = json.loads(path.read_text())
        for cell in nb["cells"]:
            test = cells.read_test_cell(cells._source(cell)) if cells.is_test(cell) else None
            gid = cells.grade_id(cell) or ""
            if test and gid.endswith("-test"):
                if not hasattr(exercises, test.check):
                    raise ValueError(f"{path.name}: the test cell {gid} calls an unknown check {test.check!r}")
                out.append(_Exercise(path.stem, gid[: -len("-test")], test.check, test.function, test.seed))
    return out


# ====================================================================== 1. nbgrader's autograde
def nbgrader_environment() -> dict:
    """The environment nbgrader needs: the course's ``bin`` (its alembic, its kernels) first on PATH."""
    bin_dir = str(Path(sys.executable).parent)  # the course's environment: its alembic, its kernels
    return {**os.environ, "PATH": bin_dir + os.pathsep + os.environ.get("PATH", ""), "JUPYTER_PREFER_ENV_PATH": "1"}


def _autograde(coursedir, assignment: str, students: list[str], jobs: int, force: bool, progress: bool) -> float:
    """nbgrader's autograde of ``students``, ``jobs`` processes at a time, each on a share of the class.

    The shares are small (about four per job) and handed out as processes finish, so that one slow
    student (a function that runs until the kernel's timeout) does not hold up a fixed half of the class.
    """
    start = time.perf_counter()
    everyone = set(_submitted(coursedir, assignment, None))
    size = max(1, math.ceil(len(students) / (4 * jobs)))
    shares = [students[k : k + size] for k in range(0, len(students), size)]
    logs = Path(coursedir.root) / "reports"
    logs.mkdir(exist_ok=True)
    bar = tqdm(total=len(students), desc=f"autograde {assignment}", unit="student", disable=not progress)

    def run(numbered) -> None:
        k, share = numbered
        exclude = ",".join(sorted(everyone - set(share)))
        args = [sys.executable, "-m", "nbgrader", "autograde", assignment]
        args += [f"--CourseDirectory.student_id_exclude={exclude}"] if exclude else []
        args += ["--force"] if force else []
        log = logs / f"{assignment}-autograde-{k + 1}.log"
        with log.open("w") as out:
            code = subprocess.run(
                args, cwd=coursedir.root, env=nbgrader_environment(), stdout=out, stderr=out
            ).returncode
        bar.update(len(share))
        if code != 0:
            text = log.read_text()[-2000:]
            raise RuntimeError(f"nbgrader autograde failed (exit code {code}); its log ends:\n{text}")

    try:
        with concurrent.futures.ThreadPoolExecutor(jobs) as pool:
            list(pool.map(run, enumerate(shares)))
    finally:
        bar.close()
    return time.perf_counter() - start


def _autograded(coursedir, assignment: str, student: str) -> bool:
    """Whether nbgrader has written every notebook of the student's autograded submission."""
    folder = _folder(coursedir, "autograded", student, assignment)
    names = [p.name for p in _folder(coursedir, "release", ".", assignment).glob("*.ipynb")]
    return folder.is_dir() and all((folder / n).exists() for n in names)


# ====================================================================== 2. the verification
def _protected(coursedir: CourseDirectory) -> list[str]:
    """The folders whose files a student's code may not read while verified."""
    package = Path(deltacourse.__file__).resolve().parent
    out = [str(package), str(Path(coursedir.root).resolve())]
    checkout = package.parent
    out += [str(checkout / d) for d in ("notebooks", "_build", "student", "tools") if (checkout / d).is_dir()]
    return out


def _verify_notebook(coursedir, assignment, notebook, exercises_, students, limits, jobs, bar) -> dict:
    """Every student's outcome on every exercise of one notebook: ``{(student, label): Outcome}``."""
    release = json.loads((_folder(coursedir, "release", ".", assignment) / f"{notebook}.ipynb").read_text())
    submissions = {}
    for s in students:
        path = _folder(coursedir, "submitted", s, assignment) / f"{notebook}.ipynb"
        submissions[s] = json.loads(path.read_text()) if path.exists() else None
    prefix = cells.plan(release, release).prefix
    cases = {e.label: hidden_inputs(getattr(exercises, e.check), e.seed) for e in exercises_}
    tasks = [(s, e) for s in students for e in exercises_]
    out: dict[tuple[str, str], Outcome] = {}
    idle: queue.Queue = queue.Queue()
    workers = [Worker(prefix, _protected(coursedir), limits) for _ in range(min(jobs, max(len(tasks), 1)))]

    def run(task):
        student, e = task
        submission = submissions[student]
        if submission is None:
            outcome = Outcome(failure=("missing", f"the notebook {notebook}.ipynb was not submitted."))
        else:
            worker = idle.get()
            try:
                steps = cells.plan(release, submission).upto(f"{e.label}-answer")
                inputs, references = cases[e.label]
                outcome = worker.run(steps, e.function, inputs, references)
            finally:
                idle.put(worker)
        bar.update(1)
        return task, outcome

    try:
        with concurrent.futures.ThreadPoolExecutor(len(workers)) as pool:
            for worker in pool.map(lambda w: (w.start(), w)[1], workers):
                idle.put(worker)
            for (student, e), outcome in pool.map(run, tasks):
                out[(student, e.label)] = outcome
    finally:
        for worker in workers:
            worker.close()
    return out


# ====================================================================== 3. flags
def _findings(submission: dict | None) -> list[tuple[int, tamper.Finding]]:
    """The submission's findings, each with the index of its cell in the notebook."""
    if submission is None:
        return []
    code = [(i, c) for i, c in enumerate(submission.get("cells", [])) if c.get("cell_type") == "code"]
    mine = [(i, c) for i, c in code if not cells.is_test(c)]
    numbers = {i: k for k, (i, _) in enumerate(code, start=1)}
    found = tamper.findings([cells._source(c) for _, c in mine], labels=[str(numbers[i]) for i, _ in mine])
    index = {numbers[i]: i for i, _ in mine}
    return [(index[f.cell], f) for f in found]


def _flag(outcome: Outcome, found: list[tamper.Finding], kernel: float | None, verified: float) -> str:
    """Why a row goes to the lecturer, in a few short reasons (empty: it does not)."""
    reasons = [str(f) for f in found[:2]] + ([f"and {len(found) - 2} more such lines"] if len(found) > 2 else [])
    if outcome.failure and outcome.failure[0] != "missing":
        reasons.append(outcome.failure[1].rstrip("."))
    reasons += [f"refused while verified: {r}" for r in dict.fromkeys(outcome.refused[:2])]
    replaced = [c for c in outcome.changed if not c.startswith("the code of ")]
    replaced += [
        c for c in outcome.changed if c.startswith("the code of ") and c[len("the code of ") :] not in replaced
    ]
    if replaced:
        reasons.append("replaced " + ", ".join(replaced[:3]) + (" ..." if len(replaced) > 3 else ""))
    if kernel is not None and abs(kernel - verified) > 0.005:
        reasons.append(f"the kernel's score ({kernel:g}) and the verified score ({verified:g}) differ")
    return "; ".join(reasons)


# ====================================================================== 4. the gradebook, the feedback, the reports
def _write_gradebook(coursedir, assignment: str, rows: list[Row]) -> None:
    with Gradebook(coursedir.db_url, coursedir.course_id) as gb:
        for r in rows:
            try:
                g = gb.find_grade(f"{r.exercise}-test", r.notebook, assignment, r.student)
            except MissingEntry:
                continue  # nbgrader did not grade this submission (it failed before the notebook ran)
            g.manual_score, g.needs_manual_grade = r.verified_points, bool(r.flag)
            try:
                comment = gb.find_comment(f"{r.exercise}-answer", r.notebook, assignment, r.student)
            except MissingEntry:
                comment = None
            if comment is not None and r.flag:
                comment.auto_comment = (
                    f"{REVIEW} {r.flag}. The points of this exercise are those of the verification in a process "
                    f"of its own ({r.verified_points:g} of {r.max_points:g}); the lecturer will look at it."
                )
            elif comment is not None and (comment.auto_comment or "").startswith(REVIEW):
                comment.auto_comment = None
        gb.db.commit()


def _write_feedback(coursedir, assignment: str, student: str, notebook: str, rows: list[Row]) -> None:
    """The verified verdict as the output of each test cell of the autograded notebook."""
    path = _folder(coursedir, "autograded", student, assignment) / f"{notebook}.ipynb"
    if not path.exists():
        return
    nb = nbformat.read(path, as_version=4)
    mine = {f"{r.exercise}-test": r for r in rows}
    for cell in nb.cells:
        r = mine.get(cells.grade_id(cell) or "")
        if r is None or not cells.is_test(cell):
            continue
        text = f"{r.message}\n"
        if r.flag:
            text += f"\n{REVIEW} {r.flag}.\n"
        cell.outputs = [
            nbformat.v4.new_output("stream", name="stdout", text=text),
            nbformat.v4.new_output("execute_result", {"text/plain": f"{r.verified_points:g}"}, execution_count=None),
        ]
    mode = path.stat().st_mode
    path.chmod(mode | stat.S_IWUSR)  # nbgrader leaves its autograded notebooks read-only
    try:
        nbformat.write(nb, path)
    finally:
        path.chmod(mode)


def _write_reports(coursedir, assignment: str, rows: list[Row]) -> tuple[Path, Path]:
    folder = Path(coursedir.root) / "reports"
    folder.mkdir(exist_ok=True)
    columns = ["student", "notebook", "exercise", "kernel_points", "verified_points", "max_points", "flag"]
    csv_path, json_path = folder / f"{assignment}.csv", folder / f"{assignment}.json"
    with csv_path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        for r in rows:
            kernel = "" if r.kernel_points is None else f"{r.kernel_points:g}"
            writer.writerow(
                [r.student, r.notebook, r.exercise, kernel, f"{r.verified_points:g}", f"{r.max_points:g}", r.flag]
            )
    json_path.write_text(json.dumps([asdict(r) for r in rows], indent=1))
    return csv_path, json_path


# ====================================================================== the command
def grade(
    course_dir: str | Path,
    assignment: str,
    *,
    jobs: int = 1,
    limits: Limits | None = None,
    students: list[str] | None = None,
    autograde: bool = True,
    force: bool = False,
    progress: bool = True,
) -> Report:
    """Autograde, verify and record one assignment of a course folder (see the module's docstring).

    Parameters
    ----------
    course_dir : path
        The nbgrader course folder (``make assignments`` writes ``_build/assignments``), after
        ``nbgrader generate_assignment ASSIGNMENT`` and with the submissions in ``submitted/``.
    assignment : str
        The assignment, e.g. ``"ch2"``.
    jobs : int
        How many students are autograded and verified at a time (one process each).
    limits : Limits, optional
        Seconds per hidden case and per cell, and memory, for a student's code in the verification
        (default ``Limits()``: 10 s, 120 s, 2 GiB).
    students : list of str, optional
        Only these students (default: every submission).
    autograde : bool
        Run nbgrader's autograde first (False: verify what is already autograded).
    force : bool
        Passed to autograde: grade again submissions that nbgrader has graded before.
    progress : bool
        Show progress bars.
    """
    jobs = count(jobs, "jobs", 1, 64)
    limits = Limits() if limits is None else instance(limits, "limits", Limits, LIMITS)
    if students is not None:
        instance(students, "students", (list, tuple), "a list of the students' ids or None")
    autograde, force = check_flag(autograde, "autograde"), check_flag(force, "force")
    progress = check_flag(progress, "progress")
    coursedir = _course(Path(instance(course_dir, "course_dir", (str, os.PathLike), "a folder's path")), assignment)
    who = _submitted(coursedir, assignment, students)
    autograde_seconds = _autograde(coursedir, assignment, who, jobs, force, progress) if autograde else 0.0
    who = [s for s in who if _autograded(coursedir, assignment, s)]
    todo = _exercises(coursedir, assignment)
    start = time.perf_counter()
    rows: list[Row] = []
    bar = tqdm(total=len(who) * len(todo), desc=f"verify {assignment}", unit="exercise", disable=not progress)
    with Gradebook(coursedir.db_url, coursedir.course_id) as gb:
        try:
            points = {e.label: gb.find_grade_cell(f"{e.label}-test", e.notebook, assignment).max_score for e in todo}
        except MissingEntry as exc:
            raise ValueError(
                f"the gradebook does not know every test cell of {assignment!r} ({exc}): "
                f"run `nbgrader generate_assignment {assignment} --force` after changing source/"
            ) from None
        kernel = {}
        for s in who:
            for e in todo:
                try:
                    kernel[(s, e.label)] = gb.find_grade(f"{e.label}-test", e.notebook, assignment, s).auto_score
                except MissingEntry:
                    kernel[(s, e.label)] = None
    notebooks = sorted({e.notebook for e in todo})
    # the jobs go to the notebooks, each notebook's page run once per worker it gets
    per_notebook = max(1, jobs // max(len(notebooks), 1))

    def verify(nb: str) -> tuple[str, dict]:
        mine = [e for e in todo if e.notebook == nb]
        return nb, _verify_notebook(coursedir, assignment, nb, mine, who, limits, per_notebook, bar)

    with concurrent.futures.ThreadPoolExecutor(max(1, jobs // per_notebook)) as pool:
        outcomes_of = dict(pool.map(verify, notebooks))
    for notebook in notebooks:
        mine = [e for e in todo if e.notebook == notebook]
        outcomes = outcomes_of[notebook]
        for s in who:
            path = _folder(coursedir, "submitted", s, assignment) / f"{notebook}.ipynb"
            submission = json.loads(path.read_text()) if path.exists() else None
            found = _findings(submission)
            tests = {
                cells.grade_id(c): i for i, c in enumerate((submission or {}).get("cells", [])) if cells.is_test(c)
            }
            for e in mine:
                outcome = outcomes[(s, e.label)]
                result = verdict(getattr(exercises, e.check), e.seed, outcome, e.function)
                verified = round(points[e.label] * result.n_passed / result.n_cases, 2) if result.n_cases else 0.0
                before = tests.get(f"{e.label}-test", 10**9)
                flag = _flag(outcome, [f for i, f in found if i < before], kernel[(s, e.label)], verified)
                rows.append(
                    Row(
                        s,
                        notebook,
                        e.label,
                        kernel[(s, e.label)],
                        verified,
                        points[e.label],
                        flag,
                        result.message,
                        round(outcome.seconds, 3),
                    )
                )
    bar.close()
    verify_seconds = time.perf_counter() - start
    _write_gradebook(coursedir, assignment, rows)
    for s in who:
        for notebook in notebooks:
            _write_feedback(
                coursedir, assignment, s, notebook, [r for r in rows if (r.student, r.notebook) == (s, notebook)]
            )
    csv_path, json_path = _write_reports(coursedir, assignment, rows)
    return Report(assignment, tuple(rows), autograde_seconds, verify_seconds, csv_path, json_path, tuple(who))
