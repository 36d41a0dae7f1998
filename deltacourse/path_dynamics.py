"""The robot's dynamics along a given path (thesis §5.1.1-5.1.2): the one layer under every timing method.

On a path ``q = f(s)`` only the timing ``s(t)`` is free. With ``qdot = f' sdot`` and
``qddot = f'' sdot² + f' sddot`` (5.2), thesis (5.2)-(5.3) the equations of motion ``tau = M qddot + C qdot + G``
become, along the path,

    tau = mu(s) sddot + nu(s) sdot² + gamma(s),   mu = M f',  nu = M f'' + C(q, f') f',  gamma = G      (5.3)

Every torque limit ``tau_min <= tau_i <= tau_max`` then bounds the pseudo-acceleration,
``alpha(s, sdot) <= sddot <= beta(s, sdot)`` (5.5)-(5.6), and where the bounds meet lies the velocity
limit curve (VLC, 5.17). :class:`PathDynamics` holds ``mu, nu, gamma`` on a grid of ``s`` with the
torque limits, built once from the robot and the path; the phase-plane method, both dynamic
programs, DMOC along the path, SPPTO's certificate and the exercises' reference answers all read
them from here. Each equation is one function below; the class only binds them to one grid.

By default ``mu, nu, gamma`` come from Codourey's model of the robot in closed form
(:func:`path_coefficients`). Any other model of the robot's dynamics, an object with a method
``inverse_dynamics(theta, dtheta, ddtheta)`` (a :class:`~deltacourse.robot.DeltaRobot` with other masses, the
multibody model of :mod:`deltacourse.physics`), gives them through ``dynamics=``
(:func:`coefficients_from_inverse_dynamics`), and every timing method built on :class:`PathDynamics` then
plans with that model.

In the code ``m, c, g`` stand for ``mu, nu, gamma`` (in kg m, kg and N m) and ``x`` for ``sdot²`` (the book's ``b``);
the bounds are lines in ``x``, ``beta_i = aU_i + b_i x`` with the slope ``b_i = -nu_i / mu_i`` (the book's
``sigma_i``) and the intercepts ``aU_i``, ``aL_i`` (the book's ``beta_i^0``, ``alpha_i^0``). The path's length is
``ell`` (the thesis' ``s_f``). Equation numbers are the course's, with the thesis' beside.

Examples
--------
>>> import numpy as np
>>> from deltacourse import DeltaRobot
>>> from deltacourse.paths import CartesianPath
>>> robot = DeltaRobot()
>>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0, 0.03, -0.38], [0.05, 0, -0.40]])
>>> pd = PathDynamics.on_grid(robot, path, 4)
>>> pd.s.shape, pd.mu.shape
((5,), (5, 3))
>>> alpha, beta = pd.bounds(pd.vlc)          # at the VLC the two bounds meet
>>> bool(np.allclose(alpha, beta, rtol=1e-6, atol=1e-6))
True
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._checks import array, count, function, instance, limits, reals, work
from .dynamics import coriolis_matrix, gravity_vector, mass_matrix
from .paths import CartesianPath, JointPath
from .robot import DeltaRobot

__all__ = [
    "ZERO_INERTIA",
    "MAX_NODES",
    "MAX_POINTS",
    "PathDynamics",
    "path_dynamics",
    "velocity_limit_curve",
    "as_joint_path",
    "torque_limits",
    "path_coefficients",
    "coefficients_from_inverse_dynamics",
    "torques",
    "acceleration_bounds",
    "bound_lines",
    "zero_inertia_cap",
    "vlc_squared",
    "interval_sddot",
    "time_from_nodes",
]

#: |mu_i(s)| at or below this (kg m) counts as zero inertia: joint i's torque does not depend on sddot
ZERO_INERTIA = 1e-12

#: the most intervals of a grid of a path's nodes (:meth:`PathDynamics.on_grid`, every timing method's ``n``)
MAX_NODES = 100_000
#: the most points the dynamics of a path are evaluated at in one call (:meth:`PathDynamics.on`)
MAX_POINTS = 200_000


# ====================================================================== inputs
def as_joint_path(robot: DeltaRobot, path) -> JointPath:
    """The path in joint space, ``theta = f(s)``: a JointPath as it is, a CartesianPath through the IK.

    A JointPath must belong to a robot of ``robot``'s geometry (``L_A``, ``L_B``, ``R_A``, ``R_B``): its
    angles put another robot's plate elsewhere. The masses may differ (a payload, a model error).

    >>> from deltacourse.paths import CartesianPath
    >>> jp = CartesianPath.from_waypoints([[0, 0, -0.4], [0.05, 0, -0.4]]).joint_path(DeltaRobot())
    >>> as_joint_path(DeltaRobot(payload=0.1), jp) is jp
    True
    >>> as_joint_path(DeltaRobot(la=0.2, lb=0.45), jp)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: the joint path was made for a robot with L_A = 0.15 m, L_B = 0.4 m, ...
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    if isinstance(path, JointPath):
        if any(getattr(path.robot, k) != getattr(robot, k) for k in _GEOMETRY):

            def text(r):
                return ", ".join(f"{label} = {getattr(r, k):g} m" for k, label in zip(_GEOMETRY, _LABELS))

            raise ValueError(
                f"the joint path was made for a robot with {text(path.robot)}, not for this one ({text(robot)}): "
                "its angles put this robot's plate elsewhere; map the Cartesian path again with "
                "path.path.joint_path(robot)"
            )
        return path
    if isinstance(path, CartesianPath):
        return path.joint_path(robot)
    raise TypeError(f"path must be a CartesianPath or a JointPath, got {type(path).__name__}")


