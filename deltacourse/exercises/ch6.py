"""Checks of chapter 6, SPPTO: the generalized force, the size of the program, separating lines, the cost.

The generalized force is :func:`deltacourse.sppto.generalized_force`; the counts of unknowns and
constraints, the line constraints (6.5), thesis (6.13)-(6.14) and the objective (6.4) are small closed forms
that the tests compare with the program :func:`deltacourse.sppto.sppto` builds and solves.
"""

from __future__ import annotations

import math

import numpy as np

from ..planning import Circle, Rectangle
from ..sppto import generalized_force as _generalized_force
from .runner import (
    CheckResult,
    _Case,
    _checked,
    _close,
    _compare_arrays,
    _compare_bool,
    _fmt,
    _random_obstacles,
    _robot_label,
    _run,
    _states,
    _unpack_numbers,
    _wrong_entries,
)

__all__ = ["check_generalized_force", "check_unknown_count", "check_separating_line", "check_path_cost"]


@_checked
def check_generalized_force(generalized_force, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``generalized_force(robot, p, tau) -> F`` (3,): the torques as a force on the plate (6.3), thesis (6.17).

    In the plate coordinates of SPPTO the joint torques ``tau`` (N m) act as the generalized force
    ``F = (d theta / dP)^T tau = J^{-T} tau`` in N, where ``J = robot.jacobian(theta)`` at
    ``theta = robot.ik(p)`` (``Pdot = J thetadot``). The reference is
    :func:`deltacourse.sppto.generalized_force` with both end nodes at ``p``. Hidden cases: random
    reachable points of the D4-500 and of another robot with random torques within ``tau_max``.
    Tolerance: every entry within 1e-6 of the largest entry of ``F``.

    Examples
    --------
    >>> def force(robot, p, tau):
    ...     return np.linalg.solve(robot.jacobian(robot.ik(p)).T, tau)
    >>> print(check_generalized_force(force))           # doctest: +ELLIPSIS
    Check passed: force agrees with the reference on all 16 hidden cases ...
    >>> def untransposed(robot, p, tau):                # J^{-1} tau instead of J^{-T} tau
    ...     return np.linalg.solve(robot.jacobian(robot.ik(p)), tau)
    >>> print(check_generalized_force(untransposed))    # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 16 of 16 hidden cases are wrong. The first: for input robot = the D4-500 (dc.DeltaRobot()),
    p = [...] m, tau = [...] N m, expected F = [...] N, got [...] (...). Hint: this is J^{-1} tau, without the
    transpose...
    """
    rng = np.random.default_rng(seed + 11)
    cases = []
    for rb, p, th in _states(seed + 11, n_default=8, n_other=8, masses=False):
        tau = np.round(rng.uniform(-rb.tau_max, rb.tau_max, 3), 3)
        label = f"{_robot_label(rb)}, p = {_fmt(p)} m, tau = {_fmt(tau)} N m"
        cases.append(_Case((rb, p, tau), label, _generalized_force(rb, p, p, tau), extra=rb.jacobian(th)))

    def compare(got, case):
        e, J = case.expected, case.extra
        tau = case.args[2]
        return _compare_arrays(
            got,
            e,
            name="F",
            unit="N",
            atol=0.0,
            rtol=1e-6,
            scale="max",
            hints=(
                lambda a: (
                    "this is J^{-1} tau, without the transpose: the virtual work tau . delta theta = "
                    "tau . J^{-1} delta P gives F = (J^{-1})^T tau = J^{-T} tau."
                    if _close(a, np.linalg.solve(J, tau), rtol=1e-5)
                    else None
                ),
                lambda a: (
                    "this is J^T tau: tau = J^T F maps a force on the plate to the torques; the check wants "
                    "the other direction, F = J^{-T} tau."
                    if _close(a, J.T @ tau, rtol=1e-5)
                    else None
                ),
                lambda a: (
                    "this is J tau; the torques act on the plate through the transposed inverse, F = J^{-T} tau."
                    if _close(a, J @ tau, rtol=1e-5)
                    else None
                ),
                lambda a: (
                    "the sign is wrong: F does the same virtual work as tau." if _close(a, -e, rtol=1e-5) else None
                ),
            ),
        )

    return _run(
        generalized_force,
        cases,
        compare,
        what="random reachable points of the D4-500 and of another robot with random torques; "
        "tolerance 1e-6 of the largest entry",
        raise_on_failure=raise_on_failure,
        references=(_generalized_force,),
    )


def _sppto_counts_reference(n: int, n_obstacles: int) -> tuple[int, int, int]:
    """(unknowns, equality constraints, separating-line inequalities) of the NLP of :func:`deltacourse.sppto.sppto`.

    With one time step per interval, one separating line per segment and rectangle (``avoid="segments"``):
    unknowns ``P_1 .. P_{n-1}``, ``u_k``, ``h_k``, ``(psi_kj, d_kj)``; equalities: the DEL equations at
    the interior nodes and the rest conditions at both ends; per line two inequalities for the segment's
    end nodes and four for the rectangle's corners.
    """
    unknowns = 3 * (n - 1) + 3 * n + n + 2 * n * n_obstacles
    return unknowns, 3 * (n + 1), (2 + 4) * n * n_obstacles


_COUNTS = ("unknowns", "equalities", "line inequalities")


@_checked
def check_unknown_count(unknown_count, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``unknown_count(n, n_obstacles) -> (unknowns, equalities, line_inequalities)`` of the SPPTO program.

    The program is the one :func:`deltacourse.sppto.sppto` builds with ``n`` intervals, ``n_obstacles``
    rectangles, one time step per interval and one separating line per segment and obstacle: the number
    of unknowns, of equality constraints, and of the inequality constraints of the separating lines.
    (Torque limits and the workspace box are bounds of the unknowns, not constraints; the bounds of the
    step ratios are not counted.) Hidden cases: the examples of the chapter and random ``n`` = 2-60 with
    0-4 obstacles. The three integers must agree exactly.

    Examples
    --------
    >>> def counts(n, n_obstacles):
    ...     return 7 * n - 3 + 2 * n * n_obstacles, 3 * (n + 1), 6 * n * n_obstacles
    >>> print(check_unknown_count(counts))               # doctest: +ELLIPSIS
    Check passed: counts agrees with the reference on all 12 hidden cases ...
    >>> def node_lines(n, n_obstacles):                   # one line per interior node, as in avoid="nodes"
    ...     return 7 * n - 3 + 2 * (n - 1) * n_obstacles, 3 * (n + 1), 5 * (n - 1) * n_obstacles
    >>> print(check_unknown_count(node_lines))           # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 9 of 12 hidden cases are wrong. The first: for input n = 10, n_obstacles = 1, the numbers of
    unknowns and line inequalities are wrong: expected (unknowns, equalities, line inequalities) = (87, 33, 60), got
    (85, 33, 45). Hint: one line per interior node is the node-only formulation, ...
    """
    rng = np.random.default_rng(seed + 12)
    pairs = [(10, 1), (10, 0), (20, 2), (40, 1), (3, 3)]
    while len(pairs) < 12:
        pair = (int(rng.integers(2, 61)), int(rng.integers(0, 5)))
        if pair not in pairs:
            pairs.append(pair)
    cases = [_Case((n, k), f"n = {n}, n_obstacles = {k}", _sppto_counts_reference(n, k)) for n, k in pairs]

    def hint(a, n, k):
        u, q, l = _sppto_counts_reference(n, k)
        clues = [
            (
                k > 0 and a[0] == u - 2 * k,
                "one line per interior node is the node-only formulation, which lets "
                "segments cut corners; here every segment has its own line, n per "
                "obstacle.",
            ),
            (
                a[0] == u + 6,
                "the start P_0 and the goal P_n are given, not unknowns: only the n - 1 interior nodes are.",
            ),
            (
                k > 0 and a[0] == u - 2 * n * k,
                "the separating lines are unknowns too: an angle phi and an offset b for every segment and obstacle.",
            ),
            (
                k > 0 and a[0] in (u + n * k, u - n * k),
                "a line e . P = d with e = (cos psi, sin psi) has two unknowns, psi and d.",
            ),
            (a[0] == u - n + 1, "every interval has its own time step h_k (one common h is the equal_steps variant)."),
            (
                a[1] in (3 * (n - 1), 3 * n),
                "besides the DEL equations at the n - 1 interior nodes, the rest "
                "conditions at both ends give three equations each.",
            ),
            (
                k > 0 and a[2] == 5 * (n - 1) * k,
                "one line per interior node is the node-only formulation; here every segment has its own line.",
            ),
            (
                k > 0 and a[2] in (4 * n * k, 5 * n * k),
                "each line has two inequalities for the end nodes of its "
                "segment (a node shared by two segments counts in both) "
                "and four for the rectangle's corners.",
            ),
            (
                k > 0 and a[2] == 2 * n * k,
                "the rectangle must lie on the other side of the line: one inequality for each of its four corners.",
            ),
        ]
        return next((text for ok, text in clues if ok), None)

    def compare(got, case):
        e = case.expected
        n, k = case.args
        counts = f"(unknowns, equalities, line inequalities) = {_fmt(e)}"
        a, problem = _unpack_numbers(got, 3, counts, f"three integers {counts}")
        if a is None:
            return problem
        bad = ~(a == np.asarray(e, dtype=float))
        if not bad.any():
            return None
        text = f"the number{'' if bad.sum() == 1 else 's'} of " + _wrong_entries(
            _COUNTS, bad, f"(unknowns, equalities, line inequalities) = {_fmt(e)}", f"{_fmt(tuple(a))}."
        )
        h = hint(a, n, k)
        return text + (f" Hint: {h}" if h else "")

    return _run(
        unknown_count,
        cases,
        compare,
        what="the chapter's examples and random n = 2 to 60 with 0 to 4 rectangles; exact agreement",
        raise_on_failure=raise_on_failure,
        references=(_sppto_counts_reference,),
    )


def _line_margins(a, b, segment, obstacle, clearance) -> tuple[float, float]:
    """(min a . P - b - delta over the segment's ends, b - max a . x over the obstacle); separated iff both >= 0."""
    a = np.asarray(a, dtype=float)
    near = float(np.min(np.asarray(segment, dtype=float) @ a)) - b - clearance
    return near, b - float(obstacle.support(a)[0])


def _separating_cases(seed: int) -> list[_Case]:
    rect = Rectangle((0.0, 0.0), (0.03125, 0.015625))  # binary fractions, so that "touching" is exact
    disc = Circle((-0.0625, 0.0), 0.03125)
    up, right, left, down = (0.0, 1.0), (1.0, 0.0), (-1.0, 0.0), (0.0, -1.0)
    horizontal = ((-0.0625, 0.046875), (0.0625, 0.046875))
    vertical = ((0.0625, -0.046875), (0.0625, 0.046875))
    special = [  # (a, b, segment, obstacle, clearance)
        (up, 0.015625, horizontal, rect, 0.03125),  # the segment exactly at the clearance, the edge on the line
        (up, 0.015625, horizontal, rect, 0.0),
        (up, 0.015625, ((-0.0625, 0.015625), (0.0625, 0.015625)), rect, 0.0),  # along the top edge: touching
        (right, 0.03125, vertical, rect, 0.03125),  # exactly at the clearance, to the right
        (left, -0.03125, vertical, rect, 0.0),  # the right line, but a points towards the rectangle
        (up, 0.0078125, horizontal, rect, 0.0),  # the line cuts the rectangle
        (up, 0.015625, ((-0.0625, 0.046875), (0.0625, 0.0078125)), rect, 0.0),  # one end on the wrong side
        (up, 0.015625, ((-0.0625, 0.0390625), (0.0625, 0.046875)), rect, 0.03125),  # closer than the clearance
        (right, -0.03125, ((0.0, -0.046875), (0.0, 0.046875)), disc, 0.03125),  # tangent to the disc, at c
        (right, -0.046875, ((0.0, -0.046875), (0.0, 0.046875)), disc, 0.0),  # the line cuts the disc
        (down, 0.0, ((-0.0625, -0.0625), (0.0625, -0.03125)), rect, 0.015625),  # the bottom edge on the line
        (left, 0.0, ((0.0625, 0.0), (0.0625, 0.03125)), disc, 0.0),  # the disc on the segment's side
    ]
    rng = np.random.default_rng(seed + 13)
    for obstacle in _random_obstacles(rng, 8, box=0.06):
        for _ in range(25):
            while True:
                phi = round(float(rng.uniform(-math.pi, math.pi)), 4)
                a = np.array([math.cos(phi), math.sin(phi)])
                b = round(float(obstacle.support(a)[0]) + float(rng.uniform(-0.006, 0.01)), 4)
                c = 0.0 if rng.random() < 0.3 else round(float(rng.uniform(0.0, 0.012)), 4)
                t = b + rng.uniform(-0.008, 0.03, 2)
                s = rng.uniform(-0.06, 0.06, 2)
                seg = np.round(t[:, None] * a + s[:, None] * np.array([-a[1], a[0]]), 4)
                if min(abs(m) for m in _line_margins(a, b, seg, obstacle, c)) > 1e-6:  # no near ties
                    break
            special.append((tuple(a.tolist()), b, tuple(map(tuple, seg.tolist())), obstacle, c))
    out = []
    for a, b, seg, obstacle, c in special:
        a_, seg_ = np.array(a, dtype=float), np.array(seg, dtype=float)
        near, side = _line_margins(a_, b, seg_, obstacle, c)
        flipped = _line_margins(-a_, -b, seg_, obstacle, c)
        label = (
            f"a = {_fmt(a_)}, b = {_fmt(b)} m, segment = {_fmt(seg_)} m, obstacle = {obstacle!r}, "
            f"clearance = {_fmt(c)} m"
        )
        out.append(
            _Case(
                (a_, float(b), seg_, obstacle, float(c)), label, near >= 0 and side >= 0, extra=(near, side, c, flipped)
            )
        )
    return out


@_checked
def check_separating_line(separates, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``separates(a, b, segment, obstacle, clearance) -> bool``: the line constraints of SPPTO (6.5), thesis
    (6.13)-(6.14).

    ``a`` is the unit normal ``n_kj`` (2,) and ``b`` the offset ``d_kj`` in m of the separating line
    ``n_kj . x = d_kj``, ``segment`` a (2, 2) array of the end points ``P, Q`` (rows), ``obstacle`` a
    :class:`~deltacourse.planning.Rectangle` or a :class:`~deltacourse.planning.Circle`, ``clearance``
    ``delta >= 0`` in m. True if the line ``a . x = b`` satisfies the constraints of
    :func:`deltacourse.sppto.sppto`: both end points at least ``delta`` on the side ``a`` points to,
    ``a . P - b >= delta`` and ``a . Q - b >= delta``, and the obstacle on the other side,
    ``a . v - b <= 0`` for every corner ``v`` or ``a . centre - b <= -r`` for a disc.
    Touching (equality) is allowed. Hidden cases: 12 tricky lines with exact ties and 200 random lines
    near 8 random rectangles and discs; the answers must agree exactly.

    Examples
    --------
    >>> def separates(a, b, segment, obstacle, clearance):
    ...     near = np.min(np.asarray(segment) @ a) - b
    ...     far = obstacle.support([a])[0] - b       # max of a . x over the obstacle
    ...     return bool(near >= clearance and far <= 0)
    >>> print(check_separating_line(separates))          # doctest: +ELLIPSIS
    Check passed: separates agrees with the reference on all 212 hidden cases ...
    >>> def strict(a, b, segment, obstacle, clearance):   # touching counted as a collision
    ...     return separates(a, b, segment, obstacle, clearance + 1e-12)
    >>> print(check_separating_line(strict))             # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... hidden cases are wrong. The first: for input a = [0, 1], b = 0.015625 m, segment =
    [[-0.0625, 0.046875], [0.0625, 0.046875]] m, obstacle = Rectangle(...), clearance = 0.03125 m,
    expected True (...), got False. Hint: touching is allowed...
    """

    def why(case) -> str:
        near, side, c, _ = case.extra
        if case.expected:
            notes = []
            if near == 0:
                notes.append("the nearer end lies exactly at the clearance" if c else "an end lies on the line")
            if side == 0:
                notes.append("the obstacle touches the line")
            return "the segment is on the side a points to, the obstacle on the other" + (
                f"; {' and '.join(notes)}" if notes else ""
            )
        reasons = []
        if near < 0:
            reasons.append(f"min(a . P, a . Q) - b = {_fmt(near + c)} m is less than the clearance")
        if side < 0:
            reasons.append(f"the obstacle reaches {_fmt(-side)} m across the line to the segment's side")
        return "; ".join(reasons)

    def compare(got, case):
        near, side, c, flipped = case.extra
        touching, wanted, obstacle = near == 0 or side == 0, case.expected, case.args[3]
        return _compare_bool(
            got,
            wanted,
            why(case),
            hints=(
                lambda: (
                    "touching is allowed: the constraints are a . P - b >= c and a . v - b <= 0, equality "
                    "included (as in chapter 4, a path may touch an obstacle)."
                    if wanted and touching
                    else None
                ),
                lambda: (
                    "the line separates, but a points towards the obstacle: the formulation wants the segment on "
                    "the side a points to (a . P - b >= c)."
                    if not wanted and min(flipped) >= 0
                    else None
                ),
                lambda: (
                    "the ends of the segment must keep the clearance c from the line: a . P - b >= c."
                    if not wanted and near < 0 <= near + c and side >= 0
                    else None
                ),
                lambda: (
                    "the disc reaches r beyond its centre towards the segment: a . centre - b <= -r."
                    if not wanted and side < 0 and hasattr(obstacle, "radius") and side + obstacle.radius >= 0
                    else None
                ),
            ),
        )

    return _run(
        separates,
        _separating_cases(seed),
        compare,
        what="12 tricky lines with exact ties and 200 random lines near rectangles and discs; exact agreement",
        raise_on_failure=raise_on_failure,
        references=(_line_margins,),
    )


def _path_cost_reference(points, h, weight_length, weight_time) -> float:
    p = np.asarray(points, dtype=float)
    n = len(p) - 1
    total_time = n * float(h) if np.ndim(h) == 0 else float(np.sum(h))
    return weight_length * float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) + weight_time * total_time


@_checked
def check_path_cost(path_cost, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``path_cost(points, h, weight_length, weight_time) -> J``: the objective (6.4), thesis (6.19).

    ``points`` are the ``n + 1`` nodes, an ``(n + 1, 3)`` array in m; ``h`` the ``n`` time steps in s,
    or one number, the common step of ``equal_steps=True``. ``J = weight_length * (length of the
    polyline through the nodes) + weight_time * (total time)``, as ``SPPTOSolution.cost``. Hidden cases:
    12 random polylines of 2 to 41 nodes (some not in one plane), with free and common steps and
    various weights. Relative tolerance 1e-9.

    Examples
    --------
    >>> def cost(points, h, weight_length=1.0, weight_time=1.0):
    ...     n = len(points) - 1
    ...     length = np.linalg.norm(np.diff(points, axis=0), axis=1).sum()
    ...     return weight_length * length + weight_time * (n * h if np.ndim(h) == 0 else np.sum(h))
    >>> print(check_path_cost(cost))                     # doctest: +ELLIPSIS
    Check passed: cost agrees with the reference on all 12 hidden cases ...
    >>> def one_step(points, h, weight_length=1.0, weight_time=1.0):   # a common h counted once
    ...     length = np.linalg.norm(np.diff(points, axis=0), axis=1).sum()
    ...     return weight_length * length + weight_time * np.sum(h)
    >>> print(check_path_cost(one_step))                 # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 5 of 12 hidden cases are wrong. The first: for input weight_length = 1, weight_time = 1,
    h = 0.0041 s, points = [...] m (11 nodes), expected J = 0.311444, got 0.274544 (...). Hint: h is one
    number here, the common step of all n intervals: the time is n h.
    """
    rng = np.random.default_rng(seed + 14)
    specs = [
        (10, False, 1.0, 1.0, False),
        (10, True, 1.0, 1.0, False),
        (1, False, 1.0, 1.0, True),
        (20, False, 0.0, 1.0, True),
        (40, True, 2.5, 1.0, True),
        (5, False, 1.0, 0.5, True),
    ]
    while len(specs) < 12:
        specs.append(
            (
                int(rng.integers(2, 41)),
                bool(rng.random() < 0.4),
                round(float(rng.uniform(0.1, 5)), 2),
                round(float(rng.uniform(0.2, 2)), 2),
                bool(rng.random() < 0.7),
            )
        )
    cases = []
    for n, common, w_len, w_time, lift in specs:
        start, goal = np.array([-0.08, -0.08, -0.34042]), np.array([0.08, 0.08, -0.34042])
        if lift:
            start, goal = (
                np.round(rng.uniform([-0.1, -0.1, -0.45], [0.1, 0.1, -0.3]), 5),
                np.round(rng.uniform([-0.1, -0.1, -0.45], [0.1, 0.1, -0.3]), 5),
            )
        s = np.linspace(0.0, 1.0, n + 1)[:, None]
        points = start + s * (goal - start)
        points[1:-1] += np.round(rng.normal(0.0, 0.01, (n - 1, 3)) * ([1.0, 1.0, 1.0] if lift else [1, 1, 0]), 5)
        points = np.round(points, 5)
        h = round(float(rng.uniform(0.002, 0.008)), 4) if common else np.round(rng.uniform(0.001, 0.01, n), 5)
        ref = _path_cost_reference(points, h, w_len, w_time)
        label = (
            f"weight_length = {_fmt(w_len)}, weight_time = {_fmt(w_time)}, h = {_fmt(h)} s, "
            f"points = {_fmt(points)} m ({n + 1} nodes)"
        )
        cases.append(_Case((points, h, w_len, w_time), label, ref))

    def compare(got, case):
        points, h, w_len, w_time = case.args
        d = np.diff(points, axis=0)
        length, straight = float(np.sum(np.linalg.norm(d, axis=1))), float(np.linalg.norm(points[-1] - points[0]))
        flat = float(np.sum(np.linalg.norm(d[:, :2], axis=1)))
        total = (len(points) - 1) * float(h) if np.ndim(h) == 0 else float(np.sum(h))
        hints = (
            lambda a: (
                "h is one number here, the common step of all n intervals: the time is n h."
                if np.ndim(h) == 0 and _close(a, w_len * length + w_time * float(h), rtol=1e-9)
                else None
            ),
            lambda a: (
                "this is the straight distance from start to goal; J takes the length of the polyline "
                "through all nodes."
                if _close(a, w_len * straight + w_time * total, rtol=1e-9)
                else None
            ),
            lambda a: (
                "this is the length of the path's projection onto the xy-plane; the nodes also move in z."
                if np.ptp(points[:, 2]) > 0 and _close(a, w_len * flat + w_time * total, rtol=1e-9)
                else None
            ),
            lambda a: (
                "the weights are swapped: weight_length multiplies the length, weight_time the time."
                if w_len != w_time and _close(a, w_time * length + w_len * total, rtol=1e-9)
                else None
            ),
        )
        return _compare_arrays(got, np.array(case.expected), name="J", unit="", atol=1e-15, rtol=1e-9, hints=hints)

    return _run(
        path_cost,
        cases,
        compare,
        what="12 random polylines with free and common steps and various weights; relative tolerance 1e-9",
        raise_on_failure=raise_on_failure,
        references=(_path_cost_reference,),
    )
