"""Tables 4.1-4.6: path planning, Examples 1 and 2 -- five seeded runs of the GA and the PRM, the exact optimum."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import examples
from .._checks import flag
from ..planning import ga, prm, shortest_path
from ..robot import thesis_tables
from .report import Row, _num

__all__ = ["GA_PARAMETERS", "SEEDS", "tables_4"]

#: GA parameters of Tables 4.1 (Example 1) and 4.4 (Example 2), as keyword arguments of
#: :func:`deltacourse.planning.ga`
GA_PARAMETERS: dict[int, dict] = {
    1: dict(generations=200, population=15, elitism=0.2, mutation=0.015, crossover=0.75),
    2: dict(generations=50, population=25, elitism=0.16, mutation=0.015, crossover=0.75),
}

#: Seeds of the five runs of each heuristic (Tables 4.2-4.6)
SEEDS: tuple[int, ...] = (0, 1, 2, 3, 4)

_PRM_OPTIONS = dict(n_nodes=200, k=10)  # the thesis does not state its n and k


def _planning_runs(k: int) -> dict:
    """Five seeded runs of the GA (thesis operators only, and with straightening) and the PRM, the exact optimum."""
    start, goal, obstacles, bounds = examples.planning(k)
    out = {
        "exact": shortest_path(start, goal, obstacles, bounds).length,
        "exact_1mm": shortest_path(start, goal, obstacles, bounds, clearance=0.001).length,
        "ga_plain": [],
        "ga": [],
        "prm": [],
        "prm_raw": [],
    }
    for seed in SEEDS:
        out["ga_plain"].append(
            ga(start, goal, obstacles, bounds, seed=seed, straighten=False, **GA_PARAMETERS[k]).length
        )
        out["ga"].append(ga(start, goal, obstacles, bounds, seed=seed, **GA_PARAMETERS[k]).length)
        p = prm(start, goal, obstacles, bounds, seed=seed, **_PRM_OPTIONS)
        out["prm"].append(p.length)
        out["prm_raw"].append(p.raw_length)
    return out


def _stats(values: Sequence[float]) -> tuple[float | None, float | None, float | None]:
    """Best, mean and population standard deviation (ddof = 0) of the finite values."""
    v = np.array([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    if len(v) == 0:
        return None, None, None
    return float(v.min()), float(v.mean()), float(v.std())


def _run_rows(table: str, thesis: dict, runs: Sequence[float], label: str, note: str) -> list[Row]:
    rows = [
        Row(table, f"{label}: run {i + 1} (seed {s})", thesis["runs_m"][i], _num(r), "m", note if i == 0 else "")
        for i, (s, r) in enumerate(zip(SEEDS, runs))
    ]
    best, mean, std = _stats(runs)
    rows += [
        Row(table, f"{label}: best", min(thesis["runs_m"]), best, "m"),
        Row(table, f"{label}: mean", thesis["mean_m"], mean, "m"),
        Row(table, f"{label}: std (ddof = 0)", thesis["std_m"], std, "m"),
    ]
    return rows


def _summary_rows(table: str, runs: Sequence[float], label: str, note: str) -> list[Row]:
    best, mean, std = _stats(runs)
    return [
        Row(table, f"{label}: best", None, best, "m", note),
        Row(table, f"{label}: mean", None, mean, "m"),
        Row(table, f"{label}: std (ddof = 0)", None, std, "m"),
    ]


def _tables_4_example(k: int) -> list[Row]:
    th = thesis_tables()
    par_t, ga_t, prm_t = ("4.1", "4.2", "4.3") if k == 1 else ("4.4", "4.5", "4.6")
    par = th["table_4_1" if k == 1 else "table_4_4"]
    runs = _planning_runs(k)
    rows = [
        Row(
            par_t,
            "iterations (generations)",
            par["iterations"],
            GA_PARAMETERS[k]["generations"],
            "",
            "the thesis' parameters, used as printed",
        ),
        Row(par_t, "population", par["population"], GA_PARAMETERS[k]["population"], ""),
        Row(par_t, "elitism", par["elitism"], GA_PARAMETERS[k]["elitism"], ""),
        Row(par_t, "mutation", par["mutation"], GA_PARAMETERS[k]["mutation"], ""),
        Row(par_t, "crossover", par["crossover"], GA_PARAMETERS[k]["crossover"], ""),
    ]

    if k == 1:
        exact_note = "exact shortest path, clearance 0 (via a corner of the square); Table 6.2 lists 0.2281"
        ga_note = "the thesis' operators only (straighten=False), seeds 0–4"
    else:
        exact_note = (
            "clearance 0: the diagonal grazes the rectangle's corner and is admissible; "
            "no clearance explains the thesis' figures (ch. 4)"
        )
        ga_note = "the thesis' operators only (straighten=False), seeds 0–4; some runs pass the rectangle's far side"
    ga_rows = _run_rows(ga_t, th[f"table_4_{2 if k == 1 else 5}"], runs["ga_plain"], "GA", ga_note)
    ga_rows += _summary_rows(ga_t, runs["ga"], "GA with straightening (course default)", "not in the thesis")
    ga_rows.append(Row(ga_t, "exact optimum (clearance 0)", None, runs["exact"], "m", exact_note))
    if k == 2:
        ga_rows.append(
            Row(ga_t, "exact optimum (clearance 1 mm)", None, runs["exact_1mm"], "m", "bends round the rounded corner")
        )
    prm_note = "n = 200 nodes, k = 10 neighbours, smoothed (the thesis states neither n nor k), seeds 0–4"
    if k == 2:
        prm_note += "; clearance 0 lets smoothing reach the straight line"
    prm_rows = _run_rows(prm_t, th[f"table_4_{3 if k == 1 else 6}"], runs["prm"], "PRM", prm_note)
    prm_rows += _summary_rows(prm_t, runs["prm_raw"], "PRM raw Dijkstra route", "the same runs before smoothing")
    prm_rows.append(Row(prm_t, "exact optimum (clearance 0)", None, runs["exact"], "m"))
    return rows + ga_rows + prm_rows


def tables_4(quick: bool = False) -> list[Row]:
    """Tables 4.1-4.6: GA and PRM on Examples 1 and 2, five seeded runs each, and the exact optimum.

    The GA runs with the parameters of Tables 4.1 / 4.4; the rows compared with the thesis use the thesis'
    operators only (``straighten=False``), the course's default GA (with straightening) follows as extra
    rows. PRM: 200 nodes, 10 neighbours, smoothed; its raw Dijkstra routes as extra rows. Clearance 0.

    Parameters
    ----------
    quick : bool
        Unused: the planners take well under a second; accepted for a uniform interface.

    Returns
    -------
    list of Row
    """
    quick = flag(quick, "quick")
    del quick
    return _tables_4_example(1) + _tables_4_example(2)
