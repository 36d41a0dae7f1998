"""What every step of SPPTO shares: argument checks, small array helpers, the GA settings of Table 4.1."""

from __future__ import annotations

import math

import numpy as np

from .._checks import count, nonnegative, point
from ..robot import DeltaRobot, UnreachableError

#: the most intervals of an SPPTO problem (its NLP grows with them: 100 take some seconds, 400 minutes)
MAX_INTERVALS = 100

#: the genetic algorithm's parameters of Table 4.1 (path guesses and the two-step method's GA plans)
_GA_TABLE_4_1: dict = dict(generations=200, population=15, elitism=0.2, mutation=0.015, crossover=0.75)


def _point3(p, name: str) -> np.ndarray:
    """``p`` as a finite 3-D point (a new float array)."""
    return point(p, name, 3)


def _check_endpoint(robot: DeltaRobot, p: np.ndarray, name: str, obstacles: tuple, clearance: float) -> None:
    """Start and goal: reachable, inside the workspace box, outside every obstacle (at ``clearance``)."""
    if not bool(robot.is_reachable(p)):
        raise UnreachableError(f"{name} {p.tolist()} is out of reach of the robot")
    if not bool(robot.in_workspace_box(p)):
        raise ValueError(f"{name} {p.tolist()} lies outside the workspace box {list(map(list, robot.workspace))}")
    for i, o in enumerate(obstacles):
        if bool(o.contains(p[:2], clearance)):
            raise ValueError(f"{name} {p.tolist()} lies inside obstacle {i} ({o!r}) at clearance {clearance}")


def _check_n(n, minimum: int, name: str = "n") -> int:
    """A number of intervals: an integer from ``minimum`` to :data:`MAX_INTERVALS`."""
    return count(n, name, minimum, MAX_INTERVALS, "a rest-to-rest motion is resolved by far fewer intervals")


def _finite_nonneg(x, name: str) -> float:
    """A finite number ``>= 0``."""
    return nonnegative(x, name)


def _frozen(a) -> np.ndarray:
    """A read-only float copy (the results' arrays)."""
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


def _distinct(points: np.ndarray) -> np.ndarray:
    """The polyline without repeated nodes (a spline needs distinct ones); the last node is kept."""
    keep = np.concatenate([[True], np.linalg.norm(np.diff(points, axis=0), axis=1) > 1e-9])
    p = points[keep]
    if not keep[-1]:
        p[-1] = points[-1]
    return p


def _min_distance(points_xy: np.ndarray, obstacles: tuple) -> float:
    """Smallest distance from the polyline's segments to any obstacle (0 if one is hit)."""
    if not obstacles or len(points_xy) < 2:
        return math.inf
    return float(min(np.min(o.segment_distance(points_xy[:-1], points_xy[1:])) for o in obstacles))
