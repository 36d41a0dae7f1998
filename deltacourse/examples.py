"""The thesis' examples, ready to use (chapters 4, 5 and 6).

* :func:`planning` -- Examples 1 and 2 of path planning in the plane of the plate (§4.4);
* :func:`spiral_path`, :func:`path2` -- the two given paths of trajectory optimization (§5.4);
* :func:`sppto` -- Examples 1 and 2 of simultaneous path planning and trajectory optimization (§6.3);
* :func:`thesis_table` -- the thesis' printed figures, e.g. ``thesis_table("table_5_1")``.

The two paths of chapter 5 are given in the thesis only as figures; the reconstructions used by the
course are described in the docstrings of :func:`spiral_path` and :func:`path2`.

Examples
--------
>>> start, goal, obstacles, bounds = planning(1)
>>> start, goal
((-0.08, -0.08), (0.08, 0.08))
>>> round(spiral_path().length, 3), round(path2().length, 3)
(0.799, 0.6)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ._checks import option
from .paths import CartesianPath
from .planning import WORKSPACE_XY, Circle, Rectangle, Shape  # WORKSPACE_XY: the x-y box of Table 3.1
from .robot import thesis_tables

__all__ = [
    "PlanningExample",
    "SPPTOExample",
    "planning",
    "sppto",
    "spiral_path",
    "path2",
    "thesis_table",
    "WORKSPACE_XY",
]


class PlanningExample(NamedTuple):
    """A path-planning example of chapter 4; unpacks as ``start, goal, obstacles, bounds``."""

    start: tuple[float, float]
    goal: tuple[float, float]
    obstacles: list[Shape]
    bounds: tuple[tuple[float, float], tuple[float, float]]


class SPPTOExample(NamedTuple):
    """An SPPTO example of chapter 6; unpacks as ``start, goal, obstacles``."""

    start: np.ndarray
    goal: np.ndarray
    obstacles: list[Shape]


_START_2D = (-0.08, -0.08)
_GOAL_2D = (0.08, 0.08)
#: The plate height of the chapter-6 examples (all arms horizontal), as the thesis writes it
_Z_SPPTO = -0.34042


def _check_example(k) -> int:
    """The number of an example of the thesis: 1 or 2."""
    return int(option(k, "the example (the thesis has Examples 1 and 2)", (1, 2)))


def planning(k: int) -> PlanningExample:
    """Example ``k`` of path planning in the plane of the plate (§4.4, Tables 4.1-4.6).

    Example 1: the square with corners (0, 0) and (0.02, 0.02) between start (-0.08, -0.08) and goal
    (0.08, 0.08). Example 2: the rectangle with corners (0.02, 0) and (0.04, 0.02) and the circle
    about (-0.04, 0) of radius 0.02 m, same start and goal.

    Returns
    -------
    PlanningExample
        ``(start, goal, obstacles, bounds)``: ``start``, ``goal`` as (x, y) tuples in m, ``obstacles`` a list of
        :class:`deltacourse.planning.Rectangle` / :class:`deltacourse.planning.Circle`, ``bounds`` the
        workspace box ``((xmin, xmax), (ymin, ymax))`` of Table 3.1.

    Examples
    --------
    >>> start, goal, obstacles, bounds = planning(2)
    >>> len(obstacles), bounds[0]
    (2, (-0.11074, 0.11074))
    >>> planning(1).obstacles[0]
    Rectangle(lower=(0.0, 0.0), upper=(0.02, 0.02))
    """
    k = _check_example(k)
    if k == 1:
        obstacles = [Rectangle((0.0, 0.0), (0.02, 0.02))]
    else:
        obstacles = [Rectangle((0.02, 0.0), (0.04, 0.02)), Circle((-0.04, 0.0), 0.02)]
    return PlanningExample(_START_2D, _GOAL_2D, obstacles, WORKSPACE_XY)


def sppto(k: int) -> SPPTOExample:
    """Example ``k`` of simultaneous path planning and trajectory optimization (§6.3, Tables 6.1-6.4).

    Start (-0.08, -0.08, -0.34042) and goal (0.08, 0.08, -0.34042) in m, at the height where all arms
    are horizontal. Example 1: the square obstacle of :func:`planning` Example 1; Example 2: a circle
    of radius 0.03 m about the origin. The thesis uses n = 10 intervals for both.

    Returns
    -------
    SPPTOExample
        ``(start, goal, obstacles)``: ``start``, ``goal`` arrays of shape (3,), ``obstacles`` a list
        of 2-D obstacles in the plane of the plate.

    Examples
    --------
    >>> start, goal, obstacles = sppto(2)
    >>> start.tolist(), obstacles[0].radius
    ([-0.08, -0.08, -0.34042], 0.03)
    """
    k = _check_example(k)
    start = np.array([*_START_2D, _Z_SPPTO])
    goal = np.array([*_GOAL_2D, _Z_SPPTO])
    if k == 1:
        obstacles = [Rectangle((0.0, 0.0), (0.02, 0.02))]
    else:
        obstacles = [Circle((0.0, 0.0), 0.03)]
    return SPPTOExample(start, goal, obstacles)


def spiral_path(robot=None) -> CartesianPath:
    """Example 1 of chapter 5: the spiral of Fig. 5.10, as the course reconstructs it.

    The thesis shows the spiral only as a figure: x and y within +-0.1 m, z from -0.295 to -0.325 m,
    arc length about 0.8 m (Fig. 5.11's axis). The course takes an Archimedean spiral that winds in
    from radius 0.1 m to the centre in 2.5 turns while descending linearly::

        u in [0, 5 pi],  r = 0.1 (1 - u / (5 pi)) m,  z = -0.295 - 0.03 u / (5 pi) m,
        P = (r cos u, r sin u, z)

    It starts at (0.1, 0, -0.295) and ends at the centre (0, 0, -0.325); its arc length is
    0.7989 m. Near the centre the radius of curvature drops to about 3 mm, which makes the last
    centimetres slow.

    Parameters
    ----------
    robot : DeltaRobot, optional
        Reachability is checked for this robot (default: the D4-500).

    Examples
    --------
    >>> path = spiral_path()
    >>> path.position([0.0, path.length]).round(4).tolist()
    [[0.1, 0.0, -0.295], [0.0, 0.0, -0.325]]
    """
    phi_end = 5 * np.pi
    dr = -0.1 / phi_end
    dz = -0.03 / phi_end

    def pos(t):
        r = 0.1 + dr * t
        return np.stack([r * np.cos(t), r * np.sin(t), -0.295 + dz * t], axis=1)

    def vel(t):
        r = 0.1 + dr * t
        return np.stack([dr * np.cos(t) - r * np.sin(t), dr * np.sin(t) + r * np.cos(t), np.full_like(t, dz)], axis=1)

    def acc(t):
        r = 0.1 + dr * t
        return np.stack(
            [-2 * dr * np.sin(t) - r * np.cos(t), 2 * dr * np.cos(t) - r * np.sin(t), np.zeros_like(t)], axis=1
        )

    return CartesianPath.from_function(pos, (0.0, phi_end), vel, acc, robot=robot, name="spiral (Example 1)")


def path2(robot=None) -> CartesianPath:
    """Example 2 of chapter 5: the 3-D path of Fig. 5.13, as the course reconstructs it.

    The thesis gives this path only as a 3-D plot (arc length about 0.6 m by Fig. 5.14's axis). The
    plot's axes span roughly 0.1 m in x and 0.4 m in y and z, more than the workspace of Table 3.1
    allows in y and z (0.22 m each), so the course does not copy its extent: it winds a path of the
    same length into the workspace as a descending helix about the z-axis::

        u in [0, 2 pi w],  w = sqrt(0.6² - 0.2²) / (2 pi 0.075) = 1.2 turns,
        P = (0.075 cos u, 0.075 sin u, -0.29 - 0.2 u / (2 pi w))

    i.e. radius 0.075 m, from (0.075, 0, -0.29) down to z = -0.49 m; arc length 0.600 m.

    Parameters
    ----------
    robot : DeltaRobot, optional
        Reachability is checked for this robot (default: the D4-500).

    Examples
    --------
    >>> path = path2()
    >>> round(path.length, 4)
    0.6
    >>> path.position([0.0]).round(4).tolist()
    [[0.075, 0.0, -0.29]]
    """
    radius, drop, length = 0.075, 0.2, 0.6
    phi_end = np.sqrt(length**2 - drop**2) / radius
    dz = -drop / phi_end

    def pos(t):
        return np.stack([radius * np.cos(t), radius * np.sin(t), -0.29 + dz * t], axis=1)

    def vel(t):
        return np.stack([-radius * np.sin(t), radius * np.cos(t), np.full_like(t, dz)], axis=1)

    def acc(t):
        return np.stack([-radius * np.cos(t), -radius * np.sin(t), np.zeros_like(t)], axis=1)

    return CartesianPath.from_function(pos, (0.0, phi_end), vel, acc, robot=robot, name="helix (Example 2)")


def thesis_table(name: str):
    """The thesis' printed figures: ``deltacourse.thesis_tables()[name]``.

    Examples
    --------
    >>> thesis_table("table_5_1")["phase_plane_s"]
    0.3986
    >>> thesis_table("table_5_2")["dp_joint"]["criterion_joint"]
    1
    """
    tables = thesis_tables()
    if not isinstance(name, str) or name not in tables:
        raise KeyError(f"no table {name!r}; the tables are {sorted(k for k in tables if not k.startswith('_'))}")
    return tables[name]
