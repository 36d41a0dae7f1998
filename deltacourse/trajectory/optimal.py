"""A time-optimal timing whose torque limits hold between the nodes too: the convex program with interior points.

Every other timing method of the course checks the limits (5.4), thesis (5.8) at its nodes only. Between two nodes
the motion has a constant pseudo-acceleration ``a_k`` (5.11), so ``b = sdot²`` is linear in ``s``,

    b(s) = (1 - w) b_k + w b_{k+1},   s = s_k + w Δs_k,   0 <= w <= 1,        (5.33, with xi for w)

while ``mu, nu, gamma`` of (5.3) keep changing with ``s``: the torque in between is not the
interpolation of the torques at the ends, and it can exceed the limit although both ends meet it. A
coarse grid is therefore *not* a conservative approximation of the continuous problem. But at any
point inside the interval the torque,

    tau_i(s) = mu_i(s) a_k + nu_i(s) ((1 - w) b_k + w b_{k+1}) + gamma_i(s),

is still linear in the unknowns of the convex program of :mod:`~deltacourse.trajectory.convex`, so
its limits are two more linear constraints, exact at that point. :func:`time_optimal` checks the
motion at many points of every interval and constrains those that need it, a cutting-plane (active-set)
loop around IPOPT: solve with the constraints found so far, check all points, add the points that
exceed their limit, solve again from the last solution, until none does.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .._checks import number
from ..path_dynamics import PathDynamics
from ..robot import DeltaRobot
from .convex import MAX_CONVEX_NODES, _kinematic_rows, _matrix, _scales, _solve, _time_objective, _torque_rows, _unscale
from .phaseplane import sweep
from .result import Trajectory, assemble_trajectory, grid_dynamics, peak_points_per_interval

__all__ = ["time_optimal"]

#: the first working set: in the intervals next to one whose torque exceeds its limit, the interior points
#: beyond this share of their limit (the profile moves there when the limit is imposed)
_NEAR = 0.99
_MAX_ROUNDS = 15
#: points per interval that an interval's limit is imposed at when it is exceeded (and its worst point)
_LATTICE = 10
#: a sub-interval between two checked points is halved at most down to this fraction of its interval
_MIN_WIDTH = 1e-3


@dataclass(frozen=True, eq=False)
class _CheckPoints:
    """The points at which the motion is checked: interval ``k``, fraction ``w`` of it, and (5.3), thesis (5.6) there.

    ``node`` marks the two ends of every interval (``w = 0``: node ``k``, ``w = 1``: node ``k + 1``,
    each with the coefficients of that node), ``lattice`` the interior points nearest to the multiples
    of ``1 / _LATTICE``; ``m, c, g`` are ``mu, nu, gamma``, shape (P, 3).
    """

    k: np.ndarray
    w: np.ndarray
    node: np.ndarray
    lattice: np.ndarray
    m: np.ndarray
    c: np.ndarray
    g: np.ndarray

    @classmethod
    def on(cls, robot: DeltaRobot, pd: PathDynamics, per_interval: int) -> _CheckPoints:
        """Both ends of every interval of ``pd`` and ``per_interval - 1`` equally spaced points inside it."""
        n = len(pd.s) - 1
        k = np.arange(n)
        ends = cls(
            np.concatenate([k, k]),
            np.concatenate([np.zeros(n), np.ones(n)]),
            np.ones(2 * n, dtype=bool),
            np.zeros(2 * n, dtype=bool),
            *(np.concatenate([v[:-1], v[1:]]) for v in pd.coefficients),
        )
        j = np.arange(1, per_interval)
        inside = ends.extend(robot, pd, np.repeat(k, len(j)), np.tile(j / per_interval, n))
        nearest = np.round(np.arange(1, _LATTICE) * per_interval / _LATTICE)  # the points nearest to w = l / 10
        on_lattice = np.tile(np.isin(j, nearest), n)
        return cls(*(inside.k, inside.w, inside.node), np.concatenate([ends.lattice, on_lattice]), *inside.coefficients)

    @property
    def coefficients(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(mu, nu, gamma)`` at the points."""
        return self.m, self.c, self.g

    def extend(self, robot: DeltaRobot, pd: PathDynamics, k, w) -> _CheckPoints:
        """These points and the interior points ``(k, w)`` (off the lattice), with (5.3), thesis (5.6) evaluated there.

        Raises ValueError (from :meth:`PathDynamics.on`) if gravity alone needs more torque than
        allowed at one of them.
        """
        s = pd.s[k] + w * (pd.s[k + 1] - pd.s[k])
        new = PathDynamics.on(robot, pd.path, s, pd.tau_max, dynamics=pd.dynamics)
        none = np.zeros(len(k), dtype=bool)
        return _CheckPoints(
            np.concatenate([self.k, k]),
            np.concatenate([self.w, w]),
            np.concatenate([self.node, none]),
            np.concatenate([self.lattice, none]),
            *(np.concatenate([a, b]) for a, b in zip(self.coefficients, new.coefficients)),
        )

    def ratios(self, b: np.ndarray, a: np.ndarray, tau_max: np.ndarray) -> np.ndarray:
        """``tau_i / tau_max_i`` at every point (P, 3) for ``b`` at the nodes and ``a`` per interval (5.3), (5.11),
        thesis (5.6), (5.29)."""
        bw = (1.0 - self.w) * b[self.k] + self.w * b[self.k + 1]
        return (self.m * a[self.k, None] + self.c * bw[:, None] + self.g) / tau_max

    def rows(self, work: np.ndarray, n: int, limits, scales):
        """The torque limits of the working set ``work`` (P, 3) as rows of the convex program."""
        p, i = np.nonzero(work)
        return _torque_rows(n, self.k[p], self.w[p], i, self.m[p, i], self.c[p, i], self.g[p, i], limits, scales)


