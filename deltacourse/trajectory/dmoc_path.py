"""DMOC of the Delta robot along a given path (thesis §5.3.5): :func:`dmoc`, the one entry point.

The generic machinery -- the discrete Lagrangian, the forced discrete Euler-Lagrange equations and
the solvers with the configurations fixed on nodes or free on a curve -- lives in
:mod:`deltacourse.dmoc`. Here the robot comes in: its Lagrangian (:func:`_delta_mechanics`), its
joint path, its torque limits, a warm start from the path dynamics, and the conversion of the
solution into a :class:`~deltacourse.trajectory.Trajectory`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from functools import lru_cache

import numpy as np

from .._checks import option
from ..dmoc import DiscreteMechanics, DMOCSolution, discretize, solve_fixed_nodes, solve_on_path
from ..dmoc.solution import _increasing_nodes, _limit_vector
from ..dynamics import lagrangian_symbolic
from ..path_dynamics import PathDynamics, _acceleration_bounds, as_joint_path, torque_limits
from ..robot import DeltaRobot
from .phaseplane import _on_grid as phase_plane_on_grid
from .phaseplane import phase_plane
from .result import Trajectory, assemble_trajectory, check_count, refuted

__all__ = ["dmoc", "MAX_DMOC_NODES", "DMOC_TIME_TOLERANCE"]

#: IPOPT settings of the free-node DMOC besides :data:`deltacourse.dmoc.DEFAULT_IPOPT_OPTIONS`: the Hessian
#: of the Lagrangian approximated by L-BFGS. The exact Hessian of the DEL equations holds third derivatives
#: of the forward kinematics; on the thesis' paths it costs several times more per iteration than the few
#: iterations it saves, and both reach the same optimum (``benchmarks/interactive.py``). The bound multipliers
#: start at ``mu / slack``, as in SPPTO. IPOPT's own scaling is off: the program is scaled to order one
#: already, and IPOPT would evaluate the Jacobian once more only to find nothing to scale (the iterates are
#: the same). Where L-BFGS stalls and IPOPT gives up (a few random paths at small ``n``), the free-node DMOC
#: solves once more with the exact Hessian from the same start (:func:`_solve_free`).
FREE_NODES_IPOPT_OPTIONS: dict = {
    "hessian_approximation": "limited-memory",
    "bound_mult_init_method": "mu-based",
    "nlp_scaling_method": "none",
}

#: IPOPT's statuses of a solved program
_IPOPT_SOLVED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")

#: the most intervals of :func:`dmoc` (some seconds to build and solve)
MAX_DMOC_NODES = 1000
#: how far below the phase plane's time on the fine grid of the check a converged DMOC time may lie: a coarse
#: discretization that is faster than that moves faster than the robot can follow between its nodes
DMOC_TIME_TOLERANCE = 0.05


def dmoc(
    robot: DeltaRobot, path, n: int = 50, tau_max=None, warm_start: bool = True, nodes: str = "free", **kw
) -> Trajectory:
    """Time-optimal motion along the path by discrete mechanics and optimal control (thesis §5.3).

    The forced discrete Euler-Lagrange equations (midpoint rule, torques constant per interval) are
    the equality constraints, rest at both ends, the objective the total time; CasADi + IPOPT.
    Two ways to tie the discrete motion to the path:

    * ``nodes="free"`` (default): :func:`deltacourse.dmoc.solve_along_path`. ``n`` intervals of
      one common time step ``h`` -- the thesis' unknowns are the torques and ``h`` -- with the
      configurations on the path, ``q_k = f(s_k)``, and the ``s_k`` free. The nodes crowd where
      the motion is slow. The NLP of each ``n`` is built once and kept: a second call with the same
      ``n`` (any path, any limits) only solves.
    * ``nodes="fixed"``: :func:`deltacourse.dmoc.solve_path`. The configurations are fixed at
      ``n + 1`` equally spaced points of the path and every interval has its own step ``h_k``.
      On paths whose optimal torques jump often, the interval torques pick up an alternating
      component (see :func:`deltacourse.dmoc.solve_fixed_nodes`) and the time converges slowly
      (spiral of chapter 5: +15 % at n = 50); ``controls="node"`` is the variant without it.

    Conversion to a :class:`Trajectory`: ``t`` is the cumulative sum of the steps; the
    pseudo-velocity at an interior node is the mean of the discrete speeds ``Δs / h`` of its two
    intervals (0 at the ends, where the robot is at rest); ``tau`` at node ``k`` is the constant torque
    of interval ``k`` (the last node repeats the last interval's; node controls are used as they are).

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals, at most :data:`MAX_DMOC_NODES`; at least 4 (with 3 the equations fix every
        unknown, except with ``equal_steps=False`` or node torques).
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).
    warm_start : bool
        Start from :func:`phase_plane` (``"free"``: its timing on ``10 max(50, n)`` points, the
        nodes at equal times, and its torques; ``"fixed"``: its time steps on the same nodes).
        Otherwise from the solvers' own quick phase-plane sweep.
    nodes : {"free", "fixed"}
    **kw
        Passed on: ``equal_steps``, ``max_rounds``, ``ipopt_options`` (``"free"``);
        ``controls``, ``h_guess``, ``ipopt_options`` (``"fixed"``).

    Returns
    -------
    Trajectory
        ``method = "dmoc"``; ``converged`` and ``message`` from IPOPT, and ``converged=False`` with the
        reason if the result fails its checks: those of every timing method at the nodes, and a time at most
        :data:`DMOC_TIME_TOLERANCE` below the phase plane's on ``10 max(50, n)`` intervals (DMOC's own
        discretization, coarser, can be faster than the robot). ``info["solution"]`` holds the raw
        solution, ``info["nodes"]`` the choice.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> line = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> free, ref = dmoc(robot, line, n=20), phase_plane(robot, line, n=1000)
    >>> free.converged, bool(abs(free.total_time / ref.total_time - 1) < 0.01)
    (True, True)
    """
    n = check_count(n, "n", 3, MAX_DMOC_NODES, "the phase plane times a path on far more nodes; compare with it")
    option(nodes, "nodes", ("free", "fixed"))
    _enough_freedom(n, nodes, kw)
    jp = as_joint_path(robot, path)
    tmin, tmax = torque_limits(robot, tau_max)
    # the limits must hold the robot on this grid, ten points per interval and at least 500 (PathDynamics raises
    # otherwise); the phase plane's timing on it is the warm start and the yard-stick of the result's time
    grid = max(50, n) * 10
    pd = PathDynamics.on_grid(robot, jp, grid, tmax)
    try:
        ref = phase_plane_on_grid(pd)
    except ValueError:  # no motion on the grid of the check: DMOC is left to find out for itself
        ref = None
    if nodes == "free":
        wrong = sorted(set(kw) - {"equal_steps", "max_rounds", "ipopt_options"})
        if wrong:
            raise ValueError(f"dmoc(nodes='free') takes no {', '.join(wrong)}")
        if warm_start and ref is None:
            phase_plane_on_grid(pd)  # raises why the path cannot be traversed
        if warm_start:
            kw["timing"], kw["torques"] = (ref.t, ref.s), ref.tau
        sol = _solve_free(robot, jp, n, tau_max=tmax, **kw)
        s = np.asarray(sol.s, dtype=float)
    else:
        s = np.linspace(0.0, jp.length, n + 1)
        if warm_start and "h_guess" not in kw:
            kw["h_guess"] = np.diff(phase_plane(robot, jp, n=n, tau_max=tmax).t)
        sol = _solve_fixed(robot, jp, s, tau_max=tmax, **kw)
    traj = _as_trajectory(robot, jp, s, sol, tmax, nodes)
    return refuted(traj, _faster_than_the_robot(traj, ref)) if traj.converged else traj


def _enough_freedom(n: int, nodes: str, kw: dict) -> None:
    """Refuse an ``n`` whose DMOC equations leave no unknown free to minimize the time.

    The DEL equations at the ``n - 1`` interior nodes and the two conditions of rest are ``3 (n + 1)``
    equations. The unknowns: with free nodes ``n - 1`` places, ``3 n`` torques and one step (or ``n``);
    with fixed nodes ``3 n`` interval torques (or ``3 (n + 1)`` node torques) and ``n`` steps.
    """
    if nodes == "free":
        unknowns = (n - 1) + 3 * n + (1 if kw.get("equal_steps", True) else n)
    else:
        unknowns = (3 * (n + 1) if kw.get("controls", "interval") == "node" else 3 * n) + n
    if unknowns - 3 * (n + 1) < 1:
        raise ValueError(
            f"dmoc(nodes={nodes!r}) with n = {n} intervals has {unknowns} unknowns and {3 * (n + 1)} equations: "
            "nothing is left to minimize the time (the equations alone fix the motion); take n >= 4"
        )


def _faster_than_the_robot(traj: Trajectory, ref: Trajectory | None) -> str:
    """Why a converged DMOC time is not to be trusted ("" if it is): more than :data:`DMOC_TIME_TOLERANCE`
    below the phase plane's time on the grid of the check, which approaches the true minimum time."""
    if ref is None or traj.total_time >= (1 - DMOC_TIME_TOLERANCE) * ref.total_time:
        return ""
    return (
        f"its time {traj.total_time:.4g} s is {100 * (1 - traj.total_time / ref.total_time):.1f} % below the phase "
        f"plane's {ref.total_time:.4g} s on {len(ref.s) - 1} intervals, more than the {100 * DMOC_TIME_TOLERANCE:g} % "
        "a discretization may gain: this discrete motion is faster than the robot can follow between its nodes; "
        "take more intervals"
    )


