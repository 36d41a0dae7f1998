"""Speed where a user waits: SPPTO (chapter 6) and DMOC along a path (chapter 5), against toppra, in one run.

A student drags an obstacle or a weight in chapter 6 and waits for the re-planned motion; a lecturer
re-times a path with DMOC in class. This benchmark measures those waits and prints each beside two
references measured in the same run on the same machine: toppra (reachability analysis, seidel solver)
on the spiral of chapter 5 at n = 1000, given its fastest honest configuration -- its joint-torque
constraint with the coefficients of the whole grid from three batched calls of the inverse dynamics
(``toppra_reference``, ``coefficients="vectorized"``) -- and the course's ``phase_plane`` on the same grid.
Each target was set as a wall time on a machine where toppra took 43 ms; the column "ratio" is a row's
time over toppra's time of this run, "target" the target over those 43 ms, and a row meets its target when
its ratio is at most that, so that the verdict carries over to a faster, slower or busier machine.

Rows (each the best of ``--repeat`` runs; SPPTO with n = 10 unless stated, the thesis' examples):

* SPPTO build: the first solve of a problem structure (n, the number of hull points of each obstacle),
  which builds the NLP; every later solve of that structure reuses it, whatever the obstacles' positions,
  the clearance, the weights, start and goal (they are parameters of the NLP);
* SPPTO cold: the default guess, program built;
* SPPTO warm: the obstacle moved by 5 mm, warm-started from the solution before the move;
* SPPTO weight: ``weight_length`` 1 -> 2, warm-started;
* SPPTO multi-start: the thesis' five initial sets (Tables 6.1 / 6.4), cold starts;
* SPPTO n = 40: continuation 10 -> 20 -> 40, programs built (and, in the row "with builds", the first
  run that builds the programs of n = 20 and 40);
* DMOC along a path (free nodes) on the spiral and the helix at n = 50 and 200, warm start included.

Run:  python benchmarks/interactive.py [--repeat 3]
"""

from __future__ import annotations

import argparse

from toppra_reference import toppra_solver  # the same directory

from deltacourse import DeltaRobot, examples
from deltacourse.sppto import _NLP_CACHE, continuation, multi_start, sppto, thesis_guesses
from deltacourse.timing import best_of
from deltacourse.trajectory import dmoc, phase_plane

#: the targets, s, on the machine where toppra took TOPPRA_REFERENCE_S (2 cores); a row meets its target when
#: its time over toppra's time of this run is at most target / TOPPRA_REFERENCE_S
TARGETS = {
    "SPPTO warm": 0.1,
    "SPPTO weight": 0.1,
    "SPPTO cold": 0.25,
    "SPPTO multi-start": 1.0,
    "SPPTO n=40": 2.0,
    "DMOC n=50": 0.1,
    "DMOC n=200": 0.5,
}
TOPPRA_REFERENCE_S = 0.043


def sol_text(sol) -> str:
    return f"{sol.iterations:4d} it, J {sol.cost:.6f}, length {sol.length:.6f} m, time {sol.total_time:.6f} s"


