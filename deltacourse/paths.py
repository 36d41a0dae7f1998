"""Smooth Cartesian paths parameterized by arc length, and their images in joint space (thesis §5.1.1).

Chapter 5 starts from a *given* geometric path of the plate and asks how fast it can be traversed.
The path is written as a function of one scalar, the path parameter ``s``; the thesis takes the arc
length, which is monotone and gives the pseudo-velocity ``sdot`` the meaning of a speed in m/s. This
module provides

* :class:`CartesianPath` -- a C² curve ``P(s)``, ``0 <= s <= length``, with ``|dP/ds| = 1``, built
  either through waypoints (:meth:`CartesianPath.from_waypoints`) or from an analytic curve
  (:meth:`CartesianPath.from_function`);
* :class:`JointPath` -- the same path in joint space, ``q = f(s)`` (5.1), with the derivatives
  ``f'`` and ``f''`` that turn the equations of motion into the path dynamics (5.2)-(5.3), thesis (5.2)-(5.6).

How the arc-length parameterization is built
--------------------------------------------
A curve is first given in some convenient parameter ``t`` (the chord length for waypoints, the angle
for a spiral, ...). Its arc length ``s(t) = ∫ |dP/dt| dt`` is computed by Gauss-Legendre quadrature
on many short sub-intervals. At each of these knots the position ``P``, the unit tangent
``T = P_t / |P_t|`` and the curvature vector ``K = (P_tt - (P_tt . T) T) / |P_t|^2`` are *exact*
derivatives with respect to ``s``; a piecewise quintic Hermite polynomial in ``s`` through these
values (position, first and second derivative at every knot) is C² and reproduces ``|dP/ds| = 1`` to about
1e-8 or better between the knots (the tests check 1e-6).

Examples
--------
>>> import numpy as np
>>> from deltacourse import DeltaRobot
>>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0, 0.03, -0.38], [0.05, 0, -0.40]])
>>> s = np.linspace(0, path.length, 7)
>>> bool(np.allclose(np.linalg.norm(path.tangent(s), axis=1), 1.0, atol=1e-6))
True
>>> jp = path.joint_path(DeltaRobot())
>>> jp.q(s).shape, jp.dq(s).shape, jp.ddq(s).shape
((7, 3), (7, 3), (7, 3))
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import BPoly, CubicSpline
from scipy.optimize import minimize_scalar

from ._checks import array, count, function, instance, reals
from .robot import DeltaRobot, UnreachableError

__all__ = ["CartesianPath", "JointPath", "SINGULARITY_MARGIN", "MAX_KNOTS"]

#: the closest a joint path may come to a singularity: ``|B_ii| / (L_A L_B)`` of every leg (the sine of the angle
#: between its forearm and the line of its arm; 0 at a serial singularity, arm and forearm in line) and
#: ``|det A| / L_B^3`` (the three forearms; 0 at a parallel singularity) at least this, about 0.6 degrees. Nearer,
#: the joint speeds along the path, ``f' = J^{-1} P'``, grow without bound and no timing of it means anything. (The
#: workspace box of Table 3.1 keeps 0.054 and 0.087.)
SINGULARITY_MARGIN = 0.01

#: the most knots an arc-length polynomial may have (the default is about 2000)
MAX_KNOTS = 200_000

# Gauss-Legendre nodes and weights on [0, 1] for the arc-length integrals
_GL_X, _GL_W = np.polynomial.legendre.leggauss(10)
_GL_X = 0.5 * (_GL_X + 1.0)
_GL_W = 0.5 * _GL_W


def _as_points(points, name: str = "points") -> np.ndarray:
    """Validate an (m, 3) array of finite waypoints, m >= 2."""
    return array(points, name, (None, 3), min_rows=2, rows="points")


def _robot(robot) -> DeltaRobot:
    """The robot argument: a DeltaRobot, or None for the D4-500."""
    return DeltaRobot() if robot is None else instance(robot, "robot", DeltaRobot, "a DeltaRobot or None")


def _check_reachable(robot: DeltaRobot, points: np.ndarray, what: str, s=None) -> None:
    """Raise UnreachableError naming the first point of ``points`` the robot cannot reach."""
    ok = robot.is_reachable(points)
    if not np.all(ok):
        k = int(np.argmin(ok))
        where = f" (s = {s[k]:.4f} m)" if s is not None else f" (index {k})"
        raise UnreachableError(f"{what} {points[k].round(5).tolist()}{where} is out of reach of the robot")


@dataclass(frozen=True, eq=False)
class CartesianPath:
    """A C² path of the plate, ``P(s)`` for ``0 <= s <= length``, parameterized by arc length.

    Build one with :meth:`from_waypoints` or :meth:`from_function`; the constructor itself takes the
    finished quintic Hermite polynomial.

    Attributes
    ----------
    poly : scipy.interpolate.BPoly
        Piecewise quintic polynomial ``P(s)`` (values of shape (3,)).
    length : float
        Arc length of the path in m.
    waypoints : numpy.ndarray or None
        The waypoints the path was built through (``from_waypoints`` only).
    name : str
        A label for plots and reports.
    knots : numpy.ndarray or None
        The arc lengths of the polynomial's knots.

    Examples
    --------
    A straight segment of 0.1 m:

    >>> line = CartesianPath.from_waypoints([[0, 0, -0.4], [0.1, 0, -0.4]])
    >>> round(line.length, 12)
    0.1
    >>> line.position([0.05]).round(6).tolist()
    [[0.05, 0.0, -0.4]]
    """

    poly: BPoly
    length: float
    waypoints: np.ndarray | None = None
    name: str = ""
    knots: np.ndarray | None = field(default=None, repr=False)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_waypoints(
        cls,
        points,
        robot: DeltaRobot | None = None,
        bc_type: str = "natural",
        knots_per_segment: int | None = None,
        name: str = "",
    ) -> CartesianPath:
        """A C² cubic spline through waypoints, re-parameterized by its arc length.

        The spline is first built in the cumulative chord length ``u`` (SciPy's ``CubicSpline``,
        natural end conditions by default), then re-parameterized so that ``|dP/ds| = 1``.

        Parameters
        ----------
        points : array_like, shape (m, 3)
            Waypoints in m, ``m >= 2``, consecutive points distinct.
        robot : DeltaRobot, optional
            The robot whose reachable set the waypoints and the curve between them must lie in
            (default: the D4-500).
        bc_type : str
            End conditions of the spline (see ``scipy.interpolate.CubicSpline``).
        knots_per_segment : int, optional
            Knots of the arc-length polynomial per spline segment (default: about 2000 in total; at most
            :data:`MAX_KNOTS` in total).
        name : str
            A label.

        Raises
        ------
        ValueError
            Wrong shape, non-finite values or repeated consecutive waypoints.
        deltacourse.UnreachableError
            A waypoint, or the spline between two of them, is out of reach.

        Examples
        --------
        >>> path = CartesianPath.from_waypoints([[0, 0, -0.4], [0.03, 0.04, -0.4], [0.06, 0.0, -0.42]])
        >>> bool(np.allclose(path.position([0.0, path.length]), [[0, 0, -0.4], [0.06, 0.0, -0.42]]))
        True
        >>> CartesianPath.from_waypoints([[0, 0, -0.4], [0.5, 0, -0.4]])
        Traceback (most recent call last):
        ...
        deltacourse.robot.UnreachableError: waypoint [0.5, 0.0, -0.4] (index 1) is out of reach of the robot
        """
        pts = _as_points(points, "points")
        robot = _robot(robot)
        _check_reachable(robot, pts, "waypoint")
        chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(chords <= 1e-12):
            k = int(np.argmin(chords))
            raise ValueError(f"waypoints {k} and {k + 1} coincide")
        u = np.concatenate([[0.0], np.cumsum(chords)])
        try:
            spline = CubicSpline(u, pts, bc_type=bc_type)
        except ValueError as err:
            raise ValueError(f"bc_type {bc_type!r} is not an end condition of scipy's CubicSpline: {err}") from None
        segments = len(pts) - 1
        if knots_per_segment is None:
            per = max(8, int(np.ceil(2000 / segments)))
        else:
            per = count(
                knots_per_segment, "knots_per_segment", 1, MAX_KNOTS // segments, "the default resolves a C2 spline"
            )
        t_knots = np.concatenate([np.linspace(u[k], u[k + 1], per + 1)[:-1] for k in range(len(pts) - 1)] + [[u[-1]]])
        path = _arc_length_path(lambda t: spline(t), lambda t: spline(t, 1), lambda t: spline(t, 2), t_knots, pts, name)
        path._check_curve(robot)
        return path

    @classmethod
    def from_function(
        cls,
        func: Callable[[np.ndarray], np.ndarray],
        t_span: tuple[float, float] = (0.0, 1.0),
        dfunc: Callable[[np.ndarray], np.ndarray] | None = None,
        ddfunc: Callable[[np.ndarray], np.ndarray] | None = None,
        n_knots: int = 2000,
        robot: DeltaRobot | None = None,
        name: str = "",
    ) -> CartesianPath:
        """An analytic curve ``P(t)``, ``t0 <= t <= t1``, re-parameterized by its arc length.

        Parameters
        ----------
        func : callable
            ``func(t)`` for an array ``t`` of shape (n,) returns the points, shape (n, 3).
        t_span : (float, float)
            The curve's own parameter range.
        dfunc, ddfunc : callable, optional
            ``dP/dt`` and ``d²P/dt²`` with the same signature. If omitted they are taken by
            fourth-order central differences (``func`` must then accept ``t`` slightly outside
            ``t_span``).
        n_knots : int
            Number of knot intervals of the arc-length polynomial (uniform in ``t``), at most :data:`MAX_KNOTS`.
        robot : DeltaRobot, optional
            Reachability is checked for this robot (default: the D4-500).
        name : str
            A label.

        Examples
        --------
        A quarter circle of radius 0.05 m has length ``pi * 0.05 / 2``:

        >>> def arc(t):
        ...     return np.stack([0.05 * np.cos(t), 0.05 * np.sin(t), np.full_like(t, -0.4)], axis=1)
        >>> path = CartesianPath.from_function(arc, (0.0, np.pi / 2))
        >>> bool(abs(path.length - np.pi * 0.05 / 2) < 1e-12)
        True
        >>> bool(np.allclose(np.linalg.norm(path.curvature_vector([0.03]), axis=1), 1 / 0.05))
        True
        """
        t0, t1 = array(t_span, "t_span", (2,))
        if not t1 > t0:
            raise ValueError(f"t_span must be finite with t1 > t0, got {t_span!r}")
        n_knots = count(n_knots, "n_knots", 2, MAX_KNOTS, "the default resolves a smooth curve")
        for arg, f in (("func", func), ("dfunc", dfunc), ("ddfunc", ddfunc)):
            if f is not None or arg == "func":
                function(f, arg, "f(t) -> (n, 3) array")

        def checked(f, what):
            def g(t):
                out = np.asarray(f(np.asarray(t, dtype=float)), dtype=float)
                if out.shape != (np.size(t), 3):
                    raise ValueError(f"{what}(t) must return shape ({np.size(t)}, 3), got {out.shape}")
                if not np.all(np.isfinite(out)):
                    raise ValueError(f"{what}(t) returned non-finite values")
                return out

            return g

        pos = checked(func, "func")
        h = 1e-3 * (t1 - t0)
        if dfunc is None:

            def d1(t):
                return (-pos(t + 2 * h) + 8 * pos(t + h) - 8 * pos(t - h) + pos(t - 2 * h)) / (12 * h)
        else:
            d1 = checked(dfunc, "dfunc")
        if ddfunc is None:

            def d2(t):
                return (-pos(t + 2 * h) + 16 * pos(t + h) - 30 * pos(t) + 16 * pos(t - h) - pos(t - 2 * h)) / (
                    12 * h**2
                )
        else:
            d2 = checked(ddfunc, "ddfunc")
        robot = _robot(robot)
        path = _arc_length_path(pos, d1, d2, np.linspace(t0, t1, n_knots + 1), None, name)
        path._check_curve(robot)
        return path

    # ------------------------------------------------------------------ evaluation
    def _s(self, s) -> np.ndarray:
        a = np.atleast_1d(reals(s, "s"))
        if a.ndim != 1:
            raise ValueError(f"s must be a scalar or a 1-D array, got shape {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("s contains non-finite values")
        tol = 1e-9 * max(self.length, 1.0)
        if np.any(a < -tol) or np.any(a > self.length + tol):
            raise ValueError(f"s must lie in [0, {self.length:.6g}], got values in [{a.min():.6g}, {a.max():.6g}]")
        return np.clip(a, 0.0, self.length)

    def position(self, s) -> np.ndarray:
        """Plate position ``P(s)``, shape (n, 3) for an array ``s`` of shape (n,)."""
        return self.poly(self._s(s))

    def tangent(self, s) -> np.ndarray:
        """Unit tangent ``dP/ds``, shape (n, 3)."""
        return self.poly(self._s(s), 1)

    def curvature_vector(self, s) -> np.ndarray:
        """Curvature vector ``d²P/ds²`` (length = curvature in 1/m), shape (n, 3)."""
        return self.poly(self._s(s), 2)

    def sample(self, n: int) -> np.ndarray:
        """``n + 1`` equally spaced values of ``s`` from 0 to ``length`` (``n`` intervals, at most 10 million)."""
        return np.linspace(0.0, self.length, count(n, "n", 1, 10_000_000, "sample the path in pieces") + 1)

    def joint_path(self, robot: DeltaRobot | None = None) -> JointPath:
        """The path in joint space, ``q = f(s)`` (5.1), for ``robot`` (default: the D4-500).

        Raises
        ------
        deltacourse.UnreachableError
            If the path leaves the robot's reachable set.
        ValueError
            If the path comes closer to a singularity than :data:`SINGULARITY_MARGIN` (see :class:`JointPath`).
        """
        return JointPath(self, _robot(robot))

    def _check_curve(self, robot: DeltaRobot, n: int = 1001) -> None:
        s = np.linspace(0.0, self.length, n)
        _check_reachable(robot, self.poly(s), "the path point", s)


def _margin(robot: DeltaRobot, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``min_i |B_ii| / (L_A L_B)`` and ``|det A| / L_B^3`` at the plate positions ``points`` (0 where the plate has
    no assembly, on the boundary itself)."""
    try:
        legs, det_a = robot._margins(*robot.constraint_matrices(robot.ik(points)))
    except UnreachableError:
        if len(points) == 1:
            return np.zeros(1), np.zeros(1)
        return tuple(np.concatenate(parts) for parts in zip(*(_margin(robot, p[None]) for p in points)))
    return np.abs(legs).min(axis=1), np.abs(det_a)


