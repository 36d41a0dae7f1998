"""``jupyter-book`` with Sphinx's parallel reading: the notebooks of the book are executed several at a time.

Jupyter Book 1.x executes each notebook while Sphinx reads it, one after the other; its command line has no
option for Sphinx's ``-j``, although its builder takes one. This wrapper is the ``jupyter-book`` command with
one more option in front, ``-j N`` (default: the number of cores), passed to Sphinx: on two cores the
notebooks run two at a time. Every extension of the book declares itself safe for parallel reading.

Usage (the Makefile calls it)::

    python tools/jb.py [-j N] build . [jupyter-book build options]
"""

from __future__ import annotations

import functools
import os
import sys

import jupyter_book.cli.main as cli
import jupyter_book.sphinx as jb_sphinx


def main(argv: list[str]) -> None:
    jobs = os.cpu_count() or 1
    if argv[:1] == ["-j"]:
        jobs, argv = int(argv[1]), argv[2:]
    # the command imports build_sphinx from jupyter_book.sphinx when it runs
    jb_sphinx.build_sphinx = functools.partial(jb_sphinx.build_sphinx, jobs=jobs)
    cli.main(args=argv, prog_name="jupyter-book")


if __name__ == "__main__":
    main(sys.argv[1:])