def sppto_rows(robot, k: int, repeat: int, row) -> None:
    """The SPPTO rows of the thesis' example ``k`` (see the module docstring)."""
    start, goal, obstacles = examples.sppto(k)
    _NLP_CACHE.clear()
    first, wall = best_of(lambda: sppto(robot, start, goal, obstacles, n=10), 1)
    row(f"Ex. {k} SPPTO build + first solve", None, wall, f"build {1e3 * first.build_time:.0f} ms")
    cold, wall = best_of(lambda: sppto(robot, start, goal, obstacles, n=10), repeat)
    row(f"Ex. {k} SPPTO cold (program built)", "SPPTO cold", wall, sol_text(cold))
    shifted = [o.shifted(0.005, 0.0) for o in obstacles]
    warm, wall = best_of(lambda: sppto(robot, start, goal, shifted, n=10, warm_start=cold), repeat)
    row(f"Ex. {k} SPPTO warm, obstacle +5 mm", "SPPTO warm", wall, sol_text(warm) + f", build {warm.build_time:g} s")
    heavy, wall = best_of(
        lambda: sppto(robot, start, goal, obstacles, n=10, weight_length=2.0, warm_start=cold), repeat
    )
    row(f"Ex. {k} SPPTO warm, weight_length 2", "SPPTO weight", wall, sol_text(heavy))
    guesses = thesis_guesses(k)
    ms, wall = best_of(lambda: multi_start(robot, start, goal, obstacles, guesses, n=10, progress=False), repeat)
    its = "/".join(str(s.iterations) for s in ms.solutions)
    row(
        f"Ex. {k} SPPTO multi-start, 5 sets", "SPPTO multi-start", wall, f"{ms.message}, {its} it, J {ms.best.cost:.6f}"
    )
    sols, wall = best_of(lambda: continuation(robot, start, goal, obstacles, ns=(10, 20, 40)), 1)
    row(f"Ex. {k} SPPTO n=40, with builds", None, wall, sol_text(sols[-1]))
    sols, wall = best_of(lambda: continuation(robot, start, goal, obstacles, ns=(10, 20, 40)), repeat)
    row(f"Ex. {k} SPPTO n=40 by continuation", "SPPTO n=40", wall, sol_text(sols[-1]))


def main(repeat: int = 3) -> None:
    robot = DeltaRobot()
    jp = examples.spiral_path().joint_path(robot)
    toppra = toppra_solver(robot, jp)
    (t_toppra, _, _), wall_toppra = best_of(lambda: toppra(1000), max(repeat, 5))
    pp, wall_pp = best_of(lambda: phase_plane(robot, jp, n=1000), max(repeat, 5))
    print("references, spiral of chapter 5, n = 1000 (best of 5):")
    print(f"  toppra, vectorized coefficients  {1e3 * wall_toppra:7.1f} ms   traversal time {t_toppra:.5f} s")
    print(
        f"  phase_plane                      {1e3 * wall_pp:7.1f} ms   traversal time {pp.total_time:.5f} s"
        f"   ({wall_pp / wall_toppra:.2f} x toppra)"
    )
    head = f"{'row':<40} {'wall ms':>9} {'target':>8} {'ratio':>7} {'target':>7} {'met':>4}   result"
    print(
        f"\n(ratios: time over toppra's {1e3 * wall_toppra:.1f} ms of this run; "
        f"targets over {1e3 * TOPPRA_REFERENCE_S:g} ms)"
    )
    print("\n" + head + "\n" + "-" * (len(head) + 30))

    def row(name: str, key: str | None, wall: float, result: str) -> None:
        target = TARGETS.get(key) if key else None
        if target is None:
            print(f"{name:<40} {1e3 * wall:9.1f} {'':>8} {wall / wall_toppra:7.1f} {'':>7} {'':>4}   {result}")
            return
        ratio, target_ratio = wall / wall_toppra, target / TOPPRA_REFERENCE_S
        met = "yes" if ratio <= target_ratio else "NO"
        print(f"{name:<40} {1e3 * wall:9.1f} {1e3 * target:8.0f} {ratio:7.1f} {target_ratio:7.1f} {met:>4}   {result}")

    for k in (1, 2):
        sppto_rows(robot, k, repeat, row)

    for name, path in (("spiral", examples.spiral_path()), ("helix", examples.path2())):
        jpath = path.joint_path(robot)
        for n in (50, 200):
            tr, wall = best_of(lambda jpath=jpath, n=n: dmoc(robot, jpath, n=n), repeat)
            sol = tr.info["solution"]
            row(
                f"DMOC along the {name}, n = {n}",
                f"DMOC n={n}",
                wall,
                f"{sol.iterations:4d} it, {sol.rounds} round(s), T {tr.total_time:.6f} s",
            )


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per row, the best is printed")
    main(parser.parse_args().repeat)
