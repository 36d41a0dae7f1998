"""What every timing method returns: a :class:`Trajectory`, assembled from the path dynamics."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .._checks import count as check_count
from .._checks import instance
from ..path_dynamics import PathDynamics, time_from_nodes
from ..paths import JointPath

__all__ = ["Trajectory", "assemble_trajectory", "check_count", "refuted", "NODE_TORQUE_TOLERANCE"]

#: a trajectory whose torques at its nodes exceed the limits by more than this share is not called converged
NODE_TORQUE_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A timing ``s(t)`` of a path, sampled at ``n + 1`` nodes ``s_0 = 0 < ... < s_n = length``.

    Attributes
    ----------
    total_time : float
        Traversal time in s, ``sum_k 2 Δs_k / (sdot_k + sdot_{k+1})`` (constant pseudo-acceleration
        between nodes, 5.30); ``dp-joint``: the sum of the reference joint's steps (5.41);
        ``dmoc``: the sum of the time steps, which are unknowns of that problem.
    t : numpy.ndarray, shape (n + 1,)
        Time at the nodes, ``t[0] = 0``, ``t[-1] = total_time``.
    s, sdot : numpy.ndarray, shape (n + 1,)
        Arc length (m) and pseudo-velocity (m/s) at the nodes; ``sdot[0] = sdot[-1] = 0``.
    sddot : numpy.ndarray, shape (n,)
        The constant pseudo-acceleration of each interval, ``(sdot_{k+1}² - sdot_k²) / (2 Δs_k)`` (5.29).
    theta, dtheta : numpy.ndarray, shape (n + 1, 3)
        Joint angles ``f(s_k)`` and velocities ``f'(s_k) sdot_k``.
    tau : numpy.ndarray, shape (n + 1, 3)
        Joint torques at the nodes. ``phase-plane``, ``dp-path``, ``dp-joint``: from (5.6) with the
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

    @property
    def n(self) -> int:
        """Number of intervals."""
        return len(self.s) - 1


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

    Unless the method gives its own, the times follow from (5.30), the accelerations from (5.29) and
    the torques from (5.6) with each interval's acceleration (:meth:`PathDynamics.node_torques`).
    ``info`` gains ``effort``, ``∫ Σ (tau_i / tau_max_i)² dt`` (per interval the mean of the two ends),
    and ``tau_max``. A result that fails the checks at the nodes (:attr:`Trajectory.converged`) comes back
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