def _check_regular(robot: DeltaRobot, path: CartesianPath, n: int = 1001) -> None:
    """Raise ValueError, saying where, if ``path`` comes nearer to a singularity than :data:`SINGULARITY_MARGIN`.

    The margins are sampled at ``n`` points; each local minimum below four times the margin is refined by a
    bounded scalar minimization between its neighbours (the margin falls like the square root of the distance
    to the boundary of the reachable set, so a path can dip close to it between two samples).
    """
    s = np.linspace(0.0, path.length, n)
    serial, parallel = _margin(robot, path.poly(s))
    for pick, (values, kind) in enumerate(((serial, "serial"), (parallel, "parallel"))):
        lows = [k for k in range(n) if values[k] <= values[max(k - 1, 0)] and values[k] <= values[min(k + 1, n - 1)]]
        for k in (k for k in lows if values[k] < 4 * SINGULARITY_MARGIN):
            where, value = s[k], values[k]
            if 0 < k < n - 1:
                best = minimize_scalar(
                    lambda x, pick=pick: float(_margin(robot, path.poly(np.array([x])))[pick][0]),
                    bounds=(s[k - 1], s[k + 1]),
                    method="bounded",
                    options={"xatol": 1e-12 * max(path.length, 1.0)},
                )
                if best.fun < value:
                    where, value = float(best.x), float(best.fun)
            if value < SINGULARITY_MARGIN:
                _singular(robot, path, where, value, kind)


