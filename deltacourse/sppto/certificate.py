"""One yard-stick for both methods (thesis §6.3): :func:`certify` judges an SPPTO or a two-step solution.

Collisions of the path actually flown, the torque limits, and the time against the phase-plane time
of a C² curve through the nodes; the answer is a :class:`Certificate` (``passed`` and why not).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .._checks import count, instance, nonnegative
from ..paths import CartesianPath
from ..planning import is_collision_free
from ..robot import DeltaRobot, UnreachableError
from ..trajectory import evaluate_dense, phase_plane
from ..trajectory.phaseplane import MAX_NODES
from .common import _distinct, _min_distance
from .problem import SPPTOSolution
from .twostep import TwoStepSolution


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
        ``max |tau| / tau_max``: SPPTO -- of the piecewise-constant DMOC torques (so this is the
        continuous check); two-step -- of the phase-plane torques at its nodes.
    smooth_torque_ratio : float
        Informative, not a pass criterion. SPPTO: ``max |tau| / tau_max`` of the inverse dynamics of
        a cubic spline through the nodes at the DMOC's node times (clamped: at rest at both ends),
        4001 samples -- a smooth interpolation of a bang-bang motion needs more than ``tau_max``.
        Two-step: the phase-plane torques re-evaluated between its nodes with constant ``sddot``
        (:func:`deltacourse.trajectory.evaluate_dense`); large where the grid does not resolve the
        fillets' curvature changes.
    spline_collision_free : bool
        SPPTO only: the C² curve through the nodes (used for the time check) avoids the obstacles too.
    certified_time : float
        Phase-plane time along the C² curve through the nodes (SPPTO) or along the path (two-step),
        ``n`` intervals.
    certified_length : float
        Length of that curve, m.
    time_ratio : float
        ``solution.total_time / certified_time``.
    passed : bool
        collision-free (SPPTO: the segments and the C² curve that is timed), ``torque_ratio <= 1 + 1e-6``
        and ``|time_ratio - 1| <= time_tolerance``. ``ok`` is the same (its former name).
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
      continuous check; besides, the torques a smooth (cubic-spline) motion through the nodes at the
      node times would need are reported.
    * **Time**: a C² curve through the nodes (:meth:`~deltacourse.paths.CartesianPath.from_waypoints`)
      is timed by :func:`deltacourse.trajectory.phase_plane` with ``n`` intervals; the DMOC time
      must agree within ``time_tolerance`` (10 %), and that curve must avoid the obstacles too (it is
      the motion whose time certifies the solution's).

    Returns
    -------
    Certificate
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    n = count(n, "n", 2, MAX_NODES, "a thousand intervals resolve the C² curve")
    time_tolerance = nonnegative(time_tolerance, "time_tolerance")
    if isinstance(solution, TwoStepSolution):
        return _certify_two_step(robot, solution, n, time_tolerance)
    if not isinstance(solution, SPPTOSolution):
        raise TypeError(f"solution must be an SPPTOSolution or a TwoStepSolution, got {type(solution).__name__}")
    return _certify_sppto(robot, solution, n, time_tolerance)


def _certify_sppto(robot: DeltaRobot, solution: SPPTOSolution, n: int, time_tolerance: float) -> Certificate:
    """Segments exactly, the DMOC torques, and the time against the phase-plane time of a C² curve through the nodes."""
    obs, c = solution.problem.obstacles, solution.problem.clearance
    pts = np.asarray(solution.points)
    if not (np.all(np.isfinite(pts)) and np.all(np.isfinite(solution.h))):
        return Certificate.failed("sppto", "non-finite solution")
    free = _free(pts[:, :2], obs, c)
    tr = float(np.max(np.abs(solution.tau)) / robot.tau_max)
    smooth_tr = _smooth_torque_ratio(robot, solution)
    t_cert, l_cert, spline_free, notes = _timed_curve(robot, pts, obs, c, n)
    ratio = solution.total_time / t_cert if np.isfinite(t_cert) else float("nan")
    if not free:
        notes.append("a segment enters an obstacle")
    if np.isfinite(t_cert) and not spline_free:
        notes.append("the C² curve through the nodes enters an obstacle")
    if tr > 1 + 1e-6:
        notes.append("torque limit exceeded")
    if np.isfinite(ratio) and abs(ratio - 1) > time_tolerance:
        notes.append(f"DMOC time differs from the phase-plane time by {100 * (ratio - 1):+.1f} %")
    passed = bool(free and spline_free and tr <= 1 + 1e-6 and np.isfinite(ratio) and abs(ratio - 1) <= time_tolerance)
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
    )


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
    """Phase-plane time and length of the C² curve through the nodes, whether it avoids the obstacles,
    and a note if it could not be timed: ``(time, length, free, notes)``."""
    try:
        path = CartesianPath.from_waypoints(_distinct(pts), robot)
        traj = phase_plane(robot, path, n=n)
        t_cert, l_cert = float(traj.total_time), float(path.length)
        dense = path.position(np.linspace(0.0, path.length, 4001))
        return t_cert, l_cert, _free(dense[:, :2], obs, c), []
    except (ValueError, RuntimeError) as exc:
        return float("nan"), float("nan"), False, [f"no phase-plane time: {exc}"]


def _certify_two_step(robot: DeltaRobot, solution: TwoStepSolution, n: int, time_tolerance: float) -> Certificate:
    """The path at 4001 samples, the phase-plane torques at the nodes and between them, the time."""
    if not solution.converged:
        return Certificate.failed("two-step", solution.message)
    obs, c = solution.obstacles, solution.clearance
    dense = solution.path.position(np.linspace(0.0, solution.path.length, 4001))
    free = _free(dense[:, :2], obs, c)
    traj = solution.trajectory if solution.trajectory.n == n else phase_plane(robot, solution.path, n=n)
    tr = float(np.max(np.abs(traj.tau)) / robot.tau_max)
    dense_tr = float(evaluate_dense(robot, solution.path, traj)["overshoot"])
    t_cert = float(traj.total_time)
    ratio = solution.total_time / t_cert
    passed = free and tr <= 1 + 1e-6 and abs(ratio - 1) <= time_tolerance
    notes = []
    if not free:
        notes.append("the path enters an obstacle")
    if tr > 1 + 1e-6:
        notes.append("torque limit exceeded at the nodes")
    if not abs(ratio - 1) <= time_tolerance:
        notes.append(f"its time differs from the phase-plane time on n = {n} by {100 * (ratio - 1):+.1f} %")
    return Certificate(
        "two-step",
        bool(free),
        _nodes_free(solution.points, obs, c),
        _min_distance(dense[:, :2], obs),
        tr,
        dense_tr,
        bool(free),
        t_cert,
        float(solution.path.length),
        ratio,
        bool(passed),
        "; ".join(notes) or "ok",
    )


def _free(points_xy: np.ndarray, obstacles: tuple, clearance: float) -> bool:
    """Collision-free at ``clearance`` less 0.1 µm (rounding)."""
    return is_collision_free(points_xy, obstacles, clearance=max(clearance - 1e-7, 0.0))


def _nodes_free(points: np.ndarray, obstacles: tuple, clearance: float) -> bool:
    """The nodes alone outside every obstacle (what a node-only formulation checks)."""
    return not any(bool(np.any(o.contains(points[:, :2], clearance))) for o in obstacles)
