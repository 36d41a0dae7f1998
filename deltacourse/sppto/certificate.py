"""One yard-stick for both methods (thesis §6.3): :func:`certify` judges an SPPTO or a two-step solution.

Collisions of the path actually flown, the torque limits along the whole motion, and the time against
the time-optimal time of a C² curve through the nodes (:func:`~deltacourse.trajectory.time_optimal`,
whose torques hold between its nodes too); the answer is a :class:`Certificate` (``passed`` and why not).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .._checks import count, instance, nonnegative
from ..paths import CartesianPath
from ..planning import is_collision_free
from ..robot import DeltaRobot, UnreachableError
from ..trajectory import time_optimal
from ..trajectory.convex import MAX_CONVEX_NODES
from .common import _distinct, _min_distance
from .problem import SPPTOSolution
from .twostep import TwoStepSolution

#: how far a densely checked timing may exceed the torque limit between its nodes (``time_optimal``'s ``tol``)
TORQUE_TOLERANCE = 1e-3


@dataclass(frozen=True, eq=False)
class Certificate:
    """How :func:`certify` judged a solution.

    Attributes
    ----------
    kind : ``"sppto"`` or ``"two-step"``.
    collision_free : bool
        SPPTO: every straight segment between the nodes (exact segment test); two-step: the path
        sampled at 4001 points.
    nodes_collision_free : bool
        The nodes alone (what a node-only formulation checks).
    min_distance : float
        Smallest distance of the checked polyline from an obstacle, m.
    torque_ratio : float
        ``max |tau| / tau_max`` of the solution's own motion, between its nodes too: SPPTO -- of the
        piecewise-constant DMOC torques (so this is the continuous check); two-step -- its timing's
        :attr:`~deltacourse.trajectory.Trajectory.peak_torque_ratio` (a dense check between the nodes).
    smooth_torque_ratio : float
        Informative, not a pass criterion. SPPTO: ``max |tau| / tau_max`` of the inverse dynamics of
        a cubic spline through the nodes at the DMOC's node times (clamped: at rest at both ends),
        4001 samples -- a smooth interpolation of a bang-bang motion needs more than ``tau_max``.
        Two-step: its timing's torques at the nodes alone (what a check at the nodes sees).
    spline_collision_free : bool
        SPPTO only: the C² curve through the nodes (used for the time check) avoids the obstacles too.
    certified_time : float
        Time-optimal time (:func:`~deltacourse.trajectory.time_optimal`, ``n`` intervals, torques within
        ``1 + TORQUE_TOLERANCE`` of the limit between the nodes too) along the C² curve through the nodes
        (SPPTO) or along the path (two-step).
    certified_length : float
        Length of that curve, m.
    time_ratio : float
        ``solution.total_time / certified_time``.
    certified_torque_ratio : float
        The largest ``|tau| / tau_max`` of that certified timing, between its nodes too.
    passed : bool
        collision-free (SPPTO: the segments and the C² curve that is timed), ``torque_ratio <= 1 + 1e-6``
        (SPPTO's exact check) or ``<= 1 + TORQUE_TOLERANCE`` (two-step, a dense check), the certified
        timing converged and ``|time_ratio - 1| <= time_tolerance``. ``ok`` is the same (its former name).
    message : str
        ``"ok"``, or what failed.
    """

    kind: str
    collision_free: bool
    nodes_collision_free: bool
    min_distance: float
    torque_ratio: float
    smooth_torque_ratio: float
    spline_collision_free: bool
    certified_time: float
    certified_length: float
    time_ratio: float
    passed: bool
    message: str
    certified_torque_ratio: float = float("nan")

    @property
    def ok(self) -> bool:
        """Alias of :attr:`passed` (read-only)."""
        return self.passed

    @classmethod
    def failed(cls, kind: str, message: str) -> Certificate:
        """The certificate of a solution that cannot be checked (not converged, non-finite)."""
        nan = float("nan")
        return cls(kind, False, False, nan, nan, nan, False, nan, nan, nan, False, message)


def certify(robot: DeltaRobot, solution, n: int = 1000, time_tolerance: float = 0.10) -> Certificate:
    """Judge an SPPTO or a two-step solution by the same yard-sticks.

    * **Collisions**: the straight segments between SPPTO nodes are checked exactly with
      :func:`deltacourse.planning.is_collision_free` (at the solution's clearance, minus 0.1 µm for
      rounding), the two-step path at 4001 samples.
    * **Torques**: the DMOC torques are piecewise constant, so ``max |tau| <= tau_max`` is the
      continuous check; a two-step timing is checked densely between its nodes
      (:attr:`~deltacourse.trajectory.Trajectory.peak_torque_ratio`). Besides, the torques a smooth
      (cubic-spline) motion through the SPPTO nodes at the node times would need are reported.
    * **Time**: a C² curve through the nodes (:meth:`~deltacourse.paths.CartesianPath.from_waypoints`;
      the two-step path itself) is timed by :func:`deltacourse.trajectory.time_optimal` with ``n``
      intervals, so that the certified motion keeps its torque limits between the nodes too; the
      solution's time must agree within ``time_tolerance`` (10 %), and that curve must avoid the
      obstacles too (it is the motion whose time certifies the solution's).

    Returns
    -------
    Certificate
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    n = count(n, "n", 2, MAX_CONVEX_NODES, "a thousand intervals resolve the C² curve")
    time_tolerance = nonnegative(time_tolerance, "time_tolerance")
    if isinstance(solution, TwoStepSolution):
        return _certify_two_step(robot, solution, n, time_tolerance)
    if not isinstance(solution, SPPTOSolution):
        raise TypeError(f"solution must be an SPPTOSolution or a TwoStepSolution, got {type(solution).__name__}")
    return _certify_sppto(robot, solution, n, time_tolerance)


def _certify_sppto(robot: DeltaRobot, solution: SPPTOSolution, n: int, time_tolerance: float) -> Certificate:
    """Segments exactly, the DMOC torques, and the time against time_optimal along a C² curve through the nodes."""
    obs, c = solution.problem.obstacles, solution.problem.clearance
    pts = np.asarray(solution.points)
    if not (np.all(np.isfinite(pts)) and np.all(np.isfinite(solution.h))):
        return Certificate.failed("sppto", "non-finite solution")
    free = _free(pts[:, :2], obs, c)
    tr = float(np.max(np.abs(solution.tau)) / robot.tau_max)
    smooth_tr = _smooth_torque_ratio(robot, solution)
    timed, l_cert, spline_free, notes = _timed_curve(robot, pts, obs, c, n)
    t_cert = timed.total_time if timed is not None else float("nan")
    ratio = solution.total_time / t_cert if np.isfinite(t_cert) else float("nan")
    if not free:
        notes.append("a segment enters an obstacle")
    if np.isfinite(t_cert) and not spline_free:
        notes.append("the C² curve through the nodes enters an obstacle")
    if tr > 1 + 1e-6:
        notes.append("torque limit exceeded")
    notes += _timing_notes(timed, ratio, time_tolerance, "DMOC time")
    passed = bool(free and spline_free and tr <= 1 + 1e-6 and np.isfinite(ratio) and not notes)
    if not passed and not notes:  # every check that failed says so above; this is a guard, not a verdict
        notes.append("a check failed")
    return Certificate(
        "sppto",
        bool(free),
        _nodes_free(pts, obs, c),
        _min_distance(pts[:, :2], obs),
        tr,
        smooth_tr,
        bool(spline_free),
        t_cert,
        l_cert,
        float(ratio),
        passed,
        "; ".join(notes) or "ok",
        _peak(timed),
    )


def _timing_notes(timed, ratio: float, time_tolerance: float, what: str) -> list[str]:
    """What is wrong with a certified timing: not converged, above the torque limit, a time too far off."""
    notes = []
    if timed is not None and not timed.converged:
        notes.append(f"the certified timing did not converge: {timed.message}")
    if timed is not None and _peak(timed) > 1 + TORQUE_TOLERANCE:
        notes.append(f"the certified timing needs {_peak(timed):.4f} tau_max between its nodes")
    if np.isfinite(ratio) and abs(ratio - 1) > time_tolerance:
        notes.append(f"{what} differs from the certified time by {100 * (ratio - 1):+.1f} %")
    return notes


def _peak(traj) -> float:
    """``peak_torque_ratio`` of a timing (nan for none)."""
    return float("nan") if traj is None else float(traj.peak_torque_ratio)


def _smooth_torque_ratio(robot: DeltaRobot, solution: SPPTOSolution) -> float:
    """``max |tau| / tau_max`` of a clamped cubic spline through the nodes at the node times (4001 samples)."""
    try:
        t = solution.t
        spl = CubicSpline(t, np.asarray(solution.points), bc_type="clamped")
        td = np.linspace(0.0, t[-1], 4001)
        th = robot.ik(spl(td))
        dth = np.gradient(th, td, axis=0, edge_order=2)
        ddth = np.gradient(dth, td, axis=0, edge_order=2)
        return float(np.max(np.abs(robot.inverse_dynamics(th, dth, ddth))) / robot.tau_max)
    except (ValueError, UnreachableError):
        return float("nan")


def _timed_curve(robot: DeltaRobot, pts: np.ndarray, obs: tuple, c: float, n: int) -> tuple:
    """The time-optimal timing and the length of the C² curve through the nodes, whether the curve avoids
    the obstacles, and a note if it could not be timed: ``(trajectory or None, length, free, notes)``."""
    try:
        path = CartesianPath.from_waypoints(_distinct(pts), robot)
        traj = time_optimal(robot, path, n=n, tol=TORQUE_TOLERANCE)
        dense = path.position(np.linspace(0.0, path.length, 4001))
        return traj, float(path.length), _free(dense[:, :2], obs, c), []
    except (ValueError, RuntimeError) as exc:
        return None, float("nan"), False, [f"no time-optimal time: {exc}"]


def _certify_two_step(robot: DeltaRobot, solution: TwoStepSolution, n: int, time_tolerance: float) -> Certificate:
    """The path at 4001 samples, its timing's torques between the nodes, the time against ``time_optimal``'s."""
    if not solution.converged:
        return Certificate.failed("two-step", solution.message)
    obs, c = solution.obstacles, solution.clearance
    dense = solution.path.position(np.linspace(0.0, solution.path.length, 4001))
    free = _free(dense[:, :2], obs, c)
    own = solution.trajectory
    same = own.method == "time-optimal" and own.n == n and own.info.get("tol", TORQUE_TOLERANCE) == TORQUE_TOLERANCE
    timed = own if same else time_optimal(robot, solution.path, n=n, tol=TORQUE_TOLERANCE)
    tr = float(own.peak_torque_ratio)
    ratio = solution.total_time / timed.total_time
    notes = [] if free else ["the path enters an obstacle"]
    if tr > 1 + TORQUE_TOLERANCE:
        notes.append(f"its timing needs {tr:.4f} tau_max between the nodes")
    notes += _timing_notes(timed, ratio, time_tolerance, "the two-step time")
    return Certificate(
        "two-step",
        bool(free),
        _nodes_free(solution.points, obs, c),
        _min_distance(dense[:, :2], obs),
        tr,
        float(np.max(np.abs(own.tau)) / robot.tau_max),
        bool(free),
        float(timed.total_time),
        float(solution.path.length),
        ratio,
        not notes,
        "; ".join(notes) or "ok",
        _peak(timed),
    )


def _free(points_xy: np.ndarray, obstacles: tuple, clearance: float) -> bool:
    """Collision-free at ``clearance`` less 0.1 µm (rounding)."""
    return is_collision_free(points_xy, obstacles, clearance=max(clearance - 1e-7, 0.0))


def _nodes_free(points: np.ndarray, obstacles: tuple, clearance: float) -> bool:
    """The nodes alone outside every obstacle (what a node-only formulation checks)."""
    return not any(bool(np.any(o.contains(points[:, :2], clearance))) for o in obstacles)
