"""What every timing method returns: a :class:`Trajectory`, assembled from the path dynamics, and the check
of its torques between the nodes (:func:`evaluate_dense`, constant pseudo-acceleration per interval)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from .._checks import count as check_count
from .._checks import instance
from ..path_dynamics import _FEWER_NODES, MAX_NODES, PathDynamics, as_joint_path, time_from_nodes, torque_limits
from ..paths import JointPath
from ..robot import DeltaRobot

__all__ = [
    "Trajectory",
    "assemble_trajectory",
    "check_count",
    "evaluate_dense",
    "grid_dynamics",
    "peak_points_per_interval",
    "refuted",
    "NODE_TORQUE_TOLERANCE",
]

#: the dense check of :attr:`Trajectory.peak_torque_ratio`: this many points per interval, and more on a
#: coarse grid, so that the whole path has at least ``PEAK_POINTS_MIN`` (see :func:`peak_points_per_interval`)
PEAK_POINTS_PER_INTERVAL = 10
PEAK_POINTS_MIN = 2000


def peak_points_per_interval(n: int) -> int:
    """Points per interval of the dense check of ``n`` intervals: 10, and at least 2000 along the path.

    >>> peak_points_per_interval(200), peak_points_per_interval(50), peak_points_per_interval(7)
    (10, 40, 286)
    """
    n = check_count(n, "n", 1)
    return max(PEAK_POINTS_PER_INTERVAL, math.ceil(PEAK_POINTS_MIN / n))


#: a trajectory whose torques at its nodes exceed the limits by more than this share is not called converged
NODE_TORQUE_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A timing ``s(t)`` of a path, sampled at ``n + 1`` nodes ``s_0 = 0 < ... < s_n = length``.

    Attributes
    ----------
    total_time : float
        Traversal time in s, ``sum_k 2 Δs_k / (sdot_k + sdot_{k+1})`` (constant pseudo-acceleration
        between nodes, (5.11)); ``dp-joint``: the sum of the reference joint's steps (5.16), thesis (5.41);
        ``dmoc``: the sum of the time steps, which are unknowns of that problem.
    t : numpy.ndarray, shape (n + 1,)
        Time at the nodes, ``t[0] = 0``, ``t[-1] = total_time``.
    s, sdot : numpy.ndarray, shape (n + 1,)
        Arc length (m) and pseudo-velocity (m/s) at the nodes; ``sdot[0] = sdot[-1] = 0``.
    sddot : numpy.ndarray, shape (n,)
        The constant pseudo-acceleration of each interval, ``(sdot_{k+1}² - sdot_k²) / (2 Δs_k)`` (5.11).
    theta, dtheta : numpy.ndarray, shape (n + 1, 3)
        Joint angles ``f(s_k)`` and velocities ``f'(s_k) sdot_k``.
    tau : numpy.ndarray, shape (n + 1, 3)
        Joint torques at the nodes. ``phase-plane``, ``dp-path``, ``dp-joint``: from (5.3) with the
        motion of the interval that starts at the node (the last node: the end of the last interval).
        ``dmoc``: the constant torque of the interval that starts at the node (the last node repeats
        the last interval's).
    method : str
        ``"phase-plane"``, ``"dp-path"``, ``"dp-joint"``, ``"dmoc"`` or ``"convex-topp"``.
    reference : int or None
        ``dp-joint`` only: the reference joint (1, 2 or 3).
    converged : bool
        False if the method did not finish normally, or if its result fails the method's own checks
        (see ``message``): every value finite, the time increasing, the torques at the nodes within
        ``(1 +`` :data:`NODE_TORQUE_TOLERANCE` ``) tau_max``, and the checks of the method.
    message : str
        What happened, in words.
    info : dict
        Method-specific extras for plots and reports (velocity limit curve, switching points, grids,
        costs, ...).
    path : JointPath or None
        The joint path that was timed, ``theta = f(s)`` (what :func:`deltacourse.control.track` follows).
    robot : DeltaRobot or None
        The robot whose dynamics the timing obeys (it may carry a payload that ``path.robot`` does not).
    peak_torque_ratio : float
        The largest ``|tau_i| / tau_max_i`` of the whole motion, *between* the nodes too: the motion with
        each interval's constant ``sddot`` (5.11), the one :func:`deltacourse.control.plan_reference`
        plays, checked at :func:`peak_points_per_interval` points of every interval and at both its
        ends (:func:`~deltacourse.trajectory.evaluate_dense`). Above 1 the motors cannot follow the
        timing; the methods that check the limits at the nodes only reach 1.05 on the thesis' spiral.
        Computed when first read. For ``dp-joint`` and ``dmoc``, whose own motion between the nodes is
        another (a reference joint's constant acceleration, constant torques), it is their node
        velocities played like the others.
    """

    total_time: float
    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    tau: np.ndarray
    method: str
    reference: int | None = None
    converged: bool = True
    message: str = ""
    info: dict = field(default_factory=dict)
    path: JointPath | None = None
    robot: DeltaRobot | None = field(default=None, repr=False)

    @property
    def n(self) -> int:
        """Number of intervals."""
        return len(self.s) - 1

    @cached_property
    def peak_torque_ratio(self) -> float:
        """Largest ``|tau_i| / tau_max_i`` along the whole motion, between the nodes too (see the class)."""
        if self.robot is None or self.path is None:
            raise ValueError("peak_torque_ratio needs the trajectory's robot and path (made by a timing method)")
        dense = evaluate_dense(
            self.robot,
            self.path,
            self,
            per_interval=peak_points_per_interval(self.n),
            tau_max=self.info.get("tau_max"),
            dynamics=self.info.get("dynamics"),
        )
        return float(dense["overshoot"])


