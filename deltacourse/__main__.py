"""Command line of the course's package: ``python -m deltacourse`` or the ``deltacourse`` script.

Commands
--------
``reproduce [--quick] [--out DIR] [--no-progress]``
    Recompute the thesis' tables (:func:`deltacourse.reproduce.reproduce`), print them (the thesis' figure
    beside the course's) and write ``reproduction.md`` and ``reproduction.csv`` into ``DIR``
    (default ``reproduce-out``).
``grade COURSE_DIR ASSIGNMENT [--jobs N] [--time-limit S] [--memory-limit GIB] [--student ID ...]``
    Grade an assignment of an nbgrader course folder (:func:`deltacourse.grade.course.grade`): nbgrader's
    autograde, then the verification of every code exercise in processes of its own, the verified points
    in the gradebook and ``COURSE_DIR/reports/ASSIGNMENT.csv``. Needs the extra ``grading`` (nbgrader).

Examples
--------
>>> main(["--version"])  # doctest: +SKIP
deltacourse 0.1.0
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence

from . import __version__
from .reproduce import reproduce
from .reproduce.report import writable_folder

try:  # nbgrader comes with the extra "grading"; without it every command but grade works
    from .grade import course as grading
    from .grade.verify import Limits
except ImportError as _missing:  # pragma: no cover - the course's set-up installs it
    grading, Limits, _GRADING_MISSING = None, None, _missing


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="deltacourse",
        description="Path planning and trajectory optimization of the Delta robot: the course's package.",
    )
    parser.add_argument("--version", action="version", version=f"deltacourse {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    rep = sub.add_parser(
        "reproduce",
        help="recompute the thesis' tables, the thesis' figures beside the course's",
        description="Recompute every table of the thesis the course reproduces (3.1, 4.1-4.6, 5.1, 5.2, "
        "6.1-6.4), print the thesis' figure beside the course's and write Markdown and CSV.",
    )
    rep.add_argument(
        "--quick", action="store_true", help="the small version for CI (SPPTO from one initial set, no reference runs)"
    )
    rep.add_argument(
        "--out",
        metavar="DIR",
        default="reproduce-out",
        help="folder for reproduction.md and reproduction.csv (default: %(default)s)",
    )
    rep.add_argument("--no-progress", action="store_true", help="no progress bar")
    grd = sub.add_parser(
        "grade",
        help="grade an assignment: nbgrader's autograde, then the verification in processes of its own",
        description="Run nbgrader's autograde for the submissions of ASSIGNMENT in the course folder COURSE_DIR "
        "(made by `make assignments`), verify every code exercise where no student code can reach the verdict, "
        "write the verified points into the gradebook and COURSE_DIR/reports/ASSIGNMENT.csv, and send what "
        "looks like tampering to the lecturer's review.",
    )
    grd.add_argument("course_dir", metavar="COURSE_DIR", help="the nbgrader course folder")
    grd.add_argument("assignment", metavar="ASSIGNMENT", help="the assignment, e.g. ch2")
    grd.add_argument("--jobs", type=_count, default=1, metavar="N", help="students at a time (default: 1)")
    grd.add_argument(
        "--time-limit", type=_seconds, default=10.0, metavar="S", help="seconds per hidden case (default: 10)"
    )
    grd.add_argument(
        "--cell-time-limit",
        type=_seconds,
        default=120.0,
        metavar="S",
        help="seconds per notebook cell in the verification (default: 120, as nbgrader's Execute.timeout)",
    )
    grd.add_argument(
        "--memory-limit", type=_gib, default=2.0, metavar="GIB", help="memory of a student's code (default: 2 GiB)"
    )
    grd.add_argument("--student", action="append", metavar="ID", help="only this student (repeatable)")
    grd.add_argument("--no-autograde", action="store_true", help="verify what nbgrader has already autograded")
    grd.add_argument("--force", action="store_true", help="let nbgrader autograde again what it graded before")
    grd.add_argument("--no-progress", action="store_true", help="no progress bars")
    return parser


def _number(text: str, kind, low: float, high: float, what: str):
    try:
        value = kind(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what}, got {text!r}") from None
    if not low <= value <= high:
        raise argparse.ArgumentTypeError(f"{what}, got {text!r}")
    return value


def _count(text: str) -> int:
    return _number(text, int, 1, 64, "an integer from 1 to 64")


def _seconds(text: str) -> float:
    return _number(text, float, 1e-3, 86400, "a number of seconds from 0.001 to 86400")


def _gib(text: str) -> float:
    return _number(text, float, 0.0625, 1024, "a number of GiB from 0.0625 to 1024")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code: 0 on success, 1 without a command (the help is printed).
    """
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 1
    if args.command == "reproduce":
        try:
            writable_folder(args.out)  # before the computation, which takes a while
        except ValueError as err:
            parser.error(f"--out: {err}")
        result = reproduce(quick=args.quick, progress=not args.no_progress)
        paths = result.write(args.out)  # first, so that a closed pipe (``| head``) cannot lose them
        try:
            print(result.markdown())
            for path in paths:
                print(f"wrote {path}")
            sys.stdout.flush()
        except BrokenPipeError:  # the reader went away; the files are written
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    if args.command == "grade":
        if grading is None:  # pragma: no cover
            parser.error(f"grade needs nbgrader (pip install -e '.[grading]'): {_GRADING_MISSING}")
        try:
            limits = Limits(args.time_limit, args.cell_time_limit, int(args.memory_limit * 2**30))
            report = grading.grade(
                args.course_dir,
                args.assignment,
                jobs=args.jobs,
                limits=limits,
                students=args.student,
                autograde=not args.no_autograde,
                force=args.force,
                progress=not args.no_progress,
            )
        except (ValueError, TypeError, RuntimeError) as exc:
            print(f"deltacourse grade: {exc}", file=sys.stderr)
            return 2
        print(report.summary())
        return 0
    parser.error(f"unknown command {args.command!r}")  # pragma: no cover (argparse rejects it first)
    return 2  # pragma: no cover


if __name__ == "__main__":
    sys.exit(main())
