"""Command line of the course's package: ``python -m deltacourse`` or the ``deltacourse`` script.

Commands
--------
``reproduce [--quick] [--out DIR] [--no-progress]``
    Recompute the thesis' tables (:func:`deltacourse.reproduce.reproduce`), print them (the thesis' figure
    beside the course's) and write ``reproduction.md`` and ``reproduction.csv`` into ``DIR``
    (default ``reproduce-out``).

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
    return parser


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
    parser.error(f"unknown command {args.command!r}")  # pragma: no cover (argparse rejects it first)
    return 2  # pragma: no cover


if __name__ == "__main__":
    sys.exit(main())
