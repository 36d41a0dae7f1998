"""The time-optimal timing of a path as a convex program (Verscheure, Demeulenaere, Swevers, De Schutter, Diehl 2009).

With ``b = sdot²`` and ``a = sddot`` as the unknowns, the dynamics along the path (5.3), thesis (5.6) are linear,
``tau = mu a + nu b + gamma``, and so is the kinematic relation ``db/ds = 2 a``. On the grid of
:func:`~deltacourse.trajectory.phase_plane` -- ``n + 1`` nodes, a constant ``a_k`` per interval, the
torque limits at both ends of every interval -- every constraint is linear in ``(b, a)``:

    b_{k+1} - b_k = 2 a_k Δs_k,                                       (5.11)
    tau_min <= mu_k a_k + nu_k b_k + gamma_k <= tau_max,
    tau_min <= mu_{k+1} a_k + nu_{k+1} b_{k+1} + gamma_{k+1} <= tau_max,
    b_k >= 0,  b_0 = b_n = 0,

and the traversal time (5.11), ``T(b) = sum_k 2 Δs_k / (sqrt(b_k) + sqrt(b_{k+1}))``, is convex in ``b``:
the square root is concave, the sum of two concave functions is concave and positive, and ``1/x`` is
convex and decreasing on ``x > 0``, so their composition is convex. The problem is a convex program;
every local optimum is the global one: the exact optimum of the discrete model that the phase-plane
sweep works on. The sweep, which keeps the largest ``sdot`` at every node, reaches it except near
zero-inertia points, where a lower ``sdot_k`` can admit a higher ``sdot_{k+1}`` and the sweep stops
short. Like the sweep the program holds the limits at the nodes only; between them the torques can
exceed them (:func:`~deltacourse.trajectory.time_optimal` adds the limits there).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
from scipy import sparse

from ..nlp import call_solver, ipopt_solver
from ..path_dynamics import PathDynamics
from ..robot import DeltaRobot
from .phaseplane import _on_grid as phase_plane_on_grid
from .result import Trajectory, assemble_trajectory, grid_dynamics, refuted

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
#: ... and for a re-solve from a previous solution and its multipliers (IPOPT's warm start)
_WARM = {
    "ipopt.warm_start_init_point": "yes",
    "ipopt.mu_init": 1e-6,
    "ipopt.warm_start_bound_push": 1e-9,
    "ipopt.warm_start_bound_frac": 1e-9,
    "ipopt.warm_start_slack_bound_push": 1e-9,
    "ipopt.warm_start_slack_bound_frac": 1e-9,
    "ipopt.warm_start_mult_bound_push": 1e-9,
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


def _scales(pd: PathDynamics) -> tuple[np.ndarray, float, float, float]:
    """The guess of ``b`` and the scales ``(b_ref, a_ref, t_ref)`` of the program's unknowns and objective.

    ``b`` is scaled by ``b_ref`` (the guess' peak), ``a`` by ``b_ref / (2 Δs)`` (then both are of order
    one) and the time by the time of the guess.
    """
    ds = np.diff(pd.s)
    b0 = _initial_guess(pd)
    b_ref = float(np.max(b0))
    a_ref = b_ref / (2.0 * float(np.min(ds)))
    t_ref = float(np.sum(2.0 * ds / (np.sqrt(b0[:-1]) + np.sqrt(b0[1:]))))
    return b0, b_ref, a_ref, t_ref


def _kinematic_rows(ds: np.ndarray, b_ref: float, a_ref: float):
    """The ``n`` relations (5.11), thesis (5.29), ``(b_{k+1} - b_k - 2 Δs_k a_k) / b_ref = 0``, as COO triplets
    ``(rows, cols, vals)``.

    The unknowns are ``z = (b_1, ..., b_{n-1}, a_0, ..., a_{n-1})``, scaled; ``b_0 = b_n = 0`` are constants
    and have no column.
    """
    n = len(ds)
    k = np.arange(n)
    col_b = np.concatenate([[-1], np.arange(n - 1), [-1]])  # column of b_k, -1: the constant zero
    rows = np.concatenate([k, k, k])
    cols = np.concatenate([col_b[k + 1], col_b[k], n - 1 + k])
    vals = np.concatenate([np.ones(n), -np.ones(n), -2.0 * ds * a_ref / b_ref])
    keep = cols >= 0
    return rows[keep], cols[keep], vals[keep]


def _torque_rows(n: int, k, w, joint, m, c, g, limits, scales: tuple[float, float]):
    """Torque limits at points inside intervals, one row per point and joint, as COO triplets and bounds.

    A point at the fraction ``w`` of interval ``k`` has ``b = (1 - w) b_k + w b_{k+1}`` (``b`` is linear
    in ``s`` when ``a_k`` is constant, (5.11), thesis (5.29)), so joint ``i``'s torque (5.3) there,
    ``mu_i a_k + nu_i ((1 - w) b_k + w b_{k+1}) + gamma_i``, is linear in the unknowns; ``w = 0`` and
    ``w = 1`` are the interval's two nodes. ``m, c, g`` are ``mu_i, nu_i, gamma_i`` at the points (one
    value per row), ``limits = (tau_min, tau_max)`` (3,) each; every row is divided by its ``tau_max_i``.
    Returns ``(rows, cols, vals), lbg, ubg``.
    """
    b_ref, a_ref = scales
    tmin, tmax = (np.asarray(v, dtype=float)[joint] for v in limits)
    r = np.arange(len(k))
    col_b = np.concatenate([[-1], np.arange(n - 1), [-1]])
    rows = np.concatenate([r, r, r])
    cols = np.concatenate([n - 1 + k, col_b[k], col_b[k + 1]])
    vals = np.concatenate([m * a_ref / tmax, (1.0 - w) * c * b_ref / tmax, w * c * b_ref / tmax])
    keep = (cols >= 0) & (vals != 0.0)
    return (rows[keep], cols[keep], vals[keep]), (tmin - g) / tmax, (tmax - g) / tmax


def _node_points(pd: PathDynamics):
    """Both nodes of every interval as points of :func:`_torque_rows`, joint by joint: ``k, w, joint, m, c, g``."""
    n = len(pd.s) - 1
    k = np.arange(n)
    ks, ws, js, nodes = [], [], [], []
    for i in range(3):  # joint i at the start (node k) and at the end (node k + 1) of interval k
        for w, node in ((0.0, k), (1.0, k + 1)):
            ks.append(k)
            ws.append(np.full(n, w))
            js.append(np.full(n, i))
            nodes.append(node)
    k, w, joint, node = (np.concatenate(x) for x in (ks, ws, js, nodes))
    return k, w, joint, pd.mu[node, joint], pd.nu[node, joint], pd.gamma[node, joint]


def _matrix(blocks, shape) -> ca.DM:
    """Stacked COO blocks ``(rows, cols, vals)`` (each block's rows counted from zero) as a sparse CasADi matrix."""
    rows, cols, vals, top = [], [], [], 0
    for r, c, v, height in blocks:
        rows.append(r + top)
        cols.append(c)
        vals.append(v)
        top += height
    csc = sparse.csc_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(top, shape))
    csc.sort_indices()
    return ca.DM(ca.Sparsity(top, shape, csc.indptr.tolist(), csc.indices.tolist()), csc.data)


