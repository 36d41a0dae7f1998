"""Benchmark of the trajectory-optimization methods of chapter 5 against toppra, measured in one run.

For both examples of the thesis (the spiral and the 3-D helix, :mod:`deltacourse.examples`) and
several grid sizes, every method's traversal time and wall time are printed beside toppra's on the
same grid (toppra: reachability analysis, ``Interpolation`` discretization, the same joint path, the
same inverse dynamics and torque limits). toppra is given its fastest honest configuration: its
joint-torque constraint with the coefficients for the whole grid computed in three batched calls of the
inverse dynamics (``toppra_reference``, ``coefficients="vectorized"``); the ratios are against that. The
column "cb wall" is toppra as shipped, calling the inverse dynamics once per gridpoint from Python,
for comparison only. ``convex-topp`` is given what ``phase_plane`` is given (the
joint path, the robot's torque limits, n intervals) and no warm start: it builds its own guess from the
velocity limit curve and solves the convex program with IPOPT; its wall time includes building the
program. ``time-optimal`` gets the same and starts from the phase-plane sweep it runs itself; its wall
time includes the sweep, the dense check between the nodes and every re-solve. Both are timed best of
three, one after the other. Ratios > 1 mean slower (in traversal time: a worse trajectory; in wall time:
a slower computation). "peak" is every trajectory's ``peak_torque_ratio``: the largest ``|tau| / tau_max``
between the nodes too, from a dense check (10 points per interval, at least 2000 along the path).

Targets: ``phase_plane`` at n = 1000 within 3x toppra's wall time; ``dp_path`` 200 x 200 under 1 s;
``time_optimal`` at n = 200 within 3x ``convex_topp``'s wall time, its peak at most 1.001.

Run:  python benchmarks/trajectory.py [--quick]
"""

from __future__ import annotations

import argparse

import numpy as np
from toppra_reference import toppra_solver  # the same directory

from deltacourse import DeltaRobot, examples
from deltacourse.timing import best_of
from deltacourse.trajectory import (
    convex_topp,
    dmoc,
    dp_joint,
    dp_path,
    phase_plane,
    select_reference_joint,
    time_optimal,
)


def timed(fn, *args, repeat: int = 1, **kw):
    """The result and the best wall time of ``repeat`` calls."""
    return best_of(lambda: fn(*args, **kw), repeat=repeat)


