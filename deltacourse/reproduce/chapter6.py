"""Tables 6.1-6.4: SPPTO against the two-step method, and the thesis' initial sets."""

from __future__ import annotations

from dataclasses import dataclass

from .. import examples
from .._checks import flag, instance
from ..planning import shortest_path
from ..robot import DeltaRobot, thesis_tables
from ..sppto import multi_start, thesis_guesses, two_step
from ..trajectory import phase_plane
from .report import Row, _num

__all__ = ["tables_6"]

_FILLET = 0.005  # m, corner radius of the two-step paths
_TIME_NOTE_6 = "times ≈ ⅓ of the thesis': Table 3.1 as printed; see ch. 5, 6"
_TIME_NOTE_6_CONV = "times ≈ 0.4 × the thesis': Table 3.1 as printed (ch. 5); the corner rounding differs"


def _table_6_example(k: int, quick: bool, robot: DeltaRobot) -> list[Row]:
    """Table 6.2 (k = 1) or 6.3 (k = 2), the methods compared, then its initial sets, Table 6.1 or 6.4."""
    th = thesis_tables()
    t, sets = th[f"table_6_{k + 1}"], th["table_6_1" if k == 1 else "table_6_4"]
    runs = _sppto_runs(k, quick, robot, sets["best_set"])
    return (
        _table_6_method_rows(k, t, runs)
        + _table_6_dmoc_rows(k, quick, t, sets["best_set"], runs)
        + _table_6_set_rows(k, quick, sets, runs)
    )


@dataclass(frozen=True)
class _SPPTORuns:
    """What Tables 6.1-6.4 report of one example, computed once."""

    exact: float  # m, the exact shortest path's length
    conventional: object  # TwoStepSolution: GA + fillet + phase-plane (the thesis: GA + DP)
    shortest: object  # TwoStepSolution: exact shortest path + fillet + phase-plane
    guesses: list  # the initial sets solved (all five, or the thesis' best when quick)
    multi_start: object  # MultiStartResult of those sets, N = 10
    curve_time: float | None  # s, phase-plane time along a C² curve through the best nodes (None when quick or none)


def _sppto_runs(k: int, quick: bool, robot: DeltaRobot, best_set: int) -> _SPPTORuns:
    """The exact optimum, both two-step variants (timed as the thesis' tables compare: limits at the nodes),
    SPPTO from the thesis' initial sets and the phase-plane time along a C² curve through its nodes."""
    start, goal, obstacles = examples.sppto(k)
    bounds = tuple(tuple(b) for b in robot.workspace[:2])
    exact = shortest_path(start[:2], goal[:2], obstacles, bounds).length
    conv = two_step(robot, start, goal, obstacles, planner="ga", fillet=_FILLET, seed=0, timing="phase-plane")
    short = two_step(robot, start, goal, obstacles, planner="shortest", fillet=_FILLET, timing="phase-plane")
    guesses = thesis_guesses(k)
    if quick:
        guesses = [guesses[best_set - 1]]
    ms = multi_start(robot, start, goal, obstacles, guesses, n=10, progress=False)
    curve = phase_plane(robot, ms.best.path(), n=1000).total_time if not quick and ms.best is not None else None
    return _SPPTORuns(exact, conv, short, guesses, ms, curve)


def _converged_value(sol, attr: str) -> float | None:
    """``sol.attr`` of a converged solution, None for a failed one."""
    return _num(getattr(sol, attr)) if sol.converged else None


def _table_6_method_rows(k: int, t: dict, runs: _SPPTORuns) -> list[Row]:
    """The exact optimum and the conventional two-step method (and its exact-shortest-path variant)."""
    table = f"6.{k + 1}"
    conv, short = runs.conventional, runs.shortest
    opt_note = "exact shortest path (tangent, arc, tangent)" if k == 2 else "exact shortest path via a corner"
    if k == 1:  # a sharp corner: the robot would have to stop there
        opt_time = None
        opt_time_note = "the thesis does not say how it got it; the exact path has a corner, where the robot must stop"
    else:  # tangent, arc, tangent is G1 and can be traversed: time it (the two-step plan without fillet)
        opt_time = _converged_value(short, "total_time")
        opt_time_note = (
            "phase-plane time along the exact path (it is G¹), N = 1000; the thesis does not say how it got its figure"
        )
    return [
        Row(table, "optimum: arc length", t["optimum"]["length_m"], runs.exact, "m", opt_note),
        Row(table, "optimum: time", t["optimum"]["time_s"], opt_time, "s", opt_time_note),
        Row(
            table,
            "GA + DP (conventional): arc length",
            t["ga_dp"]["length_m"],
            _converged_value(conv, "length"),
            "m",
            f"course: GA (Table 4.1's parameters, seed 0) + fillet {conv.fillet * 1e3:.3g} mm + phase-plane "
            "(N = 1000); the thesis: GA + DP",
        ),
        Row(
            table,
            "GA + DP (conventional): time",
            t["ga_dp"]["time_s"],
            _converged_value(conv, "total_time"),
            "s",
            _TIME_NOTE_6_CONV,
        ),
        Row(
            table,
            "GA + DP (conventional): J = length + time",
            t["ga_dp"]["length_m"] + t["ga_dp"]["time_s"],
            _converged_value(conv, "cost"),
            "",
            "(6.19); thesis: the sum of its figures",
        ),
        Row(
            table,
            "shortest path + fillet + phase-plane: arc length",
            None,
            _converged_value(short, "length"),
            "m",
            f"two-step with the exact shortest path, fillet {_FILLET * 1e3:g} mm; not in the thesis",
        ),
        Row(table, "shortest path + fillet + phase-plane: time", None, _converged_value(short, "total_time"), "s"),
        Row(table, "shortest path + fillet + phase-plane: J", None, _converged_value(short, "cost"), ""),
    ]


