"""Benchmark of simultaneous path planning and trajectory optimization (chapter 6).

For both examples of the thesis (:func:`deltacourse.examples.sppto`) and n = 10 and n = 40 intervals,
prints the wall time of one solve (the first, which builds the NLP, and a second one that reuses the
cached solver), of the multi-start over the thesis' five initial sets (Tables 6.1 / 6.4, cold starts)
and of the continuation 10 -> 20 -> 40; beside them the solution's length, time, cost (6.19), the
time-optimal time of a C² curve through its nodes (``certify``, torques within the limits between its nodes
too) and the two-step method's cost (its path timed by ``time_optimal``).

Run:  python benchmarks/sppto.py [--quick]     (--quick: n = 10 only)
"""

from __future__ import annotations

import argparse
import time

from deltacourse import DeltaRobot, examples
from deltacourse.sppto import _NLP_CACHE, certify, continuation, multi_start, sppto, thesis_guesses, two_step


def _row(name: str, wall: float, sol, robot) -> str:
    if sol is None:
        return f"{name:<34} {wall:8.2f}   (no converged solution)"
    cert = certify(robot, sol)
    return (
        f"{name:<34} {wall:8.2f} {sol.converged!s:>6} {sol.iterations:6d} {sol.length:9.5f} "
        f"{sol.total_time:9.5f} {sol.cost:9.5f} {cert.certified_time:9.5f} {cert.time_ratio:7.3f}"
    )


def main(quick: bool = False) -> None:
    robot = DeltaRobot()
    ns = (10,) if quick else (10, 40)
    head = (
        f"{'run':<34} {'wall s':>8} {'conv':>6} {'iter':>6} {'length m':>9} {'time s':>9} {'J':>9} "
        f"{'cert. s':>9} {'ratio':>7}"
    )
    for k in (1, 2):
        start, goal, obstacles = examples.sppto(k)
        print(f"\nExample {k}: {obstacles}")
        print(head)
        print("-" * len(head))
        for n in ns:
            _NLP_CACHE.clear()
            t0 = time.perf_counter()
            sol = sppto(robot, start, goal, obstacles, n=n)
            print(_row(f"n={n}: one solve (with build)", time.perf_counter() - t0, sol, robot))
            t0 = time.perf_counter()
            sol = sppto(robot, start, goal, obstacles, n=n, tau0=25.0)
            print(_row(f"n={n}: one solve (cached NLP)", time.perf_counter() - t0, sol, robot))
            t0 = time.perf_counter()
            ms = multi_start(robot, start, goal, obstacles, thesis_guesses(k), n=n, progress=False)
            wall = time.perf_counter() - t0
            n_ok = sum(s.converged for s in ms.solutions)
            print(_row(f"n={n}: multi-start, {n_ok}/5 converged", wall, ms.best, robot))
        if not quick:
            _NLP_CACHE.clear()
            t0 = time.perf_counter()
            sols = continuation(robot, start, goal, obstacles, ns=(10, 20, 40))
            print(_row("continuation 10 -> 20 -> 40", time.perf_counter() - t0, sols[-1], robot))
        for fillet in (0.002, 0.005, 0.01):
            t0 = time.perf_counter()
            ts = two_step(robot, start, goal, obstacles, planner="shortest", fillet=fillet)
            wall = time.perf_counter() - t0
            print(
                f"{'two-step, fillet ' + format(fillet * 1000, 'g') + ' mm':<34} {wall:8.2f} {ts.converged!s:>6} "
                f"{'':>6} {ts.length:9.5f} {ts.total_time:9.5f} {ts.cost:9.5f}"
            )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="n = 10 only")
    main(parser.parse_args().quick)
