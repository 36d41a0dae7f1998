"""The records of an SPPTO solve: the problem, the guess it started from, the solution -- and their checks.

* :class:`SPPTOProblem` -- everything :func:`~deltacourse.sppto.sppto` needs besides the guess and
  ``n``; :meth:`SPPTOProblem.checked` turns the user's arguments into one (or raises);
* :class:`SPPTOGuess` -- nodes, torques and steps of an initial guess;
* :class:`SPPTOSolution` -- the result; :func:`_make_solution` judges what IPOPT returned (segments
  collision-free, ``|tau| <= tau_max``, inside the box, DMOC residual) and fills it in.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from .._checks import instance, interval, mapping, number, option
from ..dmoc import node_velocities
from ..paths import CartesianPath
from ..planning import _as_obstacles, is_collision_free
from ..robot import DeltaRobot
from .common import _check_endpoint, _distinct, _finite_nonneg, _frozen, _min_distance, _point3
from .model import cartesian_mechanics, generalized_force

#: the obstacle formulations: separating lines per segment (exact), per node (leaky), none
_AVOID = ("segments", "nodes", "none")


@dataclass(frozen=True, eq=False)
class SPPTOProblem:
    """Everything :func:`sppto` needs besides the guess (kept in each solution for :func:`refine`)."""

    robot: DeltaRobot
    start: np.ndarray
    goal: np.ndarray
    obstacles: tuple
    clearance: float = 0.0
    weight_length: float = 1.0
    weight_time: float = 1.0
    equal_steps: bool = False
    h_bounds: tuple = (1e-4, 1.0)
    step_ratio: float | None = 2.0
    avoid: str = "segments"
    ipopt_options: Mapping | None = None

    @classmethod
    def checked(
        cls,
        robot: DeltaRobot,
        start,
        goal,
        obstacles,
        clearance: float = 0.0,
        weight_length: float = 1.0,
        weight_time: float = 1.0,
        equal_steps: bool = False,
        h_bounds: tuple = (1e-4, 1.0),
        step_ratio: float | None = 2.0,
        avoid: str = "segments",
        ipopt_options: Mapping | None = None,
    ) -> SPPTOProblem:
        """The problem of :func:`sppto`'s arguments (same names and meaning), checked and normalized.

        Raises
        ------
        ValueError
            Non-finite or misshapen points, bad weights, bounds, ``step_ratio``, ``avoid`` or
            ``ipopt_options``; start or goal outside the box or inside an obstacle; start = goal.
        UnreachableError
            Start or goal out of reach.
        """
        instance(robot, "robot", DeltaRobot, "a DeltaRobot")
        s0, g0 = _point3(start, "start"), _point3(goal, "goal")
        obs = _as_obstacles(obstacles)
        c = _finite_nonneg(clearance, "clearance")
        wl, wt = _finite_nonneg(weight_length, "weight_length"), _finite_nonneg(weight_time, "weight_time")
        if wl == 0 and wt == 0:
            raise ValueError("weight_length and weight_time cannot both be zero")
        option(avoid, "avoid", _AVOID)
        ratio = None if step_ratio is None else number(step_ratio, "step_ratio (or None)", low=1.0)
        h_bounds = interval(h_bounds, "h_bounds")
        _check_endpoint(robot, s0, "start", obs, c)
        _check_endpoint(robot, g0, "goal", obs, c)
        if np.allclose(s0, g0, atol=1e-12):
            raise ValueError("start and goal coincide: there is nothing to plan")
        return cls(
            robot,
            _frozen(s0),
            _frozen(g0),
            obs,
            c,
            wl,
            wt,
            bool(equal_steps),
            h_bounds,
            ratio,
            avoid,
            _options(ipopt_options),
        )


def _options(opts) -> dict | None:
    return None if opts is None else mapping(opts, "ipopt_options")


@dataclass(frozen=True, eq=False)
class SPPTOGuess:
    """The initial guess a solve started from: nodes (n+1, 3), torques (n, 3), steps (n,), a label, and
    whether it is a warm start (a solution of a nearby problem)."""

    points: np.ndarray
    tau: np.ndarray
    h: np.ndarray
    label: str = ""
    warm: bool = False

    @property
    def n(self) -> int:
        """Number of intervals."""
        return len(self.h)


@dataclass(frozen=True, eq=False)
class SPPTOSolution:
    """Result of :func:`sppto`.

    Attributes
    ----------
    points : (n+1, 3) nodes of the path, ``points[0] = start``, ``points[-1] = goal``.
    tau : (n, 3) joint torques, constant on each interval, N m.
    h : (n,) time steps, s.
    length : float
        Exact length of the polyline through the nodes (6.4), thesis (6.2), m.
    total_time : float
        ``sum(h)``, s.
    cost : float
        ``weight_length * length + weight_time * total_time`` (6.4).
    converged : bool
        IPOPT reported success and the returned point passed the checks (segments collision-free,
        ``|tau| <= tau_max``, inside the box).
    message : str
        IPOPT's return status (plus the failed check, if any).
    iterations : int
    solve_time, build_time : float
        Wall times of the IPOPT call and of building the NLP (0 when a cached solver was reused), s.
    initial : SPPTOGuess
        The guess used.
    problem : SPPTOProblem
    max_residual : float
        Largest DMOC equality residual at the solution (momentum, kg m/s).
    min_distance : float
        Smallest distance from a segment of the path to an obstacle, m (``inf`` without obstacles).
    lines : (n_obstacles, n_lines, 3) array
        The separating lines ``(n_x, n_y, d)`` (normal and offset) found, one per segment (``avoid="segments"``) or per
        interior node (``"nodes"``) and obstacle.
    """

    points: np.ndarray
    tau: np.ndarray
    h: np.ndarray
    length: float
    total_time: float
    cost: float
    converged: bool
    message: str
    iterations: int
    solve_time: float
    initial: SPPTOGuess = field(repr=False)
    problem: SPPTOProblem = field(repr=False)
    build_time: float = 0.0
    max_residual: float = float("nan")
    min_distance: float = float("inf")
    lines: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 3)), repr=False)

    @property
    def n(self) -> int:
        """Number of intervals."""
        return len(self.h)

    @property
    def t(self) -> np.ndarray:
        """Node times, ``(n+1,)``, from 0."""
        return np.concatenate([[0.0], np.cumsum(self.h)])

    @property
    def theta(self) -> np.ndarray:
        """Joint angles at the nodes, ``(n+1, 3)``."""
        return self.problem.robot.ik(self.points)

    @property
    def forces(self) -> np.ndarray:
        """Generalized forces ``(d theta/dP)^T(Pbar_k) tau_k`` of the intervals, ``(n, 3)``, N (6.3), thesis (6.17)."""
        return generalized_force(self.problem.robot, self.points[:-1], self.points[1:], self.tau)

    def velocities(self) -> np.ndarray:
        """Plate velocities at the nodes from the discrete Legendre transforms, ``(n+1, 3)``, m/s."""
        sysm = cartesian_mechanics(self.problem.robot)
        return node_velocities(sysm, self.points, self.forces, self.h)

    def path(self) -> CartesianPath:
        """A C² curve through the nodes, :meth:`deltacourse.paths.CartesianPath.from_waypoints`."""
        return CartesianPath.from_waypoints(_distinct(self.points), self.problem.robot, name="SPPTO nodes")

    def summary(self) -> str:
        """One line: status, length, time, cost Φ (6.4), thesis (6.19)."""
        return (
            f"{'converged' if self.converged else 'FAILED'} ({self.message}, {self.iterations} it): "
            f"length {self.length:.5f} m, time {self.total_time:.5f} s, Φ {self.cost:.5f}"
        )


def _make_solution(
    problem: SPPTOProblem,
    guess: SPPTOGuess,
    points,
    tau,
    h,
    lines,
    status: str,
    ok: bool,
    iterations: int,
    solve_time: float,
    build_time: float,
) -> SPPTOSolution:
    """Judge the point IPOPT returned and wrap it as an :class:`SPPTOSolution`.

    ``converged`` needs IPOPT's success *and* the checks of :func:`_faults`; a failed check is
    appended to IPOPT's status in ``message``.
    """
    finite = bool(np.all(np.isfinite(points)) and np.all(np.isfinite(tau)) and np.all(np.isfinite(h)) and np.all(h > 0))
    length = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum()) if finite else float("nan")
    total = float(np.sum(h)) if finite else float("nan")
    if finite:
        resid = _max_residual(problem.robot, points, tau, h)
        dmin = _min_distance(points[:, :2], problem.obstacles)
        faults = _faults(problem, points, tau)
    else:
        resid, dmin, faults = float("nan"), float("nan"), ["non-finite result"]
    return SPPTOSolution(
        points=_frozen(points),
        tau=_frozen(tau),
        h=_frozen(h),
        length=length,
        total_time=total,
        cost=problem.weight_length * length + problem.weight_time * total,
        converged=bool(ok and not faults),
        message=status if not (ok and faults) else f"{status}, but {', '.join(faults)}",
        iterations=int(iterations),
        solve_time=float(solve_time),
        initial=guess,
        problem=problem,
        build_time=float(build_time),
        max_residual=resid,
        min_distance=dmin,
        lines=_frozen(lines),
    )


def _max_residual(robot: DeltaRobot, points: np.ndarray, tau: np.ndarray, h: np.ndarray) -> float:
    """Largest DMOC equality residual (the thesis' (6.8)-(6.12)) of a motion, kg m/s (NaN if it cannot be evaluated)."""
    try:
        f = generalized_force(robot, points[:-1], points[1:], tau)
        r = cartesian_mechanics(robot).residual_matrix(ca.DM(points.T), ca.DM(f.T), ca.DM(h).T)
        return float(np.max(np.abs(np.array(r))))
    except RuntimeError:
        return float("nan")


def _faults(problem: SPPTOProblem, points: np.ndarray, tau: np.ndarray) -> list[str]:
    """The checks a converged solution must pass: segments clear of the obstacles, torques, box."""
    robot = problem.robot
    obs = problem.obstacles if problem.avoid != "none" else ()
    faults = []
    if obs and not is_collision_free(points[:, :2], obs, clearance=max(problem.clearance - 1e-7, 0.0)):
        faults.append("a segment enters an obstacle")
    if np.max(np.abs(tau)) > robot.tau_max * (1 + 1e-6):
        faults.append("torque limit exceeded")
    if not np.all(robot.in_workspace_box(points)):
        faults.append("a node leaves the workspace box")
    return faults