def _bulging(points: _CheckPoints, ratio: np.ndarray, bound: float, within: float) -> tuple[np.ndarray, np.ndarray]:
    """The sub-intervals between neighbouring points where the torque may exceed ``bound`` unseen: their midpoints.

    Between two points ``w_1 < w_2`` of one interval a smooth torque exceeds the larger of its two
    values by at most about ``(w_2 - w_1)² / 8 max |tau''|``; ``tau''`` is estimated by the second divided
    differences of the neighbouring triples. Returns ``(k, w)`` of the midpoints of the sub-intervals
    whose ends are ``within`` the limit but whose estimate exceeds ``bound`` (in units of ``tau_max``),
    not narrower than ``_MIN_WIDTH``.
    """
    order = np.lexsort((points.w, points.k))
    k, w, f = points.k[order], points.w[order], ratio[order]
    same = k[1:] == k[:-1]  # sub-interval j joins points j and j + 1 of one interval
    h = np.diff(w)
    safe = np.where(same, h, 1.0)
    slope = np.diff(f, axis=0) / safe[:, None]
    curv = np.abs(2.0 * np.diff(slope, axis=0) / (safe[:-1] + safe[1:])[:, None])  # at points 1 .. P-2
    curv = np.where((same[:-1] & same[1:])[:, None], curv, 0.0)
    around = np.zeros_like(slope)  # the curvature next to each sub-interval
    around[1:] = curv
    around[:-1] = np.maximum(around[:-1], curv)
    ends = np.maximum(np.abs(f[:-1]), np.abs(f[1:]))
    peak = ends + h[:, None] ** 2 / 8.0 * around
    hit = same & np.any((peak > bound) & (ends <= within), axis=1) & (h > 2.0 * _MIN_WIDTH)
    return k[:-1][hit], 0.5 * (w[:-1][hit] + w[1:][hit])


def _worst_per_interval(points: _CheckPoints, r: np.ndarray, candidate: np.ndarray) -> np.ndarray:
    """Of the ``candidate`` limits (P, 3), the one with the largest ``r`` in every interval and joint."""
    p, i = np.nonzero(candidate)
    out = np.zeros_like(candidate)
    if len(p):
        key = points.k[p] * 3 + i
        order = np.lexsort((-r[p, i], key))  # by interval and joint, the largest first
        first = np.ones(len(order), dtype=bool)
        first[1:] = key[order][1:] != key[order][:-1]
        out[p[order][first], i[order][first]] = True
    return out