def grid_dynamics(
    robot: DeltaRobot,
    path,
    n,
    tau_max,
    method: str,
    dynamics=None,
    maximum: int = MAX_NODES,
    advice: str = _FEWER_NODES,
) -> PathDynamics:
    """The path dynamics on ``n + 1`` equally spaced nodes, checked as every method on such a grid needs.

    ValueError if ``n`` is not an integer of at least 2 (on a single interval the pseudo-acceleration
    is constant, so a motion that starts and ends at rest never moves), if the torque limits cannot
    hold the robot against gravity somewhere (:meth:`PathDynamics.check_holding`), or if the velocity
    limit curve touches zero inside the path. ``method`` names the caller in the message; ``dynamics``: the
    model of the robot's dynamics to plan with, as in :class:`~deltacourse.path_dynamics.PathDynamics`; ``n``
    at most ``maximum`` (``advice`` says what to do instead).
    """
    n = check_count(n, "n", 1, maximum, advice)
    if n < 2:
        raise ValueError(
            f"{method} needs n >= 2 intervals: on a single interval the pseudo-acceleration is "
            "constant, so a motion that starts and ends at rest never moves (its time is infinite)"
        )
    pd = PathDynamics.on_grid(robot, path, n, tau_max, dynamics=dynamics)
    if np.min(pd.vlc_squared[1:-1]) <= 0.0:
        k = int(np.argmin(pd.vlc_squared[1:-1])) + 1
        raise ValueError(f"the path cannot be traversed: the velocity limit curve touches zero at s = {pd.s[k]:.4f} m")
    return pd


def assemble_trajectory(
    method: str,
    pd: PathDynamics,
    sdot,
    info: dict,
    t=None,
    tau=None,
    reference=None,
    message: str = "",
    sddot=None,
    converged: bool = True,
) -> Trajectory:
    """A Trajectory from the pseudo-velocities at the nodes of ``pd``.

    Unless the method gives its own, the times follow from (5.11), thesis (5.30), the accelerations from (5.11) and
    the torques from (5.3) with each interval's acceleration (:meth:`PathDynamics.node_torques`).
    ``info`` gains ``effort``, ``∫ Σ (tau_i / tau_max_i)² dt`` (per interval the mean of the two ends),
    and ``tau_max``; and ``dynamics``, the model the timing planned with, where it is not Codourey's
    (:attr:`Trajectory.peak_torque_ratio` checks with the same model).
    A result that fails the checks at the nodes (:attr:`Trajectory.converged`) comes back
    with ``converged=False`` and the reason appended to ``message``.
    """
    s, tmax = pd.s, pd.tau_max
    node_tau, sdd = pd.node_torques(sdot)
    tau = node_tau if tau is None else tau
    sdd = sdd if sddot is None else sddot
    t = time_from_nodes(s, sdot) if t is None else t
    u2 = np.sum((tau / tmax) ** 2, axis=1)
    info = dict(info)
    info.setdefault("effort", float(np.sum(np.diff(t) * 0.5 * (u2[:-1] + u2[1:]))))
    info.setdefault("tau_max", tmax)
    if pd.dynamics is not None:
        info.setdefault("dynamics", pd.dynamics)
    traj = Trajectory(
        total_time=float(t[-1]),
        t=t,
        s=s,
        sdot=sdot,
        sddot=sdd,
        theta=pd.q,
        dtheta=pd.dq * sdot[:, None],
        tau=tau,
        method=method,
        reference=reference,
        converged=converged,
        message=message,
        info=info,
        path=pd.path,
        robot=pd.robot,
    )
    return refuted(traj, _node_fault(traj, tmax)) if converged else traj


def _node_fault(traj: Trajectory, tmax: np.ndarray) -> str:
    """What is wrong with a trajectory at its nodes ("" if nothing): non-finite values, a clock that runs
    backwards, torques beyond the limits by more than :data:`NODE_TORQUE_TOLERANCE`."""
    parts = (traj.t, traj.sdot, traj.theta, traj.tau, [traj.total_time])
    if not all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in parts):
        return "its result has non-finite values"
    if not (traj.total_time > 0 and np.all(np.diff(traj.t) >= 0)):
        return f"its time stamps do not increase from 0 to a positive total time ({traj.total_time:g} s)"
    ratio = np.abs(traj.tau) / tmax
    k, i = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    if ratio[k, i] > 1 + NODE_TORQUE_TOLERANCE:
        return (
            f"the torque of joint {i + 1} at node {k} (s = {traj.s[k]:.4f} m) is {ratio[k, i]:.6g} times its "
            f"limit (allowed: 1 + {NODE_TORQUE_TOLERANCE:g})"
        )
    return ""


