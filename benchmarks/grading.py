"""Benchmark of ``deltacourse grade``: its verification beside nbgrader's own autograde, one job against two.

Run ``python benchmarks/grading.py [--chapter 2] [--copies 1]`` from the project root. It writes the course
folder of the chapter, submits the class of eight of ``tools/sample_class.py`` (``--copies`` times, under
other names) and grades it twice from scratch, with ``--jobs 1`` and ``--jobs 2``. It prints, for each, the
seconds of nbgrader's autograde (the reference, measured in the same run: the same notebooks in the course's
kernel) and of the verification, their ratio, and the two runs' ratio; and it checks that both runs leave the
same gradebook (every grade's score and review flag) and the same report.

The peer, nbgrader's autograde, runs as the course configures it (``c.Execute.timeout = 120`` and an
immediate kernel shutdown), with the endless student's kernel held for ``--cell-timeout`` seconds (default 10,
so that one student does not dominate the reference).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))

import sample_class  # noqa: E402
from nbgrader.api import Gradebook  # noqa: E402

from deltacourse.grade.course import grade  # noqa: E402
from deltacourse.grade.verify import Limits  # noqa: E402


def _class(folder: Path, chapter: int, copies: int, cell_timeout: int) -> None:
    sample_class.write_class(folder, chapter, cell_timeout=cell_timeout)
    submitted = folder / "submitted"
    for k in range(1, copies):
        for student in [p for p in submitted.iterdir() if "-copy" not in p.name]:
            shutil.copytree(student, submitted / f"{student.name}-copy{k}")


def _gradebook(folder: Path, assignment: str) -> dict:
    with Gradebook(f"sqlite:///{folder / 'gradebook.db'}") as gb:
        out = {}
        for student in gb.students:
            sub = gb.find_submission(assignment, student.id)
            for nb in sub.notebooks:
                for g in nb.grades:
                    out[(student.id, nb.name, g.name)] = (g.score, g.needs_manual_grade)
        return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--chapter", type=int, default=2)
    parser.add_argument("--copies", type=int, default=1, help="the class of eight this many times")
    parser.add_argument("--cell-timeout", type=int, default=10)
    parser.add_argument("--time-limit", type=float, default=2.0, help="seconds per hidden case in the verification")
    args = parser.parse_args(argv)
    assignment = f"ch{args.chapter}"
    results = {}
    with tempfile.TemporaryDirectory() as tmp:
        for jobs in (1, 2):
            folder = Path(tmp) / f"jobs{jobs}"
            _class(folder, args.chapter, args.copies, args.cell_timeout)
            start = time.perf_counter()
            report = grade(folder, assignment, jobs=jobs, limits=Limits(time_limit=args.time_limit), progress=False)
            total = time.perf_counter() - start
            rows = sorted(
                (r.student, r.notebook, r.exercise, r.kernel_points, r.verified_points, r.flag != "")
                for r in report.rows
            )
            results[jobs] = (report, total, _gradebook(folder, assignment), rows)
    n = len(results[1][0].students)
    print(f"deltacourse grade, {assignment}, a class of {n} ({len(results[1][0].rows)} exercises to verify)")
    print(f"{'jobs':>4}  {'autograde s':>11}  {'verification s':>14}  {'verification / autograde':>25}  {'total s':>7}")
    for jobs, (report, total, _, _) in results.items():
        ratio = report.verify_seconds / report.autograde_seconds
        print(
            f"{jobs:>4}  {report.autograde_seconds:11.1f}  {report.verify_seconds:14.1f}  {ratio:25.2f}  {total:7.1f}"
        )
    print(f"two jobs / one job, total: {results[2][1] / results[1][1]:.2f}")
    same_book = results[1][2] == results[2][2]
    same_report = results[1][3] == results[2][3]
    print(f"same gradebook: {same_book}; same report: {same_report}")
    return 0 if same_book and same_report else 1


if __name__ == "__main__":
    sys.exit(main())