def _as_trajectory(robot: DeltaRobot, jp, s: np.ndarray, sol, tmax: np.ndarray, nodes: str) -> Trajectory:
    """A DMOC solution as a Trajectory: ``t`` from the steps, ``sdot`` at an interior node the mean of
    the discrete speeds ``Δs / h`` of its two intervals, ``tau`` the interval torques (the last node
    repeating the last interval's)."""
    h = np.asarray(sol.h, dtype=float)
    u = np.asarray(sol.u, dtype=float)
    t = np.concatenate([[0.0], np.cumsum(h)])
    speed = np.diff(s) / h
    sdot = np.concatenate([[0.0], 0.5 * (speed[:-1] + speed[1:]), [0.0]])
    tau = u if len(u) == len(s) else np.concatenate([u, u[-1:]])
    pd = PathDynamics.on(robot, jp, s, tmax, hold=False)
    traj = assemble_trajectory(
        "dmoc",
        pd,
        sdot,
        {"solution": sol, "h": h, "nodes": nodes},
        t=t,
        tau=tau,
        message=str(sol.message),
        converged=bool(sol.converged),
    )
    return replace(traj, total_time=float(np.sum(h)))


@lru_cache(maxsize=16)
def _delta_mechanics(robot) -> DiscreteMechanics:
    return discretize(lambda q, v: lagrangian_symbolic(robot, q, v), 3)