def _singular(robot: DeltaRobot, path: CartesianPath, s: float, value: float, kind: str) -> None:
    """Raise the ValueError of :func:`_check_regular` for the point ``s`` of ``path``."""
    p = path.poly(np.array([s]))[0]
    where = f"at s = {s:.4f} m, P = {p.round(5).tolist()}"
    if kind == "serial":
        try:
            legs = np.abs(robot.singularity_measures(robot.ik(p))["legs"])
            leg = f"leg {int(np.argmin(legs)) + 1}'s arm and forearm are"
        except (UnreachableError, np.linalg.LinAlgError):
            leg = "an arm and its forearm are"
        what = (
            f"{leg} {np.degrees(np.arcsin(min(value, 1.0))):.2g} degrees from a straight line "
            f"(|B_ii| / (L_A L_B) = {value:.2g})"
        )
    else:
        what = f"the three forearms are nearly coplanar (|det A| / L_B^3 = {value:.2g})"
    raise ValueError(
        f"the path comes too close to a {kind} singularity {where}: {what}, below the margin "
        f"{SINGULARITY_MARGIN}; the joint speeds along the path grow without bound there. Keep the path "
        "farther inside the workspace"
    )


def _quintic_hermite(x: np.ndarray, p: np.ndarray, v: np.ndarray, a: np.ndarray) -> BPoly:
    """The piecewise quintic with value ``p``, first derivative ``v`` and second ``a`` at the knots ``x``.

    On ``[x_k, x_{k+1}]`` of width ``h`` its Bernstein coefficients follow from the derivatives of a
    Bernstein polynomial at the ends, ``B'(0) = 5 (c_1 - c_0) / h`` and ``B''(0) = 20 (c_2 - 2 c_1 + c_0) / h²``
    (and the same at the other end): the polynomial of ``BPoly.from_derivatives``, built for all intervals
    at once.

    >>> x = np.array([0.0, 0.5, 2.0]); f = np.polynomial.Polynomial([1.0, -2.0, 0.5, 3.0, -1.0, 0.25])
    >>> poly = _quintic_hermite(x, f(x), f.deriv(1)(x), f.deriv(2)(x))  # a quintic is reproduced exactly
    >>> t = np.linspace(0.0, 2.0, 7)
    >>> bool(np.allclose(poly(t), f(t))), bool(np.allclose(poly(t, 2), f.deriv(2)(t)))
    (True, True)
    """
    h = np.diff(x).reshape((-1,) + (1,) * (p.ndim - 1))
    p0, p1, v0, v1, a0, a1 = p[:-1], p[1:], v[:-1], v[1:], a[:-1], a[1:]
    c = [
        p0,
        p0 + h * v0 / 5,
        p0 + 2 * h * v0 / 5 + h**2 * a0 / 20,
        p1 - 2 * h * v1 / 5 + h**2 * a1 / 20,
        p1 - h * v1 / 5,
        p1,
    ]
    return BPoly(np.stack(c), x)


