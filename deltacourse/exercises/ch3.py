"""Checks of chapter 3, dynamics: the gravity vector, the mass matrix and the energies ((3.6), (3.7)).

The references are :func:`deltacourse.dynamics.gravity_vector`, :func:`~deltacourse.dynamics.mass_matrix`
and :func:`~deltacourse.dynamics.energies` on hidden states of the D4-500 and of a robot with a payload.
"""

from __future__ import annotations

import numpy as np

from .. import dynamics as dyn
from .runner import (
    CheckResult,
    _Case,
    _checked,
    _close,
    _compare_arrays,
    _fmt,
    _robot_label,
    _run,
    _states,
    _unpack_numbers,
    _wrong_entries,
)

__all__ = ["check_gravity_vector", "check_mass_matrix", "check_energies"]


def _dyn_cases(seed: int, velocities: bool = False):
    rng = np.random.default_rng(seed + 100)
    out = []
    for rb, _, th in _states(seed + 3, n_default=8, n_other=8):
        th = np.round(th, 6)
        dth = np.round(rng.uniform(-10, 10, 3), 3) if velocities else None
        out.append((rb, th, dth))
    return out


@_checked
def check_gravity_vector(gravity_torques, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``gravity_torques(robot, theta) -> G`` (3,): the torques that hold the robot at rest (3.6).

    Hidden cases: random configurations of the D4-500 and of another robot with other masses, a
    payload and another split ``r``. Tolerance 1e-9 N m + 1e-9 relative.

    Examples
    --------
    >>> from deltacourse import dynamics as dyn
    >>> print(check_gravity_vector(dyn.gravity_vector))        # doctest: +ELLIPSIS
    Check passed: gravity_vector agrees with the reference on all 16 hidden cases ...
    >>> def arm_pushes_up(robot, theta):             # the arm's weight with the wrong sign
    ...     J = robot.jacobian(theta)
    ...     return robot.m_nt * robot.g * J[2] + robot.g * robot.r_gb * robot.m_arm * np.cos(theta)
    >>> print(check_gravity_vector(arm_pushes_up))   # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 16 of 16 hidden cases are wrong. The first: for input robot = the D4-500 (dc.DeltaRobot()),
    theta = [...] rad, expected G = [...] N m, got [...] (...). Hint: the arms' own weight has the
    wrong sign: ...
    """
    cases = []
    for rb, th, _ in _dyn_cases(seed):
        arm = rb.g * rb.r_gb * rb.m_arm * np.cos(th)
        cases.append(
            _Case((rb, th), f"{_robot_label(rb)}, theta = {_fmt(th)} rad", dyn.gravity_vector(rb, th), extra=arm)
        )

    def compare(got, case):
        e, arm = case.expected, case.extra
        return _compare_arrays(
            got,
            e,
            name="G",
            unit="N m",
            atol=1e-9,
            rtol=1e-9,
            hints=(
                lambda a: (
                    "the arms' own weight has the wrong sign: Gamma_Gb pulls each arm down (towards larger "
                    "theta), and G = -J^T F_g - Gamma_Gb."
                    if _close(a, e + 2 * arm)
                    else None
                ),
                lambda a: "G has the wrong sign overall: tau = G holds the robot at rest." if _close(a, -e) else None,
                lambda a: (
                    "only the arms' part is right: the plate's weight acts through J^T, -J^T F_g = m_nt g (row 3 of J)."
                    if _close(a, -arm)
                    else None
                ),
            ),
        )

    return _run(
        gravity_torques,
        cases,
        compare,
        what="random configurations of the D4-500 and of a robot with a payload; tolerance 1e-9 N m + 1e-9 relative",
        raise_on_failure=raise_on_failure,
        references=(dyn.gravity_vector, dyn.inverse_dynamics, dyn.inverse_dynamics_lagrangian),
    )


@_checked
def check_mass_matrix(mass_matrix, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``mass_matrix(robot, theta) -> M`` (3 x 3), ``M = I_b 1 + m_nt J^T J`` (3.6).

    Hidden cases: random configurations of the D4-500 and of another robot with other masses.
    Tolerance 1e-9 of the largest entry.

    Examples
    --------
    >>> from deltacourse import dynamics as dyn
    >>> print(check_mass_matrix(dyn.mass_matrix))         # doctest: +ELLIPSIS
    Check passed: mass_matrix agrees with the reference on all 16 hidden cases ...
    >>> def outer(robot, theta):                           # J J^T instead of J^T J
    ...     J = robot.jacobian(theta)
    ...     return robot.ib * np.eye(3) + robot.m_nt * J @ J.T
    >>> print(check_mass_matrix(outer))                   # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 16 of 16 hidden cases are wrong. The first: ... Hint: this looks like I_b 1 + m_nt J J^T;
    the plate's share is m_nt J^T J.
    """
    cases = []
    for rb, th, _ in _dyn_cases(seed):
        J = rb.jacobian(th)
        cases.append(
            _Case((rb, th), f"{_robot_label(rb)}, theta = {_fmt(th)} rad", dyn.mass_matrix(rb, th), extra=(J, rb))
        )

    def compare(got, case):
        e, (J, rb) = case.expected, case.extra
        return _compare_arrays(
            got,
            e,
            name="M",
            unit="kg m²",
            atol=0.0,
            rtol=1e-9,
            scale="max",
            hints=(
                lambda a: (
                    "this looks like I_b 1 + m_nt J J^T; the plate's share is m_nt J^T J."
                    if _close(a, rb.ib * np.eye(3) + rb.m_nt * J @ J.T)
                    else None
                ),
                lambda a: (
                    "the arms' inertia I_b on the diagonal is missing." if _close(a, e - rb.ib * np.eye(3)) else None
                ),
            ),
        )

    return _run(
        mass_matrix,
        cases,
        compare,
        what="random configurations of the D4-500 and of another robot; tolerance 1e-9 of the largest entry",
        raise_on_failure=raise_on_failure,
        references=(dyn.mass_matrix,),
    )


@_checked
def check_energies(energies, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``energies(robot, theta, dtheta) -> (T, V)``: kinetic and potential energy in J.

    ``V`` takes the base plane ``z = 0`` as its zero level. Hidden cases: random states (angles of
    reachable points, velocities up to 10 rad/s) of the D4-500 and of another robot with other masses.
    Tolerance 1e-9 J + 1e-9 relative.

    Examples
    --------
    >>> from deltacourse import dynamics as dyn
    >>> print(check_energies(dyn.energies))               # doctest: +ELLIPSIS
    Check passed: energies agrees with the reference on all 16 hidden cases ...
    >>> def no_arms(robot, theta, dtheta):                # forgets the arms' kinetic energy
    ...     T, V = dyn.energies(robot, theta, dtheta)
    ...     return T - 0.5 * robot.ib * np.sum(np.square(dtheta)), V
    >>> print(check_energies(no_arms))                    # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 16 of 16 hidden cases are wrong. The first: for input robot = the D4-500 (dc.DeltaRobot()),
    theta = [...] rad, dtheta = [...] rad/s, T is wrong: expected (T, V) = (...) J, got (...) J ...
    Hint: the arms' kinetic energy... is missing.
    """
    cases = []
    for rb, th, dth in _dyn_cases(seed, velocities=True):
        T, V = dyn.energies(rb, th, dth)
        cases.append(
            _Case(
                (rb, th, dth),
                f"{_robot_label(rb)}, theta = {_fmt(th)} rad, dtheta = {_fmt(dth)} rad/s",
                np.array([T, V]),
                extra=(rb, th, dth),
            )
        )

    def compare(got, case):
        e = case.expected
        rb, th, dth = case.extra
        a, problem = _unpack_numbers(got, 2, "the tuple (T, V)", "two numbers (T, V)")
        if a is None:
            return problem
        bad = ~(np.abs(a - e) <= 1e-9 + 1e-9 * np.abs(e))
        if not bad.any():
            return None
        text = _wrong_entries(
            "TV", bad, f"(T, V) = {_fmt(tuple(e))} J", f"{_fmt(tuple(a))} J (tolerance 1e-9 J + 1e-9 relative)."
        )
        arm_t = 0.5 * rb.ib * float(np.sum(dth**2))
        arm_v = rb.m_arm * rb.g * rb.r_gb * float(np.sum(np.sin(th)))
        if bad[0] and abs(a[0] - (e[0] - arm_t)) < 1e-9 + 1e-9 * abs(e[0]):
            text += " Hint: the arms' kinetic energy, I_b |thetadot|² / 2, is missing."
        elif bad[0] and abs(a[0] - 2 * e[0]) < 1e-9 + 1e-9 * abs(e[0]):
            text += " Hint: T is twice too large: kinetic energy is m v² / 2."
        elif bad[1] and abs(a[1] - (e[1] + 2 * arm_v)) < 1e-9 + 1e-9 * abs(e[1]):
            text += (
                " Hint: the arms' potential energy has the wrong sign: an arm that points down "
                "(theta > 0) lowers its centre of mass."
            )
        return text

    return _run(
        energies,
        cases,
        compare,
        what="random states of the D4-500 and of another robot; tolerance 1e-9 J + 1e-9 relative",
        raise_on_failure=raise_on_failure,
        references=(dyn.energies,),
    )