def _time_objective(ds: np.ndarray, b_ref: float, t_ref: float) -> ca.Function:
    """The traversal time (5.11), thesis (5.30) of the scaled ``b_1 ... b_{n-1}``, divided by ``t_ref`` (``b_0 = b_n
    = 0``)."""
    zs = ca.SX.sym("z", len(ds) - 1)
    root = ca.sqrt(b_ref * ca.vertcat(0.0, zs, 0.0))
    return ca.Function("time", [zs], [ca.sum1(2.0 * ds / (root[:-1] + root[1:])) / t_ref])  # (5.11)


def _solve(name: str, objective: ca.Function, A: ca.DM, bounds, z0: np.ndarray, warm: dict | None = None):
    """IPOPT on ``min objective(z[:n-1])`` s.t. ``lbg <= A z <= ubg``, ``b >= 0``: ``(z, multipliers, stats)``.

    ``bounds = (lbg, ubg)``; the first ``n - 1`` unknowns are the ``b`` (bounded below by 0), the rest the
    ``a``. ``warm``: the multipliers ``lam_g``, ``lam_x`` of a previous solution, to start IPOPT from
    them (with a small barrier parameter, :data:`_WARM`); ``multipliers`` are this solution's.
    """
    nz = A.size2()
    n = (nz + 1) // 2
    z = ca.MX.sym("z", nz)
    opts = _IPOPT if warm is None else {**_IPOPT, **_WARM}
    solver = ipopt_solver(name, {"x": z, "f": objective(z[: n - 1]), "g": ca.mtimes(A, z)}, opts)
    lbz = np.concatenate([np.zeros(n - 1), np.full(n, -np.inf)])
    start = {} if warm is None else {"lam_g0": warm["lam_g"], "lam_x0": warm["lam_x"]}
    sol = call_solver(solver, x0=z0, lbx=lbz, ubx=np.full(nz, np.inf), lbg=bounds[0], ubg=bounds[1], **start)
    multipliers = {"lam_g": np.asarray(sol["lam_g"], dtype=float).ravel(), "lam_x": np.asarray(sol["lam_x"]).ravel()}
    return np.asarray(sol["x"], dtype=float).ravel(), multipliers, solver.stats()


