"""Recompute every table of the thesis that the course reproduces, the thesis' figure beside the course's.

``python -m deltacourse reproduce`` (or the ``deltacourse`` console script) runs :func:`reproduce`, prints the
result and writes it as Markdown and CSV. The tables:

* **3.1** -- the D4-500's parameters (thesis vs :class:`~deltacourse.robot.DeltaRobot`), the home height;
* **4.1-4.6** -- path planning, Examples 1 and 2: the GA parameters, five seeded runs (seeds 0-4) of the
  GA and of the PRM, their best / mean / standard deviation (ddof = 0, as printed), the exact optimum;
* **5.1, 5.2** -- time-optimal motion along the spiral (n = 50) and the helix (n = 80): DP in joint space
  with each reference joint, the joint selection criterion, DP with the path parameter, the phase-plane
  method, DMOC;
* **6.1-6.4** -- simultaneous path planning and trajectory optimization (SPPTO) against the two-step
  (conventional) method, and the thesis' initial sets.

Each :class:`Row` holds one cell of a thesis table: what it is, the thesis' figure as printed (or None where
the thesis has none), the course's, the unit and a short note on known deviations. The course's figures come
from the model of Table 3.1 *as printed*; its times are about half (ch. 5) and a third (ch. 6) of the
thesis' -- the chapters show why, and nothing here is tuned to hit the thesis' numbers.

``quick=True`` is the small version for CI: every table, the same grids, but one initial set for SPPTO
(set 2, the thesis' best) instead of all five, no phase-plane time along the SPPTO nodes and no n = 1000
reference runs.

Examples
--------
>>> rows = table_3_1()
>>> [(r.quantity, r.thesis, r.course) for r in rows][:2]
[('L_A (upper arm)', 0.15, 0.15), ('L_B (forearm)', 0.4, 0.4)]
>>> r = Reproduction(rows, quick=True, wall_time=0.0)
>>> "| L_A (upper arm)" in r.markdown()
True
>>> r.csv().splitlines()[0]
'table,quantity,thesis,course,unit,course/thesis,note'
"""

from __future__ import annotations

import time
from collections.abc import Callable

from tqdm import tqdm

from .._checks import flag, instance
from ..robot import DeltaRobot
from .chapter3 import table_3_1
from .chapter4 import GA_PARAMETERS, SEEDS, _tables_4_example, tables_4
from .chapter5 import _table_5_example, tables_5
from .chapter6 import _table_6_example, tables_6
from .report import TABLE_TITLES, Reproduction, Row

__all__ = [
    "Row",
    "Reproduction",
    "TABLE_TITLES",
    "GA_PARAMETERS",
    "SEEDS",
    "table_3_1",
    "tables_4",
    "tables_5",
    "tables_6",
    "reproduce",
]


def _steps(quick: bool, robot: DeltaRobot) -> list[tuple[str, Callable[[], list[Row]]]]:
    return [
        ("Table 3.1", lambda: table_3_1(robot)),
        ("Tables 4.1–4.3 (Example 1)", lambda: _tables_4_example(1)),
        ("Tables 4.4–4.6 (Example 2)", lambda: _tables_4_example(2)),
        ("Table 5.1 (spiral)", lambda: _table_5_example(1, quick, robot)),
        ("Table 5.2 (helix)", lambda: _table_5_example(2, quick, robot)),
        ("Tables 6.1–6.2 (Example 1)", lambda: _table_6_example(1, quick, robot)),
        ("Tables 6.3–6.4 (Example 2)", lambda: _table_6_example(2, quick, robot)),
    ]


def reproduce(quick: bool = False, progress: bool = True, robot: DeltaRobot | None = None) -> Reproduction:
    """Recompute every reproduced table of the thesis (3.1, 4.1–4.6, 5.1, 5.2, 6.1–6.4).

    Parameters
    ----------
    quick : bool
        The small version (CI): SPPTO from one initial set, no time along its nodes, no n = 1000 references.
        A few seconds; the full version takes a little longer.
    progress : bool
        Show a tqdm progress bar over the steps (on stderr).
    robot : DeltaRobot, optional
        Default: the D4-500 of Table 3.1.

    Returns
    -------
    Reproduction
        ``.markdown()``, ``.csv()``, ``.write(folder)``.
    """
    robot = DeltaRobot() if robot is None else instance(robot, "robot", DeltaRobot, "a DeltaRobot or None")
    quick, progress = flag(quick, "quick"), flag(progress, "progress")
    t0 = time.perf_counter()
    rows: list[Row] = []
    steps = _steps(quick, robot)
    with tqdm(steps, desc="reproduce", disable=not progress, unit="step") as bar:
        for name, step in bar:
            bar.set_postfix_str(name)
            rows += step()
    return Reproduction(tuple(rows), bool(quick), time.perf_counter() - t0)
