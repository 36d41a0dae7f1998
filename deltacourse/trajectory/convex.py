"""The time-optimal timing of a path as a convex program (Verscheure, Demeulenaere, Swevers, De Schutter, Diehl 2009).

With ``b = sdot²`` and ``a = sddot`` as the unknowns, the dynamics along the path (5.6) are linear,
``tau = mu a + nu b + gamma``, and so is the kinematic relation ``db/ds = 2 a``. On the grid of
:func:`~deltacourse.trajectory.phase_plane` -- ``n + 1`` nodes, a constant ``a_k`` per interval, the
torque limits at both ends of every interval -- every constraint is linear in ``(b, a)``:

    b_{k+1} - b_k = 2 a_k Δs_k,                                       (5.29)
    tau_min <= mu_k a_k + nu_k b_k + gamma_k <= tau_max,
    tau_min <= mu_{k+1} a_k + nu_{k+1} b_{k+1} + gamma_{k+1} <= tau_max,
    b_k >= 0,  b_0 = b_n = 0,

and the traversal time (5.30), ``T(b) = sum_k 2 Δs_k / (sqrt(b_k) + sqrt(b_{k+1}))``, is convex in ``b``:
the square root is concave, the sum of two concave functions is concave and positive, and ``1/x`` is
convex and decreasing on ``x > 0``, so their composition is convex. The problem is a convex program;
every local optimum is the global one, and it is the optimum of the same discrete model as the
phase-plane method.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from scipy import sparse

from ..nlp import call_solver, ipopt_solver
from ..path_dynamics import PathDynamics
from ..robot import DeltaRobot
from .phaseplane import _on_grid as phase_plane_on_grid
from .result import Trajectory, assemble_trajectory, check_count, refuted

__all__ = ["convex_topp", "MAX_CONVEX_NODES"]

#: the most intervals of :func:`convex_topp` (IPOPT takes some seconds there)
MAX_CONVEX_NODES = 10_000

#: IPOPT's settings: quiet, a tight tolerance (the problem is convex, IPOPT converges fast)
_IPOPT = {
    "ipopt.print_level": 0,
    "print_time": False,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-10,
    "ipopt.constr_viol_tol": 1e-10,
    "ipopt.max_iter": 500,
}


def _initial_guess(pd: PathDynamics) -> np.ndarray:
    """A guess of ``b``: a bump ``sin(pi s / l)`` below a quarter of the velocity limit curve.

    Only the path dynamics go in (no other method's solution): the VLC caps ``b`` node by node, the
    bump brings the guess to rest at both ends. The guess need not be feasible; IPOPT starts from it.
    """
    s, vlc = pd.s, pd.vlc_squared
    finite = vlc[np.isfinite(vlc)]
    top = float(np.max(finite)) if finite.size and np.max(finite) > 0 else 1.0
    cap = np.where(np.isfinite(vlc), vlc, top)
    return np.maximum(0.25 * cap * np.sin(np.pi * s / s[-1]), 1e-6 * top)


def _program(pd: PathDynamics):
    """The convex program on the grid of ``pd``: variables, objective, linear constraints and their bounds.

    The unknowns are ``z = (b_1, ..., b_{n-1}, a_0, ..., a_{n-1})``; ``b_0 = b_n = 0`` are constants,
    so that ``sqrt`` is never differentiated at zero. ``b`` is scaled by ``b_ref``, ``a`` by
    ``b_ref / (2 Δs)`` (then both are of order one), every torque by its limit and the time by the
    time of the guess. The constraints are ``lbg <= A z <= ubg`` with a constant sparse matrix ``A``
    (rows: the ``n`` relations (5.29), then the ``6 n`` torque limits, joint by joint, at the start
    and the end of every interval); only the objective is nonlinear.
    """
    s = pd.s
    n = len(s) - 1
    ds = np.diff(s)
    b0 = _initial_guess(pd)
    b_ref = float(np.max(b0))
    a_ref = b_ref / (2.0 * float(np.min(ds)))
    t_ref = float(np.sum(2.0 * ds / (np.sqrt(b0[:-1]) + np.sqrt(b0[1:]))))
    k = np.arange(n)
    col_b = np.concatenate([[-1], np.arange(n - 1), [-1]])  # column of b_k, -1: the constant zero
    col_a = n - 1 + k
    rows, cols, vals = [], [], []

    def put(r, c, v):
        keep = c >= 0
        rows.append(r[keep])
        cols.append(c[keep])
        vals.append(np.broadcast_to(v, r.shape)[keep])

    put(k, col_b[k + 1], 1.0)  # (b_{k+1} - b_k - 2 Δs_k a_k) / b_ref = 0   (5.29)
    put(k, col_b[k], -1.0)
    put(k, col_a, -2.0 * ds * a_ref / b_ref)
    lbg, ubg = [np.zeros(n)], [np.zeros(n)]
    m, c, g = pd.mu, pd.nu, pd.gamma
    tmin, tmax = pd.tau_min, pd.tau_max
    row = n
    for i in range(3):  # joint i at the start (node k) and at the end (node k + 1) of interval k
        for node in (k, k + 1):
            r = row + k
            put(r, col_a, m[node, i] * a_ref / tmax[i])
            put(r, col_b[node], c[node, i] * b_ref / tmax[i])
            lbg.append((tmin[i] - g[node, i]) / tmax[i])
            ubg.append((tmax[i] - g[node, i]) / tmax[i])
            row += n
    rows, cols, vals = (np.concatenate(x) for x in (rows, cols, vals))
    csc = sparse.csc_matrix((vals, (rows, cols)), shape=(row, 2 * n - 1))
    csc.sort_indices()
    A = ca.DM(ca.Sparsity(row, 2 * n - 1, csc.indptr.tolist(), csc.indices.tolist()), csc.data)

    zs = ca.SX.sym("z", n - 1)
    root = ca.sqrt(b_ref * ca.vertcat(0.0, zs, 0.0))
    time = ca.Function("time", [zs], [ca.sum1(2.0 * ds / (root[:-1] + root[1:])) / t_ref])  # (5.30)
    z = ca.MX.sym("z", 2 * n - 1)
    nlp = {"x": z, "f": time(z[: n - 1]), "g": ca.mtimes(A, z)}
    z0 = np.concatenate([b0[1:-1] / b_ref, np.diff(b0) / (2.0 * ds) / a_ref])
    lbz = np.concatenate([np.zeros(n - 1), np.full(n, -np.inf)])
    ubz = np.full(2 * n - 1, np.inf)
    return nlp, z0, (lbz, ubz, np.concatenate(lbg), np.concatenate(ubg)), (b_ref, a_ref, t_ref)


def convex_topp(robot: DeltaRobot, path, n: int = 200, tau_max=None) -> Trajectory:
    """Time-optimal timing along a path as a convex program (Verscheure et al. 2009), solved by IPOPT.

    The same discrete model as :func:`~deltacourse.trajectory.phase_plane`: ``n + 1`` equally spaced
    nodes, a constant pseudo-acceleration per interval (5.29), the torques (5.6) within their limits
    at both ends of every interval, rest at both ends. In the variables ``b = sdot²`` (nodes) and
    ``a = sddot`` (intervals) the constraints are linear and the time (5.30)
    ``sum_k 2 Δs_k / (sqrt(b_k) + sqrt(b_{k+1}))`` is convex, so the nonlinear program that CasADi
    hands to IPOPT, with exact first and second derivatives, has one optimum: the phase plane's.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals, ``2 <= n <=`` :data:`MAX_CONVEX_NODES`.
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).

    Returns
    -------
    Trajectory
        ``method = "convex-topp"``; ``converged`` and ``message`` from IPOPT. ``info`` holds ``b``
        (``sdot²`` at the nodes), ``a`` (``sddot`` per interval, as IPOPT returned it),
        ``iterations`` and the solver's ``return_status``. The torques at node ``k`` are those of the
        interval that starts there (the last node: the end of the last interval).

    Raises
    ------
    ValueError
        If ``n < 2``, if the torque limits cannot hold the robot against gravity somewhere on the
        path, or if the velocity limit curve touches zero inside the path (no motion can pass).

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> from deltacourse.trajectory import phase_plane
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> traj = convex_topp(robot, path, n=40)
    >>> traj.method, traj.converged, float(traj.sdot[0]), float(traj.sdot[-1])
    ('convex-topp', True, 0.0, 0.0)
    >>> bool(abs(traj.total_time / phase_plane(robot, path, n=40).total_time - 1) < 1e-6)
    True
    """
    n = check_count(n, "n", 1, MAX_CONVEX_NODES, "the phase plane solves the same discrete model on more nodes")
    if n < 2:
        raise ValueError(
            "convex_topp needs n >= 2 intervals: on a single interval the pseudo-acceleration is "
            "constant, so a motion that starts and ends at rest never moves (its time is infinite)"
        )
    pd = PathDynamics.on_grid(robot, path, n, tau_max)
    xmax = pd.vlc_squared
    if np.min(xmax[1:-1]) <= 0.0:
        k = int(np.argmin(xmax[1:-1])) + 1
        raise ValueError(f"the path cannot be traversed: the velocity limit curve touches zero at s = {pd.s[k]:.4f} m")
    nlp, z0, (lbz, ubz, lbg, ubg), (b_ref, a_ref, _) = _program(pd)
    solver = ipopt_solver("convex_topp", nlp, _IPOPT)
    sol = call_solver(solver, x0=z0, lbx=lbz, ubx=ubz, lbg=lbg, ubg=ubg)
    stats = solver.stats()
    z = np.asarray(sol["x"], dtype=float).ravel()
    b = np.concatenate([[0.0], np.maximum(b_ref * z[: n - 1], 0.0), [0.0]])
    a = a_ref * z[n - 1 :]
    status = str(stats.get("return_status", ""))
    converged = bool(stats.get("success", False))
    info = {"b": b, "a": a, "iterations": int(stats.get("iter_count", -1)), "return_status": status}
    message = f"IPOPT: {status} after {info['iterations']} iterations"
    traj = assemble_trajectory("convex-topp", pd, np.sqrt(b), info, message=message, converged=converged)
    return refuted(traj, _slower_than_the_phase_plane(pd, traj)) if traj.converged else traj


def _slower_than_the_phase_plane(pd: PathDynamics, traj: Trajectory) -> str:
    """Why ``traj`` is not the optimum of its grid ("" if it may be): the phase plane's greedy sweep solves the same
    discrete model with an admissible motion, so the optimum is never slower (1e-6 for rounding)."""
    try:
        greedy = phase_plane_on_grid(pd).total_time
    except ValueError:  # the sweep finds no motion on these nodes: nothing to compare with
        return ""
    if traj.total_time > greedy * (1 + 1e-6):
        return f"its time {traj.total_time:.6g} s is above the phase plane's {greedy:.6g} s on the same nodes"
    return ""