def _arc_length_path(pos, d1, d2, t_knots: np.ndarray, waypoints, name: str) -> CartesianPath:
    """Build the arc-length quintic Hermite polynomial of a curve given in parameter ``t``."""
    t0, t1 = t_knots[:-1], t_knots[1:]
    tq = (t0[:, None] + (t1 - t0)[:, None] * _GL_X[None, :]).ravel()
    speed_q = np.linalg.norm(d1(tq), axis=1).reshape(len(t0), -1)
    ds = (t1 - t0) * (speed_q @ _GL_W)
    s_knots = np.concatenate([[0.0], np.cumsum(ds)])
    p = pos(t_knots)
    v = d1(t_knots)
    a = d2(t_knots)
    speed = np.linalg.norm(v, axis=1)
    if np.any(speed <= 1e-12 * max(1.0, float(np.max(speed)))):
        raise ValueError("the curve has a point of zero speed (a cusp); it cannot be parameterized by arc length")
    tan = v / speed[:, None]
    curv = (a - np.sum(a * tan, axis=1, keepdims=True) * tan) / speed[:, None] ** 2
    poly = _quintic_hermite(s_knots, p, tan, curv)
    return CartesianPath(
        poly=poly,
        length=float(s_knots[-1]),
        waypoints=None if waypoints is None else np.array(waypoints),
        name=name,
        knots=s_knots,
    )


