"""The thesis' sensitivity study (§6.3): one SPPTO problem from several initial guesses, the best kept.

The guesses are the thesis' sets of Tables 6.1 and 6.4 (:func:`~deltacourse.sppto.thesis_guesses`) or
paths of the planners of ch. 4 (:func:`~deltacourse.sppto.path_guesses`), both in
:mod:`deltacourse.sppto.guesses`.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from tqdm import tqdm

from .._checks import number, positive, shown
from ..robot import DeltaRobot
from .problem import SPPTOSolution
from .solve import sppto


@dataclass(frozen=True, eq=False)
class MultiStartResult:
    """Result of :func:`multi_start`: every solution and the best converged one (lowest cost)."""

    solutions: tuple
    guesses: tuple
    best: SPPTOSolution | None
    best_index: int | None
    wall_time: float

    @property
    def converged(self) -> bool:
        """At least one guess converged (then ``best`` is its solution of lowest cost)."""
        return self.best is not None

    @property
    def message(self) -> str:
        """How many guesses converged, e.g. ``"5 of 5 converged"``."""
        return f"{sum(s.converged for s in self.solutions)} of {len(self.solutions)} converged"

    def table(self) -> list[dict]:
        """One row per guess: label, converged, iterations, length, time, cost."""
        return [
            {
                "label": s.initial.label,
                "converged": s.converged,
                "message": s.message,
                "iterations": s.iterations,
                "length": s.length,
                "time": s.total_time,
                "cost": s.cost,
                "solve_time": s.solve_time,
            }
            for s in self.solutions
        ]


def multi_start(
    robot: DeltaRobot, start, goal, obstacles, guesses: Iterable, n: int = 10, progress: bool = True, **kwargs
) -> MultiStartResult:
    """Solve the same SPPTO problem from several initial guesses and keep the best (thesis §6.3).

    Parameters
    ----------
    robot, start, goal, obstacles, n
        As in :func:`sppto`.
    guesses : iterable
        Each a pair ``(tau0, h0)`` (the thesis' sets, :data:`THESIS_GUESSES`) or a mapping with any of
        ``tau0``, ``h0``, ``path0``, ``side``, ``warm_start``, ``label`` (e.g. from
        :func:`thesis_guesses`, :func:`path_guesses`).
    progress : bool
        Show a tqdm progress bar.
    **kwargs
        Passed to every :func:`sppto` call (``clearance``, ``equal_steps``, ``ipopt_options``, ...).

    Returns
    -------
    MultiStartResult
        ``best`` is the converged solution of lowest cost (None if none converged).
    """
    options = _guess_options(guesses)
    t0 = time.perf_counter()
    sols = [
        sppto(robot, start, goal, obstacles, n=n, **{**kwargs, **d})
        for d in tqdm(options, desc="SPPTO multi-start", disable=not progress, leave=False)
    ]
    ok = [i for i, s in enumerate(sols) if s.converged]
    best = min(ok, key=lambda i: sols[i].cost) if ok else None
    return MultiStartResult(
        tuple(sols), tuple(options), None if best is None else sols[best], best, time.perf_counter() - t0
    )


def _guess_options(guesses: Iterable) -> list[dict]:
    """Each guess as the keyword arguments of :func:`sppto` it stands for, with a label."""
    if isinstance(guesses, (str, bytes, Mapping)) or not isinstance(guesses, Iterable):
        raise ValueError(f"guesses must be a sequence of guesses, got {shown(guesses)}")
    out = []
    for i, g in enumerate(guesses):
        if isinstance(g, Mapping):
            d = dict(g)
        else:
            try:
                t, h = g
                label = f"({number(t, f'tau0 of guess {i}'):g} N m, {positive(h, f'h0 of guess {i}'):g} s)"
            except (TypeError, ValueError) as err:
                raise ValueError(
                    f"guess {i} must be a pair (tau0, h0) of numbers or a mapping, got {g!r} ({err})"
                ) from None
            d = {"tau0": t, "h0": h, "label": label}
        unknown = set(d) - {"tau0", "h0", "path0", "side", "warm_start", "label"}
        if unknown:
            raise ValueError(f"guess {i} has unknown keys {sorted(unknown)}")
        d.setdefault("label", f"guess {i + 1}")
        out.append(d)
    return out