def _exceeded(points: _CheckPoints, r: np.ndarray, work: np.ndarray, bound: float, n: int) -> np.ndarray:
    """The limits (P, 3) to impose next: in every interval and joint with an interior point beyond ``bound``
    (``r`` = ``|tau_i| / tau_max_i``), the worst point and the points of the lattice."""
    over = ~points.node[:, None] & ~work & (r > bound)
    hit = np.zeros((n, 3), dtype=bool)
    p, i = np.nonzero(over)
    hit[points.k[p], i] = True
    return ~work & (_worst_per_interval(points, r, over) | (hit[points.k] & points.lattice[:, None]))


def _anticipated(points: _CheckPoints, r: np.ndarray, work: np.ndarray, n: int) -> np.ndarray:
    """In the two intervals on either side of those with imposed interior limits, the lattice points beyond
    ``_NEAR`` of their limit: imposed in the first solve, since the profile moves there."""
    busy = np.zeros(n + 4, dtype=bool)
    busy[points.k[np.any(work & ~points.node[:, None], axis=1)] + 2] = True
    near = busy[:-4] | busy[1:-3] | busy[2:-2] | busy[3:-1] | busy[4:]
    return (points.lattice & near[points.k])[:, None] & ~work & (r > _NEAR)


def time_optimal(robot: DeltaRobot, path, n: int = 200, tol: float = 1e-3, tau_max=None, dynamics=None) -> Trajectory:
    """The fastest timing along a path whose torques stay within ``(1 + tol) tau_max`` along the whole motion.

    The discrete model of :func:`~deltacourse.trajectory.convex_topp` -- ``n + 1`` equally spaced
    nodes, a constant pseudo-acceleration per interval (5.11), thesis (5.29), the time (5.11), the torque limits at
    both ends of every interval -- with the limits imposed inside the intervals too, wherever the
    motion needs it. The motion is checked at :func:`~deltacourse.trajectory.result.peak_points_per_interval`
    equally spaced points of every interval (10 at ``n >= 200``) and at both its ends; between two of
    them the torque's curvature bounds what the check could miss, and where that could exceed
    ``1 + tol`` the sub-interval is halved and checked again. The loop (a cutting-plane method):

    1. start from the phase-plane sweep's profile on the same nodes; impose every node limit and, in
       every interval and joint whose torque exceeds ``1 + tol / 2`` at an interior point, the limits at
       that point and at the interval's lattice points (``w = j / 10``); in the two intervals on either
       side, the lattice points above 99 % of their limit (the profile moves there);
    2. solve the convex program with these limits (IPOPT, from the last solution and its multipliers);
    3. halve the sub-intervals whose torque could exceed ``1 + tol`` unseen (:func:`_bulging`), then
       check every point; every interval and joint still beyond ``1 + tol / 2`` has its limits imposed
       the same way; repeat from 2 until none is.

    The node limits hold exactly (as in ``convex_topp``), so the time is never below ``convex_topp``'s on
    the same grid; the interior points are exact where imposed and within ``1 + tol / 2`` where checked.
    On the thesis' spiral at ``n = 200`` its time lies a fraction of a per mille above ``convex_topp``'s, whose
    torques reach 1.05 tau_max between the nodes.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals (at least 2).
    tol : float
        The torques stay within ``(1 + tol) tau_max`` between the nodes (``0 < tol < 1``).
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).
    dynamics : object, optional
        A model of the robot's dynamics with an ``inverse_dynamics`` method to plan and check with instead
        of Codourey's (e.g. ``deltacourse.physics.MultibodyModel(robot, "rods")``); see
        :class:`~deltacourse.path_dynamics.PathDynamics`.

    Returns
    -------
    Trajectory
        ``method = "time-optimal"``; ``converged`` is False if IPOPT failed or the loop did not settle
        (``message`` says which). ``info`` holds ``b``, ``a`` (as in ``convex_topp``),
        ``peak_torque_ratio`` (the largest ``|tau_i| / tau_max_i`` at all points checked),
        ``constrained_points`` (interior points with an imposed limit), ``constrained_limits`` (imposed
        limits, nodes included), ``checked_points`` (all points, the nodes' two sides counted once
        each), ``rounds`` and ``iterations`` (IPOPT's, per round), ``return_status``, ``tol`` and
        ``wall_time`` (s, the whole call).

    Raises
    ------
    ValueError
        If ``n < 2`` or ``tol`` is not in (0, 1), if the torque limits cannot hold the robot against
        gravity somewhere on the path, or if the velocity limit curve touches zero inside the path.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> from deltacourse.trajectory import convex_topp
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> traj = time_optimal(robot, path, n=40)
    >>> traj.method, traj.converged, bool(traj.peak_torque_ratio <= 1.001)
    ('time-optimal', True, True)
    >>> bool(traj.total_time >= convex_topp(robot, path, n=40).total_time * (1 - 1e-9))
    True
    """
    t_start = time.perf_counter()
    tol = number(tol, "tol", 0.0, 1.0, low_open=True, high_open=True)
    pd = grid_dynamics(
        robot,
        path,
        n,
        tau_max,
        "time_optimal",
        dynamics,
        MAX_CONVEX_NODES,
        "the grid's time is within 0.5 % at n = 1000",
    )
    points = _CheckPoints.on(robot, pd, peak_points_per_interval(n))
    ds, limits, tmax = np.diff(pd.s), (pd.tau_min, pd.tau_max), pd.tau_max
    _, b_ref, a_ref, t_ref = _scales(pd)
    objective = _time_objective(ds, b_ref, t_ref)
    kinematics = (*_kinematic_rows(ds, b_ref, a_ref), n)
    bound = 1.0 + 0.5 * tol  # an interior point beyond it is imposed
    b, a, *_ = sweep(pd)  # the start: the phase plane's profile, within the limits at the nodes
    r = np.abs(points.ratios(b, a, tmax))
    work = points.node[:, None] & np.ones(3, dtype=bool)  # every node limit, as in convex_topp
    work |= _exceeded(points, r, work, bound, n)
    work |= _anticipated(points, r, work, n)
    z, warm, keys = np.concatenate([b[1:-1] / b_ref, a / a_ref]), None, None
    iterations, status, settled, success = [], "", False, False
    for _ in range(_MAX_ROUNDS):
        (rows, lbg, ubg) = points.rows(work, n, limits, (b_ref, a_ref))
        A = _matrix([kinematics, (*rows, len(lbg))], 2 * n - 1)
        p, i = np.nonzero(work)
        if warm is not None:  # the last multipliers, zero for the limits imposed now
            lam = np.zeros(n + len(p))
            lam[:n] = warm["lam_g"][:n]
            lam[n + np.searchsorted(p * 3 + i, keys)] = warm["lam_g"][n:]
            warm = {"lam_g": lam, "lam_x": warm["lam_x"]}
        keys = p * 3 + i
        bounds = (np.r_[np.zeros(n), lbg], np.r_[np.zeros(n), ubg])
        z, warm, stats = _solve("time_optimal", objective, A, bounds, z, warm)
        iterations.append(int(stats.get("iter_count", -1)))
        status, success = str(stats.get("return_status", "")), bool(stats.get("success", False))
        if not success:
            break
        b, a = _unscale(z, b_ref, a_ref)
        for _ in range(8):  # halve the sub-intervals where the torque may exceed 1 + tol unseen
            k_new, w_new = _bulging(points, points.ratios(b, a, tmax), 1.0 + tol, bound)
            if not len(k_new):
                break
            points = points.extend(robot, pd, k_new, w_new)
            work = np.concatenate([work, np.zeros((len(k_new), 3), dtype=bool)])
        new = _exceeded(points, np.abs(points.ratios(b, a, tmax)), work, bound, n)
        if not new.any():
            settled = True
            break
        work |= new
    b, a = _unscale(z, b_ref, a_ref)
    peak = float(np.max(np.abs(points.ratios(b, a, tmax))))
    inner = int(np.sum(np.any(work, axis=1) & ~points.node))
    info = {
        "b": b,
        "a": a,
        "peak_torque_ratio": peak,
        "constrained_points": inner,
        "constrained_limits": int(np.sum(work)),
        "checked_points": int(len(points.k)),
        "rounds": len(iterations),
        "iterations": iterations,
        "return_status": status,
        "tol": float(tol),
        "wall_time": time.perf_counter() - t_start,
    }
    message = (
        f"IPOPT: {status}; {len(iterations)} round(s), limits imposed at {inner} interior point(s); "
        f"largest torque {peak:.4f} tau_max at {len(points.k)} points checked"
    )
    if success and not settled:
        message += f"; still exceeded after {_MAX_ROUNDS} rounds"
    return assemble_trajectory("time-optimal", pd, np.sqrt(b), info, message=message, converged=settled)
