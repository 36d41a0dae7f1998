"""Checks of chapter 7, following the optimal motion: the computed-torque law, the gains, saturation.

The references are :func:`deltacourse.control.gains`, :func:`~deltacourse.control.saturation_share` and
the law of :func:`~deltacourse.control.computed_torque` written with given model terms.
"""

from __future__ import annotations

import numpy as np

from .. import control as ctl
from .. import dynamics as dyn
from ..robot import DeltaRobot
from .runner import CheckResult, _Case, _checked, _close, _compare_arrays, _fmt, _run, _unpack_numbers, _wrong_entries

__all__ = ["check_computed_torque", "check_gains", "check_saturation_share"]


def _computed_torque_reference(M, c, ref, theta, dtheta, kp, kd) -> np.ndarray:
    """``M (thetaddot_ref - K_d errdot - K_p err) + c`` with the tracking error ``err = theta - theta_ref`` (7.2)."""
    return M @ ctl.commanded_acceleration(theta, dtheta, ref, kp, kd) + c


@_checked
def check_computed_torque(law, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``law(M, c, ref, theta, dtheta, kp, kd) -> tau`` (3,), the computed-torque law (7.2).

    ``M`` is the model's mass matrix (3 x 3) at ``theta``, ``c = Ĉ thetadot + Ĝ`` (3,) its velocity and
    gravity terms, ``ref = (theta_ref, dtheta_ref, ddtheta_ref)``, ``kp`` and ``kd`` gain matrices;
    ``tau = M (thetaddot_ref - K_d errdot - K_p err) + c`` with the tracking error ``err = theta - theta_ref``.
    Hidden cases:
    mass matrices of the D4-500 at random states, random references near them, diagonal and full
    gains. Tolerance 1e-9 N m + 1e-9 relative.

    Examples
    --------
    >>> import numpy as np
    >>> def law(M, c, ref, theta, dtheta, kp, kd):
    ...     err, derr = theta - ref[0], dtheta - ref[1]
    ...     return M @ (ref[2] - kd @ derr - kp @ err) + c
    >>> print(check_computed_torque(law))                 # doctest: +ELLIPSIS
    Check passed: law agrees with the reference on all 10 hidden cases ...
    >>> def sign_flipped(M, c, ref, theta, dtheta, kp, kd):
    ...     err, derr = ref[0] - theta, ref[1] - dtheta
    ...     return M @ (ref[2] - kd @ derr - kp @ err) + c
    >>> print(check_computed_torque(sign_flipped))        # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 10 of 10 hidden cases are wrong. ... Hint: the feedback pushes the wrong way: ...
    """
    rng = np.random.default_rng(seed + 700)
    robot = DeltaRobot()
    cases = []
    for k in range(10):
        th = np.round(rng.uniform(-0.2, 0.8, 3), 4)
        dth = np.round(rng.uniform(-5, 5, 3), 3)
        ref = (
            np.round(th + rng.uniform(-0.02, 0.02, 3), 5),
            np.round(dth + rng.uniform(-0.5, 0.5, 3), 4),
            np.round(rng.uniform(-500, 500, 3), 2),
        )
        M = np.round(dyn.mass_matrix(robot, th), 8)
        cg = np.round(dyn.inverse_dynamics(robot, th, dth, np.zeros(3)), 6)
        if k % 2:
            kp, kd = np.diag(np.round(rng.uniform(100, 900, 3), 1)), np.diag(np.round(rng.uniform(20, 60, 3), 1))
        else:
            a = rng.uniform(-1, 1, (3, 3))
            kp = np.round(400 * np.eye(3) + 30 * (a + a.T), 2)
            kd = np.round(40 * np.eye(3) + 3 * (a + a.T), 3)
        label = (
            f"M = {_fmt(M, 5)}, c = {_fmt(cg)} N m, ref = {_fmt(ref)}, theta = {_fmt(th)} rad, "
            f"dtheta = {_fmt(dth)} rad/s, kp = {_fmt(kp)}, kd = {_fmt(kd)}"
        )
        cases.append(
            _Case((M, cg, ref, th, dth, kp, kd), label, _computed_torque_reference(M, cg, ref, th, dth, kp, kd))
        )

    def compare(got, case):
        M, cg, ref, th, dth, kp, kd = case.args
        e = case.expected
        flipped = M @ (ref[2] + kd @ (dth - ref[1]) + kp @ (th - ref[0])) + cg
        return _compare_arrays(
            got,
            e,
            name="tau",
            unit="N m",
            atol=1e-9,
            rtol=1e-9,
            hints=(
                lambda a: (
                    "the feedback pushes the wrong way: with the error err = theta - theta_ref the commanded "
                    "acceleration is thetaddot_ref - K_d errdot - K_p err."
                    if _close(a, flipped)
                    else None
                ),
                lambda a: "c = Ĉ thetadot + Ĝ is missing: add it after M (...)." if _close(a, e - cg) else None,
                lambda a: (
                    "the gains act outside the mass matrix: M multiplies the whole commanded acceleration, "
                    "thetaddot_ref - K_d errdot - K_p err."
                    if _close(a, M @ ref[2] - kd @ (dth - ref[1]) - kp @ (th - ref[0]) + cg)
                    else None
                ),
                lambda a: "the feed-forward thetaddot_ref is missing." if _close(a, e - M @ ref[2]) else None,
            ),
        )

    return _run(
        law,
        cases,
        compare,
        what="mass matrices of the D4-500 at random states, diagonal and full gains; "
        "tolerance 1e-9 N m + 1e-9 relative",
        raise_on_failure=raise_on_failure,
        references=(_computed_torque_reference, ctl.commanded_acceleration),
    )


@_checked
def check_gains(gains, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``gains(omega_n, zeta) -> (kp, kd)`` for the error equation (7.3), ``errddot + kd errdot + kp err = 0``.

    Reference: :func:`deltacourse.control.gains`, ``kp = omega_n²``, ``kd = 2 zeta omega_n``. Hidden
    cases: natural frequencies from 5 to 200 rad/s, damping ratios from 0.3 to 2. Tolerance 1e-9 relative.

    Examples
    --------
    >>> print(check_gains(lambda w, z: (w**2, 2 * z * w)))           # doctest: +ELLIPSIS
    Check passed: your function agrees with the reference on all 8 hidden cases ...
    >>> print(check_gains(lambda w, z: (w**2, z * w)))               # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: 8 of 8 hidden cases are wrong. ... Hint: kd is half as large as it should be: ...
    """
    rng = np.random.default_rng(seed + 710)
    cases = []
    for k in range(8):
        w = 20.0 if k == 0 else round(float(rng.uniform(5, 200)), 2)
        z = 1.0 if k == 0 else round(float(rng.uniform(0.3, 2.0)), 3)
        cases.append(_Case((w, z), f"omega_n = {_fmt(w)} rad/s, zeta = {_fmt(z)}", np.array(ctl.gains(w, z))))

    def compare(got, case):
        w, z = case.args
        e = case.expected
        a, problem = _unpack_numbers(got, 2, "the pair (kp, kd)", "two numbers (kp, kd)")
        if a is None:
            return problem
        bad = ~(np.abs(a - e) <= 1e-9 * np.abs(e))
        if not bad.any():
            return None
        text = _wrong_entries(("kp", "kd"), bad, f"(kp, kd) = {_fmt(tuple(e))}", f"{_fmt(tuple(a))}.")
        if _close(a, e[::-1]):
            return text + " Hint: kp and kd are swapped."
        if bad[1] and _close(a[1], e[1] / 2):
            return (
                text + " Hint: kd is half as large as it should be: compare s² + kd s + kp with "
                "s² + 2 zeta omega_n s + omega_n²."
            )
        if bad[0] and _close(a[0], w):
            return text + " Hint: kp is the square of the natural frequency."
        if bad[1] and _close(a[1], 2 * z * np.sqrt(w)):
            return text + " Hint: kd = 2 zeta omega_n, not 2 zeta sqrt(omega_n)."
        return text

    return _run(
        gains,
        cases,
        compare,
        what="omega_n from 5 to 200 rad/s, zeta from 0.3 to 2; tolerance 1e-9 relative",
        raise_on_failure=raise_on_failure,
        references=(ctl.gains,),
    )


@_checked
def check_saturation_share(share, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
    """Check ``share(t, tau, tau_max) -> float``: the share of the time some motor asks for more than its limit.

    ``t`` (m,) increasing, not equally spaced; ``tau`` (m, 3); ``tau_max`` a number or (3,). Sample ``j``
    counts for the step ``[t_j, t_{j+1}]``; reference :func:`deltacourse.control.saturation_share`.
    Tolerance 1e-9.

    Examples
    --------
    >>> from deltacourse import control as ctl
    >>> print(check_saturation_share(ctl.saturation_share))                # doctest: +ELLIPSIS
    Check passed: saturation_share agrees with the reference on all 8 hidden cases ...
    >>> import numpy as np
    >>> def counts_samples(t, tau, tau_max):
    ...     return float(np.mean(np.any(np.abs(tau) > tau_max, axis=1)))
    >>> print(check_saturation_share(counts_samples))    # doctest: +ELLIPSIS +NORMALIZE_WHITESPACE
    Not yet: ... Hint: you count samples; the steps are not equally long: ...
    """
    rng = np.random.default_rng(seed + 720)
    cases = []
    for k in range(8):
        m = int(rng.integers(6, 9))
        t = np.round(np.cumsum(np.concatenate([[0.0], rng.uniform(0.001, 0.01, m - 1)])), 5)
        tmax = 35.2 if k % 2 == 0 else np.round(rng.uniform(20, 40, 3), 1)
        tau = np.round(rng.uniform(-45, 45, (m, 3)), 1)
        label = f"t = {_fmt(t)} s, tau = {_fmt(tau, 4)} N m, tau_max = {_fmt(tmax)} N m"
        cases.append(_Case((t, tau, tmax), label, ctl.saturation_share(t, tau, tmax)))

    def compare(got, case):
        t, tau, tmax = case.args
        e = case.expected
        a, problem = _unpack_numbers(got, 1, "a share between 0 and 1", "one number")
        if a is None:
            return problem
        if abs(a[0] - e) <= 1e-9:
            return None
        over = np.any(np.abs(tau) > tmax, axis=1)
        text = f"expected share = {_fmt(e)}, got {_fmt(a[0])} (tolerance 1e-9)."
        if _close(a[0], float(np.mean(over))) or _close(a[0], float(np.mean(over[:-1]))):
            text += " Hint: you count samples; the steps are not equally long: weigh each by its duration."
        elif _close(a[0], float(np.sum(np.diff(t)[np.all(np.abs(tau[:-1]) > tmax, axis=1)]) / (t[-1] - t[0]))):
            text += " Hint: one motor at its limit is enough, not all three."
        elif _close(a[0], float(np.sum(np.diff(t)[over[1:]]) / (t[-1] - t[0]))):
            text += " Hint: sample k counts for the step that starts at t_k, not the one that ends there."
        return text

    return _run(
        share,
        cases,
        compare,
        what="random torques on unequal steps, one limit or one per motor; tolerance 1e-9",
        raise_on_failure=raise_on_failure,
        references=(ctl.saturation_share,),
    )
