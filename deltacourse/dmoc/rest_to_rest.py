"""Optimal rest-to-rest motion of any Lagrangian system by DMOC (thesis §5.3.4): :func:`solve_rest_to_rest`."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .._checks import interval, option, positive
from ..nlp import Variables
from .discrete import DiscreteMechanics, Lagrangian, discrete_inverse_dynamics, discretize
from .solution import (
    _BOUND_SHRINK,
    DMOCSolution,
    _finite_vector,
    _guess_field,
    _intervals,
    _limit_vector,
    _run_ipopt,
    _solution,
)

__all__ = ["solve_rest_to_rest"]


def solve_rest_to_rest(
    lagrangian: Lagrangian,
    q0,
    qf,
    n: int,
    u_max,
    objective: str = "time",
    duration: float | None = None,
    h_bounds: tuple | None = None,
    q_bounds: tuple | None = None,
    initial_guess=None,
    equal_steps: bool = True,
    ipopt_options: Mapping | None = None,
) -> DMOCSolution:
    """Optimal rest-to-rest motion of a Lagrangian system by DMOC (the thesis' (5.46)-(5.61)).

    Unknowns: the interior nodes ``q_1 .. q_{n-1}``, the controls ``u_0 .. u_{n-1}`` (one per
    interval, ``|u_i| <= u_max_i``) and, for the time-optimal problem, the time step(s).
    Constraints: the forced DEL equations (5.22), thesis (5.52) at ``k = 1 .. n-1`` and the boundary conditions
    (5.27) with zero velocity at both ends, ``dof (n+1)`` equations in all.
    Objective: ``sum h`` (``objective="time"``) or the midpoint-rule effort
    ``C_d = h |u_k|^2`` summed over the intervals (the thesis' (5.53), (5.54), (5.59)) with ``h = duration / n``
    fixed (``objective="effort"``).

    Scaling: controls are optimized as ``u / u_max``, time steps as ``h / h_ref`` with
    ``h_ref = T_guess / n``, nodes per coordinate by the distance to travel, residuals are
    divided by ``h_ref u_max`` (an impulse), the objective by its guessed size.

    Parameters
    ----------
    lagrangian : callable ``lagrangian(q, qdot)`` -> CasADi scalar
        ``ℒ = T - V`` written with CasADi-compatible operations; ``q``, ``qdot`` are column vectors.
    q0, qf : array_like (dof,)
        Start and goal configurations (at rest).
    n : int
        Number of intervals (``n >= 2``).
    u_max : float or array_like (dof,)
        Control bounds ``|u_i| <= u_max_i``.
    objective : {"time", "effort"}
    duration : float, optional
        Fixed final time; required for ``"effort"``, not used with ``"time"``.
    h_bounds : (float, float), optional
        Bounds of the free time step(s); default ``(h_ref / 100, 100 h_ref)``.
    q_bounds : (lower, upper), optional
        Bounds of the interior nodes, scalars or ``(dof,)`` arrays.
    initial_guess : DMOCSolution or mapping with ``q`` (n+1, dof), ``u`` (n, dof), ``h``, optional
        Warm start (missing fields are guessed). Default: a smooth cubic from ``q0`` to ``qf``,
        ``T_guess`` from a double-integrator estimate with the mass matrix at ``q0``, the controls
        from :func:`discrete_inverse_dynamics`.
    equal_steps : bool
        Time-optimal only: one common time step (the thesis' ``h``) or a free step per interval.
    ipopt_options : mapping, optional
        IPOPT options (``"max_iter"``, ``"tol"``, ...) overriding :data:`DEFAULT_IPOPT_OPTIONS`.

    Returns
    -------
    DMOCSolution
        ``converged=False`` (with IPOPT's status in ``message``) when IPOPT fails; never raises for
        that.

    Raises
    ------
    ValueError
        Non-finite or wrongly shaped input, ``n < 2``, ``u_max <= 0``, an unknown objective, a
        missing or non-positive duration, ``q0 == qf`` for the time-optimal problem.

    Examples
    --------
    Minimum effort for the double integrator over ``T = 1``: the optimum of the continuous problem
    costs ``12 d^2 / T^3 = 12``; the discrete one is slightly more.

    >>> sol = solve_rest_to_rest(lambda q, v: 0.5 * v[0] ** 2, [0.0], [1.0], n=10, u_max=100.0,
    ...                          objective="effort", duration=1.0)
    >>> sol.converged, round(sol.cost, 4)
    (True, 12.1212)
    """
    p = _rest_to_rest_problem(
        lagrangian, q0, qf, n, u_max, objective, duration, h_bounds, q_bounds, initial_guess, equal_steps
    )
    g_q, g_u, h_start = _rest_to_rest_guess(p, initial_guess)
    t_build = time.perf_counter()
    var, x, f, g = _rest_to_rest_nlp(p)
    build_expr = time.perf_counter() - t_build
    n = p.n
    guess = {"dq": (g_q[1:-1] - p.q0).T, "u": g_u.T}
    # bounds in the solver's units (value / scale); the controls within +-(1 - 1e-8) of their limits
    lower = {"dq": np.repeat(((p.q_lower - p.q0) / p.q_scale)[:, None], n - 1, axis=1), "u": -_BOUND_SHRINK}
    upper = {"dq": np.repeat(((p.q_upper - p.q0) / p.q_scale)[:, None], n - 1, axis=1), "u": _BOUND_SHRINK}
    if p.objective == "time":
        guess["h"] = h_start[:1] if p.equal_steps else h_start
        lower["h"], upper["h"] = p.h_lower / p.h_ref, p.h_upper / p.h_ref
    xs, stats, t_nlp, t_solve = _run_ipopt(
        x, f, g, var.pack(guess), var.pack(lower, scaled=True), var.pack(upper, scaled=True), ipopt_options
    )
    sol = var.unpack(xs)
    q_opt = np.vstack([p.q0, (p.q0[:, None] + sol["dq"]).T, p.qf])
    u_opt = np.clip(sol["u"].T, -p.u_max, p.u_max)
    if p.objective == "time":
        h_opt = np.full(n, sol["h"][0, 0]) if p.equal_steps else sol["h"][0]
        cost = float(np.sum(h_opt))
    else:
        h_opt = p.h_fixed
        cost = float(np.sum(h_opt * np.sum(u_opt**2, axis=1)))
    return _solution(p.sys, q_opt, u_opt, h_opt, cost, stats, build_expr + t_nlp, t_solve, p.objective)


@dataclass(frozen=True, eq=False)
class _RestToRest:
    """A checked rest-to-rest problem with its scales: ``h_ref = T_guess / n``, nodes scaled per
    coordinate by the distance to travel, controls by their limits."""

    sys: DiscreteMechanics
    q0: np.ndarray
    qf: np.ndarray
    n: int
    u_max: np.ndarray
    objective: str
    duration: float | None
    equal_steps: bool
    t_guess: float
    h_ref: float
    h_lower: float
    h_upper: float
    q_scale: np.ndarray
    q_lower: np.ndarray
    q_upper: np.ndarray

    @property
    def dof(self) -> int:
        return len(self.q0)

    @property
    def h_fixed(self) -> np.ndarray:
        """The steps of the effort problem, ``duration / n`` each."""
        return np.full(self.n, float(self.duration) / self.n)


def _rest_to_rest_problem(
    lagrangian, q0, qf, n, u_max, objective, duration, h_bounds, q_bounds, initial_guess, equal_steps
) -> _RestToRest:
    """Check the arguments of :func:`solve_rest_to_rest` and choose the scales."""
    q0a = _finite_vector(q0, "q0")
    dof = len(q0a)
    qfa = _finite_vector(qf, "qf", dof)
    n = _intervals(n)
    umax = _limit_vector(u_max, dof, "u_max")
    option(objective, "objective", ("time", "effort"))
    if objective == "effort":
        if duration is None:
            raise ValueError("objective='effort' needs a positive finite duration, got None")
        duration = positive(duration, "duration")
    elif duration is not None:
        raise ValueError("duration fixes the final time; it is only used with objective='effort'")
    dq = qfa - q0a
    if objective == "time" and not np.any(dq != 0):
        raise ValueError("q0 and qf coincide: the minimum time of a rest-to-rest motion is zero")
    sys = discretize(lagrangian, dof)
    t_guess = _time_guess(sys, q0a, dq, umax, n, objective, duration, initial_guess)
    h_ref = t_guess / n
    if h_bounds is None:
        h_lo, h_hi = h_ref / 100, h_ref * 100
    else:
        h_lo, h_hi = interval(h_bounds, "h_bounds")
    q_scale = np.maximum(np.abs(dq), 0.1 * np.max(np.abs(dq)))
    q_scale = np.where(q_scale > 0, q_scale, 1.0)
    lo_q, hi_q = _node_bounds(q_bounds, dof)
    return _RestToRest(
        sys, q0a, qfa, n, umax, objective, duration, equal_steps, t_guess, h_ref, h_lo, h_hi, q_scale, lo_q, hi_q
    )


def _guessed_steps(initial_guess, n: int):
    """The time steps of a warm start (``None`` if it has none)."""
    g_h = _guess_field(initial_guess, "h") if initial_guess is not None else None
    if g_h is None:
        return None
    g_h = np.asarray(g_h, dtype=float)
    g_h = np.full(n, float(g_h)) if g_h.ndim == 0 else g_h.ravel()
    if g_h.shape != (n,) or not (np.all(np.isfinite(g_h)) and np.all(g_h > 0)):
        raise ValueError(f"initial_guess h must be positive with shape ({n},)")
    return g_h


def _time_guess(sys, q0, dq, umax, n, objective, duration, initial_guess) -> float:
    """The duration, or a guess of the minimum time: the warm start's, else a double integrator's
    ``2 sqrt(m d / u_max)`` with the mass matrix at the start, for the slowest coordinate."""
    if objective == "effort":
        _guessed_steps(initial_guess, n)
        return float(duration)
    g_h = _guessed_steps(initial_guess, n)
    if g_h is not None:
        return float(g_h.sum())
    dof = len(q0)
    m0 = np.array(sys.mass(q0, np.zeros(dof))).reshape(dof, dof)
    t_guess = float(np.max(2 * np.sqrt(np.abs(np.diag(m0)) * np.abs(dq) / umax)))
    return t_guess if np.isfinite(t_guess) and t_guess > 0 else 1.0


def _node_bounds(q_bounds, dof: int) -> tuple[np.ndarray, np.ndarray]:
    """``q_bounds = (lower, upper)`` as two (dof,) arrays (infinite if None)."""
    if q_bounds is None:
        return np.full(dof, -np.inf), np.full(dof, np.inf)
    try:
        lo_q, hi_q = q_bounds
    except (TypeError, ValueError):
        raise ValueError(f"q_bounds must be a pair (lower, upper), got {q_bounds!r}") from None
    lo_q = np.broadcast_to(np.asarray(lo_q, dtype=float), (dof,)).copy()
    hi_q = np.broadcast_to(np.asarray(hi_q, dtype=float), (dof,)).copy()
    if np.any(np.isnan(lo_q)) or np.any(np.isnan(hi_q)) or np.any(lo_q > hi_q):
        raise ValueError(f"q_bounds must satisfy lower <= upper, got {q_bounds!r}")
    return lo_q, hi_q


def _rest_to_rest_guess(p: _RestToRest, initial_guess):
    """The starting nodes, controls and steps: the warm start's where given, else a smooth cubic from
    ``q0`` to ``qf``, equal steps ``h_ref`` and the discrete inverse dynamics along the cubic."""
    n, dof = p.n, p.dof
    g_h = _guessed_steps(initial_guess, n)
    g_q = _guess_field(initial_guess, "q") if initial_guess is not None else None
    if g_q is None:
        tau = np.linspace(0.0, 1.0, n + 1)[:, None]
        g_q = p.q0 + (p.qf - p.q0) * (3 * tau**2 - 2 * tau**3)
    g_q = np.asarray(g_q, dtype=float).reshape(-1, dof) if np.size(g_q) == (n + 1) * dof else None
    if g_q is None or not np.all(np.isfinite(g_q)):
        raise ValueError(f"initial_guess q must be finite with shape ({n + 1}, {dof})")
    h_start = p.h_fixed if p.objective == "effort" else (g_h if g_h is not None else np.full(n, p.h_ref))
    if p.objective == "time":
        h_start = np.clip(h_start, p.h_lower, p.h_upper)
        if p.equal_steps:
            h_start = np.full(n, float(np.clip(np.mean(h_start), p.h_lower, p.h_upper)))
    g_u = _guess_field(initial_guess, "u") if initial_guess is not None else None
    if g_u is None:
        g_u = discrete_inverse_dynamics(p.sys, g_q, h_start)
    g_u = np.asarray(g_u, dtype=float).reshape(-1, dof) if np.size(g_u) == n * dof else None
    if g_u is None or not np.all(np.isfinite(g_u)):
        raise ValueError(f"initial_guess u must be finite with shape ({n}, {dof})")
    g_q = g_q.copy()
    g_q[1:-1] = np.clip(g_q[1:-1], p.q_lower, p.q_upper)
    return g_q, np.clip(g_u, -p.u_max, p.u_max), h_start


def _rest_to_rest_nlp(p: _RestToRest):
    """The decision variables (the interior nodes as displacements from ``q0``, the controls, the
    step(s)), the scaled objective and the scaled DEL residuals (5.22), (5.27), thesis (5.52), (5.57), (5.58)."""
    n, dof = p.n, p.dof
    n_h = (1 if p.equal_steps else n) if p.objective == "time" else 0
    var = Variables.of(dq=((dof, n - 1), p.q_scale[:, None]), u=((dof, n), p.u_max[:, None]), h=((1, n_h), p.h_ref))
    x, v = var.symbols()
    Q = ca.horzcat(ca.DM(p.q0), ca.repmat(ca.DM(p.q0), 1, n - 1) + v["dq"], ca.DM(p.qf))
    U = v["u"]
    if p.objective == "time":
        H = ca.repmat(v["h"], 1, n) if p.equal_steps else v["h"]
        f = ca.sum2(H) / p.t_guess
    else:
        H = ca.DM(p.h_fixed).T
        f = ca.sum2(H * ca.sum1(U**2)) / (float(p.duration) * float(np.mean(p.u_max**2)))
    R = p.sys.residual_matrix(Q, U, H)
    g = ca.vec(ca.diag(ca.DM(1.0 / (p.h_ref * p.u_max))) @ R)
    return var, x, f, g
