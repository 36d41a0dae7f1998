"""Solve SPPTO: :func:`sppto` (one problem, one guess), :func:`refine` and :func:`continuation` (more intervals).

:func:`sppto` is four steps, each in its own module: check the arguments into an
:class:`~deltacourse.sppto.problem.SPPTOProblem` (:mod:`~deltacourse.sppto.problem`), make the guess
(:mod:`~deltacourse.sppto.guesses`), solve the NLP -- built once per problem structure and cached --
and read the solution (:mod:`~deltacourse.sppto.program`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

from .._checks import instance, shown
from ..robot import DeltaRobot
from .common import _check_n
from .guesses import _interpolate, _make_guess
from .problem import SPPTOGuess, SPPTOProblem, SPPTOSolution, _make_solution
from .program import _cached_nlp, _motion, _run_ipopt


def sppto(
    robot: DeltaRobot,
    start,
    goal,
    obstacles,
    n: int = 10,
    tau0: float | Sequence[float] | None = 20.0,
    h0: float | Sequence[float] | None = 0.25,
    path0=None,
    clearance: float = 0.0,
    weight_length: float = 1.0,
    weight_time: float = 1.0,
    equal_steps: bool = False,
    ipopt_options: Mapping | None = None,
    warm_start=None,
    h_bounds: tuple = (1e-4, 1.0),
    step_ratio: float | None = 2.0,
    avoid: str = "segments",
    side: str = "left",
    label: str = "",
) -> SPPTOSolution:
    """Plan and time a rest-to-rest motion around obstacles in one DMOC problem (thesis ch. 6, its (6.6)-(6.19)).

    Unknowns (the thesis' (6.18)): the interior nodes ``P_1 .. P_{n-1}``, the torques ``u_k`` of the intervals, the
    time steps ``h_k`` (one common ``h`` with ``equal_steps``) and one separating line per segment and
    obstacle. Constraints: forced DEL equations with the Cartesian Lagrangian and the forces
    ``(h_k/2)(d theta/dP)^T(Pbar_k) u_k`` (the thesis' (6.8)), boundary conditions for rest (the thesis' (6.9)-(6.12)),
    ``|u| <= tau_max`` (the thesis' (6.7)), the workspace box, obstacle avoidance on every segment (6.5), thesis
    (6.13)-(6.14).
    Objective (6.4): ``weight_length * length + weight_time * time``. The formulation is explained in
    :mod:`deltacourse.sppto`, the unknowns and their scaling in :mod:`deltacourse.sppto.program`.

    Parameters
    ----------
    robot : DeltaRobot
    start, goal : array_like (3,)
        Plate positions at rest, m.
    obstacles : Rectangle, Circle, Polygon or a sequence of them
        2-D obstacles in the plate's plane (extruded in ``z``).
    n : int
        Number of intervals (the thesis uses ``n = 10``), ``n >= 2``.
    tau0 : float or (3,), optional
        Initial torque on every joint (or per joint) and interval, N m (Tables 6.1, 6.4). ``None``:
        torques that fit the guessed motion (discrete inverse dynamics).
    h0 : float or (n,), optional
        Initial time step(s), s. ``None``: from a phase-plane timing of the path guess.
    path0 : array_like (m, 3) or (m, 2), optional
        Path guess: ``n + 1`` nodes, or any polyline (resampled with :func:`resample_polyline`; a 2-D
        one gets ``z`` interpolated from start to goal). Default :func:`initial_path` on ``side``.
    clearance : float
        Minimum distance of the path from every obstacle, m.
    weight_length, weight_time : float
        Weights of (6.4); both 1 in the thesis.
    equal_steps : bool
        One common time step (the thesis' ``h``) instead of one per interval.
    ipopt_options : mapping, optional
        Overrides :data:`DEFAULT_SPPTO_IPOPT_OPTIONS` (e.g. ``{"max_iter": 50}``).
    warm_start : SPPTOSolution or mapping with ``points``, ``tau``, ``h``, optional
        A complete guess (it takes precedence over ``tau0``, ``h0``, ``path0``); its shapes must fit ``n``.
        IPOPT then starts its barrier parameter small (:data:`~deltacourse.sppto.program.WARM_MU_INIT`),
        since the guess is the solution of a nearby problem.
    h_bounds : (float, float)
        Bounds of every time step, s.
    step_ratio : float or None
        Free steps satisfy ``mean(h) / step_ratio <= h_k <= step_ratio * mean(h)`` (``None``: no such
        constraint; ignored with ``equal_steps``).
    avoid : {"segments", "nodes", "none"}
        Obstacle constraints on the segments (the default, exact), on the nodes only, or none.
    side : {"left", "right"}
        Side of the default path guess.
    label : str
        Stored with the guess (for multi-start tables).

    Returns
    -------
    SPPTOSolution
        ``converged=False`` with IPOPT's status when the solve fails; this function does not raise
        for that.

    Raises
    ------
    ValueError
        Wrong shapes, non-finite input, ``n < 2``, bad weights or bounds, start or goal outside the
        workspace box or inside an obstacle.
    UnreachableError
        Start or goal out of reach.
    """
    n = _check_n(n, 2)
    problem = SPPTOProblem.checked(
        robot,
        start,
        goal,
        obstacles,
        clearance=clearance,
        weight_length=weight_length,
        weight_time=weight_time,
        equal_steps=equal_steps,
        h_bounds=h_bounds,
        step_ratio=step_ratio,
        avoid=avoid,
        ipopt_options=ipopt_options,
    )
    guess = _make_guess(problem, n, tau0=tau0, h0=h0, path0=path0, warm_start=warm_start, side=side, label=label)
    return _solve(problem, guess)


def _solve(problem: SPPTOProblem, guess: SPPTOGuess) -> SPPTOSolution:
    """Solve the (cached) NLP of ``problem`` from ``guess`` and judge the result."""
    nlp, built = _cached_nlp(problem, guess.n)
    run = _run_ipopt(nlp, problem, guess)
    points, tau, h, lines = _motion(run.values, problem, guess.n)
    return _make_solution(
        problem,
        guess,
        points,
        tau,
        h,
        lines,
        run.status,
        run.ok,
        run.iterations,
        run.solve_time,
        nlp.build_time if built else 0.0,
    )


# ============================================================================ continuation in n
def refine(solution: SPPTOSolution, n_new: int, **kwargs) -> SPPTOSolution:
    """Continuation in ``n``: re-solve the same problem on ``n_new`` intervals, warm-started by ``solution``.

    The new nodes are placed on the old polyline at fractional node indices ``k n / n_new`` (so the
    path keeps its clearance), the new time steps follow the old node times, each new interval takes
    the torque of the old interval containing its midpoint.

    Parameters
    ----------
    solution : SPPTOSolution
    n_new : int
        The finer number of intervals (any ``n_new >= 2``; ``2 n`` is the usual step).
    **kwargs
        Guess options of :func:`sppto` (``label``; ``tau0``, ``h0``, ``path0``, ``side`` are
        overridden by the warm start); the problem itself, IPOPT's options included, is the solution's.
    """
    instance(solution, "solution", SPPTOSolution, "an SPPTOSolution (of sppto)")
    n_new = _check_n(n_new, 2, "n_new")
    guess = _make_guess(solution.problem, n_new, warm_start=_interpolate(solution, n_new), **kwargs)
    return _solve(solution.problem, guess)


def continuation(
    robot: DeltaRobot, start, goal, obstacles, ns: Sequence[int] = (10, 20, 40), **kwargs
) -> tuple[SPPTOSolution, ...]:
    """Solve on ``ns[0]`` intervals, then :func:`refine` to ``ns[1]``, ``ns[2]``, ...

    Each stage starts from the previous one (from the last converged one if a stage fails).

    Returns
    -------
    tuple of SPPTOSolution, one per entry of ``ns``.
    """
    if isinstance(ns, (str, bytes)) or not isinstance(ns, Iterable):
        raise ValueError(f"ns must be a sequence of numbers of intervals, e.g. (10, 20, 40), got {shown(ns)}")
    ns = [_check_n(k, 2, "every entry of ns") for k in ns]
    if not ns:
        raise ValueError("ns must not be empty")
    ipopt = kwargs.pop("ipopt_options", None)
    first = sppto(robot, start, goal, obstacles, n=ns[0], ipopt_options=ipopt, **kwargs)
    out = [first]
    base = first
    for k in ns[1:]:
        sol = refine(base, k)
        out.append(sol)
        if sol.converged or not base.converged:
            base = sol
    return tuple(out)
