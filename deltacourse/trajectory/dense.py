"""Between the nodes: re-evaluate any trajectory's torques densely (constant pseudo-acceleration per interval)."""

from __future__ import annotations

import numpy as np

from .._checks import instance
from ..path_dynamics import PathDynamics, as_joint_path, time_from_nodes, torque_limits
from ..robot import DeltaRobot
from .result import Trajectory, check_count

__all__ = ["evaluate_dense"]


def evaluate_dense(robot: DeltaRobot, path, traj: Trajectory, per_interval: int = 20, tau_max=None) -> dict:
    """Re-evaluate a trajectory's torques between its nodes, with constant ``sddot`` per interval.

    Every method of this module decides at the nodes only. Between two nodes the pseudo-acceleration is
    taken constant, ``sddot_k = (sdot_{k+1}² - sdot_k²) / (2 Δs_k)`` (5.29), so ``sdot² `` grows
    linearly in ``s``; the torques (5.6) along this motion are evaluated at ``per_interval + 1``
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
    m, c, g = PathDynamics.on(robot, jp, np.concatenate([s_d, s_e]), tmax, hold=False).coefficients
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