def main(quick: bool = False) -> None:
    robot = DeltaRobot()
    pp_sizes = [50, 100, 200] if quick else [50, 100, 200, 1000]
    dp_sizes = [50, 100] if quick else [50, 100, 200]
    rows = []
    for name, path, n_thesis in [("spiral", examples.spiral_path(), 50), ("helix", examples.path2(), 80)]:
        jp = path.joint_path(robot)
        ref = toppra_solver(robot, jp)
        ref_callback = toppra_solver(robot, jp, coefficients="callback")
        cache, cache_callback = {}, {}

        # the loop's current values are bound as defaults (both functions are used in this iteration only)
        def reference(n, cache=cache, ref=ref):
            if n not in cache:
                cache[n] = min((ref(n) for _ in range(3)), key=lambda r: r[1])  # best of three wall times
            return cache[n]

        def callback_wall(n, cache=cache_callback, ref=ref_callback):
            if n not in cache:
                cache[n] = ref(n)[1]
            return cache[n]

        def add(method, grid, n, traj, wall, name=name, jp=jp, reference=reference, callback_wall=callback_wall):
            t_ref, w_ref, _ = reference(n)
            rows.append(
                (
                    name,
                    method,
                    grid,
                    traj.total_time,
                    traj.total_time / t_ref,
                    float(np.max(traj.sdot)),
                    traj.peak_torque_ratio,
                    wall,
                    wall / w_ref,
                    t_ref,
                    w_ref,
                    callback_wall(n),
                )
            )

        for n in sorted(set(pp_sizes + [n_thesis])):
            traj, wall = timed(phase_plane, robot, jp, n=n)
            add("phase-plane", f"n={n}", n, traj, wall)
        # the convex program gets the same joint path and torque limits as the phase plane, and no warm start;
        # time_optimal the same, and the two are timed alike (best of three, one after the other)
        for n in [200] if quick else [200, 1000]:
            traj, wall = timed(convex_topp, robot, jp, n=n, repeat=3)
            add("convex-topp" + ("" if traj.converged else " (not converged)"), f"n={n}", n, traj, wall)
            traj, wall = timed(time_optimal, robot, jp, n=n, repeat=3)
            add("time-optimal" + ("" if traj.converged else " (not converged)"), f"n={n}", n, traj, wall)
        for n in sorted(set(dp_sizes + [n_thesis])):
            traj, wall = timed(dp_path, robot, jp, n_s=n, n_v=n)
            add("dp-path", f"{n}x{n}", n, traj, wall)
        for n in sorted(set(dp_sizes[:2] + [n_thesis])):
            joint, _ = select_reference_joint(robot, jp, n)
            traj, wall = timed(dp_joint, robot, jp, n_s=n, n_v=n)
            add(f"dp-joint (ref {joint})", f"{n}x{n}", n, traj, wall)
            best, wall = timed(dp_joint, robot, jp, n_s=n, n_v=n, reference="all")
            add(f"dp-joint best ({best.reference})", f"{n}x{n}", n, best, wall)
        dmoc_sizes = [25, n_thesis] if quick else [25, n_thesis, 100, 200]
        for n in sorted(set(dmoc_sizes)):
            traj, wall = timed(dmoc, robot, jp, n=n)
            add("dmoc" + ("" if traj.converged else " (not converged)"), f"n={n}", n, traj, wall)
        traj, wall = timed(dmoc, robot, jp, n=n_thesis, nodes="fixed")
        add("dmoc fixed nodes" + ("" if traj.converged else " (not converged)"), f"n={n_thesis}", n_thesis, traj, wall)

    header = (
        "path",
        "method",
        "grid",
        "time [s]",
        "/toppra",
        "peak sdot",
        "peak",
        "wall [s]",
        "/toppra",
        "toppra time",
        "toppra wall",
        "cb wall",
    )
    widths = (7, 22, 9, 9, 8, 9, 9, 9, 8, 11, 11, 8)
    print(" ".join(h.ljust(w) for h, w in zip(header, widths)))
    for r in rows:
        cells = (
            r[0],
            r[1],
            r[2],
            f"{r[3]:.4f}",
            f"{r[4]:.4f}",
            f"{r[5]:.2f}",
            f"{r[6]:.4f}",
            f"{r[7]:.3f}",
            f"{r[8]:.2f}",
            f"{r[9]:.4f}",
            f"{r[10]:.3f}",
            f"{r[11]:.3f}",
        )
        print(" ".join(c.ljust(w) for c, w in zip(cells, widths)))

    print()
    for r in rows:
        if r[1] == "phase-plane" and r[2] == "n=1000":
            verdict = "ok" if r[8] <= 3.0 else "MISSED"
            print(
                f"target {r[0]}: phase_plane n=1000 wall {r[7]:.3f} s = {r[8]:.2f} x toppra with vectorized "
                f"coefficients (<= 3): {verdict}; {r[7] / r[11]:.3f} x toppra with its per-gridpoint callback"
            )
        if r[1] == "time-optimal" and r[2] == "n=200":
            cv = next(c for c in rows if c[0] == r[0] and c[1].startswith("convex-topp") and c[2] == "n=200")
            verdict = "ok" if r[7] <= 3.0 * cv[7] and r[6] <= 1.001 else "MISSED"
            print(
                f"target {r[0]}: time_optimal n=200 wall {r[7]:.3f} s = {r[7] / cv[7]:.2f} x convex_topp (<= 3), "
                f"peak {r[6]:.5f} tau_max (convex_topp {cv[6]:.4f}; <= 1.001), time {100 * (r[3] / cv[3] - 1):+.3f} % "
                f"against convex_topp: {verdict}"
            )
        if r[1] == "dp-path" and r[2] == "200x200":
            verdict = "ok" if r[7] < 1.0 else "MISSED"
            print(f"target {r[0]}: dp_path 200x200 wall {r[7]:.3f} s (< 1 s): {verdict}")
        if r[1] == "dmoc" and r[2] == "n=50":
            verdict = "ok" if r[7] < 3.0 else "MISSED"
            print(f"target {r[0]}: dmoc n=50 wall {r[7]:.3f} s (< 3 s): {verdict}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smaller grids only")
    main(parser.parse_args().quick)
