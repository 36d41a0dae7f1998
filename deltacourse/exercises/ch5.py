"""Checks of chapter 5, trajectories: the VLC, a Bellman step, the double integrator, velocity caps, DMOC,
the feasible set of one interval.

The velocity limit curve is the package's (``_vlc_reference``), the feasible set of an interval is
decided by the package's torques (5.3), thesis (5.6) (:func:`deltacourse.path_dynamics.torques`), the
interval forces solve the package's DMOC conditions (:func:`deltacourse.dmoc.del_residuals`) interval by interval; the
bang-bang carriage, the Bellman step and the joint-velocity cap are closed forms the package has no
function for.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from ..dmoc import DiscreteMechanics, del_residuals, discrete_forces, discretize
from ..path_dynamics import acceleration_bounds, torques, vlc_squared
from .runner import (
    CheckResult,
    _as_float_array,
    _Case,
    _checked,
    _close,
    _compare_arrays,
    _compare_bool,
    _fmt,
    _run,
    _unpack_numbers,
    _unpack_pair,
    _wrong_entries,
)

__all__ = [
    "check_vlc_point",
    "check_bellman_step",
    "check_double_integrator",
    "check_joint_velocity_cap",
    "check_interval_forces",
    "check_interval_feasible_set",
]


def _vlc_reference(m, c, g, tau_max) -> float:
    """``sdot_max`` at one ``s`` (5.8), thesis (5.17): the package's velocity limit curve for one set of
    coefficients."""
    tm = np.broadcast_to(np.asarray(tau_max, dtype=float), (3,))
    x = vlc_squared(m, c, g, -tm, tm)
    return float(np.sqrt(x[0]))


@_checked
def check_vlc_point(vlc_point, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``vlc_point(m, c, g, tau_max) -> sdot_max``: the velocity limit curve at one ``s`` (5.8), thesis (5.17).

    ``m``, ``c``, ``g`` are the three coefficients of ``tau = m sddot + c sdot² + g`` (arrays of shape
    (3,), every ``m_i`` non-zero), ``tau_max`` the symmetric torque limit; the function returns the largest
    ``sdot`` in m/s at which some ``sddot`` keeps every torque within the limits. Hidden cases: 24 random
    coefficient sets with the signs and sizes of the Delta robot's. Relative tolerance 1e-6.

    Examples
    --------
    >>> from deltacourse.trajectory import acceleration_bounds
    >>> from scipy.optimize import brentq
    >>> def by_bisection(m, c, g, tau_max):        # where the bounds L and U meet
    ...     gap = lambda v: np.subtract(*acceleration_bounds([m], [c], [g], [v], -tau_max, tau_max)[::-1])[0]
    ...     return brentq(gap, 0.0, 1e3, xtol=1e-12)
    >>> print(check_vlc_point(by_bisection))          # doctest: +ELLIPSIS
    Check passed: by_bisection agrees with the reference on all 24 hidden cases ...
    >>> print(check_vlc_point(lambda m, c, g, tau_max: by_bisection(m, c, g, tau_max) ** 2))
    ... # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 24 of 24 hidden cases are wrong. The first: for input m = [...] kg m, c = [...] kg,
    g = [...] N m, tau_max = ... N m, expected sdot_max = ... m/s, got ... Hint: this is sdot_max²
    (x in the text); the check wants sdot_max in m/s.
    """
    rng = np.random.default_rng(seed + 7)
    cases = []
    while len(cases) < 24:
        m = np.round(rng.uniform(-0.1, 0.1, 3), 5)
        if np.min(np.abs(m)) < 0.005:
            continue
        c = np.round(rng.uniform(-1.2, 1.2, 3), 5)
        tau = round(float(rng.uniform(8.0, 40.0)), 1)
        g = np.round(rng.uniform(-0.15, 0.15, 3) * tau, 4)
        ref = _vlc_reference(m, c, g, tau)
        if not (np.isfinite(ref) and ref > 0):
            continue
        label = f"m = {_fmt(m)} kg m, c = {_fmt(c)} kg, g = {_fmt(g)} N m, tau_max = {tau!r} N m"
        cases.append(_Case((m, c, g, tau), label, ref))

    def no_swap(m, c, g, tau):  # the mistake of ignoring the sign of m_i
        b = -c / m
        au, al = (tau - g) / m, (-tau - g) / m
        caps = [(au[j] - al[i]) / (b[i] - b[j]) for i in range(3) for j in range(3) if i != j and b[i] > b[j]]
        caps = [x for x in caps if x > 0]
        return math.sqrt(min(caps)) if caps else math.inf

    def compare(got, case):
        e = case.expected
        m, c, g, tau = case.args
        return _compare_arrays(
            got,
            np.array(e),
            name="sdot_max",
            unit="m/s",
            atol=0.0,
            rtol=1e-6,
            hints=(
                lambda a: (
                    "this is sdot_max² (x in the text); the check wants sdot_max in m/s." if _close(a, e**2) else None
                ),
                lambda a: (
                    "for a joint with m_i < 0 the two bounds change places: (tau_max - g_i)/m_i is then the lower one."
                    if _close(a, no_swap(m, c, g, tau))
                    else None
                ),
            ),
        )

    return _run(
        vlc_point,
        cases,
        compare,
        what="24 random coefficient sets with mixed signs; relative tolerance 1e-6",
        raise_on_failure=raise_on_failure,
        references=(_vlc_reference, vlc_squared),
    )