@dataclass(frozen=True, eq=False)
class JointPath:
    """A Cartesian path seen in joint space: ``q = f(s)`` (5.1) and its derivatives in ``s``.

    With the Jacobian ``J`` (``Pdot = J qdot``) and the plate's path ``P(s)``:

    * ``f(s) = ik(P(s))``;
    * ``f'(s) = J^{-1} P'(s)``, from ``P' = J f'`` (5.2);
    * ``f''(s) = J^{-1} (P''(s) - Jdot f')``, from differentiating once more along the path:
      ``P'' = J f'' + (dJ/ds) f'``; ``(dJ/ds) f'`` is the robot's velocity-product term
      ``Jdot thetadot`` evaluated with ``thetadot = f'``.

    Then ``qdot = f' sdot`` (5.2) and ``qddot = f'' sdot² + f' sddot`` (5.2), thesis (5.3).

    A joint path is refused (``ValueError``, naming where) if the Cartesian path leaves the reachable set
    (``UnreachableError``) or comes nearer to a singularity than :data:`SINGULARITY_MARGIN` anywhere: at a
    serial singularity (an arm in line with its forearm, on the boundary of the workspace) ``f'`` is
    infinite, at a parallel one the robot loses control of its plate. The check samples the path at 1001
    points and refines every local minimum of the margin, so it does not depend on the grid a timing
    method takes later.

    Examples
    --------
    >>> import numpy as np
    >>> from deltacourse import DeltaRobot
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> jp = path.joint_path(DeltaRobot())
    >>> s, h = np.array([0.04]), 1e-5
    >>> fd = (jp.q(s + h) - jp.q(s - h)) / (2 * h)
    >>> bool(np.allclose(jp.dq(s), fd, atol=1e-7))
    True
    """

    path: CartesianPath
    robot: DeltaRobot

    def __post_init__(self) -> None:
        instance(self.path, "path", CartesianPath, "a CartesianPath")
        instance(self.robot, "robot", DeltaRobot, "a DeltaRobot")
        self.path._check_curve(self.robot)
        _check_regular(self.robot, self.path)

    @property
    def length(self) -> float:
        """Arc length of the underlying Cartesian path in m."""
        return self.path.length

    def derivatives(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(f, f', f'')`` at ``s`` in one pass, each of shape (n, 3)."""
        p = self.path.position(s)
        c1 = self.path.tangent(s)
        c2 = self.path.curvature_vector(s)
        q = self.robot.ik(p)
        try:
            jac = self.robot.jacobian(q)
            dq = np.linalg.solve(jac, c1[..., None])[..., 0]
            jdt = self.robot.kinematics_state(q, dq)["Jdot_thetadot"]
            ddq = np.linalg.solve(jac, (c2 - jdt)[..., None])[..., 0]
        except np.linalg.LinAlgError as err:
            raise ValueError("the path passes through a singularity of the robot") from err
        if not (np.all(np.isfinite(dq)) and np.all(np.isfinite(ddq))):
            raise ValueError("the path passes through a singularity of the robot")
        return q, dq, ddq

    def q(self, s) -> np.ndarray:
        """Joint angles ``f(s)`` in rad, shape (n, 3)."""
        return self.robot.ik(self.path.position(s))

    def dq(self, s) -> np.ndarray:
        """``f'(s) = dq/ds`` in rad/m, shape (n, 3)."""
        return self.derivatives(s)[1]

    def ddq(self, s) -> np.ndarray:
        """``f''(s) = d²q/ds²`` in rad/m², shape (n, 3)."""
        return self.derivatives(s)[2]
