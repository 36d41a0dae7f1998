"""The nonlinear program of SPPTO (the thesis' (6.6)-(6.19)): its unknowns, constraints and objective, built once and
solved.

The decision vector (the thesis' (6.18)) is a :class:`deltacourse.nlp.Variables` layout, :func:`_variables`; the
solver works on each block divided by its scale, so that its numbers are near one:

=======  ==================  ===========  ===================================================
block    shape               scale        what
=======  ==================  ===========  ===================================================
``p``    3 x (n-1)           0.1 m        the interior nodes ``P_1 .. P_{n-1}`` (columns)
``tau``  3 x n               ``tau_max``  the torques ``u_k``, constant on each interval
``h``    1 x n (1 x 1)       0.01 s       the time steps (one common ``h`` with ``equal_steps``)
``phi``  n_obst x n_lines    1 rad        the angles psi of the separating lines' normals
``d``    n_obst x n_lines    0.1 m        the lines' offsets, ``e . P = d``
=======  ==================  ===========  ===================================================

``n_lines`` is ``n`` (one line per segment), ``n - 1`` (per interior node, ``avoid="nodes"``) or 0.

Everything a user moves is a *parameter* of the NLP (:func:`_parameters`): start and goal, the
clearance, the two weights of (6.4), thesis (6.19) and each obstacle's :attr:`~deltacourse.planning.Shape.rounded_hull`
(its corners, or a disc's centre, and a radius). So one built solver serves every problem of the same
*structure* -- ``n``, the number of hull points of each obstacle, ``equal_steps``, ``step_ratio``,
``avoid`` and IPOPT's options (:func:`_cached_nlp`): dragging an obstacle or a weight re-solves without
building anything.

The program is assembled from one interval (:class:`_Intervals`). The DEL equation of a node is the sum
of terms of its two intervals (:func:`~deltacourse.sppto.model._interval_terms`), so the exact derivatives
IPOPT evaluates in every iteration -- the constraints' Jacobian and the Hessian of the Lagrangian -- follow
by the chain rule from those of one interval, which CasADi forms once per robot
(:func:`_interval_derivatives`); the program's functions evaluate them through a map over the intervals.
A build then takes milliseconds for any ``n``, where forming the derivatives of the whole flat program
took a second at ``n = 40``, and the derivatives evaluate as fast as the flat program's (the Hessian a
little faster). The objective and the other constraints have small graphs and are differentiated as they
are (:func:`_flat_functions`).

The constraints are scaled too: each momentum residual is divided by the impulse
``0.01 s * tau_max / L_A``, obstacle margins are in cm, the step-ratio bounds in units of 0.01 s.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property, lru_cache

import casadi as ca
import numpy as np

from ..dmoc import DEFAULT_IPOPT_OPTIONS, _ipopt_options
from ..nlp import Variables, call_solver, ipopt_solver, options_key
from ..planning import hull_support_terms
from ..robot import DeltaRobot
from .guesses import _init_lines
from .model import _box_reachable, _interval_terms, _reach_ratio
from .problem import SPPTOGuess, SPPTOProblem

#: IPOPT settings of :func:`sppto` unless overridden by ``ipopt_options``. The bound multipliers start at
#: ``mu / slack`` ("mu-based") rather than at 1: from the thesis' initial sets, whose steps are tens of times
#: too long, IPOPT then needs about 50 iterations instead of up to 600 (measured in ``benchmarks/sppto.py``).
DEFAULT_SPPTO_IPOPT_OPTIONS: dict = {
    **DEFAULT_IPOPT_OPTIONS,
    "tol": 1e-8,
    "acceptable_tol": 1e-6,
    "max_iter": 3000,
    "bound_mult_init_method": "mu-based",
}

#: IPOPT's barrier parameter at the start of a warm-started solve (``warm_start=``, :func:`refine`), instead of
#: IPOPT's 0.1: the previous solution lies near the end of the new problem's barrier path, and starting there
#: about halves the iterations after an obstacle moved by a few millimetres (``benchmarks/interactive.py``)
WARM_MU_INIT = 1e-5

_P_SCALE = 0.1  # m: unit of the node and line-offset variables
_H_REF = 0.01  # s: unit of the time-step variables
_MARGIN_SCALE = 0.01  # m: unit of the obstacle-margin constraints
_LEN_EPS = 1e-4  # m: smoothing of |P_{k+1} - P_k|
_REACH_EPS = 1e-3  # margin of the reachability constraint |K| / sqrt(a^2 + b^2) <= 1 - eps


# ============================================================================ the parameters
def _structure(problem: SPPTOProblem) -> tuple[int, ...]:
    """The number of hull points of each obstacle the program avoids (none with ``avoid="none"``)."""
    if problem.avoid == "none":
        return ()
    return tuple(len(o.rounded_hull[0]) for o in problem.obstacles)


def _parameters(structure: tuple[int, ...]) -> Variables:
    """The NLP's parameters: start, goal, clearance, the weights of (6.4), thesis (6.19) and each obstacle's hull.

    Obstacle ``j`` is ``hull_j`` (its ``m_j`` hull points as columns) and ``radius_j``.
    """
    hulls = {}
    for j, m in enumerate(structure):
        hulls[f"hull_{j}"] = (2, m)
        hulls[f"radius_{j}"] = (1, 1)
    return Variables.of(start=(3, 1), goal=(3, 1), clearance=(1, 1), weights=(2, 1), **hulls)


def _parameter_values(problem: SPPTOProblem) -> np.ndarray:
    """The parameter vector of ``problem`` (layout :func:`_parameters`)."""
    values = {
        "start": problem.start,
        "goal": problem.goal,
        "clearance": problem.clearance,
        "weights": (problem.weight_length, problem.weight_time),
    }
    for j, _ in enumerate(_structure(problem)):
        points, radius = problem.obstacles[j].rounded_hull
        values[f"hull_{j}"], values[f"radius_{j}"] = points.T, radius
    return _parameters(_structure(problem)).pack(values)


# ============================================================================ the unknowns
def _n_lines(n: int, avoid: str) -> int:
    """Separating lines per obstacle: one per segment, per interior node, or none."""
    return {"segments": n, "nodes": n - 1}.get(avoid, 0)


def _variables(robot: DeltaRobot, n: int, n_obstacles: int, equal_steps: bool, avoid: str) -> Variables:
    """The layout of the decision vector (the thesis' (6.18)): names, shapes and scales of its blocks (module
    docstring)."""
    lines = (n_obstacles, _n_lines(n, avoid))
    return Variables.of(
        p=((3, n - 1), _P_SCALE),
        tau=((3, n), float(robot.tau_max)),
        h=((1, 1 if equal_steps else n), _H_REF),
        phi=lines,
        d=(lines, _P_SCALE),
    )


# ============================================================================ the program
@dataclass(frozen=True, eq=False)
class SPPTONLP:
    """A built SPPTO program: the IPOPT solver, its unknowns' layout and the constraint bounds.

    ``nlp["solver"]`` etc. still work (mapping access, as when this was a dict).
    """

    solver: ca.Function
    variables: Variables
    lbg: np.ndarray
    ubg: np.ndarray
    build_time: float  # s, of the program's functions, its derivatives and ``ca.nlpsol``
    options: dict = field(default_factory=dict, repr=False)  # the solver's, derivatives included, as for ``ca.nlpsol``

    def __getitem__(self, key: str):
        return getattr(self, key)

    @cached_property
    def warm_solver(self) -> ca.Function:
        """The same program for a warm start: IPOPT's barrier parameter starts at :data:`WARM_MU_INIT`
        (unless the options set ``mu_init``); the derivatives are the functions of :attr:`solver`, in its
        options (no new build)."""
        options = {**self.options, "ipopt": {"mu_init": WARM_MU_INIT, **self.options.get("ipopt", {})}}
        return ipopt_solver("sppto_warm", self.solver.oracle(), options)


def _build(
    robot: DeltaRobot,
    n: int,
    structure: tuple[int, ...],
    equal_steps: bool,
    step_ratio: float | None,
    avoid: str,
    opts: tuple,
) -> SPPTONLP:
    """The SPPTO NLP for one problem structure, the rest its parameters (:func:`_parameters`).

    ``structure`` holds the number of hull points of each obstacle (:func:`_structure`). Constraints in
    this order: the forced DEL equations and the boundary conditions for rest (the thesis' (6.8)-(6.12)), summed from
    the intervals' terms (:class:`_Intervals`), the reachability margin (only where the box is not
    entirely reachable), the separating lines (6.5), thesis (6.13)-(6.14), the step ratio. Objective (6.4).
    """
    t0 = time.perf_counter()
    variables = _variables(robot, n, len(structure), equal_steps, avoid)
    x, v = variables.symbols()
    par, given = _parameters(structure).symbols()
    Q = ca.horzcat(given["start"], v["p"], given["goal"])  # all nodes, 3 x (n+1)
    H = ca.repmat(v["h"], 1, n) if equal_steps else v["h"]
    intervals = _Intervals.of(robot, Q, v["tau"], H, x, par)
    groups = _reachability(robot, Q)  # the constraints after the DEL equations, as (g, lbg, ubg)
    for j, _ in enumerate(structure):
        hull = given[f"hull_{j}"]
        points = [(hull[0, i], hull[1, i]) for i in range(hull.shape[1])]
        obstacle = (points, given[f"radius_{j}"])
        groups += _separating_lines(obstacle, Q, v["phi"][j, :], v["d"][j, :], given["clearance"], avoid)
    if not equal_steps and step_ratio is not None:
        groups += _step_ratio(H, step_ratio)
    d = Q[:, 1:] - Q[:, :-1]
    w = given["weights"]
    f = w[0] * ca.sum2(ca.sqrt(ca.sum1(d**2) + _LEN_EPS**2)) + w[1] * ca.sum2(H)
    g_other = ca.vertcat(ca.SX(0, 1), *(g for g, _, _ in groups))
    program, derivatives = _functions(robot, intervals, _flat_functions(x, par, f, g_other))
    options = {**_ipopt_options({**DEFAULT_SPPTO_IPOPT_OPTIONS, **dict(opts)}), **derivatives}
    solver = ipopt_solver("sppto", program, options)
    zero = np.zeros(intervals.size)  # the DEL equations are equalities
    lbg = np.concatenate([zero, *(lb for _, lb, _ in groups)])
    ubg = np.concatenate([zero, *(ub for _, _, ub in groups)])
    return SPPTONLP(solver, variables, lbg, ubg, time.perf_counter() - t0, options)


# ============================================================================ the DEL equations, interval by interval
@dataclass(frozen=True, eq=False)
class _Intervals:
    """The forced DEL equations and rest conditions (the thesis' (6.8)-(6.12)) as sums of the intervals' terms, and
    their
    derivatives by the chain rule.

    The unknowns of interval ``k`` are ``z_k = (P_k, P_{k+1}, u_k, h_k)``, its terms ``e(z_k)``
    (:func:`~deltacourse.sppto.model._interval_terms`). Two linear maps with constant matrices connect them
    to the NLP:

    * ``z = S x + T p`` -- all intervals' unknowns from the solver's (scaled) unknowns ``x`` and the
      parameters ``p`` (start and goal are parameters): a selection times the blocks' scales;
    * ``g = A e`` -- the constraints from all intervals' terms: each node's equation sums the terms of
      its two intervals, divided by the impulse ``0.01 s * tau_max / L_A``.

    So IPOPT's derivatives follow from those of one interval (:func:`_interval_derivatives`), with
    ``mu = A^T lambda`` the multipliers of each interval's terms::

        dg/dx = A diag(de/dz(z_k)) S,      d^2(lambda . g)/dx^2 = S^T diag(d^2(mu_k . e)/dz^2(z_k)) S.
    """

    S: ca.DM
    T: ca.DM
    A: ca.DM

    @classmethod
    def of(cls, robot: DeltaRobot, Q, U, H, x, par) -> _Intervals:
        """The matrices for nodes ``Q`` (3 x (n+1)), torques ``U`` (3 x n) and steps ``H`` (1 x n), all
        SX expressions of ``x`` and ``par``."""
        n = U.shape[1]
        z = ca.vec(ca.vertcat(Q[:, :-1], Q[:, 1:], U, H))
        e = ca.SX.sym("e", 6, n)
        sums = ca.horzcat(e[:3, :1], e[:3, 1:] + e[3:, :-1], e[3:, -1:])
        impulse = _H_REF * float(robot.tau_max) / robot.la
        # the Jacobians of linear maps are constant matrices
        S, T = (ca.evalf(ca.jacobian(z, y)) for y in (x, par))
        return cls(S, T, ca.evalf(ca.jacobian(ca.vec(sums) / impulse, ca.vec(e))))

    @property
    def n(self) -> int:
        """The number of intervals."""
        return self.A.shape[1] // 6

    @property
    def size(self) -> int:
        """The number of constraints, ``3 (n + 1)``."""
        return self.A.shape[0]

    def unknowns(self, x, p):
        """The intervals' unknowns ``z_k`` as the columns of a 10 x n matrix."""
        return ca.reshape(ca.mtimes(self.S, x) + ca.mtimes(self.T, p), 10, self.n)

    def constraints(self, terms):
        """``g = A e`` from the intervals' terms, the columns of ``terms`` (6 x n)."""
        return ca.mtimes(self.A, ca.vec(terms))

    def jacobian(self, jacobians):
        """``dg/dx`` from the intervals' ``de/dz`` (6 x 10 each, side by side)."""
        return ca.mtimes(self.A, ca.mtimes(_block_diagonal(jacobians, 10), self.S))

    def multipliers(self, lam):
        """``mu = A^T lambda``: the multipliers of the intervals' terms, as the columns of a 6 x n matrix."""
        return ca.reshape(ca.mtimes(self.A.T, lam), 6, self.n)

    def hessian(self, hessians):
        """``d^2(lambda . g)/dx^2`` from the intervals' ``d^2(mu_k . e)/dz^2`` (10 x 10 each, side by side)."""
        return ca.mtimes(self.S.T, ca.mtimes(_block_diagonal(hessians, 10), self.S))


def _block_diagonal(blocks, width: int):
    """The blocks of ``width`` columns, side by side in ``blocks``, on the diagonal of one matrix."""
    return ca.diagcat(*ca.horzsplit(blocks, width))


@lru_cache(maxsize=16)
def _interval_derivatives(robot: DeltaRobot) -> tuple[ca.Function, ca.Function]:
    """One interval's terms and their Jacobian, ``z -> (e, de/dz)``, and the Hessian of their weighted sum,
    ``(z, mu) -> d^2(mu . e)/dz^2`` (10 x 10), of :func:`~deltacourse.sppto.model._interval_terms`.

    Built once per robot and shared by every program: CasADi differentiates the function of one interval
    (10 unknowns) instead of the flat graph of a whole program, whose Jacobian and Hessian took about a
    second to form at ``n = 40``. Common subexpressions are merged in the results, which takes a tenth of a
    second (once) and saves a quarter of the Hessian's operations in every IPOPT iteration.
    """
    z, mu = ca.SX.sym("z", 10), ca.SX.sym("mu", 6)
    e = _interval_terms(robot)(z)
    with_jacobian = ca.Function("interval_jac", [z], ca.cse([e, ca.jacobian(e, z)]))
    hessian = ca.Function("interval_hess", [z, mu], [ca.cse(ca.hessian(ca.dot(mu, e), z)[0])])
    return with_jacobian, hessian


def _flat_functions(x, par, f, g) -> dict[str, ca.Function]:
    """The objective ``f`` and the constraints ``g`` other than the DEL equations (SX expressions of the
    solver's unknowns ``x`` and the parameters ``par``, with a small graph), and their derivatives by CasADi.

    ``f``, ``g``; ``grad_f`` gives ``f`` and its gradient, ``jac_g`` gives ``g`` and its Jacobian, ``hess``
    maps ``(x, p, sigma, mu)`` to ``d^2(sigma f + mu . g)/dx^2``.
    """
    sigma, mu = ca.SX.sym("sigma"), ca.SX.sym("mu", g.numel())
    return {
        "f": ca.Function("f_other", [x, par], [f]),
        "g": ca.Function("g_other", [x, par], [g]),
        "grad_f": ca.Function("grad_f_other", [x, par], [f, ca.gradient(f, x)]),
        "jac_g": ca.Function("jac_g_other", [x, par], [g, ca.jacobian(g, x)]),
        "hess": ca.Function("hess_other", [x, par, sigma, mu], [ca.hessian(sigma * f + ca.dot(mu, g), x)[0]]),
    }


def _functions(robot: DeltaRobot, intervals: _Intervals, flat: dict) -> tuple[dict, dict]:
    """The program for ``ca.nlpsol`` and IPOPT's derivatives (its options ``grad_f``, ``jac_g``,
    ``hess_lag``), as MX functions of the solver's unknowns ``x`` and the parameters ``p``.

    The constraints are the DEL equations, from the interval functions mapped over the ``n`` intervals and
    summed by ``intervals``, then the other constraints of ``flat`` (:func:`_flat_functions`), which also
    has the objective. Nothing here has the size of the whole program, so it takes milliseconds.
    """
    x, p = ca.MX.sym("x", flat["f"].size1_in(0)), ca.MX.sym("p", flat["f"].size1_in(1))
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", intervals.size + flat["g"].size1_out(0))
    lam_del, lam_other = lam_g[: intervals.size], lam_g[intervals.size :]
    n = intervals.n
    z = intervals.unknowns(x, p)
    with_jacobian, hessian = (fn.map(n) for fn in _interval_derivatives(robot))
    e, de_dz = with_jacobian(z)
    g_other, jac_other = flat["jac_g"](x, p)
    g = ca.vertcat(intervals.constraints(_interval_terms(robot).map(n)(z)), flat["g"](x, p))
    jac_g = ca.vertcat(intervals.jacobian(de_dz), jac_other)
    hess = intervals.hessian(hessian(z, intervals.multipliers(lam_del))) + flat["hess"](x, p, lam_f, lam_other)
    derivatives = {
        "grad_f": ca.Function("nlp_grad_f", [x, p], [*flat["grad_f"](x, p)], ["x", "p"], ["f", "grad_f_x"]),
        "jac_g": ca.Function(
            "nlp_jac_g", [x, p], [ca.vertcat(intervals.constraints(e), g_other), jac_g], ["x", "p"], ["g", "jac_g_x"]
        ),
        "hess_lag": ca.Function(
            "nlp_hess_l", [x, p, lam_f, lam_g], [ca.triu(hess)], ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"]
        ),
    }
    return {"x": x, "p": p, "f": flat["f"](x, p), "g": g}, derivatives


def _reachability(robot: DeltaRobot, Q) -> list[tuple]:
    """``|K_i| <= (1 - eps) sqrt(a_i^2 + b_i^2)`` (3.2) at the interior nodes, for robots whose box is not
    entirely reachable (for the D4-500 it is, and the constraint would only slow IPOPT down)."""
    n = Q.shape[1] - 1
    if n <= 1 or _box_reachable(robot):
        return []
    q = ca.SX.sym("q", 3)
    rr = ca.Function("rr", [q], [_reach_ratio(robot, q) ** 2]).map(n - 1)
    return [(ca.vec(rr(Q[:, 1:-1])), np.zeros(3 * (n - 1)), np.full(3 * (n - 1), (1 - _REACH_EPS) ** 2))]


def _separating_lines(obstacle: tuple, Q, phi, d, clearance, avoid: str) -> list[tuple]:
    """One obstacle's lines ``e . P = d``, ``e = (cos psi, sin psi)`` (6.5), thesis (6.13)-(6.14), as ``g >= 0``
    in cm; ``phi`` holds the angles psi.

    Both ends of each segment (or each interior node) at least ``clearance`` on the side ``e``
    points to, the obstacle on the other: ``e . P <= d`` for all its points, that is ``d >= e . o + r``
    for each point ``o`` of its rounded hull ``obstacle = (points, r)`` (its support terms,
    :func:`deltacourse.planning.hull_support_terms`).
    """
    points, radius = obstacle
    a = ca.vertcat(ca.cos(phi), ca.sin(phi))  # 2 x n_lines
    ends = (Q[:2, :-1], Q[:2, 1:]) if avoid == "segments" else (Q[:2, 1:-1],)
    margins = [ca.sum1(a * e) - d - clearance for e in ends]
    margins += [d - term for term in hull_support_terms(a[0, :], a[1, :], points, radius)]
    k = phi.shape[1]
    return [(ca.vec(m / _MARGIN_SCALE), np.zeros(k), np.full(k, np.inf)) for m in margins]


def _step_ratio(H, step_ratio: float) -> list[tuple]:
    """``mean(h) / step_ratio <= h_k <= step_ratio * mean(h)`` (linear), in units of 0.01 s."""
    n = H.shape[1]
    h = H / _H_REF
    mean = ca.sum2(h) / n
    return [
        (ca.vec(h - mean / step_ratio), np.zeros(n), np.full(n, np.inf)),
        (ca.vec(step_ratio * mean - h), np.zeros(n), np.full(n, np.inf)),
    ]


# ============================================================================ the cache of built programs
class _NLPCache:
    """Built programs by structure, the least recently used dropped beyond ``size`` (a build takes seconds)."""

    def __init__(self, size: int):
        self.size = size
        self._built: OrderedDict = OrderedDict()

    def get(self, key, build) -> tuple[SPPTONLP, bool]:
        """The program of ``key`` and whether it was built now (``build()``) rather than found."""
        if key in self._built:
            self._built.move_to_end(key)
            return self._built[key], False
        nlp = self._built[key] = build()
        if len(self._built) > self.size:
            self._built.popitem(last=False)
        return nlp, True

    def clear(self) -> None:
        self._built.clear()


_NLP_CACHE = _NLPCache(24)


def _cached_nlp(problem: SPPTOProblem, n: int) -> tuple[SPPTONLP, bool]:
    """The program of ``problem``'s structure on ``n`` intervals, and whether it was built now (False: from
    the cache).

    Options that cannot be hashed (e.g. a list value) build a new program every time.
    """
    args = (problem.robot, n, _structure(problem), problem.equal_steps, problem.step_ratio, problem.avoid)
    opts = options_key(problem.ipopt_options)
    if opts is None:
        return _build(*args, tuple(problem.ipopt_options.items())), True
    return _NLP_CACHE.get((*args, opts), lambda: _build(*args, opts))


# ============================================================================ solving
def _bounds_and_start(variables: Variables, problem: SPPTOProblem, guess: SPPTOGuess) -> tuple:
    """``x0, lbx, ubx``: the guess (with its separating lines) and the bounds, packed by block name.

    Nodes inside the workspace box, ``|tau| <= tau_max``, steps within ``h_bounds``, lines free; the
    guess is clipped to the bounds.
    """
    n, robot = guess.n, problem.robot
    ws = np.asarray(robot.workspace, dtype=float)
    tmax = float(robot.tau_max)
    phi, d = _init_lines(
        guess.points, problem.obstacles if problem.avoid != "none" else (), problem.clearance, problem.avoid
    )
    h = guess.h[:1] if problem.equal_steps else guess.h
    x0 = variables.pack({"p": guess.points[1:-1].T, "tau": guess.tau.T, "h": h, "phi": phi, "d": d})
    lbx = variables.pack(
        {"p": np.repeat(ws[:, :1], n - 1, axis=1), "tau": -tmax, "h": problem.h_bounds[0], "phi": -np.inf, "d": -np.inf}
    )
    ubx = variables.pack(
        {"p": np.repeat(ws[:, 1:], n - 1, axis=1), "tau": tmax, "h": problem.h_bounds[1], "phi": np.inf, "d": np.inf}
    )
    return np.clip(x0, lbx, ubx), lbx, ubx


@dataclass(frozen=True)
class _Run:
    """What one IPOPT call returned: the unknowns by block name (physical units) and its status."""

    values: dict
    status: str
    ok: bool
    iterations: int
    solve_time: float


def _run_ipopt(nlp: SPPTONLP, problem: SPPTOProblem, guess: SPPTOGuess) -> _Run:
    """Solve from ``guess``; an evaluation error IPOPT cannot recover from returns the guess, not converged."""
    x0, lbx, ubx = _bounds_and_start(nlp.variables, problem, guess)
    solver = nlp.warm_solver if guess.warm else nlp.solver
    t0 = time.perf_counter()
    try:
        res = call_solver(
            solver,
            x0=x0,
            lbx=lbx,
            ubx=ubx,
            lbg=nlp.lbg,
            ubg=nlp.ubg,
            p=_parameter_values(problem),
        )
        xs = np.array(res["x"]).ravel()
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        ok, iters = bool(stats.get("success", False)), int(stats.get("iter_count", -1))
    except RuntimeError as exc:
        xs, status, ok, iters = x0, f"error: {exc}", False, -1
    return _Run(nlp.variables.unpack(xs), status, ok, iters, time.perf_counter() - t0)


def _motion(values: Mapping, problem: SPPTOProblem, n: int) -> tuple:
    """The unknowns by name as the motion: nodes ``(n+1, 3)`` with start and goal, torques ``(n, 3)``,
    steps ``(n,)``, separating lines ``(n_obstacles, n_lines, 3)`` as ``(n_x, n_y, d)``."""
    points = np.vstack([problem.start, values["p"].T, problem.goal])
    h = values["h"].ravel()
    h = np.full(n, h[0]) if problem.equal_steps else h
    phi, d = values["phi"], values["d"]
    lines = np.stack([np.cos(phi), np.sin(phi), d], axis=-1) if len(phi) else np.zeros((0, 0, 3))
    return points, values["tau"].T, h, lines
