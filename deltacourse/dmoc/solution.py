"""What the DMOC solvers share: their result, IPOPT's options and call, the checks of their inputs."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .._checks import array, count, limits
from ..nlp import call_solver, ipopt_solver, options_key
from .discrete import DiscreteMechanics, del_residuals

__all__ = ["DMOCSolution", "DEFAULT_IPOPT_OPTIONS", "MAX_INTERVALS"]

#: the most intervals of a DMOC problem (the NLP grows with them; a thousand take some seconds)
MAX_INTERVALS = 2000

#: IPOPT settings used unless the caller overrides them (``ipopt_options``)
DEFAULT_IPOPT_OPTIONS: dict = {
    "print_level": 0,
    "sb": "yes",
    "tol": 1e-10,
    "acceptable_tol": 1e-8,
    "max_iter": 1000,
}


@dataclass(frozen=True, eq=False)
class DMOCSolution:
    """Result of :func:`solve_rest_to_rest`, :func:`solve_fixed_nodes` and :func:`solve_on_path`.

    Attributes
    ----------
    total_time : float
        ``sum(h)`` in s.
    q : (n+1, dof) nodes (for :func:`solve_fixed_nodes` the fixed nodes).
    u : (n, dof) controls, constant on each interval ((n+1, dof) for node controls).
    h : (n,) time steps.
    cost : float
        The objective's value, unscaled (``sum h`` or ``sum h |u|^2``).
    converged : bool
        IPOPT reported success.
    message : str
        IPOPT's return status (``"Solve_Succeeded"``, ``"Maximum_Iterations_Exceeded"``, ...).
    iterations : int
        IPOPT iterations.
    solve_time : float
        Wall time of the IPOPT call in s.
    build_time : float
        Wall time to build the NLP (symbolic expressions, derivatives, solver) in s; for
        :func:`solve_on_path`, whose programs are kept, only the preparation of its parameters when the
        program of that size was built before.
    max_residual : float
        Largest absolute DMOC equality-constraint residual at the returned point (N·m·s for the
        Delta: momentum units).
    objective : str
        ``"time"`` or ``"effort"``.
    controls : str
        ``"interval"`` (``u`` has n rows, constant on each interval, (5.21), thesis (5.61)) or ``"node"``
        (``u`` has n+1 rows, trapezoidal forces; :func:`solve_fixed_nodes` only).
    s : (n+1,) or None
        :func:`solve_on_path` only: the path parameters of the nodes,
        ``q_k = f(s_k)``, which are unknowns of that problem.
    rounds : int
        :func:`solve_on_path` only: how many NLPs the moving windows took (1 when no window bound
        was active at the first solution).
    """

    total_time: float
    q: np.ndarray
    u: np.ndarray
    h: np.ndarray
    cost: float
    converged: bool
    message: str
    iterations: int
    solve_time: float
    build_time: float = 0.0
    max_residual: float = float("nan")
    objective: str = "time"
    controls: str = "interval"
    s: np.ndarray | None = None
    rounds: int = 1

    @property
    def t(self) -> np.ndarray:
        """Time stamps of the nodes, ``(n+1,)``, starting at 0."""
        return np.concatenate([[0.0], np.cumsum(self.h)])


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


#: the scaled control bounds are +-(1 - 1e-8): IPOPT relaxes bounds by 1e-8 (bound_relax_factor),
#: so the returned controls respect |u| <= u_max to rounding error
_BOUND_SHRINK = 1.0 - 1e-8


def _ipopt_options(user: Mapping | None) -> dict:
    opts = {"print_time": False, "ipopt": dict(DEFAULT_IPOPT_OPTIONS)}
    if user:
        if not isinstance(user, Mapping):
            raise ValueError(f"ipopt_options must be a mapping, got {user!r}")
        for key, val in user.items():
            if key.startswith("ipopt."):
                opts["ipopt"][key[6:]] = val
            elif key in ("print_time", "expand", "error_on_fail", "verbose", "record_time"):
                opts[key] = val
            else:
                opts["ipopt"][key] = val
    return opts


def _options_key(user: Mapping | None) -> tuple | None:
    """The caller's IPOPT options as a sorted tuple of items, a key for a cache of built solvers; None if a
    value cannot be hashed. Options that are not a mapping raise the ValueError of :func:`_ipopt_options`."""
    _ipopt_options(user)
    return options_key(user)


def _run_ipopt(x, f, g, x0, lbx, ubx, ipopt_options):
    """Build and call IPOPT; return (x*, stats, build_time, solve_time)."""
    t0 = time.perf_counter()
    solver = ipopt_solver("dmoc", {"x": x, "f": f, "g": g}, _ipopt_options(ipopt_options))
    xs, stats, solve_time = _call_ipopt(solver, x0, lbx, ubx)
    return xs, stats, time.perf_counter() - t0 - solve_time, solve_time


def _call_ipopt(solver: ca.Function, x0, lbx, ubx, p=None):
    """Call a built IPOPT solver (equality constraints ``g = 0``, parameters ``p``); return (x*, stats, solve_time)."""
    t0 = time.perf_counter()
    res = call_solver(solver, x0=x0, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0, p=np.zeros(0) if p is None else p)
    solve_time = time.perf_counter() - t0
    return np.array(res["x"]).ravel(), solver.stats(), solve_time


def _finite_vector(x, name: str, dof: int | None = None) -> np.ndarray:
    return array(np.atleast_1d(x) if np.ndim(x) == 0 else x, name, (dof,))


def _limit_vector(u_max, dof: int, name: str) -> np.ndarray:
    return limits(u_max, name, dof)


def _intervals(n, name: str = "n", minimum: int = 2) -> int:
    """A number of intervals of a DMOC problem: an integer from ``minimum`` to :data:`MAX_INTERVALS`."""
    return count(n, name, minimum, MAX_INTERVALS, "a finer discretization changes the time by less than its error")


def _enough_freedom(unknowns: int, equations: int, n: int) -> None:
    """Refuse a problem whose equations fix every unknown: nothing is left to minimize (IPOPT would call the
    one solution of the equations "feasible" and stop)."""
    if unknowns <= equations:
        raise ValueError(
            f"with n = {n} intervals there are {unknowns} unknowns and {equations} equations: nothing is left to "
            "minimize (the equations alone fix the motion); take more intervals"
        )


def _increasing_nodes(s, name: str, min_intervals: int) -> np.ndarray:
    """A finite, strictly increasing vector of at least ``min_intervals + 1`` path parameters."""
    a = _finite_vector(s, name)
    _intervals(len(a) - 1, f"the number of intervals of {name}", 0)
    if len(a) < min_intervals + 1:
        raise ValueError(
            f"{name} must hold at least {min_intervals + 1} nodes (n >= {min_intervals} intervals), got {len(a)}"
        )
    if not np.all(np.diff(a) > 0):
        raise ValueError(f"{name} must be strictly increasing")
    return a


def _guess_field(guess, name: str):
    if isinstance(guess, Mapping):
        return guess.get(name)
    return getattr(guess, name, None)


def _solution(
    sys: DiscreteMechanics, q, u, h, cost, stats, build_time, solve_time, objective, controls="interval"
) -> DMOCSolution:
    ok = bool(np.all(np.isfinite(q)) and np.all(np.isfinite(u)) and np.all(np.isfinite(h)) and np.all(h > 0))
    resid = float(np.max(np.abs(del_residuals(sys, q, u, h)))) if ok else float("nan")
    return DMOCSolution(
        total_time=float(np.sum(h)),
        q=_frozen(q),
        u=_frozen(u),
        h=_frozen(h),
        cost=float(cost),
        converged=bool(stats.get("success", False)) and ok,
        message=str(stats.get("return_status", "unknown")),
        iterations=int(stats.get("iter_count", -1)),
        solve_time=float(solve_time),
        build_time=float(build_time),
        max_residual=resid,
        objective=objective,
        controls=controls,
    )