def _table_6_dmoc_rows(k: int, quick: bool, t: dict, best_set: int, runs: _SPPTORuns) -> list[Row]:
    """SPPTO's best solution (and, unless quick, the phase-plane time along a C² curve through its nodes)."""
    table, label, best = f"6.{k + 1}", "DMOC (SPPTO)", runs.multi_start.best
    how = f"N = 10, initial set {best_set} only (quick)" if quick else "N = 10, best of the thesis' five initial sets"
    rows = [
        Row(table, f"{label}: arc length", t["dmoc"]["length_m"], None if best is None else best.length, "m", how),
        Row(table, f"{label}: time", t["dmoc"]["time_s"], None if best is None else best.total_time, "s", _TIME_NOTE_6),
        Row(
            table,
            f"{label}: J = length + time",
            t["dmoc"]["length_m"] + t["dmoc"]["time_s"],
            None if best is None else best.cost,
            "",
            "the simultaneous method wins in the course",
        ),
    ]
    if runs.curve_time is not None:
        rows.append(
            Row(
                table,
                f"{label}: phase-plane time along a C² curve through its nodes",
                None,
                runs.curve_time,
                "s",
                "N = 1000 (limits at the nodes); not in the thesis",
            )
        )
    return rows


def _table_6_set_rows(k: int, quick: bool, sets: dict, runs: _SPPTORuns) -> list[Row]:
    """Table 6.1 / 6.4: each initial set run, what it gives, and the best set."""
    sets_table, ms = ("6.1" if k == 1 else "6.4"), runs.multi_start
    rows = []
    for g, sol in zip(runs.guesses, ms.solutions):
        i = next(j for j, (tau, h) in enumerate(sets["sets"]) if (tau, h) == (g["tau0"], g["h0"])) + 1
        tau, h = sets["sets"][i - 1]
        rows += [
            Row(
                sets_table, f"set {i}: torque guess", tau, g["tau0"], "N m", "" if rows else "every joint and interval"
            ),
            Row(sets_table, f"set {i}: time-step guess", h, g["h0"], "s"),
            Row(
                sets_table,
                f"set {i}: J = length + time",
                None,
                _num(sol.cost) if sol.converged else None,
                "",
                "converged" if sol.converged else f"not converged: {sol.message}",
            ),
        ]
    costs = [s.cost for s in ms.solutions if s.converged]
    if quick:
        best_note = "quick: only the thesis' best set was run"
    elif costs:
        best_note = (
            f"lowest J; {len(costs)} of {len(ms.solutions)} converged, their J within "
            f"{100 * (max(costs) / min(costs) - 1):.2g} %"
        )
    else:
        best_note = "no set converged"
    rows.append(
        Row(
            sets_table,
            "best set",
            sets["best_set"],
            None if quick or ms.best_index is None else ms.best_index + 1,
            "index",
            best_note,
        )
    )
    return rows


def tables_6(quick: bool = False, robot: DeltaRobot | None = None) -> list[Row]:
    """Tables 6.1-6.4: SPPTO (DMOC in Cartesian space) against the two-step method, Examples 1 and 2.

    For each example: the exact shortest path ("optimum"), the conventional method (GA + fillet +
    phase-plane; the thesis used GA + DP) and the exact-shortest-path variant of it, and the DMOC solution
    with n = 10 from the thesis' initial sets, with length, time and the cost Phi = length + time (6.19).

    Parameters
    ----------
    quick : bool
        Solve SPPTO from the thesis' best set (set 2) only instead of a multi-start over all five, and skip
        the phase-plane time along a curve through its nodes.
    robot : DeltaRobot, optional
        Default: the D4-500.

    Returns
    -------
    list of Row
    """
    quick = flag(quick, "quick")
    robot = DeltaRobot() if robot is None else instance(robot, "robot", DeltaRobot, "a DeltaRobot or None")
    return _table_6_example(1, quick, robot) + _table_6_example(2, quick, robot)