#: what to do instead of a grid beyond MAX_NODES
_FEWER_NODES = "a timing converges on far fewer nodes; split a path that long into pieces"

#: the parameters of a robot that its joint paths depend on, and their symbols
_GEOMETRY, _LABELS = ("la", "lb", "ra", "rb"), ("L_A", "L_B", "R_A", "R_B")


def torque_limits(robot: DeltaRobot, tau_max=None) -> tuple[np.ndarray, np.ndarray]:
    """Symmetric torque limits ``(-tau_max, tau_max)`` as two (3,) arrays (default: the robot's).

    >>> torque_limits(DeltaRobot(), [1.0, 2.0, 3.0])[0].tolist()
    [-1.0, -2.0, -3.0]
    """
    tm = limits(instance(robot, "robot", DeltaRobot, "a DeltaRobot").tau_max if tau_max is None else tau_max, "tau_max")
    return -tm, tm


# ====================================================================== the equations
def path_coefficients(robot: DeltaRobot, q, dq, ddq) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(mu, nu, gamma)`` of (5.3), thesis (5.6) from ``f``, ``f'``, ``f''`` at the nodes, each of shape (n, 3).

    ``mu = M(f) f'``, ``nu = M(f) f'' + C(f, f') f'`` and ``gamma = G(f)``, from the batched mass
    matrix, Coriolis matrix and gravity vector (``C(q, qdot) qdot`` is quadratic in ``qdot``, so
    ``C(f, f' sdot) f' sdot = C(f, f') f' sdot²``).
    """
    mm = mass_matrix(robot, q)
    cc = coriolis_matrix(robot, q, dq)
    m = np.einsum("nij,nj->ni", mm, dq)
    c = np.einsum("nij,nj->ni", mm, ddq) + np.einsum("nij,nj->ni", cc, dq)
    return m, c, gravity_vector(robot, q)


def coefficients_from_inverse_dynamics(dynamics, q, dq, ddq) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(mu, nu, gamma)`` of (5.3), thesis (5.6) from any model's inverse dynamics ``tau = ID(theta, thetadot,
    thetaddot)``.

    ``ID`` is affine in ``thetaddot`` and quadratic in ``thetadot``, so along the path
    ``ID(f, f' sdot, f'' sdot² + f' sddot) = mu sddot + nu sdot² + gamma`` with

        gamma = ID(f, 0, 0),    mu = ID(f, 0, f') - gamma,    nu = ID(f, f', f'') - gamma

    (the construction of toppra's joint-torque constraint). ``dynamics`` is any object with a method
    ``inverse_dynamics(theta, dtheta, ddtheta)`` for batches of shape (n, 3).

    >>> robot = DeltaRobot()
    >>> q, dq, ddq = np.array([[0.1, 0.3, 0.2]]), np.array([[1.0, -0.5, 0.2]]), np.array([[3.0, 1.0, -2.0]])
    >>> exact = path_coefficients(robot, q, dq, ddq)
    >>> generic = coefficients_from_inverse_dynamics(robot, q, dq, ddq)
    >>> all(bool(np.allclose(a, b, rtol=1e-12, atol=1e-12)) for a, b in zip(exact, generic))
    True
    """
    function(getattr(dynamics, "inverse_dynamics", None), "dynamics.inverse_dynamics", "(theta, dtheta, ddtheta)")
    q = array(q, "q", (None, 3), 1, "nodes")
    dq, ddq = array(dq, "dq", q.shape), array(ddq, "ddq", q.shape)
    zero = np.zeros_like(q)
    g = dynamics.inverse_dynamics(q, zero, zero)
    m = dynamics.inverse_dynamics(q, zero, dq) - g
    c = dynamics.inverse_dynamics(q, dq, ddq) - g
    return m, c, g


def _coefficients(m, c, g) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``mu, nu, gamma`` as three finite float arrays of one shape ``(n, 3)`` (a single ``(3,)`` row as ``n = 1``)."""
    m, c, g = (np.atleast_2d(reals(a, name)) for a, name in ((m, "mu"), (c, "nu"), (g, "gamma")))
    if not (m.shape == c.shape == g.shape and m.ndim == 2 and m.shape[1] == 3):
        raise ValueError(f"mu, nu and gamma must have one shape (n, 3), got {m.shape}, {c.shape} and {g.shape}")
    return m, c, g


def torques(m, c, g, sdot, sddot) -> np.ndarray:
    """The torques along the path, ``tau = mu sddot + nu sdot² + gamma`` (5.3), thesis (5.6), shape (n, 3).

    >>> torques([[1.0, 0, 0]], [[0, 2.0, 0]], [[0, 0, 3.0]], [2.0], [5.0]).tolist()
    [[5.0, 8.0, 3.0]]
    """
    m, c, g = _coefficients(m, c, g)
    x = _per_node(sdot, "sdot", len(m)) ** 2
    sdd = _per_node(sddot, "sddot", len(m))
    return m * sdd + c * x + g


def acceleration_bounds(m, c, g, sdot, tau_min, tau_max) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``alpha(s, sdot) <= sddot <= beta(s, sdot)`` from the torque limits (5.5)-(5.6), thesis (5.9)-(5.11),
    (5.15)-(5.16).

    For joint ``i`` the limits ``tau_min <= mu_i sddot + nu_i sdot² + gamma_i <= tau_max`` (5.4) give
    ``(tau_min - nu_i sdot² - gamma_i) / mu_i <= sddot <= (tau_max - nu_i sdot² - gamma_i) / mu_i`` if
    ``mu_i > 0``, with the two ends exchanged if ``mu_i < 0``. ``alpha`` is the largest lower bound,
    ``beta`` the smallest upper bound. A joint with zero inertia along the path (``mu_i = 0``, common on a
    Delta robot) does not bound ``sddot`` at all; if its torque ``nu_i sdot² + gamma_i`` is outside the
    limits, no acceleration is admissible and ``alpha = +inf``, ``beta = -inf``.

    Parameters
    ----------
    m, c, g : array_like, shape (n, 3)
        The coefficients ``mu``, ``nu``, ``gamma`` of (5.3).
    sdot : array_like, shape (n,) or scalar
        Pseudo-velocity.
    tau_min, tau_max : float or array_like (3,)

    Returns
    -------
    (alpha, beta) : arrays of shape (n,)

    Examples
    --------
    >>> alpha, beta = acceleration_bounds([[2.0, -1.0, 0.0]], [[0.0, 0.0, 1.0]], [[0.0, 0.0, 0.0]],
    ...                                    [1.0], -4.0, 4.0)
    >>> alpha.tolist(), beta.tolist()
    ([-2.0], [2.0])
    """
    m, c, g = _coefficients(m, c, g)
    return _acceleration_bounds(m, c, g, _per_node(sdot, "sdot", len(m)), tau_min, tau_max)


def _acceleration_bounds(m, c, g, sdot, tau_min, tau_max) -> tuple[np.ndarray, np.ndarray]:
    """:func:`acceleration_bounds` of checked ``(n, 3)`` coefficients, ``sdot`` an ``(n, 1)`` column or a number."""
    x = sdot**2
    lo = np.asarray(tau_min, dtype=float) - c * x - g
    hi = np.asarray(tau_max, dtype=float) - c * x - g
    zero = np.abs(m) <= ZERO_INERTIA
    safe = np.where(zero, 1.0, m)
    lower = np.where(m > 0, lo / safe, hi / safe)
    upper = np.where(m > 0, hi / safe, lo / safe)
    inside = (lo <= 0) & (hi >= 0)
    lower = np.where(zero, np.where(inside, -np.inf, np.inf), lower)
    upper = np.where(zero, np.where(inside, np.inf, -np.inf), upper)
    return lower.max(axis=1), upper.min(axis=1)


def bound_lines(m, c, g, tau_min, tau_max) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The per-joint bounds as lines in ``x = sdot²``: ``beta_i = aU_i + b_i x``, ``alpha_i = aL_i + b_i x`` (5.7),
    thesis (5.15).

    Returns ``(aU, aL, b)``, each (n, 3). Zero-inertia joints get ``aU = +inf``, ``aL = -inf``,
    ``b = 0`` (they never bind ``sddot``; :func:`zero_inertia_cap` caps ``x`` for them).

    >>> [a.tolist() for a in bound_lines([[2.0, 0, 0]], [[4.0, 0, 0]], [[0.0, 0, 0]], -4.0, 4.0)]
    [[[2.0, inf, inf]], [[-2.0, -inf, -inf]], [[-2.0, 0.0, 0.0]]]
    """
    m, c, g = _coefficients(m, c, g)
    zero = np.abs(m) <= ZERO_INERTIA
    safe = np.where(zero, 1.0, m)
    b = np.where(zero, 0.0, -c / safe)
    a_hi = (tau_max - g) / safe
    a_lo = (tau_min - g) / safe
    a_up = np.where(zero, np.inf, np.where(m > 0, a_hi, a_lo))
    a_low = np.where(zero, -np.inf, np.where(m > 0, a_lo, a_hi))
    return a_up, a_low, b


def zero_inertia_cap(m, c, g, tau_min, tau_max) -> np.ndarray:
    """The cap on ``x = sdot²`` of the zero-inertia joints, where ``nu_i x + gamma_i`` reaches a limit, (n,)."""
    m, c, g = _coefficients(m, c, g)
    zero = np.abs(m) <= ZERO_INERTIA
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.where(c > 0, (tau_max - g) / c, (tau_min - g) / c)
    return np.where(zero & (c != 0), cap, np.inf).min(axis=1)


def vlc_squared(m, c, g, tau_min, tau_max) -> np.ndarray:
    """The velocity limit curve in ``x = sdot²``, in closed form at every ``s`` (5.8), thesis (5.17).

    The admissible ``x`` at one ``s`` is where every lower bound is below every upper bound,
    ``alpha_i(x) <= beta_j(x)`` for all pairs ``(i, j)``: a linear inequality in ``x`` per pair. With the
    gravity torques inside the limits it holds at ``x = 0``, so each pair whose lines converge
    (``b_i > b_j``) caps ``x`` at ``(aU_j - aL_i) / (b_i - b_j)``. A zero-inertia joint caps ``x``
    where its torque ``nu_i x + gamma_i`` reaches a limit. The VLC is the smallest cap (``inf`` if none).

    >>> vlc_squared([[1.0, -1.0, 0.0]], [[-1.0, -1.0, 0.0]], [[0.0, 0.0, 0.0]], -2.0, 2.0).tolist()
    [2.0]
    """
    m, c, g = _coefficients(m, c, g)
    tau_min = np.broadcast_to(np.asarray(tau_min, dtype=float), (3,))
    tau_max = np.broadcast_to(np.asarray(tau_max, dtype=float), (3,))
    a_up, a_low, b = bound_lines(m, c, g, tau_min, tau_max)
    zero = np.abs(m) <= ZERO_INERTIA
    caps = [np.full(len(m), np.inf)]
    for i in range(3):
        for j in range(3):
            if i == j:
                continue
            slope = b[:, i] - b[:, j]
            ok = ~zero[:, i] & ~zero[:, j] & (slope > 0)
            with np.errstate(divide="ignore", invalid="ignore"):
                cap = (a_up[:, j] - a_low[:, i]) / slope
            caps.append(np.where(ok, cap, np.inf))
    for i in range(3):
        ci = c[:, i]
        with np.errstate(divide="ignore", invalid="ignore"):
            cap = np.where(ci > 0, (tau_max[i] - g[:, i]) / ci, (tau_min[i] - g[:, i]) / ci)
        caps.append(np.where(zero[:, i] & (ci != 0), cap, np.inf))
    return np.maximum(np.min(caps, axis=0), 0.0)


def _per_node(v, name: str, n: int) -> np.ndarray:
    """A value per node (or one for all) as an ``(n, 1)`` column."""
    a = reals(v, name)
    if a.size not in (1, n):
        raise ValueError(f"{name} must be one number or one per node ({n}), got shape {a.shape}")
    return np.broadcast_to(a.ravel(), (n,))[:, None]


def _nodes(s, sdot) -> tuple[np.ndarray, np.ndarray]:
    """Nodes ``s`` and pseudo-velocities ``sdot`` there: two finite 1-D arrays of one length, at least two."""
    s, sdot = array(s, "s", (None,), 2, "nodes"), array(sdot, "sdot", (None,))
    if s.shape != sdot.shape:
        raise ValueError(f"s and sdot must have one length, got {len(s)} and {len(sdot)}")
    return s, sdot


def interval_sddot(s, sdot) -> np.ndarray:
    """The constant pseudo-acceleration of every interval, ``(sdot_{k+1}² - sdot_k²) / (2 Δs_k)`` (5.11), thesis (5.29).

    >>> interval_sddot([0.0, 1.0, 2.0], [0.0, 2.0, 0.0]).tolist()
    [2.0, -2.0]
    """
    s, sdot = _nodes(s, sdot)
    return np.diff(sdot**2) / (2.0 * np.diff(s))


def time_from_nodes(s, sdot) -> np.ndarray:
    """Time stamps with constant pseudo-acceleration per interval, ``Δt = 2 Δs / (sdot_k + sdot_{k+1})`` (5.11),
    thesis (5.30).

    >>> time_from_nodes([0.0, 1.0, 2.0], [0.0, 2.0, 0.0]).tolist()
    [0.0, 1.0, 2.0]
    """
    s, sdot = _nodes(s, sdot)
    with np.errstate(divide="ignore"):
        dt = 2.0 * np.diff(s) / (sdot[:-1] + sdot[1:])
    return np.concatenate([[0.0], np.cumsum(dt)])


# ====================================================================== bound to a grid
@dataclass(frozen=True, eq=False)
class PathDynamics:
    """The dynamics (5.3), thesis (5.6) of a robot along a joint path at the nodes ``s``, with the torque limits.

    Build it with :meth:`on` (given nodes) or :meth:`on_grid` (``n + 1`` equally spaced nodes).

    Attributes
    ----------
    s : numpy.ndarray, shape (N,)
        The nodes (arc length, m).
    q, dq, ddq : numpy.ndarray, shape (N, 3)
        ``f``, ``f'`` and ``f''`` of the joint path at the nodes.
    mu, nu, gamma : numpy.ndarray, shape (N, 3)
        The coefficients of (5.3).
    tau_min, tau_max : numpy.ndarray, shape (3,)
        The torque limits.
    path : JointPath or None
        The joint path (None when built from its values alone).
    robot : DeltaRobot or None
        The robot whose dynamics these are (None when built directly from the coefficients).
    dynamics : object or None
        The model ``mu, nu, gamma`` were computed from, if not Codourey's model of the robot (see the
        module's description).
    """

    s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    mu: np.ndarray
    nu: np.ndarray
    gamma: np.ndarray
    tau_min: np.ndarray
    tau_max: np.ndarray
    path: JointPath | None = None
    robot: DeltaRobot | None = None
    dynamics: object | None = None

    @classmethod
    def on(cls, robot: DeltaRobot, path, s, tau_max=None, hold: bool = True, dynamics=None) -> PathDynamics:
        """The dynamics at the nodes ``s`` of ``path`` (a CartesianPath or a JointPath).

        ``hold=True`` (default) raises ValueError if holding the robot still somewhere on the path
        already needs more torque than allowed (then no motion is admissible). ``dynamics``: a model with
        an ``inverse_dynamics`` method to take ``mu, nu, gamma`` from instead of Codourey's model of
        ``robot`` (:func:`coefficients_from_inverse_dynamics`); the robot still maps the path to the joints.
        """
        s = array(np.atleast_1d(s), "s", (None,), 1, "nodes")
        work(len(s), "the number of points in s", MAX_POINTS, "evaluate the dynamics at fewer points, or in batches")
        tmin, tmax = torque_limits(robot, tau_max)
        jp = as_joint_path(robot, path)
        return cls.from_values(robot, s, *jp.derivatives(s), (tmin, tmax), hold, path=jp, dynamics=dynamics)

    @classmethod
    def from_values(
        cls, robot: DeltaRobot, s, q, dq, ddq, limits, hold: bool = True, path=None, dynamics=None
    ) -> PathDynamics:
        """The dynamics from the joint path's values ``f, f', f''`` at the nodes and ``limits = (tau_min, tau_max)``."""
        if dynamics is None:
            coefficients = path_coefficients(robot, q, dq, ddq)
        else:
            coefficients = coefficients_from_inverse_dynamics(dynamics, q, dq, ddq)
        pd = cls(s, q, dq, ddq, *coefficients, *limits, path=path, robot=robot, dynamics=dynamics)
        if hold:
            pd.check_holding()
        return pd

    @classmethod
    def on_grid(cls, robot: DeltaRobot, path, n: int, tau_max=None, hold: bool = True, dynamics=None) -> PathDynamics:
        """The dynamics at ``n + 1`` equally spaced nodes from 0 to the path's length (``n <=`` :data:`MAX_NODES`)."""
        n = count(n, "n", 1, MAX_NODES, _FEWER_NODES)
        jp = as_joint_path(robot, path)
        return cls.on(robot, jp, np.linspace(0.0, jp.length, n + 1), tau_max, hold, dynamics)

    def check_holding(self) -> None:
        """Raise ValueError if gravity alone needs a torque outside the limits at some node."""
        g, lo, hi = self.gamma, self.tau_min, self.tau_max
        bad = (g < lo) | (g > hi)
        if np.any(bad):
            k, i = np.argwhere(bad)[0]
            raise ValueError(
                f"the torque limits cannot hold the robot on this path: at s = {self.s[k]:.4f} m joint {i + 1} "
                f"needs {g[k, i]:.3f} N m against gravity alone, outside [{lo[i]:.3f}, {hi[i]:.3f}] N m"
            )

    @property
    def coefficients(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(mu, nu, gamma)``."""
        return self.mu, self.nu, self.gamma

    def torques(self, sdot, sddot) -> np.ndarray:
        """(5.3), thesis (5.6) at the nodes for pseudo-velocities ``sdot`` and accelerations ``sddot``."""
        return torques(self.mu, self.nu, self.gamma, sdot, sddot)

    def bounds(self, sdot) -> tuple[np.ndarray, np.ndarray]:
        """``(alpha, beta)`` at the nodes for pseudo-velocities ``sdot`` (5.5)-(5.6), thesis (5.9)-(5.16)."""
        return acceleration_bounds(self.mu, self.nu, self.gamma, sdot, self.tau_min, self.tau_max)

    @cached_property
    def lines(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(aU, aL, b)``: the bounds as lines in ``x = sdot²``, see :func:`bound_lines`."""
        return bound_lines(self.mu, self.nu, self.gamma, self.tau_min, self.tau_max)

    @cached_property
    def zero_inertia_cap(self) -> np.ndarray:
        """The cap on ``x`` of the zero-inertia joints at every node, see :func:`zero_inertia_cap`."""
        return zero_inertia_cap(self.mu, self.nu, self.gamma, self.tau_min, self.tau_max)

    @cached_property
    def vlc_squared(self) -> np.ndarray:
        """The VLC in ``x = sdot²`` at the nodes (5.8), thesis (5.17)."""
        return vlc_squared(self.mu, self.nu, self.gamma, self.tau_min, self.tau_max)

    @property
    def vlc(self) -> np.ndarray:
        """The VLC, the largest admissible pseudo-velocity at every node (m/s; ``inf`` where none binds)."""
        return np.sqrt(self.vlc_squared)

    def node_torques(self, sdot) -> tuple[np.ndarray, np.ndarray]:
        """Torques at the nodes with each interval's constant pseudo-acceleration (5.11), thesis (5.29), and those
        accelerations.

        Node ``k`` takes the acceleration of the interval that starts there, the last node that of the
        last interval.
        """
        sdd = interval_sddot(self.s, sdot)
        return self.torques(sdot, np.concatenate([sdd, sdd[-1:]])), sdd


# ====================================================================== in one call
def path_dynamics(robot: DeltaRobot, joint_path, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The coefficients of the dynamics along the path, ``tau = mu sddot + nu sdot² + gamma`` (5.3), thesis (5.6).

    ``mu = M(f) f'``, ``nu = M(f) f'' + C(f, f') f'`` and ``gamma = G(f)``, from the batched
    :func:`~deltacourse.dynamics.mass_matrix`, :func:`~deltacourse.dynamics.coriolis_matrix`
    (``C(q, qdot) qdot`` is quadratic in ``qdot``, so ``C(f, f' sdot) f' sdot = C(f, f') f' sdot²``)
    and :func:`~deltacourse.dynamics.gravity_vector`.

    Parameters
    ----------
    robot : DeltaRobot
    joint_path : JointPath or CartesianPath
    s : array_like, shape (n,)
        Arc-length positions in m.

    Returns
    -------
    (mu, nu, gamma) : three arrays of shape (n, 3)

    Examples
    --------
    The coefficients reproduce the inverse dynamics of a motion along the path:

    >>> import numpy as np
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> jp = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]]).joint_path(robot)
    >>> s, sd, sdd = np.array([0.03]), 2.0, 15.0
    >>> mu, nu, gamma = path_dynamics(robot, jp, s)
    >>> q, dq, ddq = jp.derivatives(s)
    >>> tau = robot.inverse_dynamics(q, dq * sd, ddq * sd**2 + dq * sdd)
    >>> bool(np.allclose(mu * sdd + nu * sd**2 + gamma, tau))
    True
    """
    return PathDynamics.on(robot, joint_path, s, hold=False).coefficients


def velocity_limit_curve(robot: DeltaRobot, path, s, tau_max=None) -> np.ndarray:
    """The velocity limit curve: the largest admissible pseudo-velocity at each ``s`` (5.8), thesis (5.17).

    Above it no pseudo-acceleration satisfies all torque limits (``alpha > beta``). Computed in closed
    form per ``s`` from the pairwise conditions ``alpha_i <= beta_j`` and the zero-inertia joints.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    s : array_like, shape (n,)
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).

    Returns
    -------
    numpy.ndarray, shape (n,)
        ``sdot_max(s)`` in m/s (``inf`` where no torque limit binds).

    Raises
    ------
    ValueError
        If gravity alone needs more torque than allowed somewhere on the path.

    Examples
    --------
    At the VLC the two bounds meet:

    >>> import numpy as np
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0, 0.03, -0.38], [0.05, 0, -0.40]])
    >>> s = np.linspace(0, path.length, 5)
    >>> v = velocity_limit_curve(robot, path, s)
    >>> alpha, beta = acceleration_bounds(*path_dynamics(robot, path, s), v, -35.2, 35.2)
    >>> bool(np.allclose(alpha, beta, rtol=1e-6, atol=1e-6))
    True
    """
    return PathDynamics.on(robot, path, s, tau_max).vlc