def _reachability_steps(pd: PathDynamics) -> np.ndarray:
    """Time steps from a quick forward/backward sweep in the phase plane (a warm start only).

    ``x = sdot²`` is capped by the velocity limit curve, grown forward with
    ``x_{k+1} = x_k + 2 Δs beta_k`` from rest and backward with ``x_k = x_{k+1} - 2 Δs alpha_{k+1}`` to
    rest; then ``h_k = 2 Δs / (sdot_k + sdot_{k+1})`` (constant pseudo-acceleration per interval).
    """
    npts, ds = len(pd.s), np.diff(pd.s)
    vlc = pd.vlc_squared
    x = np.zeros(npts)
    m, c, g, lo, hi = pd.mu, pd.nu, pd.gamma, pd.tau_min, pd.tau_max
    for k in range(npts - 1):
        up = _acceleration_bounds(m[k : k + 1], c[k : k + 1], g[k : k + 1], np.sqrt(x[k]), lo, hi)[1][0]
        x[k + 1] = min(vlc[k + 1], max(x[k] + 2 * ds[k] * max(up, 0.0), 0.0))
    x[-1] = 0.0
    for k in range(npts - 2, -1, -1):
        low = _acceleration_bounds(m[k + 1 : k + 2], c[k + 1 : k + 2], g[k + 1 : k + 2], np.sqrt(x[k + 1]), lo, hi)[0][
            0
        ]
        x[k] = min(x[k], max(x[k + 1] - 2 * ds[k] * min(low, 0.0), 0.0))
    x[0] = 0.0
    v = np.sqrt(np.maximum(x, 0.0))
    vmax = float(v.max())
    if not np.isfinite(vmax) or vmax <= 0:
        v = np.full(npts, 1.0)
        v[0] = v[-1] = 0.0
        vmax = 1.0
    v[1:-1] = np.maximum(v[1:-1], 0.05 * vmax)
    return 2 * ds / (v[:-1] + v[1:])