def refuted(traj: Trajectory, fault: str) -> Trajectory:
    """``traj`` with ``converged=False`` and ``fault`` added to its message (as it is if ``fault`` is empty)."""
    instance(traj, "traj", Trajectory, "a Trajectory")
    if not fault:
        return traj
    message = f"{traj.message}; but {fault}" if traj.message else fault
    return replace(traj, converged=False, message=message)


def evaluate_dense(
    robot: DeltaRobot, path, traj: Trajectory, per_interval: int = 20, tau_max=None, dynamics=None
) -> dict:
    """Re-evaluate a trajectory's torques between its nodes, with constant ``sddot`` per interval.

    Every method of this module decides at the nodes only. Between two nodes the pseudo-acceleration is
    taken constant, ``sddot_k = (sdot_{k+1}² - sdot_k²) / (2 Δs_k)`` (5.11), thesis (5.29), so ``sdot² `` grows
    linearly in ``s``; the torques (5.3) along this motion are evaluated at ``per_interval + 1``
    points of every interval. A method that checks the limits only at the nodes overshoots them in
    between; this function measures by how much.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
        The path the trajectory was computed for.
    traj : Trajectory
    per_interval : int
        Sub-intervals per interval, at most 1000 (and at most
        :data:`~deltacourse.path_dynamics.MAX_POINTS` points in all).
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).
    dynamics : object, optional
        The model of the robot's dynamics to evaluate the torques with (default: Codourey's), as in
        :class:`~deltacourse.path_dynamics.PathDynamics`.

    Returns
    -------
    dict
        ``s``, ``t``, ``sdot``, ``tau`` (dense samples, shapes (n_dense,), (n_dense,), (n_dense,), (n_dense, 3));
        ``overshoot``: the largest ``|tau_i| / tau_max_i`` (1.0 means exactly at the limit);
        ``saturated_fraction``: the share of nodes where some actuator is within 2 % of its limit
        (torques at the node with the acceleration of the interval that starts there); ``effort``:
        ``∫ Σ (tau_i / tau_max_i)² dt`` along the dense samples.

    Examples
    --------
    >>> from deltacourse.trajectory import phase_plane
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> d = evaluate_dense(robot, path, phase_plane(robot, path, n=200))
    >>> bool(0.98 < d["overshoot"] < 1.02), bool(d["saturated_fraction"] > 0.9)
    (True, True)
    """
    per_interval = check_count(per_interval, "per_interval", 1, 1000, "the torques change little within an interval")
    instance(traj, "traj", Trajectory, "a Trajectory")
    jp = as_joint_path(robot, path)
    _, tmax = torque_limits(robot, tau_max)
    s = np.asarray(traj.s, dtype=float)
    x = np.asarray(traj.sdot, dtype=float) ** 2
    ds = np.diff(s)
    sdd = np.diff(x) / (2 * ds)
    frac = np.linspace(0.0, 1.0, per_interval + 1)[:-1]
    k = np.repeat(np.arange(len(ds)), per_interval)
    w = np.tile(frac, len(ds))
    s_d = np.concatenate([s[k] + w * ds[k], s[-1:]])
    x_d = np.concatenate([x[k] + 2 * sdd[k] * (w * ds[k]), x[-1:]])
    sdd_d = np.concatenate([sdd[k], sdd[-1:]])
    # each interval is also evaluated at its own end, with its own acceleration
    s_e = s[1:]
    x_e = x[1:]
    m, c, g = PathDynamics.on(robot, jp, np.concatenate([s_d, s_e]), tmax, hold=False, dynamics=dynamics).coefficients
    nd = len(s_d)
    tau_d = m[:nd] * sdd_d[:, None] + c[:nd] * np.maximum(x_d, 0.0)[:, None] + g[:nd]
    tau_e = m[nd:] * sdd[:, None] + c[nd:] * x_e[:, None] + g[nd:]
    ratio = max(float(np.max(np.abs(tau_d) / tmax)), float(np.max(np.abs(tau_e) / tmax)))
    node_idx = np.concatenate([np.arange(len(ds)) * per_interval, [nd - 1]])
    node_tau = tau_d[node_idx]
    node_tau[-1] = tau_e[-1]
    saturated = np.any(np.abs(node_tau) >= 0.98 * tmax, axis=1)
    sdot_d = np.sqrt(np.maximum(x_d, 0.0))
    t_d = time_from_nodes(s_d, sdot_d)
    u2 = np.sum((tau_d / tmax) ** 2, axis=1)
    return {
        "s": s_d,
        "t": t_d,
        "sdot": sdot_d,
        "tau": tau_d,
        "overshoot": ratio,
        "saturated_fraction": float(np.mean(saturated)),
        "effort": float(np.sum(np.diff(t_d) * 0.5 * (u2[:-1] + u2[1:]))),
    }
