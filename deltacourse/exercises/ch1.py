"""Checks of chapter 1, the robot: the home height, the lumped masses and the angle on the axis.

The references are the package's :class:`~deltacourse.robot.DeltaRobot` (``home_z``, the lumped
parameters ``ib``, ``m_nt``, ``m_arm``, ``r_gb``, ``ik``); the hidden robots come from the runner.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import ik_symbolic
from ..robot import DeltaRobot, UnreachableError
from .runner import (
    _DEFAULT_ROBOT,
    CheckResult,
    _Case,
    _checked,
    _close,
    _compare_arrays,
    _fmt,
    _random_robot,
    _robot_label,
    _run,
    _unpack_numbers,
    _wrong_entries,
)

__all__ = ["check_home_height", "check_lumped_masses", "check_axis_angle"]


@_checked
def check_home_height(home_height, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``home_height(robot) -> z_home``: the plate height (m) with all arms horizontal.

    Hidden cases: the D4-500 and seven robots with other lengths ``la``, ``lb``, ``ra``, ``rb``.
    Tolerance 1e-10 m.

    Parameters
    ----------
    home_height : callable
        ``home_height(robot)`` returning a float (negative: below the base).
    seed : int
        Seed of the hidden cases.
    raise_on_failure : bool
        Raise :class:`CheckFailure` instead of returning a failed result.

    Returns
    -------
    CheckResult

    Examples
    --------
    >>> print(check_home_height(lambda robot: robot.home_z))      # doctest: +ELLIPSIS
    Check passed: your function agrees with the reference on all 8 hidden cases ...
    >>> r = check_home_height(lambda robot: -np.sqrt(robot.lb**2 - (robot.ra + robot.rb + robot.la) ** 2))
    >>> r.passed, r.message.startswith("Not yet: 8 of 8 hidden cases are wrong. The first: for input robot")
    (False, True)
    """
    rng = np.random.default_rng(seed)
    robots = [_DEFAULT_ROBOT] + [_random_robot(rng, masses=False) for _ in range(7)]
    cases = [_Case((rb,), _robot_label(rb), rb.home_z) for rb in robots]

    def compare(got, case):
        return _compare_arrays(
            got,
            np.array(case.expected),
            name="z_home",
            unit="m",
            atol=1e-10,
            hints=(
                lambda a: (
                    "the plate hangs below the base, so z_home is negative." if _close(a, -case.expected) else None
                ),
            ),
        )

    return _run(
        home_height,
        cases,
        compare,
        what="the D4-500 and 7 robots of other lengths; tolerance 1e-10 m",
        raise_on_failure=raise_on_failure,
        references=(DeltaRobot.home_z,),
    )


_LUMPED = ("I_b", "m_nt", "m_arm", "r_Gb")
_LUMPED_UNITS = ", ".join(f"{n} in {u}" for n, u in zip(_LUMPED, ("kg m²", "kg", "kg", "m")))


@_checked
def check_lumped_masses(lumped_masses, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``lumped_masses(robot) -> (ib, m_nt, m_arm, r_gb)``: Codourey's lumped parameters (A.1)-(A.8).

    Hidden cases: the D4-500 and nine robots with other lengths, masses, motor inertia, payload and
    mass split ``r``. Relative tolerance 1e-9 on each of the four numbers.

    Examples
    --------
    >>> def lumped(robot):
    ...     return robot.ib, robot.m_nt, robot.m_arm, robot.r_gb
    >>> check_lumped_masses(lumped).passed
    True
    >>> def no_payload(robot):                     # forgets the payload in m_nt
    ...     return robot.ib, robot.mc + 6 * (1 - robot.r) * robot.mb, robot.m_arm, robot.r_gb
    >>> print(check_lumped_masses(no_payload))   # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 5 of 10 hidden cases are wrong. The first: for input robot = dc.DeltaRobot(...payload=...),
    m_nt is wrong: expected (I_b, m_nt, m_arm, r_Gb) = (...), got (...).
    """
    rng = np.random.default_rng(seed)
    robots = [_DEFAULT_ROBOT] + [_random_robot(rng) for _ in range(9)]
    cases = [_Case((rb,), _robot_label(rb), np.array([rb.ib, rb.m_nt, rb.m_arm, rb.r_gb])) for rb in robots]

    def compare(got, case):
        e = case.expected
        a, problem = _unpack_numbers(
            got, 4, "the tuple (ib, m_nt, m_arm, r_gb)", "four numbers (ib, m_nt, m_arm, r_gb)"
        )
        if a is None:
            return problem
        bad = ~(np.abs(a - e) <= 1e-9 * np.abs(e) + 1e-15)
        if not bad.any():
            return None
        return _wrong_entries(
            _LUMPED,
            bad,
            f"(I_b, m_nt, m_arm, r_Gb) = {_fmt(tuple(e))}",
            f"{_fmt(tuple(a))} ({_LUMPED_UNITS}; relative tolerance 1e-09).",
        )

    return _run(
        lumped_masses,
        cases,
        compare,
        what="the D4-500 and 9 robots with other masses, payloads and splits r; relative tolerance 1e-9",
        raise_on_failure=raise_on_failure,
        references=(DeltaRobot.ib, DeltaRobot.m_nt, DeltaRobot.m_arm, DeltaRobot.r_gb),
    )


@_checked
def check_axis_angle(axis_angle, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``axis_angle(robot, z) -> theta``: the common motor angle (rad) that puts the plate at (0, 0, z).

    Hidden cases: heights on the axis for the D4-500 and two other robots, the working mode (elbows
    out). Tolerance 1e-8 rad (enough for a root finder such as ``scipy.optimize.brentq``).

    Examples
    --------
    >>> print(check_axis_angle(lambda robot, z: robot.ik([0.0, 0.0, z])[0]))   # doctest: +ELLIPSIS
    Check passed: your function agrees with the reference on all 18 hidden cases ...
    >>> print(check_axis_angle(lambda robot, z: np.rad2deg(robot.ik([0.0, 0.0, z])[0])))
    ... # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 18 of 18 hidden cases are wrong. The first: for input robot = the D4-500 (dc.DeltaRobot()),
    z = ..., expected theta = ... rad, got ... Hint: this looks like degrees; the check wants radians.
    """
    rng = np.random.default_rng(seed)
    cases = []
    for robot in (_DEFAULT_ROBOT, _random_robot(rng, masses=False), _random_robot(rng, masses=False)):
        while sum(c.args[0] is robot for c in cases) < 6:
            th = float(rng.uniform(-0.2, 1.3))
            try:
                z = round(float(robot.fk([th] * 3)[2]), 4)
            except UnreachableError:
                continue
            p = [0.0, 0.0, z]
            if not robot.is_reachable(p):
                continue
            ref = float(robot.ik(p)[0])
            if abs(ref - th) > 1e-2:  # only the working mode (elbow out)
                continue
            cases.append(_Case((robot, z), f"{_robot_label(robot)}, z = {z!r} m", ref))

    def compare(got, case):
        e = case.expected
        return _compare_arrays(
            got,
            np.array(e),
            name="theta",
            unit="rad",
            atol=1e-8,
            angles=True,
            hints=(
                lambda a: "this looks like degrees; the check wants radians." if _close(a, np.rad2deg(e)) else None,
                lambda a: "the angle is positive when the arms point down." if _close(a, -e) else None,
            ),
        )

    return _run(
        axis_angle,
        cases,
        compare,
        what="heights on the axis for the D4-500 and 2 other robots; tolerance 1e-8 rad",
        raise_on_failure=raise_on_failure,
        references=(DeltaRobot.ik, ik_symbolic),
    )