def _joint_path_values(joint_path, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``f``, ``f'``, ``f''`` of a joint path at ``s``, each checked finite with shape ``(len(s), 3)``."""
    parts = []
    for name in ("q", "dq", "ddq"):
        fn = getattr(joint_path, name, None)
        if not callable(fn):
            raise ValueError(f"joint_path must provide a method {name}(s)")
        a = np.asarray(fn(s), dtype=float)
        if a.shape != (len(s), 3) or not np.all(np.isfinite(a)):
            raise ValueError(f"joint_path.{name}(s) must return finite values of shape ({len(s)}, 3), got {a.shape}")
        parts.append(a)
    return parts[0], parts[1], parts[2]


def _solve_fixed(
    robot,
    joint_path,
    s_nodes,
    tau_max=None,
    h_guess=None,
    ipopt_options: Mapping | None = None,
    controls: str = "interval",
) -> DMOCSolution:
    """Time-optimal motion of the Delta robot along a given path by DMOC (§5.3.5, (5.1), (5.27), thesis (5.62)-(5.67)).

    The configurations are fixed, ``q_k = f(s_k)`` (joint angles on the path, (5.1)); the
    unknowns are the torques ``u_k`` (``n x 3``, constant per interval) and the time steps ``h_k``
    (``n``, free, positive). Equality constraints: the forced DEL equations (5.22) at the ``n - 1``
    interior nodes and the boundary conditions (5.27) for rest at both ends:
    ``3 (n - 1) + 6 = 3n + 3`` equations for ``4n`` unknowns, so ``n - 3`` degrees of freedom
    remain for the objective ``sum h`` (the problem needs ``n >= 3``). Torque bounds
    ``|u_i| <= tau_max_i`` (the thesis' (5.64)). The Lagrangian is
    :func:`deltacourse.dynamics.lagrangian_symbolic`. With ``controls="node"`` there are
    ``3 (n + 1)`` torques, the same ``3 (n + 1)`` equations and ``n`` degrees of freedom.

    Scaling: the torques are optimized as ``u / tau_max``, each step as ``h_k / h_guess_k``, the
    residual of a node is divided by ``tau_max`` times the guessed impulse ``(h_{k-1} + h_k)/2``
    around it, the objective by the guessed total time. Warm start: ``h`` from ``h_guess`` or from
    a quick phase-plane reachability sweep on the nodes, ``u`` from
    :func:`discrete_inverse_dynamics`; IPOPT starts with a small barrier parameter so that it stays
    near the warm start (from the default it can land in a slow local optimum with alternating
    torques). Because the nodes are fixed, the gradients of ``ℒ_d`` are exact Laurent polynomials
    ``a/h + b + c h`` in the step; their coefficients are computed once and the NLP is built from
    them (n = 50: about 0.03 s to build, 0.01 s to solve), checked against the full expressions.

    Parameters
    ----------
    robot : DeltaRobot
    joint_path : object with methods ``q(s)``, ``dq(s)``, ``ddq(s)`` returning ``(m, 3)`` arrays
        ``f``, ``f'`` and ``f''`` of ``theta = f(s)`` (as ``CartesianPath.joint_path(robot)``).
    s_nodes : array_like (n+1,)
        Strictly increasing path-parameter nodes (usually equally spaced, arc length in m).
    tau_max : float or array_like (3,), optional
        Torque limits; default ``robot.tau_max``.
    h_guess : array_like (n,), optional
        Initial time steps (e.g. from the phase-plane method).
    ipopt_options : mapping, optional
        IPOPT options overriding :data:`DEFAULT_IPOPT_OPTIONS` (and ``mu_init = 1e-3``, which
        keeps IPOPT near the warm start).
    controls : {"interval", "node"}
        The thesis' interval torques (default) or node torques with trapezoidal forces; see
        :func:`deltacourse.dmoc.solve_fixed_nodes` for why the latter converge better along a fixed path.

    Returns
    -------
    DMOCSolution
        ``q`` holds the fixed nodes; ``converged=False`` with IPOPT's status when it fails.

    Raises
    ------
    ValueError
        Wrong shapes, non-finite values, fewer than 3 intervals, non-increasing nodes,
        ``tau_max <= 0``.
    """
    s = _increasing_nodes(s_nodes, "s_nodes", 3)
    n = len(s) - 1
    tmax = _limit_vector(robot.tau_max if tau_max is None else tau_max, 3, "tau_max")
    q, dq, ddq = _joint_path_values(joint_path, s)
    sys = _delta_mechanics(robot)

    if h_guess is None:
        hg = _reachability_steps(PathDynamics.from_values(robot, s, q, dq, ddq, (-tmax, tmax), hold=False))
    else:
        hg = np.asarray(h_guess, dtype=float).ravel()
        if hg.shape != (n,) or not (np.all(np.isfinite(hg)) and np.all(hg > 0)):
            raise ValueError(f"h_guess must be positive and finite with shape ({n},)")
    return solve_fixed_nodes(sys, q, tmax, hg, controls=controls, ipopt_options=ipopt_options)


def _solve_free(
    robot,
    joint_path,
    n: int,
    tau_max=None,
    timing=None,
    torques=None,
    equal_steps: bool = True,
    max_rounds: int = 30,
    ipopt_options: Mapping | None = None,
) -> DMOCSolution:
    """Time-optimal motion of the Delta robot along a given path by DMOC, the nodes free on the path.

    :func:`deltacourse.dmoc.solve_on_path` with the robot's Lagrangian
    (:func:`deltacourse.dynamics.lagrangian_symbolic`) and the joint path ``theta = f(s)``: ``n``
    intervals of one common time step ``h`` (the thesis' unknowns are the torques and ``h``,
    §5.3.5), the configurations ``f(s_k)`` with the ``s_k`` free.
    Compare :func:`_solve_fixed`, where the nodes are fixed at given ``s_k`` and every interval has
    its own step.

    Start: the nodes at equal times of a reference timing, ``s(k T / n)``. The timing is
    ``timing = (t, s)`` if given (the course passes the phase-plane solution), else a quick
    forward/backward sweep of the phase plane on 1000 equally spaced points. The torque of an interval
    starts as the mean of the reference's ``torques`` at its two ends if they are given, else from
    :func:`discrete_inverse_dynamics` on the starting nodes. The reference's torques are smooth and
    within the limits; the least-squares torques on given nodes alternate from interval to interval
    (see :func:`deltacourse.dmoc.solve_fixed_nodes`) and, clipped to the limits, leave the DEL
    equations far from satisfied: IPOPT needs about a fifth more iterations from them (measured on the
    spiral, the helix and random paths, n = 11 to 100).

    Solver: IPOPT with L-BFGS (:data:`FREE_NODES_IPOPT_OPTIONS`). Where IPOPT gives up with it (L-BFGS
    stalls on a few random paths at small ``n``), the program is solved once more from the same start with
    the exact Hessian, unless ``ipopt_options`` chose the Hessian; the result counts the iterations and
    times of both, and its message names both outcomes.

    Parameters
    ----------
    robot : DeltaRobot
    joint_path : object with ``length`` and methods ``q(s)``, ``dq(s)``, ``ddq(s)`` (as ``JointPath``)
    n : int
        Number of intervals (at least 3).
    tau_max : float or array_like (3,), optional
        Torque limits; default ``robot.tau_max``.
    timing : (t, s) arrays, optional
        A reference timing of the path (increasing ``t`` from 0, ``s`` from 0 to the length).
    torques : array_like (len(t), 3), optional
        The reference's torques at the instants ``t`` of ``timing``.
    equal_steps, max_rounds, ipopt_options
        As in :func:`deltacourse.dmoc.solve_on_path`.

    Returns
    -------
    DMOCSolution
        ``s`` holds the nodes' arc lengths, ``q`` the joint angles there.
    """
    n = check_count(n, "n", 3, MAX_DMOC_NODES)
    tmax = _limit_vector(robot.tau_max if tau_max is None else tau_max, 3, "tau_max")
    length = float(joint_path.length)
    if torques is not None and timing is None:
        raise ValueError("torques need the timing they belong to")
    if timing is None:
        sf = np.linspace(0.0, length, 1001)
        qf, dqf, ddqf = _joint_path_values(joint_path, sf)
        hf = _reachability_steps(PathDynamics.from_values(robot, sf, qf, dqf, ddqf, (-tmax, tmax), hold=False))
        tf = np.concatenate([[0.0], np.cumsum(hf)])
    else:
        tf, sf = (np.asarray(a, dtype=float).ravel() for a in timing)
        if tf.shape != sf.shape or len(tf) < 2 or not (np.all(np.diff(tf) > 0) and np.all(np.diff(sf) >= 0)):
            raise ValueError("timing must be two arrays (t, s) of the same length, t increasing, s non-decreasing")
        if not (abs(sf[0]) <= 1e-9 * length and abs(sf[-1] - length) <= 1e-9 * length):
            raise ValueError(f"timing's s must run from 0 to the path's length {length}")
    t0 = np.linspace(0.0, tf[-1], n + 1)
    s0 = np.interp(t0, tf, sf)
    s0[0], s0[-1] = 0.0, length
    if not np.all(np.diff(s0) > 0):
        raise ValueError("the reference timing stands still somewhere: its equal-time nodes coincide")
    options = _with_free_node_defaults(ipopt_options)
    u0 = None if torques is None else _interval_torques(torques, tf, t0)

    def solve(opts):
        return solve_on_path(
            _delta_mechanics(robot),
            joint_path.q,
            s0,
            tmax,
            tf[-1] / n,
            u_guess=u0,
            equal_steps=equal_steps,
            max_rounds=max_rounds,
            ipopt_options=opts,
        )

    sol = solve(options)
    chosen = isinstance(ipopt_options, Mapping) and "hessian_approximation" in ipopt_options
    if sol.converged or chosen or sol.message.split(";")[0] in _IPOPT_SOLVED:
        return sol  # converged, the caller's choice of Hessian, or not IPOPT's failure (the windows')
    exact = solve({**options, "hessian_approximation": "exact"})  # L-BFGS stalled: the exact Hessian
    if exact.converged:
        best, message = exact, f"{exact.message} (exact Hessian; with L-BFGS: {sol.message})"
    else:
        best, message = sol, f"{sol.message} (L-BFGS; with the exact Hessian: {exact.message})"
    return replace(
        best,
        message=message,
        iterations=sol.iterations + exact.iterations,
        solve_time=sol.solve_time + exact.solve_time,
        build_time=sol.build_time + exact.build_time,
    )


def _interval_torques(torques, t: np.ndarray, t_nodes: np.ndarray) -> np.ndarray:
    """The mean of the reference ``torques`` (given at the instants ``t``) at the two ends of every interval."""
    tau = np.asarray(torques, dtype=float)
    if tau.shape != (len(t), 3) or not np.all(np.isfinite(tau)):
        raise ValueError(f"torques must be finite with shape ({len(t)}, 3), one row per instant of timing")
    at_nodes = np.column_stack([np.interp(t_nodes, t, tau[:, i]) for i in range(3)])
    return 0.5 * (at_nodes[:-1] + at_nodes[1:])


def _with_free_node_defaults(ipopt_options):
    """The user's IPOPT options over :data:`FREE_NODES_IPOPT_OPTIONS` (anything else is passed on, so that the
    solver's own check words the error)."""
    if ipopt_options is None:
        return dict(FREE_NODES_IPOPT_OPTIONS)
    return {**FREE_NODES_IPOPT_OPTIONS, **ipopt_options} if isinstance(ipopt_options, Mapping) else ipopt_options
