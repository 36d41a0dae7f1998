"""Checks of chapter 2, kinematics: inverse and forward kinematics and the Jacobian.

The references are :meth:`DeltaRobot.ik <deltacourse.robot.DeltaRobot.ik>`, ``fk`` and ``jacobian``;
the hints know the other root of each leg (:func:`deltacourse.kinematics.ik_roots`) and the upper
intersection of the three spheres.
"""

from __future__ import annotations

import numpy as np

from ..kinematics import fk_symbolic, ik_coefficients, ik_roots, ik_symbolic
from ..robot import DeltaRobot
from .runner import CheckResult, _Case, _checked, _close, _compare_arrays, _fmt, _robot_label, _run, _states, _wrap

__all__ = ["check_ik", "check_fk", "check_jacobian"]


def _ik_other_root(robot: DeltaRobot, p: np.ndarray) -> np.ndarray:
    """The non-working-mode root of every leg (for a hint only)."""
    return np.array([ik_roots(*ik_coefficients(robot, p, i))[1] for i in range(3)])


@_checked
def check_ik(ik, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``ik(robot, p) -> theta``: inverse kinematics, the working mode (elbows out), in rad.

    Hidden cases: random points of the workspace box of the D4-500 and reachable points of another
    robot. Angles that differ by a multiple of 2 pi count as equal. Tolerance 1e-9 rad.

    Examples
    --------
    >>> print(check_ik(lambda robot, p: robot.ik(p)))       # doctest: +ELLIPSIS
    Check passed: your function agrees with the reference on all 18 hidden cases ...
    >>> print(check_ik(lambda robot, p: np.rad2deg(robot.ik(p))))   # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 18 of 18 hidden cases are wrong. The first: for input robot = the D4-500 (dc.DeltaRobot()),
    p = [...] m, expected theta = [...] rad, got [...] (largest error ... rad; tolerance 1e-09 rad).
    Hint: this looks like degrees; the check wants radians.
    """
    cases = [
        _Case((rb, p), f"{_robot_label(rb)}, p = {_fmt(p)} m", th, extra=_ik_other_root(rb, p))
        for rb, p, th in _states(seed)
    ]

    def compare(got, case):
        e, other = case.expected, case.extra

        def other_root(a):
            legs = [i + 1 for i in range(3) if abs(_wrap(a[i] - other[i])) < 1e-6 and abs(_wrap(a[i] - e[i])) > 1e-6]
            if legs:
                return (
                    f"for leg(s) {legs} you took the other root of k1 cos(theta) + k2 sin(theta) = k3 (2.4); the "
                    "working mode is the one with the larger cos(theta) (the elbow farther out)."
                )
            return None

        return _compare_arrays(
            got,
            e,
            name="theta",
            unit="rad",
            atol=1e-9,
            angles=True,
            hints=(
                lambda a: "this looks like degrees; the check wants radians." if _close(a, np.rad2deg(e)) else None,
                other_root,
                lambda a: (
                    (
                        "every leg gets the same angles as if the point were seen from arm 1: rotate P into the "
                        "frame of each arm (azimuth phi_i) first."
                    )
                    if np.ptp(a) < 1e-9 < np.ptp(e)
                    else None
                ),
            ),
        )

    return _run(
        ik,
        cases,
        compare,
        what="random reachable points of the D4-500 and of another robot; tolerance 1e-9 rad",
        raise_on_failure=raise_on_failure,
        references=(DeltaRobot.ik, ik_symbolic),
    )


@_checked
def check_fk(fk, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``fk(robot, theta) -> p``: forward kinematics, the lower intersection of the three spheres.

    Hidden cases: motor angles of random reachable points of the D4-500 and of another robot.
    Tolerance 1e-9 m.

    Examples
    --------
    >>> print(check_fk(lambda robot, theta: robot.fk(theta)))       # doctest: +ELLIPSIS
    Check passed: your function agrees with the reference on all 18 hidden cases ...
    >>> print(check_fk(lambda robot, theta: robot.fk(theta) * [1, 1, -1]))
    ... # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 18 of 18 hidden cases are wrong. The first: for input robot = the D4-500 (dc.DeltaRobot()),
    theta = [...] rad, expected p = [...] m, got [...] (...). Hint: the plate hangs below the base (z < 0).
    """
    cases = []
    for rb, p, th in _states(seed + 1):
        th = np.round(th, 6)
        p = rb.fk(th)
        centres = rb.elbows(th) - rb.plate_joints(np.zeros(3))
        normal = np.cross(centres[1] - centres[0], centres[2] - centres[0])
        normal /= np.linalg.norm(normal)
        upper = p - 2 * normal * np.dot(p - centres[0], normal)
        cases.append(_Case((rb, th), f"{_robot_label(rb)}, theta = {_fmt(th)} rad", p, extra=upper))

    def compare(got, case):
        e = case.expected
        return _compare_arrays(
            got,
            e,
            name="p",
            unit="m",
            atol=1e-9,
            hints=(
                lambda a: (
                    "this is the upper intersection of the three spheres; the robot's plate is the lower one."
                    if _close(a, case.extra, atol=1e-9)
                    else None
                ),
                lambda a: "the plate hangs below the base (z < 0)." if a[2] > 0 else None,
                lambda a: (
                    "the spheres are centred at S_i = E_i - R_B e_i (2.6): did you forget to shift the elbows by R_B?"
                    if abs(np.hypot(a[0], a[1]) - np.hypot(e[0], e[1])) > 1e-6 and abs(a[2] - e[2]) > 1e-3
                    else None
                ),
            ),
        )

    return _run(
        fk,
        cases,
        compare,
        what="motor angles of random reachable points of the D4-500 and of another robot; tolerance 1e-9 m",
        raise_on_failure=raise_on_failure,
        references=(DeltaRobot.fk, fk_symbolic),
    )


@_checked
def check_jacobian(jacobian, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``jacobian(robot, theta) -> J`` (3 x 3) with ``Pdot = J thetadot``.

    Hidden cases: random reachable configurations of the D4-500 and of another robot. Tolerance:
    every entry within 1e-6 of the largest entry of ``J`` (central finite differences pass too).

    Examples
    --------
    >>> print(check_jacobian(lambda robot, theta: robot.jacobian(theta)))    # doctest: +ELLIPSIS
    Check passed: your function agrees with the reference on all 18 hidden cases ...
    >>> print(check_jacobian(lambda robot, theta: np.linalg.inv(robot.jacobian(theta))))
    ... # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 18 of 18 hidden cases are wrong. The first: ... Hint: this is the inverse of J, which maps
    plate velocities to motor speeds; the check wants J with Pdot = J thetadot.
    """
    cases = []
    for rb, _, th in _states(seed + 2):
        th = np.round(th, 6)
        cases.append(_Case((rb, th), f"{_robot_label(rb)}, theta = {_fmt(th)} rad", rb.jacobian(th)))

    def compare(got, case):
        e = case.expected
        return _compare_arrays(
            got,
            e,
            name="J",
            unit="m/rad",
            atol=0.0,
            rtol=1e-6,
            scale="max",
            hints=(
                lambda a: (
                    "this is the inverse of J, which maps plate velocities to motor speeds; the check wants J "
                    "with Pdot = J thetadot."
                    if _close(a, np.linalg.inv(e), rtol=1e-5)
                    else None
                ),
                lambda a: (
                    "this is the transpose of J: column k of J is dP/dtheta_k." if _close(a, e.T, rtol=1e-5) else None
                ),
            ),
        )

    return _run(
        jacobian,
        cases,
        compare,
        what="random reachable configurations of the D4-500 and of another robot; tolerance 1e-6 of the largest entry",
        raise_on_failure=raise_on_failure,
        references=(DeltaRobot.jacobian, DeltaRobot.constraint_matrices, DeltaRobot.kinematics_state),
    )
