"""DMOC with the configurations on a curve ``q = f(s)`` (thesis §5.3.5), for any Lagrangian system.

Two minimum-time problems from rest to rest: :func:`solve_fixed_nodes`, the configurations fixed at
given nodes and only the controls and steps free, and :func:`solve_on_path`, the nodes free on the
curve with one common step. :func:`deltacourse.trajectory.dmoc` uses both for the Delta robot.

:func:`solve_on_path` keeps what it builds: the NLP of one round, for every problem of the same size,
is built once (:func:`_window_program`) with everything that changes -- the local interpolants of the
curve, the end nodes, the limits, the scales -- as its parameters, so later rounds and later calls only
solve. The derivatives of one interval are taken symbolically once per Lagrangian
(:func:`_interval_on_curve`) and give the constraints' Jacobian (:func:`_window_jacobian`).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import lru_cache

import casadi as ca
import numpy as np

from .._checks import array, count, interval, nonnegative, option, shown
from ..nlp import Variables, ipopt_solver
from .discrete import DiscreteMechanics, _mechanics, discrete_inverse_dynamics
from .solution import (
    _BOUND_SHRINK,
    DMOCSolution,
    _call_ipopt,
    _enough_freedom,
    _frozen,
    _increasing_nodes,
    _intervals,
    _ipopt_options,
    _limit_vector,
    _options_key,
    _run_ipopt,
    _solution,
)

__all__ = ["solve_fixed_nodes", "solve_on_path"]

#: degree of the local Chebyshev interpolants of the path in :func:`solve_on_path` (windows where it
#: does not fit are made smaller)
_WINDOW_DEGREE = 9
#: a window counts as active when a node ends this close to its edge (in units of the half-width)
_WINDOW_EDGE = 0.98
#: how far the windows of the first and the last interior node reach towards the fixed end nodes (a fraction
#: of the gap; the windows between two free nodes reach half-way): the optimum often moves the node next to an
#: end by more than half its gap, and a window that held it back took another round (helix, n = 200)
_END_REACH = 0.7
#: intervals per call of the interval functions of a window round (:func:`_over_intervals`): one SX function
#: of ten intervals, their operations inlined, runs 1.5 to 2 times as fast per interval as ten calls of the
#: function of one interval (the processor overlaps the independent intervals' work), with identical results
_CHUNK = 10


def _step_coefficients(sys: DiscreteMechanics, q: np.ndarray, hg: np.ndarray):
    """``D1 ℒ_d(q_k, q_{k+1}, h) = a/h + b + c h`` (and the same for ``D2 ℒ_d``) on fixed nodes.

    For a Lagrangian quadratic in the velocities, ``ℒ = T2 + T1 - V``, the midpoint discrete
    Lagrangian is ``ℒ_d = T2(qbar, dq)/h + T1(qbar, dq) - h V(qbar)``, so with the nodes fixed its
    gradients are exactly Laurent polynomials in the step. Fitting them at three steps and checking
    at two more replaces the large symbolic expressions of the DEL equations by three numbers per
    coordinate and interval (the NLP builds in milliseconds). Returns ``None`` when the check fails.
    """
    n = len(hg)
    qa, qb = q[:-1].T, q[1:].T
    d1, d2 = sys.D1Ld.map(n), sys.D2Ld.map(n)
    ts = (0.5, 1.0, 2.0)
    vals1 = [np.array(d1(qa, qb, (t * hg)[None, :])) for t in ts]  # each dof x n
    vals2 = [np.array(d2(qa, qb, (t * hg)[None, :])) for t in ts]
    # solve [1/h, 1, h] c = v per interval: the basis at h = t hg
    basis = np.array([[1 / t, 1.0, t] for t in ts])  # in units of hg: a' = a/hg, c' = c hg
    inv = np.linalg.inv(basis)
    out = []
    for vals in (vals1, vals2):
        v = np.stack(vals)  # 3 x dof x n
        cf = np.einsum("ij,jkn->ikn", inv, v)  # a', b, c' (scaled)
        a, b, c = cf[0] * hg, cf[1], cf[2] / hg
        out.append((a, b, c))
    for t in (0.3, 3.0):  # check at steps not used in the fit
        h = t * hg
        for fn, (a, b, c) in zip((d1, d2), out):
            ref = np.array(fn(qa, qb, h[None, :]))
            fit = a / h + b + c * h
            scale = np.abs(ref).max() + 1e-300
            if not np.all(np.abs(fit - ref) <= 1e-9 * scale):
                return None
    return out


def _residual_matrix_fixed(sys: DiscreteMechanics, q: np.ndarray, coef, U, H):
    """The DMOC constraints (5.22), (5.27), thesis (5.52), (5.57), (5.58) on fixed nodes from the step coefficients."""
    (a1, b1, c1), (a2, b2, c2) = coef
    dof = q.shape[1]
    Hd = ca.repmat(H, dof, 1)
    d1 = ca.DM(a1) / Hd + ca.DM(b1) + ca.DM(c1) * Hd  # D1 ℒ_d(q_k, q_{k+1}, h_k), dof x n
    d2 = ca.DM(a2) / Hd + ca.DM(b2) + ca.DM(c2) * Hd  # D2 ℒ_d(q_k, q_{k+1}, h_k)
    rest = np.zeros(dof)
    return sys.residuals_from_gradients(d1, d2, U, H, sys.D2L(q[0], rest), sys.D2L(q[-1], rest))


def solve_fixed_nodes(
    lagrangian,
    q_nodes,
    u_max,
    h_guess,
    u_guess=None,
    smoothing: float = 0.0,
    h_bounds: tuple | None = None,
    controls: str = "interval",
    ipopt_options: Mapping | None = None,
) -> DMOCSolution:
    """Minimum-time DMOC with the configurations fixed: only controls and time steps are free.

    The core of :func:`deltacourse.trajectory.dmoc` with ``nodes="fixed"``. Unknowns ``u_k``
    (``n x dof``, ``|u_i| <= u_max_i``) and ``h_k`` (``n``); constraints (5.22), thesis (5.52) at the interior
    nodes and (5.27) for rest at both ends, ``dof (n+1)`` equations for ``(dof+1) n``
    unknowns.

    Parameters
    ----------
    lagrangian : callable ``lagrangian(q, qdot)`` or DiscreteMechanics
    q_nodes : array_like (n+1, dof)
        The fixed nodes.
    u_max : float or array_like (dof,)
    h_guess : array_like (n,)
        Initial time steps; they also scale the unknowns (``h_k`` is optimized as ``h_k / h_guess_k``).
    u_guess : array_like (n, dof) (or (n+1, dof) for node controls), optional
        Initial controls; default :func:`discrete_inverse_dynamics` at ``h_guess``, clipped.
    smoothing : float
        Weight of an optional penalty ``smoothing * mean(|(u_{k+1} - u_k) / u_max|^2)`` added to the
        scaled objective ``sum h / sum h_guess``; 0 (default) is the plain time-optimal problem.
    h_bounds : (float, float), optional
        Bounds of every step; default ``(min(h_guess) / 100, 100 max(h_guess))``.
    controls : {"interval", "node"}
        ``"interval"`` (default): one control per interval with ``F^-_k = F^+_k = (h/2) u_k``
        (5.21), as in the thesis. ``"node"``: one control per node with trapezoidal forces
        (:func:`discrete_forces_trapezoid`); the bounds then hold at the nodes.
    ipopt_options : mapping, optional

    Notes
    -----
    With the configurations fixed, interval controls enter every DEL equation only through the
    sum ``(h_{k-1} u_{k-1} + h_k u_k)/2``; the controls follow from the steps by an alternating
    recursion, and the end condition adds ``dof`` equations on the steps. Where the torques of a
    time-optimal motion jump (bang-bang switches) the recursion leaves an alternating
    ("checkerboard") component in the controls that eats into the torque limits. For the Delta
    robot (three torques, one path coordinate) it cost 1-18 % of the time at ``n = 50`` in the
    course's measurements, depending on the path and on the parity of ``n``, and it shrinks only
    like ``1/n``; for one degree of freedom it is harmless. Node controls have no such mode and
    converge smoothly to the continuous optimum (from below, since the bounds hold only at the
    nodes).

    Returns
    -------
    DMOCSolution
        ``cost`` is ``sum h`` (without the smoothing penalty).

    Examples
    --------
    The double integrator on ten equally spaced nodes: the optimum is bang-bang, 2 s.

    >>> q = np.linspace(0.0, 1.0, 11)[:, None]
    >>> sol = solve_fixed_nodes(lambda q, v: 0.5 * v[0] ** 2, q, 1.0, np.full(10, 0.2))
    >>> sol.converged, round(sol.total_time, 6)
    (True, 2.0)
    """
    qa = array(q_nodes, "q_nodes", (None, None), 3, "nodes (n >= 2 intervals)")
    n, dof = _intervals(qa.shape[0] - 1, "the number of intervals of q_nodes"), qa.shape[1]
    sys = _mechanics(lagrangian, dof)
    tmax = _limit_vector(u_max, dof, "u_max")
    hg = np.asarray(h_guess, dtype=float).ravel()
    if hg.shape != (n,) or not (np.all(np.isfinite(hg)) and np.all(hg > 0)):
        raise ValueError(f"h_guess must be positive and finite with shape ({n},)")
    option(controls, "controls", ("interval", "node"))
    nu = n if controls == "interval" else n + 1
    _enough_freedom(nu * dof + n, dof * (n + 1), n)
    if u_guess is None:
        ug = discrete_inverse_dynamics(sys, qa, hg, controls=controls)
    else:
        ug = np.asarray(u_guess, dtype=float)
        if ug.shape != (nu, dof) or not np.all(np.isfinite(ug)):
            raise ValueError(f"u_guess must be finite with shape ({nu}, {dof})")
    ug = np.clip(ug, -tmax, tmax)
    smoothing = nonnegative(smoothing, "smoothing")
    if h_bounds is None:
        h_lo, h_hi = 1e-2 * float(hg.min()), 1e2 * float(hg.max())
    else:
        h_lo, h_hi = interval(h_bounds, "h_bounds")

    t_build = time.perf_counter()
    var, x, f, g = _fixed_nodes_nlp(sys, qa, tmax, hg, nu, smoothing)
    build_expr = time.perf_counter() - t_build
    # bounds in the solver's units: controls within +-(1 - 1e-8) of their limits, steps h / h_guess
    lower = var.pack({"u": -_BOUND_SHRINK, "h": h_lo / hg}, scaled=True)
    upper = var.pack({"u": _BOUND_SHRINK, "h": h_hi / hg}, scaled=True)
    if ipopt_options is not None and not isinstance(ipopt_options, Mapping):
        raise ValueError(f"ipopt_options must be a mapping, got {ipopt_options!r}")
    opts = {"mu_init": 1e-3}  # a good warm start: do not let the barrier push it to the centre
    opts.update(dict(ipopt_options or {}))
    xs, stats, t_nlp, t_solve = _run_ipopt(
        x, f, g, var.pack({"u": ug.T, "h": np.clip(hg, h_lo, h_hi)}), lower, upper, opts
    )
    sol = var.unpack(xs)
    u_opt = np.clip(sol["u"].T, -tmax, tmax)
    h_opt = sol["h"][0]
    return _solution(sys, qa, u_opt, h_opt, float(np.sum(h_opt)), stats, build_expr + t_nlp, t_solve, "time", controls)


def _fixed_nodes_nlp(
    sys: DiscreteMechanics, qa: np.ndarray, tmax: np.ndarray, hg: np.ndarray, nu: int, smoothing: float
):
    """The unknowns (controls scaled by their limits, steps by their guesses), the scaled objective and
    the DEL residuals of :func:`solve_fixed_nodes`, each node's divided by ``u_max`` times the guessed
    impulse ``(h_{k-1} + h_k) / 2`` around it."""
    n, dof = len(hg), qa.shape[1]
    var = Variables.of(u=((dof, nu), tmax[:, None]), h=((1, n), hg[None, :]))
    x, v = var.symbols()
    U, H = v["u"], v["h"]
    coef = _step_coefficients(sys, qa, hg)
    if coef is None:  # a Lagrangian that is not quadratic in the velocities: full expressions
        R = sys.residual_matrix(ca.DM(qa.T), U, H)
    else:
        R = _residual_matrix_fixed(sys, qa, coef, U, H)
    impulse = np.concatenate([[hg[0] / 2], (hg[:-1] + hg[1:]) / 2, [hg[-1] / 2]])  # (n+1,)
    g = ca.vec(R * ca.DM(1.0 / (tmax[:, None] * impulse[None, :])))
    f = ca.sum2(H) / float(hg.sum())
    if smoothing > 0:
        us = var.split(x)["u"]
        f = f + smoothing * ca.sumsqr(us[:, 1:] - us[:, :-1]) / (dof * (nu - 1))
    return var, x, f, g


@lru_cache(maxsize=8)
def _clenshaw_function(degree: int, dof: int) -> ca.Function:
    """``f(x, c) = sum_j c_j T_j(x)`` for ``x`` in [-1, 1] and coefficients ``c`` ((degree+1) x dof)."""
    x = ca.SX.sym("x")
    c = ca.SX.sym("c", degree + 1, dof)
    b1, b2 = ca.SX.zeros(1, dof), ca.SX.zeros(1, dof)
    for j in range(degree, 0, -1):
        b1, b2 = 2 * x * b1 - b2 + c[j, :], b1
    return ca.Function("chebyshev", [x, c], [(x * b1 - b2 + c[0, :]).T])


def _window_interpolants(curve, s: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float):
    """Chebyshev interpolants of ``curve`` on windows ``[lo_k, hi_k]`` around ``s_k``; ``(coef, degree, lo, hi)``.

    Degree :data:`_WINDOW_DEGREE`, checked against the curve at 41 points per window. A window the
    interpolant misses by more than ``tol`` (a path that is only C² across its spline knots) is
    halved towards ``s_k`` until it fits (ValueError after 30 halvings).
    """
    lo, hi = lo.astype(float).copy(), hi.astype(float).copy()
    degree = _WINDOW_DEGREE
    x = np.cos(np.pi * (np.arange(degree + 1) + 0.5) / (degree + 1))  # Chebyshev points
    xt = np.linspace(-1.0, 1.0, 41)
    V = np.polynomial.chebyshev.chebvander(x, degree)
    Vt = np.polynomial.chebyshev.chebvander(xt, degree)
    coef = None
    todo = np.arange(len(lo))
    for _ in range(31):
        mid, half = (lo[todo] + hi[todo]) / 2, (hi[todo] - lo[todo]) / 2
        vals = np.asarray(curve((mid[:, None] + half[:, None] * x).ravel()), dtype=float)
        dof = vals.shape[1]
        c = np.linalg.solve(V[None], vals.reshape(len(todo), degree + 1, dof))
        ref = np.asarray(curve((mid[:, None] + half[:, None] * xt).ravel()), dtype=float)
        err = np.abs(Vt[None] @ c - ref.reshape(len(todo), 41, dof)).max(axis=(1, 2))
        if coef is None:
            coef = np.empty((len(lo), degree + 1, dof))
        coef[todo] = c
        bad = err > tol
        if not np.any(bad):
            return coef, degree, lo, hi
        todo = todo[bad]
        lo[todo] = s[todo] - (s[todo] - lo[todo]) / 2
        hi[todo] = s[todo] + (hi[todo] - s[todo]) / 2
    raise ValueError(f"the path is too rough near s = {lo[todo[0]]:.4g}: no local interpolant matches it")


def solve_on_path(
    lagrangian,
    curve,
    s_guess,
    u_max,
    h_guess,
    u_guess=None,
    equal_steps: bool = True,
    max_rounds: int = 30,
    ipopt_options: Mapping | None = None,
) -> DMOCSolution:
    """Minimum-time DMOC with the configurations constrained to a curve ``q = f(s)``, the nodes free on it.

    The holonomic constraint ``q_k = f(s_k)`` replaces the configurations by one unknown each, the
    path parameter ``s_k`` of node ``k`` (``s_0`` and ``s_n`` stay at the ends). Unknowns: the interior
    ``s_k``, the interval controls ``u_k`` (``|u_i| <= u_max_i``, forces (5.21), thesis (5.61)) and one common time
    step ``h`` (``equal_steps=True``, the thesis' unknown ``h``) or a step per interval. Constraints:
    the forced DEL equations (5.22) and the boundary conditions (5.27) for rest at both
    ends. Objective: ``sum h``. Because the step is common, the nodes crowd where the motion is slow
    (tight curves, the ends) without anybody placing them there.

    How ``f`` enters the NLP: node ``k`` may move inside a window around its starting value that
    reaches half-way to each neighbour, so the nodes stay ordered, and :data:`_END_REACH` of the way to
    an end of the path, which does not move; on that window ``f`` is replaced by
    a Chebyshev interpolant of degree 9 that matches ``f`` to 1e-10 of its range (a window where it
    does not, e.g. across the knots of a spline that is only C², is halved until it does), which is
    smooth and cheap to differentiate. If a node ends on the edge of its window, the windows are
    centred on the new nodes and the NLP is solved again from that point (at most ``max_rounds``
    times). The returned ``q`` are ``f(s_k)`` themselves and ``max_residual`` is measured with them.

    The NLP of a round is built once for each structure -- the Lagrangian, ``n``, ``equal_steps`` and
    the IPOPT options -- and kept for the next rounds and calls (the 16 most recent structures): the
    interpolants, the end nodes, ``u_max`` and the scales are its parameters. A repeated call then only
    solves, and ``build_time`` is the few milliseconds of the interpolants.

    Parameters
    ----------
    lagrangian : callable ``lagrangian(q, qdot)`` or DiscreteMechanics
    curve : callable
        ``curve(s)`` for an array ``s`` of shape ``(m,)`` returns ``f(s)`` of shape ``(m, dof)``.
    s_guess : array_like (n+1,)
        Strictly increasing starting nodes; the first and last are the ends of the path.
    u_max : float or array_like (dof,)
    h_guess : float or array_like (n,)
        Starting step(s) (their mean with ``equal_steps``); they also scale the unknowns.
    u_guess : array_like (n, dof), optional
        Starting controls; default :func:`discrete_inverse_dynamics` on the starting nodes, clipped.
    equal_steps : bool
        One common time step (default) or one per interval.
    max_rounds : int
        Largest number of NLPs (window moves). A node moves at most half-way to a neighbour per round;
        where the nodes must travel several gaps from their start (small ``n``), it takes more than ten
        rounds (up to 24 on random paths at ``n = 11``); the thesis' paths need one.
    ipopt_options : mapping, optional

    Returns
    -------
    DMOCSolution
        With ``s`` (the nodes' path parameters) and ``rounds``; ``converged=False`` when IPOPT
        fails or a node still sits on the edge of its window after ``max_rounds``.

    Examples
    --------
    The double integrator along the curve ``q = s`` is the problem of :func:`solve_rest_to_rest`:
    bang-bang, 2 s for a unit distance, the nodes at ``t^2 / 2`` and ``1 - (2 - t)^2 / 2``.

    >>> sol = solve_on_path(lambda q, v: 0.5 * v[0] ** 2, lambda s: s[:, None],
    ...                     np.linspace(0.0, 1.0, 5), 1.0, 0.5)
    >>> sol.converged, round(sol.total_time, 6), sol.s.round(6).tolist()
    (True, 2.0, [0.0, 0.125, 0.5, 0.875, 1.0])
    """
    s0 = _increasing_nodes(s_guess, "s_guess", 2)
    n = len(s0) - 1
    if not callable(curve):
        raise ValueError(f"curve must be a callable curve(s) -> (m, dof) array, got {shown(curve)}")
    q_ends = np.asarray(curve(s0[[0, -1]]), dtype=float)
    if q_ends.ndim != 2 or q_ends.shape[0] != 2 or not np.all(np.isfinite(q_ends)):
        raise ValueError(f"curve(s) must return finite values of shape (m, dof), got {q_ends.shape}")
    dof = q_ends.shape[1]
    sys = _mechanics(lagrangian, dof)
    umax = _limit_vector(u_max, dof, "u_max")
    hg = np.asarray(h_guess, dtype=float)
    hg = np.full(n, float(hg)) if hg.ndim == 0 else hg.ravel()
    if hg.shape != (n,) or not (np.all(np.isfinite(hg)) and np.all(hg > 0)):
        raise ValueError(f"h_guess must be positive and finite, a scalar or shape ({n},)")
    max_rounds = count(max_rounds, "max_rounds", 1, 1000, "a node moves half-way to a neighbour per round")
    _enough_freedom((n - 1) + n * dof + (1 if equal_steps else n), dof * (n + 1), n)
    if equal_steps:
        hg = np.full(n, float(np.mean(hg)))
    q_all = np.asarray(curve(np.linspace(s0[0], s0[-1], 201)), dtype=float)
    tol = 1e-10 * max(float(np.ptp(q_all, axis=0).max()), 1e-300)
    if u_guess is None:
        ug = discrete_inverse_dynamics(sys, np.asarray(curve(s0), dtype=float), hg)
    else:
        ug = np.asarray(u_guess, dtype=float)
        if ug.shape != (n, dof) or not np.all(np.isfinite(ug)):
            raise ValueError(f"u_guess must be finite with shape ({n}, {dof})")
    ug = np.clip(ug, -umax, umax)
    h_ref, t_guess = float(np.mean(hg)), float(np.sum(hg))

    s, u, h = s0.copy(), ug, hg.copy()
    build = solve = 0.0
    iterations = 0
    for rounds in range(1, max_rounds + 1):  # noqa: B007 (``rounds`` is reported after the loop)
        s, u, h, stats, edge, times = _window_round(
            sys, curve, q_ends, s, u, h, umax, h_ref, t_guess, equal_steps, tol, ipopt_options
        )
        build, solve = build + times[0], solve + times[1]
        iterations += int(stats.get("iter_count", 0))
        if not stats.get("success", False) or not edge:
            break
    q = np.asarray(curve(s), dtype=float)
    out = _solution(sys, q, u, h, float(np.sum(h)), stats, build, solve, "time")
    message = out.message + (f"; a node on the edge of its window after {rounds} rounds" if edge else "")
    return replace(
        out, s=_frozen(s), rounds=rounds, iterations=iterations, message=message, converged=out.converged and not edge
    )


def _window_round(sys, curve, q_ends, s, u, h, umax, h_ref, t_guess, equal_steps, tol, ipopt_options):
    """One NLP of :func:`solve_on_path`: every interior node inside a window around its current place.

    Node ``k`` sits at ``mid_k + half_k x_k`` with ``|x_k| <= 1`` on a Chebyshev interpolant of the
    curve; the controls are scaled by ``u_max``, the step(s) by ``h_ref``. The program comes from
    :func:`_window_program` (built once per structure); the interpolants and the scales are its parameters.
    Returns the new nodes, controls and steps, IPOPT's statistics, whether a node ended on the edge of its
    window, and the (build, solve) times.
    """
    n, dof = len(s) - 1, q_ends.shape[1]
    t_build = time.perf_counter()
    gaps = np.diff(s)
    lo, hi = s[1:-1] - gaps[:-1] / 2, s[1:-1] + gaps[1:] / 2
    lo[0], hi[-1] = s[1] - _END_REACH * gaps[0], s[-2] + _END_REACH * gaps[-1]  # the ends stay where they are
    coef, degree, lo, hi = _window_interpolants(curve, s[1:-1], lo, hi, tol)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    program = _cached_window_program(sys, n, degree, equal_steps, ipopt_options)
    ends = np.zeros((2, degree + 1, dof))
    ends[:, 0] = q_ends  # the fixed end nodes: constant interpolants, at x = 0
    interpolants = np.concatenate([ends[:1], coef, ends[1:]])
    par = {"coef": np.concatenate(list(interpolants), axis=1), "u_max": umax, "h_ref": h_ref, "t_guess": t_guess}
    var = _window_variables(n, dof, equal_steps, umax[:, None], h_ref)
    guess = var.pack({"x": (s[1:-1] - mid) / half, "u": u.T, "h": h[:1] if equal_steps else h})
    lower = var.pack({"x": -1.0, "u": -_BOUND_SHRINK, "h": 0.01}, scaled=True)  # in the solver's units
    upper = var.pack({"x": 1.0, "u": _BOUND_SHRINK, "h": 100.0}, scaled=True)
    build = time.perf_counter() - t_build
    sol_x, stats, t_solve = _call_ipopt(program.solver, guess, lower, upper, program.parameters.pack(par))
    sol = var.unpack(sol_x)
    xk = np.clip(sol["x"][0], -1.0, 1.0)
    s = np.concatenate([s[:1], mid + half * xk, s[-1:]])
    u = np.clip(sol["u"].T, -umax, umax)
    h = np.full(n, sol["h"][0, 0]) if equal_steps else sol["h"][0]
    edge = bool(np.any(np.abs(xk) >= _WINDOW_EDGE))
    return s, u, h, stats, edge, (build, t_solve)


# ============================================================================ the program of a window round
def _window_variables(n: int, dof: int, equal_steps: bool, u_scale=1.0, h_scale=1.0) -> Variables:
    """The unknowns of a window round: the nodes' places ``x`` in their windows, the controls, the step(s).

    The program is built in the solver's units (unit scales, the real scales enter as parameters); the
    guesses and the solution are packed and unpacked with the real ones, ``u_max`` and ``h_ref``.
    """
    return Variables.of(x=(1, n - 1), u=((dof, n), u_scale), h=((1, 1 if equal_steps else n), h_scale))


def _window_parameters(n: int, dof: int, degree: int) -> Variables:
    """The parameters of a window round: the interpolants of all ``n + 1`` nodes side by side (``coef``, the
    fixed ends as constants), the torque limits, the reference step and the guessed total time (the scales)."""
    return Variables.of(coef=(degree + 1, dof * (n + 1)), u_max=(dof, 1), h_ref=(1, 1), t_guess=(1, 1))


@dataclass(frozen=True, eq=False)
class _WindowProgram:
    """A built window round: the IPOPT solver and the layout of its parameters."""

    solver: ca.Function
    parameters: Variables


def _cached_window_program(sys: DiscreteMechanics, n: int, degree: int, equal_steps: bool, ipopt_options):
    """The program of :func:`_window_program` for these options: from the cache unless an option value
    cannot be hashed (then built for this call only)."""
    key = _options_key(ipopt_options)
    if key is None:
        return _window_program.__wrapped__(sys, n, degree, equal_steps, tuple(ipopt_options.items()))
    return _window_program(sys, n, degree, equal_steps, key)


@lru_cache(maxsize=16)
def _window_program(sys: DiscreteMechanics, n: int, degree: int, equal_steps: bool, options: tuple) -> _WindowProgram:
    """The NLP of a window round with ``n`` intervals, built once and kept for every later round and call.

    Everything that changes from round to round and from problem to problem -- the windows' interpolants,
    the end nodes, the torque limits and the scales -- is a parameter (:func:`_window_parameters`), so the
    second round of a problem and every later problem of the same structure (the mechanics ``sys``, ``n``,
    the degree, ``equal_steps`` and the IPOPT ``options``, as items) only solve; building takes about as
    long as one solve. The constraints' Jacobian is :func:`_window_jacobian`.
    """
    dof = sys.dof
    var = _window_variables(n, dof, equal_steps)
    z, _ = var.symbols(ca.MX)
    p, par = _window_parameters(n, dof, degree).symbols(ca.MX)
    C = par["coef"]
    rest = ca.DM.zeros(dof)
    momenta = (sys.D2L(C[0, :dof].T, rest), sys.D2L(C[0, -dof:].T, rest))  # of the ends, at rest
    scale = ca.repmat(par["h_ref"] * par["u_max"], 1, n + 1)  # each residual in units of h_ref u_max

    def motion(w):
        """The solver's vector as the nodes' window places (the ends at 0), the controls and the steps."""
        b = var.split(w)
        H = (ca.repmat(b["h"], 1, n) if equal_steps else b["h"]) * par["h_ref"]
        return ca.horzcat(0, b["x"], 0), b["u"] * ca.repmat(par["u_max"], 1, n), H

    def constraints(d, U, H):
        """The scaled DMOC equations from every interval's gradients ``d`` (2 dof x n)."""
        return ca.vec(sys.residuals_from_gradients(d[:dof, :], d[dof:, :], U, H, *momenta) / scale)

    gradients, tangents = _interval_on_curve(sys, degree)
    X, U, H = motion(z)
    intervals = (X[:, :-1], X[:, 1:], H, C[:, :-dof], C[:, dof:])  # with the interpolants at both ends
    g = constraints(_over_intervals(gradients, n, intervals)[0], U, H)
    opts = _ipopt_options(dict(options))
    jac_g = _window_jacobian(z, motion, constraints, _over_intervals(tangents, n, intervals))
    opts["jac_g"] = ca.Function("jac_g", [z, p], jac_g, ["x", "p"], ["g", "jac_g_x"])
    nlp = {"x": z, "p": p, "f": ca.sum2(H) / par["t_guess"], "g": g}
    return _WindowProgram(ipopt_solver("dmoc_on_path", nlp, opts), _window_parameters(n, dof, degree))


def _window_jacobian(z, motion, constraints, tangents) -> list:
    """The constraints and their Jacobian at ``z`` from each interval's derivatives (:func:`_interval_on_curve`).

    The constraints are linear in the interval gradients ``d``. Replace each ``d`` by its tangent at ``z``,
    ``d + d_xa dx_a + d_xb dx_b + d_h dh`` for a move ``w - z``: the constraints keep their value and their
    derivative at ``z``, and CasADi differentiates this linear model of them at almost no cost.
    """
    d, d_xa, d_xb, d_h = tangents
    X, _, H = motion(z)
    w = ca.MX.sym("w", z.shape[0])
    Xw, Uw, Hw = motion(w)
    rows = d.shape[0]
    move = (ca.repmat(Xw[:, :-1] - X[:, :-1], rows, 1), ca.repmat(Xw[:, 1:] - X[:, 1:], rows, 1))
    linear = constraints(d + d_xa * move[0] + d_xb * move[1] + d_h * ca.repmat(Hw - H, rows, 1), Uw, Hw)
    return ca.substitute([linear, ca.jacobian(linear, w)], [w], [z])  # at w = z, in one graph


@lru_cache(maxsize=8)
def _interval_on_curve(sys: DiscreteMechanics, degree: int) -> tuple:
    """One interval of a window round, its end nodes on their interpolants, and its derivatives.

    ``gradients(x_a, x_b, h, c_a, c_b) -> d``: the nodes ``q = sum_j c_j T_j(x)`` at the places ``x_a``,
    ``x_b`` of the interpolants ``c_a``, ``c_b`` (:func:`_clenshaw_function`), and ``d``, the gradients
    ``D1 ℒ_d`` and ``D2 ℒ_d`` stacked (2 dof). ``tangents`` returns ``d`` and its derivatives with respect
    to ``x_a``, ``x_b`` and ``h``, differentiated symbolically once per Lagrangian: CasADi's own
    differentiation of the mapped ``gradients`` evaluates four dense directions per interval (three colours
    of the nodes and the step) and takes about 1.4 times as long. Each comes with its version for
    :data:`_CHUNK` intervals (:func:`_over_intervals`).
    """
    dof = sys.dof
    xa, xb, h = ca.SX.sym("xa"), ca.SX.sym("xb"), ca.SX.sym("h")
    ca_, cb = ca.SX.sym("ca", degree + 1, dof), ca.SX.sym("cb", degree + 1, dof)
    cheb = _clenshaw_function(degree, dof)
    d = ca.vertcat(*sys.interval_function(cheb(xa, ca_), cheb(xb, cb), h))
    args = [xa, xb, h, ca_, cb]
    gradients = ca.Function("interval_on_curve", args, [d])
    tangents = ca.Function("interval_tangents", args, [d, *(ca.jacobian(d, arg) for arg in (xa, xb, h))])
    return tuple((f, _chunk_of(f, _CHUNK)) for f in (gradients, tangents))


def _chunk_of(f: ca.Function, k: int) -> ca.Function:
    """The SX function ``f`` of one interval for ``k`` intervals side by side, its operations inlined."""
    args = [ca.SX.sym(f.name_in(i), f.size1_in(i), k * f.size2_in(i)) for i in range(f.n_in())]
    return ca.Function(f"{f.name()}_{k}", args, f.map(k).call(args))


def _over_intervals(functions: tuple, n: int, args) -> list:
    """The outputs of one interval's function for ``n`` intervals side by side (one column block each).

    ``functions`` is the function and its version for :data:`_CHUNK` intervals (:func:`_chunk_of`), mapped
    over the first ``n // _CHUNK`` chunks; the remaining intervals go one by one.
    """
    single, chunk = functions
    widths = [single.size2_in(i) for i in range(single.n_in())]
    full = n - n % _CHUNK
    parts = []
    if full:
        parts.append(chunk.map(full // _CHUNK).call([a[:, : full * w] for a, w in zip(args, widths)]))
    if n > full:
        parts.append(single.map(n - full).call([a[:, full * w :] for a, w in zip(args, widths)]))
    return [ca.horzcat(*outputs) for outputs in zip(*parts)]
