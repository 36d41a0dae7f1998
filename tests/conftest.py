"""Fixtures shared by the test modules: the default robot, the thesis' examples and short test paths.

The package's objects are immutable (frozen dataclasses), so every fixture here is built once per
session (once per worker under pytest-xdist). The examples' start and goal arrays are handed out
read-only and their obstacles as tuples, so that no test can change them for the tests after it.
The package is imported inside the fixtures: the tests that do not use it (the book's text, the
notebooks' outputs) still run when it does not import.
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING

import numpy as np
import pytest

if TYPE_CHECKING:
    from deltacourse import DeltaRobot
    from deltacourse.paths import CartesianPath, JointPath


def _read_only(point) -> np.ndarray:
    out = np.array(point, dtype=float)
    out.flags.writeable = False
    return out


@pytest.fixture(scope="session")
def robot() -> DeltaRobot:
    """The D4-500 with the parameters of Table 3.1 of the thesis (Shareef 2015): ``DeltaRobot()``."""
    from deltacourse import DeltaRobot

    return DeltaRobot()


@pytest.fixture(scope="session")
def spiral() -> CartesianPath:
    """Example 1 of chapter 5, the spiral of the thesis' Fig. 5.10 as rebuilt by ``examples.spiral_path()``."""
    from deltacourse import examples

    return examples.spiral_path()


@pytest.fixture(scope="session")
def helix() -> CartesianPath:
    """Example 2 of chapter 5, the 3-D path of the thesis' Fig. 5.13 rebuilt as a helix by ``examples.path2()``."""
    from deltacourse import examples

    return examples.path2()


@pytest.fixture(scope="session")
def spiral_joint(spiral, robot) -> JointPath:
    """The spiral in the default robot's joint space, ``q = f(s)``."""
    return spiral.joint_path(robot)


@pytest.fixture(scope="session")
def helix_joint(helix, robot) -> JointPath:
    """The helix in the default robot's joint space, ``q = f(s)``."""
    return helix.joint_path(robot)


@pytest.fixture(scope="session")
def random_path(robot):
    """``random_path(seed, m=5)``: the spline through ``m`` points of the workspace box sampled with ``seed``."""
    from deltacourse.paths import CartesianPath

    @functools.cache
    def make(seed: int, m: int = 5) -> CartesianPath:
        return CartesianPath.from_waypoints(robot.sample_workspace(m, seed=seed))

    return make


@pytest.fixture(scope="session")
def smooth_random_paths(random_path, robot) -> list[JointPath]:
    """Three seeded random splines through 5 reachable points of the workspace box, radius of curvature >= 1 cm."""
    from deltacourse import UnreachableError

    found, seed = [], 0
    while len(found) < 3:
        try:
            path = random_path(seed)
        except UnreachableError:
            path = None
        seed += 1
        if path is None:
            continue
        kappa = np.linalg.norm(path.curvature_vector(np.linspace(0, path.length, 4001)), axis=1)
        if kappa.max() <= 100.0:
            found.append(path.joint_path(robot))
    return found


@pytest.fixture(scope="session")
def planning_example():
    """``planning_example(k)``: ``(start, goal, obstacles, bounds)`` of Example k of path planning (thesis §4.4)."""
    from deltacourse import examples

    @functools.cache
    def make(k: int) -> tuple:
        start, goal, obstacles, bounds = examples.planning(k)
        return start, goal, tuple(obstacles), bounds

    return make


@pytest.fixture(scope="session")
def sppto_example():
    """``sppto_example(k)``: ``(start, goal, obstacles)`` of Example k of SPPTO (thesis §6.3), arrays read-only."""
    from deltacourse import examples

    @functools.cache
    def make(k: int) -> tuple:
        start, goal, obstacles = examples.sppto(k)
        return _read_only(start), _read_only(goal), tuple(obstacles)

    return make