@_checked
def check_bellman_step(bellman_step, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``bellman_step(cost_next, stage) -> (cost_here, best_next)``: one stage of (5.15), thesis (5.31).

    ``stage[a, b]`` is the cost of going from velocity index ``a`` at node ``k`` to index ``b`` at node
    ``k + 1`` (``inf``: inadmissible), ``cost_next[b]`` the cost-to-go at node ``k + 1``. The function
    returns the cost-to-go at node ``k`` for every ``a`` and the index of a best successor. Hidden cases:
    6 random stages of 3 to 40 velocities with many inadmissible transitions. Costs must agree to 1e-12
    relative; where the cost-to-go is finite, ``best_next[a]`` must attain it.

    Examples
    --------
    >>> def step(cost_next, stage):
    ...     total = stage + cost_next[None, :]
    ...     best = np.argmin(total, axis=1)
    ...     return total[np.arange(len(cost_next)), best], best
    >>> print(check_bellman_step(step))                 # doctest: +ELLIPSIS
    Check passed: step agrees with the reference on all 6 hidden cases ...
    >>> def forgetful(cost_next, stage):                # forgets the cost-to-go of the successors
    ...     best = np.argmin(stage, axis=1)
    ...     return stage[np.arange(len(cost_next)), best], best
    >>> print(check_bellman_step(forgetful))            # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... hidden cases are wrong. The first: for input cost_next = [...], stage = [...],
    at velocity index a = ...: expected cost_here[a] = ..., got ...
    """
    rng = np.random.default_rng(seed + 8)
    cases = []
    for n_v in (3, 5, 8, 12, 25, 40):
        stage = np.round(rng.uniform(0.001, 0.02, (n_v, n_v)), 5)
        stage[rng.random((n_v, n_v)) < 0.4] = np.inf
        cost = np.round(rng.uniform(0.0, 0.2, n_v), 5)
        cost[rng.random(n_v) < 0.3] = np.inf
        cost[rng.integers(n_v)] = round(float(rng.uniform(0.0, 0.2)), 5)
        total = stage + cost[None, :]
        ref = total.min(axis=1)
        label = (
            f"cost_next = {_fmt(cost)}, stage = {_fmt(stage)}"
            if n_v <= 8
            else f"a random stage of {n_v} x {n_v} transitions (cost_next = {_fmt(cost)})"
        )
        cases.append(_Case((cost, stage), label, ref, extra=total))

    def compare(got, case):
        e, total = case.expected, case.extra
        n_v = len(e)
        pair, problem = _unpack_pair(got, "(cost_here, best_next)")
        if pair is None:
            return problem
        cost_here, best = pair
        a, why = _as_float_array(cost_here, (n_v,))
        if a is None:
            return f"cost_here: expected {_fmt(e)}, {why}."
        with np.errstate(invalid="ignore"):
            bad = ~((a == e) | (np.abs(a - e) <= 1e-12 * np.abs(e)))
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            return (
                f"at velocity index a = {k}: expected cost_here[a] = {_fmt(e[k])}, got {_fmt(a[k])} "
                f"({int(bad.sum())} of {n_v} entries differ)."
            )
        p, why = _as_float_array(best, (n_v,))
        if p is None:
            return f"best_next: expected {n_v} successor indices, {why}."
        for k in np.flatnonzero(np.isfinite(e)):
            j = p[k]
            valid = bool(np.isfinite(j)) and j == round(j) and 0 <= j < n_v
            if not valid or not abs(total[k, int(j)] - e[k]) <= 1e-12 * abs(e[k]):
                worth = total[k, int(j)] if valid else float("nan")
                return (
                    f"at velocity index a = {k}: expected best_next[a] = {int(np.argmin(total[k]))}, "
                    f"where stage[a, b] + cost_next[b] takes its minimum {_fmt(e[k])}, got {_fmt(j)}, "
                    f"where it is {_fmt(worth)}: that is not a best successor."
                )
        return None

    return _run(
        bellman_step,
        cases,
        compare,
        what="6 random stages of 3 to 40 velocities with inadmissible transitions; costs to 1e-12",
        raise_on_failure=raise_on_failure,
    )


def _rest_to_rest_reference(mass, distance, f_acc, f_brake) -> np.ndarray:
    U, B = f_acc / mass, f_brake / mass
    s_switch = B * distance / (U + B)
    v_peak = math.sqrt(2 * U * s_switch)
    return np.array([v_peak / U + v_peak / B, s_switch, v_peak])


@_checked
def check_double_integrator(rest_to_rest, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``rest_to_rest(mass, distance, f_acc, f_brake) -> (T, s_switch, v_peak)``.

    A carriage of ``mass`` (kg) moves ``distance`` (m) from rest to rest; it can push with at most
    ``f_acc`` and brake with at most ``f_brake`` (N). The function returns the minimum time (s), the
    position of the switching point (m) and the peak speed (m/s). Hidden cases: the example of the text
    (2 kg, 0.5 m, 10 N both ways) and 11 random carriages, most of them with different push and brake.
    Relative tolerance 1e-9.

    Examples
    --------
    >>> def bang_bang(mass, distance, f_acc, f_brake):
    ...     U, B = f_acc / mass, f_brake / mass
    ...     s = B * distance / (U + B)
    ...     v = np.sqrt(2 * U * s)
    ...     return v / U + v / B, s, v
    >>> print(check_double_integrator(bang_bang))       # doctest: +ELLIPSIS
    Check passed: bang_bang agrees with the reference on all 12 hidden cases ...
    >>> def symmetric(mass, distance, f_acc, f_brake):    # ignores the brake force
    ...     return bang_bang(mass, distance, f_acc, f_acc)
    >>> print(check_double_integrator(symmetric))       # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 10 of 12 hidden cases are wrong. The first: for input mass = ... kg, distance = ... m,
    f_acc = ... N, f_brake = ... N, T and s_switch and v_peak are wrong: expected (T, s_switch, v_peak) =
    (...), got (...) ...
    """
    rng = np.random.default_rng(seed + 9)
    params = [(2.0, 0.5, 10.0, 10.0)]
    for i in range(11):
        fa = round(float(rng.uniform(2.0, 30.0)), 2)
        fb = fa if i == 0 else round(float(rng.uniform(2.0, 30.0)), 2)
        params.append((round(float(rng.uniform(0.5, 5.0)), 2), round(float(rng.uniform(0.1, 2.0)), 3), fa, fb))
    cases = [
        _Case(
            p,
            f"mass = {p[0]!r} kg, distance = {p[1]!r} m, f_acc = {p[2]!r} N, f_brake = {p[3]!r} N",
            _rest_to_rest_reference(*p),
        )
        for p in params
    ]

    def compare(got, case):
        e = case.expected
        a, problem = _unpack_numbers(got, 3, "the tuple (T, s_switch, v_peak)", "three numbers (T, s_switch, v_peak)")
        if a is None:
            return problem
        bad = ~(np.abs(a - e) <= 1e-9 * np.abs(e))
        if not bad.any():
            return None
        text = _wrong_entries(
            ("T", "s_switch", "v_peak"),
            bad,
            f"(T, s_switch, v_peak) = {_fmt(tuple(e))} (s, m, m/s)",
            f"{_fmt(tuple(a))} (relative tolerance 1e-9).",
        )
        if bad[1] and abs(a[1] - case.args[1] / 2) < 1e-9:
            text += " Hint: the switching point lies in the middle only if pushing and braking are equally strong."
        return text

    return _run(
        rest_to_rest,
        cases,
        compare,
        what="the example of the text and 11 random carriages; relative tolerance 1e-9",
        raise_on_failure=raise_on_failure,
        references=(_rest_to_rest_reference,),
    )


@_checked
def check_joint_velocity_cap(velocity_cap, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``velocity_cap(dq, qdot_max) -> sdot_cap``: the VLC of joint-velocity limits.

    ``dq`` is ``f'(s)`` at ``n`` points, shape ``(n, 3)`` in rad/m; ``qdot_max`` the limit of
    ``|qdot_i|`` in rad/s, a number or one per joint. The function returns, for every point, the largest
    ``sdot`` (m/s) with ``|f_i' sdot| <= qdot_max_i`` for all joints (``inf`` where ``f' = 0``).
    Hidden cases: 6 random sets of derivatives (with zeros) and limits. Relative tolerance 1e-12.

    Examples
    --------
    >>> def cap(dq, qdot_max):
    ...     with np.errstate(divide="ignore"):
    ...         return np.min(np.asarray(qdot_max) / np.abs(dq), axis=1)
    >>> print(check_joint_velocity_cap(cap))            # doctest: +ELLIPSIS
    Check passed: cap agrees with the reference on all 6 hidden cases ...
    >>> def loosest(dq, qdot_max):                        # the loosest joint instead of the tightest
    ...     with np.errstate(divide="ignore"):
    ...         return np.max(np.asarray(qdot_max) / np.abs(dq), axis=1)
    >>> print(check_joint_velocity_cap(loosest))        # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 6 of 6 hidden cases are wrong. The first: for input dq = [...] rad/m, qdot_max = ... rad/s,
    expected sdot_cap = [...] m/s, got [...] ...
    """
    rng = np.random.default_rng(seed + 10)
    cases = []
    for i in range(6):
        n = int(rng.integers(3, 9))
        dq = np.round(rng.uniform(-12.0, 12.0, (n, 3)), 3)
        dq[rng.random((n, 3)) < 0.15] = 0.0
        if i == 2:
            dq[0] = 0.0
        qd = round(float(rng.uniform(10, 40)), 1) if i % 2 == 0 else np.round(rng.uniform(10, 40, 3), 1)
        with np.errstate(divide="ignore"):
            ref = np.min(np.asarray(qd) / np.abs(dq), axis=1)
        cases.append(_Case((dq, qd), f"dq = {_fmt(dq)} rad/m, qdot_max = {_fmt(qd)} rad/s", ref))

    def compare(got, case):
        e = case.expected
        dq, qd = case.args
        return _compare_arrays(
            got,
            e,
            name="sdot_cap",
            unit="m/s",
            atol=0.0,
            rtol=1e-12,
            hints=(lambda a: "some caps are negative: the limit is on |qdot_i|." if np.any(a < 0) else None,),
        )

    return _run(
        velocity_cap,
        cases,
        compare,
        what="6 random sets of path derivatives with zeros and limits; relative tolerance 1e-12",
        raise_on_failure=raise_on_failure,
    )


@lru_cache(maxsize=16)
def _carriage(mass: float) -> DiscreteMechanics:
    """The discrete mechanics of a carriage, ``L = m qdot² / 2`` with ``m = mass`` kg (one per mass)."""
    return discretize(lambda q, qdot: 0.5 * mass * qdot[0] ** 2, 1)


def _interval_forces_reference(mass: float, q: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, float]:
    """Interval forces from the start condition and the DEL equations, and the end condition's residual.

    The conditions are the package's, :func:`deltacourse.dmoc.del_residuals`: row 0 the start (5.27), thesis (5.57),
    row ``k`` the DEL equation (5.22) at node ``k``, the last row the end (5.27). Without forces they
    leave the residuals ``free``; the forces (5.21) of the controls add ``F^+_{k-1} + F^-_k`` at node
    ``k``, so that node ``k``'s condition, solved for ``u_k``, gives the forces one after the other.
    """
    carriage = _carriage(float(mass))
    free = del_residuals(carriage, q, np.zeros(len(h)), h)[:, 0]
    f_minus, f_plus = discrete_forces(1.0, np.asarray(h, dtype=float))  # the forces of a unit control
    u = np.empty(len(h))
    u[0] = -free[0] / f_minus[0]  # (5.27): free_0 + F^-_0 u_0 = 0
    for k in range(1, len(h)):  # (5.22): free_k + F^+_{k-1} u_{k-1} + F^-_k u_k = 0
        u[k] = -(free[k] + f_plus[k - 1] * u[k - 1]) / f_minus[k]
    return u, float(del_residuals(carriage, q, u, h)[-1, 0])  # (5.27) with rest at the end


@_checked
def check_interval_forces(interval_forces, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``interval_forces(mass, q, h) -> (u, end_residual)``: DMOC's forces on fixed nodes.

    A carriage ``L = m qdot^2 / 2`` passes the fixed nodes ``q`` (``n + 1`` positions in m) with the
    time steps ``h`` (``n``, in s), starting at rest. The function returns the force ``u_k`` (N) of
    every interval that satisfies the start condition (5.27), thesis (5.57) and the forced DEL equations (5.22) with
    the thesis' discrete forces ``F^-_k = F^+_k = (h_k / 2) u_k`` (5.21), computed interval by interval
    from the start, and the residual of the end condition (5.27) for rest at the end,
    ``m (q_n - q_{n-1}) / h_{n-1} + (h_{n-1} / 2) u_{n-1}`` in N s (zero when the steps fit the nodes).
    Hidden cases: 8 random carriages, nodes and steps (3 to 12 intervals). Relative tolerance 1e-9
    (of the largest force; the residual of the largest impulse).

    Examples
    --------
    >>> def forces(mass, q, h):
    ...     v = np.diff(q) / h
    ...     u = [2 * mass * v[0] / h[0]]
    ...     for k in range(1, len(h)):
    ...         u.append((2 * mass * (v[k] - v[k - 1]) - h[k - 1] * u[-1]) / h[k])
    ...     return np.array(u), mass * v[-1] + h[-1] * u[-1] / 2
    >>> print(check_interval_forces(forces))             # doctest: +ELLIPSIS
    Check passed: forces agrees with the reference on all 8 hidden cases ...
    >>> def one_interval(mass, q, h):                     # each DEL equation given to one interval only
    ...     v = np.diff(q) / h
    ...     u = np.r_[2 * mass * v[0] / h[0], 2 * mass * np.diff(v) / h[1:]]
    ...     return u, mass * v[-1] + h[-1] * u[-1] / 2
    >>> print(check_interval_forces(one_interval))       # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 8 of 8 hidden cases are wrong. The first: for input mass = ... kg, q = [...] m, h = [...] s,
    expected u = [...] N, got [...] ...
    """
    rng = np.random.default_rng(seed + 12)
    cases = []
    for i in range(8):
        n = int(rng.integers(3, 13))
        mass = round(float(rng.uniform(0.5, 5.0)), 2)
        q = np.concatenate([[0.0], np.cumsum(np.round(rng.uniform(0.01, 0.1, n), 4))])
        if i == 3:  # a motion that turns back
            q[n // 2 + 1 :] = q[n // 2 + 1 :] - 2 * (q[n // 2 + 1 :] - q[n // 2])
        h = np.round(rng.uniform(0.02, 0.2, n), 4) if i % 2 else np.full(n, round(float(rng.uniform(0.02, 0.2)), 4))
        u, end = _interval_forces_reference(mass, q, h)
        cases.append(_Case((mass, q, h), f"mass = {mass!r} kg, q = {_fmt(q)} m, h = {_fmt(h)} s", (u, end)))

    def compare(got, case):
        u, end = case.expected
        mass, q, h = case.args
        pair, problem = _unpack_pair(got, "(u, end_residual)")
        if pair is None:
            return problem
        gu, gend = pair
        ref = _interval_forces_reference
        hints = (
            lambda a: (
                "each DEL equation holds the forces of *two* intervals, h_{k-1} u_{k-1} / 2 + h_k u_k / 2; "
                "solve it for u_k with u_{k-1} already known."
                if np.allclose(a[1:], 2 * mass * np.diff(np.diff(q) / h) / h[1:], rtol=1e-6)
                else None
            ),
            lambda a: (
                "the discrete forces are (h/2) u at each end of an interval, not h u."
                if np.allclose(a, ref(mass, q, h)[0] / 2, rtol=1e-6)
                else None
            ),
            lambda a: (
                "the start condition: the momentum at rest is zero, so (h_0 / 2) u_0 = m (q_1 - q_0) / h_0."
                if not np.isclose(a[0], u[0], rtol=1e-6)
                else None
            ),
        )
        problem = _compare_arrays(gu, u, name="u", unit="N", atol=0.0, rtol=1e-9, scale="max", hints=hints)
        if problem:
            return problem
        try:
            g = float(np.asarray(gend, dtype=float))
        except (TypeError, ValueError):
            return f"expected the end residual {_fmt(end)} N s, got {_fmt(gend)}."
        scale = float(np.max(np.abs(u * h)))
        if not abs(g - end) <= 1e-9 * scale:
            text = (
                f"expected end_residual = {_fmt(end)} N s, got {_fmt(g)} N s (tolerance 1e-9 of the largest impulse)."
            )
            if abs(g + end) <= 1e-9 * scale:
                text += (
                    " Hint: the sign: (5.58) reads -p_n + D2 L_d(q_{n-1}, q_n) + (h_{n-1} / 2) u_{n-1} with p_n = 0."
                )
            return text
        return None

    return _run(
        interval_forces,
        cases,
        compare,
        what="8 random carriages, nodes and steps; relative tolerance 1e-9",
        raise_on_failure=raise_on_failure,
        references=(_interval_forces_reference, del_residuals),
    )


def _interval_torques(m, c, g, ds, b) -> np.ndarray:
    """The torques (5.3), thesis (5.6) at both ends of an interval with ``b = (sdot_k², sdot_{k+1}²)``, shape (2, 3).

    The pseudo-acceleration is the interval's constant ``a = (b_{k+1} - b_k) / (2 Δs)`` (5.11).
    """
    b = np.asarray(b, dtype=float)
    a = (b[1] - b[0]) / (2.0 * ds)
    return torques(m, c, g, np.sqrt(np.maximum(b, 0.0)), a)


def _feasible_reference(m, c, g, ds, tau_max, b) -> tuple[bool, str]:
    """Is ``b`` in the feasible set of the interval, and why (in words)."""
    if min(b) < 0:
        return False, "b_{k+1} = sdot_{k+1}² cannot be negative" if b[1] < 0 else "b_k cannot be negative"
    tau = _interval_torques(m, c, g, ds, b)
    end, joint = np.unravel_index(int(np.argmax(np.abs(tau))), tau.shape)
    where = ("start", "end")[end]
    if np.abs(tau[end, joint]) > tau_max:
        return False, f"joint {joint + 1} needs {tau[end, joint]:.4f} N m at the {where} of the interval"
    return True, f"all six torques are within the limits, the largest {tau[end, joint]:.4f} N m"


def _feasible_cases(seed: int) -> list:
    """Random intervals and points (b_k, b_{k+1}), none closer to the boundary than 1e-4 of the limit."""
    rng = np.random.default_rng(seed + 13)
    cases = []
    while len(cases) < 40:
        tau = round(float(rng.uniform(8.0, 40.0)), 1)
        m0 = rng.uniform(-0.1, 0.1, 3)
        m = np.round(np.stack([m0, m0 + rng.uniform(-0.03, 0.03, 3)]), 5)
        c0 = rng.uniform(-1.2, 1.2, 3)
        c = np.round(np.stack([c0, c0 + rng.uniform(-0.3, 0.3, 3)]), 5)
        g0 = rng.uniform(-0.15, 0.15, 3) * tau
        g = np.round(np.stack([g0, g0 + rng.uniform(-0.02, 0.02, 3) * tau]), 4)
        ds = round(float(rng.uniform(0.002, 0.02)), 4)
        top = float(np.min(vlc_squared(m, c, g, -tau, tau)))
        if not (np.isfinite(top) and top > 0):
            continue
        bk = float(rng.uniform(0.0, 1.1 * min(top, 400.0)))
        lo, hi = (float(x[0]) for x in acceleration_bounds(m[:1], c[:1], g[:1], math.sqrt(bk), -tau, tau))
        if len(cases) % 10 == 9 or not lo < hi:  # a negative b_{k+1}, or a start above the VLC
            b1 = -float(rng.uniform(0.01, 0.2)) * top if len(cases) % 10 == 9 else bk
        else:  # an acceleration around the start's admissible range
            b1 = bk + 2 * ds * float(rng.uniform(lo - 0.3 * (hi - lo), hi + 0.3 * (hi - lo)))
        b = (round(bk, 4), round(b1, 4))
        if b[1] >= 0:
            margin = np.min(np.abs(np.abs(_interval_torques(m, c, g, ds, b)) - tau))
            if margin < 1e-4 * tau:
                continue
        ok, why = _feasible_reference(m, c, g, ds, tau, b)
        label = (
            f"m = {_fmt(m)} kg m, c = {_fmt(c)} kg, g = {_fmt(g)} N m (rows: start and end of the interval), "
            f"ds = {ds!r} m, tau_max = {tau!r} N m, b = {_fmt(b)} m²/s²"
        )
        cases.append(_Case((m, c, g, ds, tau, b), label, ok, extra=why))
    return cases


@_checked
def check_interval_feasible_set(interval_feasible, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``interval_feasible(m, c, g, ds, tau_max, b) -> bool``: is ``b`` in the interval's feasible set?

    One interval of the path, of length ``ds`` (m), with the coefficients ``m``, ``c``, ``g`` of
    ``tau = m sddot + c sdot² + g`` (5.3), thesis (5.6) at its two ends (arrays of shape (2, 3): row 0 the start,
    row 1 the end), a symmetric torque limit ``tau_max`` (N m) and a point ``b = (b_k, b_{k+1})`` of
    squared pseudo-velocities (m²/s²). The function returns True if the point is feasible: both
    ``b`` non-negative and, with the interval's constant ``a = (b_{k+1} - b_k) / (2 ds)`` (5.11), all
    six torques ``m a + c b + g`` (three joints, two ends) within ``[-tau_max, tau_max]``. Hidden
    cases: 40 random intervals and points, none within 1e-4 of the limit from the boundary; the
    answers must agree exactly.

    Examples
    --------
    >>> def feasible(m, c, g, ds, tau_max, b):
    ...     a = (b[1] - b[0]) / (2 * ds)
    ...     tau = m * a + c * np.array(b)[:, None] + g
    ...     return bool(min(b) >= 0 and np.all(np.abs(tau) <= tau_max))
    >>> print(check_interval_feasible_set(feasible))     # doctest: +ELLIPSIS
    Check passed: feasible agrees with the reference on all 40 hidden cases ...
    >>> def start_only(m, c, g, ds, tau_max, b):          # looks at the start of the interval only
    ...     a = (b[1] - b[0]) / (2 * ds)
    ...     return bool(min(b) >= 0 and np.all(np.abs(m[0] * a + c[0] * b[0] + g[0]) <= tau_max))
    >>> print(check_interval_feasible_set(start_only))   # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... hidden cases are wrong. The first: for input m = [...] kg m, ..., expected False
    (joint ... needs ... N m at the end of the interval), got True. Hint: ...
    """

    def compare(got, case):
        m, c, g, ds, tau, b = case.args
        start = _interval_torques(m, c, g, ds, b)[0]
        no_two = _interval_torques(m, c, g, ds / 2, b)
        hints = (
            lambda: (
                "the limits hold at *both* ends of the interval: the end has its own m, c, g and b_{k+1}."
                if min(b) >= 0 and bool(np.all(np.abs(start) <= tau)) != case.expected
                else None
            ),
            lambda: (
                "the acceleration of the interval is (b_{k+1} - b_k) / (2 ds): d(sdot²)/ds = 2 sddot."
                if min(b) >= 0 and bool(np.all(np.abs(no_two) <= tau)) != case.expected
                else None
            ),
            lambda: "b = sdot² is never negative: such a point is not feasible." if min(b) < 0 else None,
        )
        return _compare_bool(got, case.expected, case.extra, hints)

    return _run(
        interval_feasible,
        _feasible_cases(seed),
        compare,
        what="40 random intervals and points (b_k, b_{k+1}); exact agreement",
        raise_on_failure=raise_on_failure,
        references=(_feasible_reference, _interval_torques),
    )
