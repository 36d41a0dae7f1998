"""The Delta robot's kinematic equations as functions (course §2.1, thesis §3.2-3.3), below
:class:`~deltacourse.robot.DeltaRobot`.

These are the formulas that the robot's methods and the symbolic models (dynamics, SPPTO) share,
written once: the arm azimuths ``PHI``, the closure of one leg as
``kappa_1 cos(theta) + kappa_2 sin(theta) = kappa_3`` (:func:`ik_coefficients`, the course's (2.4)) and its
two roots (:func:`ik_roots`, (2.5)), the intersection of three spheres (:func:`_trilaterate`, (2.6)) and the
CasADi versions of inverse and forward kinematics. The functions take
any object with the robot's lengths ``la``, ``lb``, ``ra``, ``rb``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ._checks import option, point, points, reals

if TYPE_CHECKING:
    from .robot import DeltaRobot

__all__ = ["PHI", "ik_coefficients", "ik_roots", "ik_symbolic", "fk_symbolic"]

#: arm azimuths phi_i = (i - 1) * 120 deg, in rad
PHI = np.deg2rad([0.0, 120.0, 240.0])
_SYMBOLIC = (ca.SX, ca.MX)
_E = np.stack([np.cos(PHI), np.sin(PHI), np.zeros(3)], axis=1)  # row i: unit vector e_i


def _as_batch(x, name: str, width: int = 3) -> tuple[np.ndarray, bool]:
    """Validate ``x`` as shape (width,) or (n, width) of finite floats; return (batch, was_single)."""
    a = points(x, name, width, min_count=0)
    return a, np.ndim(x) == 1


def _trilaterate(centres, radius, xp):
    """Lower intersection of three spheres of equal ``radius`` about the rows of ``centres`` (2.6).

    Works for NumPy batches (``centres`` of shape (n, 3, 3), ``xp = numpy``) and for a single
    CasADi expression (``centres`` a list of three 3-vectors, ``xp = casadi``). Returns the point(s)
    and the discriminant (negative: no intersection).
    """
    if xp is np:
        c1, c2, c3 = centres[:, 0], centres[:, 1], centres[:, 2]

        def dot(u, v):
            return np.sum(u * v, axis=-1, keepdims=True)

        def cross(u, v):
            return np.cross(u, v)

        def sqrt(v):
            return np.sqrt(np.maximum(v, 0.0))

        def sign(v):
            return np.where(v >= 0, 1.0, -1.0)

        def zpart(v):
            return v[..., 2:3]
    else:
        c1, c2, c3 = centres

        def dot(u, v):
            return xp.dot(u, v)

        cross = xp.cross
        sqrt = xp.sqrt
        sign = xp.sign

        def zpart(v):
            return v[2]

    d21 = c2 - c1
    d31 = c3 - c1
    d = sqrt(dot(d21, d21))
    ex = d21 / d
    i = dot(ex, d31)
    ey_raw = d31 - i * ex
    ey = ey_raw / sqrt(dot(ey_raw, ey_raw))
    ez = cross(ex, ey)
    ez = ez * sign(zpart(ez))  # orient ez upward so that "lower" is -ez
    j = dot(ey, d31)
    x = d / 2
    y = (i**2 + j**2) / (2 * j) - i * x / j
    disc = radius**2 - x**2 - y**2
    z = sqrt(disc)
    p = c1 + x * ex + y * ey - z * ez
    if xp is np:
        # coincident or collinear centres (a parallel singularity): no unique assembly
        scale = radius * 1e-9
        degenerate = (d[:, 0] < scale) | (np.linalg.norm(ey_raw, axis=-1) < scale)
        return p, np.where(degenerate, -1.0, disc[:, 0])
    return p, disc


# ---------------------------------------------------------------------- symbolic kinematics
def fk_symbolic(robot: DeltaRobot, theta):
    """Forward kinematics as a CasADi expression (for automatic differentiation and NLPs).

    Parameters
    ----------
    robot : DeltaRobot
    theta : casadi.SX or casadi.MX, shape (3, 1)

    Returns
    -------
    casadi expression, shape (3, 1): the plate position, the same branch as :meth:`DeltaRobot.fk`.

    Examples
    --------
    >>> import casadi as ca
    >>> from deltacourse import DeltaRobot
    >>> th = ca.SX.sym("th", 3)
    >>> f = ca.Function("fk", [th], [fk_symbolic(DeltaRobot(), th)])
    >>> np.allclose(np.array(f([0.2, 0.5, 0.4])).ravel(), DeltaRobot().fk([0.2, 0.5, 0.4]))
    True
    """
    if not isinstance(theta, _SYMBOLIC):
        theta = ca.DM(point(theta, "theta", 3, "three joint angles"))
    centres = []
    for i in range(3):
        e = ca.DM(_E[i])
        radial = robot.ra + robot.la * ca.cos(theta[i]) - robot.rb
        centres.append(ca.vertcat(radial * e[0], radial * e[1], -robot.la * ca.sin(theta[i])))
    p, _ = _trilaterate(centres, robot.lb, ca)
    return p


def ik_coefficients(robot: DeltaRobot, p, i: int):
    """``(kappa_1, kappa_2, kappa_3)`` of leg ``i``'s closure ``kappa_1 cos(theta_i) + kappa_2 sin(theta_i) = kappa_3``,
    the course's (2.4) (thesis (3.1)-(3.4)).

    Works on NumPy numbers and on CasADi expressions alike (``p`` indexable as ``p[0], p[1], p[2]``):
    in the frame of arm ``i`` (2.2) the plate is at ``(x, y, z)``, ``kappa_1 = 2 L_A (R_A - R_B - x)``,
    ``kappa_2 = 2 L_A z``, ``kappa_3 = L_B^2 - L_A^2 - (R_A - R_B - x)^2 - y^2 - z^2``.

    >>> from deltacourse import DeltaRobot
    >>> a, b, k = ik_coefficients(DeltaRobot(), [0.0, 0.0, DeltaRobot().home_z], 0)
    >>> bool(np.isclose(a, k))   # theta = 0 solves a cos(theta) + b sin(theta) = K
    True
    """
    option(i, "i (the leg: 0, 1 or 2)", (0, 1, 2))
    if not isinstance(p, _SYMBOLIC):
        p = reals(p, "p")
        if p.ndim == 0 or len(p) != 3:
            raise ValueError(f"p must hold the three coordinates x, y, z (shape (3,) or (3, n)), got shape {p.shape}")
    c, s = float(np.cos(PHI[i])), float(np.sin(PHI[i]))
    x = p[0] * c + p[1] * s
    y = -p[0] * s + p[1] * c
    z = p[2]
    d = robot.ra - robot.rb - x
    return 2 * robot.la * d, 2 * robot.la * z, robot.lb**2 - robot.la**2 - d**2 - y**2 - z**2


def ik_roots(a, b, k):
    """The two solutions of ``a cos(theta) + b sin(theta) = k`` (the course's (2.5), with ``a, b, k`` for
    ``kappa_1, kappa_2, kappa_3``): ``(working, other)``.

    ``theta = atan2(b, a) +- acos(k / sqrt(a^2 + b^2))``. The working mode (elbows out) is the root
    with the larger ``cos(theta)``; since ``cos(u + w) - cos(u - w) = -2 sin(u) sin(w)`` with ``u = atan2(b, a)``
    of the sign of ``b`` and ``sin(w) >= 0``, that is the ``+`` root where ``b <= 0`` (the plate below the
    base) and the ``-`` root where ``b > 0``. NaN where ``|k| > sqrt(a^2 + b^2)`` (out of reach). Accepts
    NumPy arrays or CasADi expressions (then without the NaN check).

    >>> from deltacourse import DeltaRobot
    >>> a, b, k = ik_coefficients(DeltaRobot(), [0.0, 0.0, DeltaRobot().home_z], 0)
    >>> working, other = ik_roots(a, b, k)
    >>> round(float(working), 12), bool(other < -1.0)
    (0.0, True)
    """
    if isinstance(a, _SYMBOLIC) or isinstance(b, _SYMBOLIC) or isinstance(k, _SYMBOLIC):
        alpha, beta = ca.atan2(b, a), ca.acos(k / ca.sqrt(a**2 + b**2))
        sign = 1 - 2 * (b > 0)
        return alpha + sign * beta, alpha - sign * beta
    return _roots(*(reals(x, name, bounds=True) for x, name in ((a, "a"), (b, "b"), (k, "k"))))


def _roots(a: np.ndarray, b: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`ik_roots` of NumPy arrays, unchecked: NaN in (a point far out), NaN out (out of reach)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = k / np.hypot(a, b)
        alpha = np.arctan2(b, a)
    beta = np.arccos(np.where(np.abs(ratio) <= 1.0, ratio, np.nan))
    sign = np.where(b > 0, -1.0, 1.0)
    return alpha + sign * beta, alpha - sign * beta


def ik_symbolic(robot: DeltaRobot, p):
    """Inverse kinematics as a CasADi expression (working mode, valid inside the reachable set).

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> q = ca.SX.sym("p", 3)
    >>> f = ca.Function("ik", [q], [ik_symbolic(DeltaRobot(), q)])
    >>> pt = [0.05, -0.02, -0.40]
    >>> np.allclose(np.array(f(pt)).ravel(), DeltaRobot().ik(pt))
    True
    """
    return ca.vertcat(*(ik_roots(*ik_coefficients(robot, p, i))[0] for i in range(3)))