def _unscale(z: np.ndarray, b_ref: float, a_ref: float) -> tuple[np.ndarray, np.ndarray]:
    """``(b, a)`` at the nodes and per interval from the scaled unknowns, ``b_0 = b_n = 0``, ``b >= 0``."""
    n = (len(z) + 1) // 2
    return np.concatenate([[0.0], np.maximum(b_ref * z[: n - 1], 0.0), [0.0]]), a_ref * z[n - 1 :]


def _program(pd: PathDynamics):
    """The convex program on the grid of ``pd``: its objective, constraint matrix, bounds, start and scales.

    The unknowns are ``z = (b_1, ..., b_{n-1}, a_0, ..., a_{n-1})``; ``b_0 = b_n = 0`` are constants,
    so that ``sqrt`` is never differentiated at zero. Scales: :func:`_scales`. The constraints are
    ``lbg <= A z <= ubg`` with a constant sparse matrix ``A`` (rows: the ``n`` relations (5.11), thesis (5.29), then the
    ``6 n`` torque limits, joint by joint, at the start and the end of every interval); only the
    objective is nonlinear.
    """
    s = pd.s
    n = len(s) - 1
    ds = np.diff(s)
    b0, b_ref, a_ref, t_ref = _scales(pd)
    kin = _kinematic_rows(ds, b_ref, a_ref)
    (tr, lb, ub) = _torque_rows(n, *_node_points(pd), (pd.tau_min, pd.tau_max), (b_ref, a_ref))
    A = _matrix([(*kin, n), (*tr, len(lb))], 2 * n - 1)
    bounds = (np.concatenate([np.zeros(n), lb]), np.concatenate([np.zeros(n), ub]))
    z0 = np.concatenate([b0[1:-1] / b_ref, np.diff(b0) / (2.0 * ds) / a_ref])
    return _time_objective(ds, b_ref, t_ref), A, bounds, z0, (b_ref, a_ref)


def convex_topp(robot: DeltaRobot, path, n: int = 200, tau_max=None, dynamics=None) -> Trajectory:
    """Time-optimal timing along a path as a convex program (Verscheure et al. 2009), solved by IPOPT.

    The same discrete model as :func:`~deltacourse.trajectory.phase_plane`: ``n + 1`` equally spaced
    nodes, a constant pseudo-acceleration per interval (5.11), thesis (5.29), the torques (5.3) within their limits
    at both ends of every interval, rest at both ends. In the variables ``b = sdot²`` (nodes) and
    ``a = sddot`` (intervals) the constraints are linear and the time (5.11)
    ``sum_k 2 Δs_k / (sqrt(b_k) + sqrt(b_{k+1}))`` is convex, so the nonlinear program that CasADi
    hands to IPOPT, with exact first and second derivatives, has one optimum: the exact optimum of the
    phase plane's discrete model, which the sweep of :func:`~deltacourse.trajectory.phase_plane` can
    miss near zero-inertia points (it is then never slower than the sweep). The limits hold at the
    nodes only; :attr:`~deltacourse.trajectory.Trajectory.peak_torque_ratio` tells how far the torques
    exceed them in between, :func:`~deltacourse.trajectory.time_optimal` keeps them there too.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals, ``2 <= n <=`` :data:`MAX_CONVEX_NODES`.
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).
    dynamics : object, optional
        A model of the robot's dynamics with an ``inverse_dynamics`` method to plan with instead of
        Codourey's (e.g. ``deltacourse.physics.MultibodyModel(robot, "rods")``); see
        :class:`~deltacourse.path_dynamics.PathDynamics`.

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
    pd = grid_dynamics(
        robot,
        path,
        n,
        tau_max,
        "convex_topp",
        dynamics,
        MAX_CONVEX_NODES,
        "the phase plane solves the same model on more nodes",
    )
    objective, A, bounds, z0, (b_ref, a_ref) = _program(pd)
    z, _, stats = _solve("convex_topp", objective, A, bounds, z0)
    b, a = _unscale(z, b_ref, a_ref)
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
