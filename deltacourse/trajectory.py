"""Time-optimal motion along a given path (thesis ch. 5): phase plane, dynamic programming, DMOC.

The path is fixed, ``q = f(s)`` with ``s`` the arc length of the plate's path; only the timing
``s(t)`` is free. With ``qdot = f' sdot`` and ``qddot = f'' sdot² + f' sddot`` (5.2)-(5.3) the
equations of motion ``tau = M qddot + C qdot + G`` become, along the path,

    tau = mu(s) sddot + nu(s) sdot² + gamma(s),   mu = M f',  nu = M f'' + C(q, f') f',  gamma = G      (5.6)

and every torque limit ``tau_min <= tau_i <= tau_max`` turns into a bound on the pseudo-acceleration,
``alpha(s, sdot) <= sddot <= beta(s, sdot)`` (5.9)-(5.11), (5.15)-(5.16). Where the bounds cross, ``alpha = beta``,
lies the velocity limit curve (VLC, 5.17): no admissible motion is faster.

Methods (all return a :class:`Trajectory`):

* :func:`phase_plane` -- Bobrow's / Shin and McKay's numerical integration with switching points (§5.1);
* :func:`dp_path` -- dynamic programming on a grid of (s, sdot) (Shin and McKay, §5.2.1, App. A.3.1);
* :func:`dp_joint` -- dynamic programming over the velocity of one reference joint (Singh and Leu with
  the thesis' modification, §5.2.2, App. A.3.2), the reference chosen by
  :func:`select_reference_joint` (criterion 5.44);
* :func:`dmoc` -- discrete mechanics and optimal control (§5.3), a wrapper of
  :func:`deltacourse.dmoc.solve_path`.

:func:`evaluate_dense` re-evaluates any trajectory between its nodes, assuming a constant
pseudo-acceleration per interval, and measures how far the torques overshoot their limits there.

Torque limits are symmetric, ``-tau_max <= tau_i <= tau_max``, with ``tau_max`` taken from the robot
unless given (a scalar or one value per joint).

Examples
--------
>>> import numpy as np
>>> from deltacourse import DeltaRobot
>>> from deltacourse.paths import CartesianPath
>>> robot = DeltaRobot()
>>> path = CartesianPath.from_waypoints([[-0.08, -0.08, -0.40], [0.0, 0.02, -0.38], [0.08, 0.08, -0.40]])
>>> traj = phase_plane(robot, path, n=100)
>>> traj.method, traj.s.shape, traj.tau.shape
('phase-plane', (101,), (101, 3))
>>> bool(0.05 < traj.total_time < 0.2)
True
>>> bool(np.all(np.abs(traj.tau) <= robot.tau_max * 1.001))
True
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .dynamics import coriolis_matrix, gravity_vector, mass_matrix
from .paths import CartesianPath, JointPath
from .robot import DeltaRobot

__all__ = [
    "Trajectory",
    "path_dynamics",
    "acceleration_bounds",
    "velocity_limit_curve",
    "phase_plane",
    "dp_path",
    "dp_joint",
    "select_reference_joint",
    "dmoc",
    "evaluate_dense",
]

#: |mu_i(s)| below this (kg m) counts as zero inertia: joint i's torque does not depend on sddot
_ZERO_INERTIA = 1e-12


# ====================================================================== the result
@dataclass(frozen=True, eq=False)
class Trajectory:
    """A timing ``s(t)`` of a path, sampled at ``n + 1`` nodes ``s_0 = 0 < ... < s_n = length``.

    Attributes
    ----------
    total_time : float
        Traversal time in s, ``sum_k 2 Δs_k / (sdot_k + sdot_{k+1})`` (constant pseudo-acceleration
        between nodes, 5.30); ``dp-joint``: the sum of the reference joint's steps (5.41);
        ``dmoc``: the sum of the time steps, which are unknowns of that problem.
    t : numpy.ndarray, shape (n + 1,)
        Time at the nodes, ``t[0] = 0``, ``t[-1] = total_time``.
    s, sdot : numpy.ndarray, shape (n + 1,)
        Arc length (m) and pseudo-velocity (m/s) at the nodes; ``sdot[0] = sdot[-1] = 0``.
    sddot : numpy.ndarray, shape (n,)
        The constant pseudo-acceleration of each interval, ``(sdot_{k+1}² - sdot_k²) / (2 Δs_k)`` (5.29).
    theta, dtheta : numpy.ndarray, shape (n + 1, 3)
        Joint angles ``f(s_k)`` and velocities ``f'(s_k) sdot_k``.
    tau : numpy.ndarray, shape (n + 1, 3)
        Joint torques at the nodes. ``phase-plane``, ``dp-path``, ``dp-joint``: from (5.6) with the
        motion of the interval that starts at the node (the last node: the end of the last interval).
        ``dmoc``: the constant torque of the interval that starts at the node (the last node repeats
        the last interval's).
    method : str
        ``"phase-plane"``, ``"dp-path"``, ``"dp-joint"`` or ``"dmoc"``.
    reference : int or None
        ``dp-joint`` only: the reference joint (1, 2 or 3).
    converged : bool
        False if the method did not finish normally (see ``message``).
    message : str
        What happened, in words.
    info : dict
        Method-specific extras for plots and reports (velocity limit curve, switching points, grids,
        costs, ...).
    """

    total_time: float
    t: np.ndarray
    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    tau: np.ndarray
    method: str
    reference: int | None = None
    converged: bool = True
    message: str = ""
    info: dict = field(default_factory=dict)

    @property
    def n(self) -> int:
        """Number of intervals."""
        return len(self.s) - 1


# ====================================================================== helpers
def _joint_path(robot: DeltaRobot, path) -> JointPath:
    if isinstance(path, JointPath):
        return path
    if isinstance(path, CartesianPath):
        return path.joint_path(robot)
    raise TypeError(f"path must be a CartesianPath or a JointPath, got {type(path).__name__}")


def _limits(robot: DeltaRobot, tau_max) -> tuple[np.ndarray, np.ndarray]:
    """Symmetric torque limits as two (3,) arrays."""
    tm = robot.tau_max if tau_max is None else tau_max
    tm = np.broadcast_to(np.asarray(tm, dtype=float), (3,)).copy()
    if not np.all(np.isfinite(tm)) or np.any(tm <= 0):
        raise ValueError(f"tau_max must be positive and finite, got {tau_max!r}")
    return -tm, tm


def _check_int(value, name: str, minimum: int) -> int:
    if isinstance(value, bool) or int(value) != value or int(value) < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def path_dynamics(robot: DeltaRobot, joint_path, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The coefficients of the dynamics along the path, ``tau = mu sddot + nu sdot² + gamma`` (5.6).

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
    return _path_data(robot, _joint_path(robot, joint_path), s)[3:]


def _path_data(robot: DeltaRobot, jp: JointPath, s):
    """``(q, f', f'', mu, nu, gamma)`` at ``s`` (``m, c, g`` in the code)."""
    q, dq, ddq = jp.derivatives(s)
    mm = mass_matrix(robot, q)
    cc = coriolis_matrix(robot, q, dq)
    m = np.einsum("nij,nj->ni", mm, dq)
    c = np.einsum("nij,nj->ni", mm, ddq) + np.einsum("nij,nj->ni", cc, dq)
    g = gravity_vector(robot, q)
    return q, dq, ddq, m, c, g


def _check_gravity(g: np.ndarray, tau_min: np.ndarray, tau_max: np.ndarray, s: np.ndarray) -> None:
    """Raise ValueError if holding the robot still somewhere on the path already needs too much torque."""
    bad = (g < tau_min) | (g > tau_max)
    if np.any(bad):
        k, i = np.argwhere(bad)[0]
        raise ValueError(
            f"the torque limits cannot hold the robot on this path: at s = {s[k]:.4f} m joint {i + 1} "
            f"needs {g[k, i]:.3f} N m against gravity alone, outside [{tau_min[i]:.3f}, {tau_max[i]:.3f}] N m"
        )


def acceleration_bounds(m, c, g, sdot, tau_min, tau_max) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``alpha(s, sdot) <= sddot <= beta(s, sdot)`` from the torque limits (5.9)-(5.11), (5.15)-(5.16).

    For joint ``i`` the limits ``tau_min <= mu_i sddot + nu_i sdot² + gamma_i <= tau_max`` (5.8) give
    ``(tau_min - nu_i sdot² - gamma_i) / mu_i <= sddot <= (tau_max - nu_i sdot² - gamma_i) / mu_i`` if
    ``mu_i > 0``, with the two ends exchanged if ``mu_i < 0``. ``alpha`` is the largest lower bound,
    ``beta`` the smallest upper bound. A joint with zero inertia along the path (``mu_i = 0``, common on a
    Delta robot) does not bound ``sddot`` at all; if its torque ``nu_i sdot² + gamma_i`` is outside the
    limits, no acceleration is admissible and ``alpha = +inf``, ``beta = -inf``.

    Parameters
    ----------
    m, c, g : array_like, shape (n, 3)
        The coefficients ``mu``, ``nu``, ``gamma`` of (5.6), see :func:`path_dynamics`.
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
    m = np.atleast_2d(np.asarray(m, dtype=float))
    c = np.atleast_2d(np.asarray(c, dtype=float))
    g = np.atleast_2d(np.asarray(g, dtype=float))
    x = np.broadcast_to(np.asarray(sdot, dtype=float) ** 2, m.shape[:1])[:, None]
    lo = np.asarray(tau_min, dtype=float) - c * x - g
    hi = np.asarray(tau_max, dtype=float) - c * x - g
    zero = np.abs(m) <= _ZERO_INERTIA
    safe = np.where(zero, 1.0, m)
    lower = np.where(m > 0, lo / safe, hi / safe)
    upper = np.where(m > 0, hi / safe, lo / safe)
    inside = (lo <= 0) & (hi >= 0)
    lower = np.where(zero, np.where(inside, -np.inf, np.inf), lower)
    upper = np.where(zero, np.where(inside, np.inf, -np.inf), upper)
    return lower.max(axis=1), upper.min(axis=1)


def _bound_coefficients(m, c, g, tau_min, tau_max):
    """Write the per-joint bounds as lines in ``x = sdot²``: ``beta_i = aU_i + b_i x``, ``alpha_i = aL_i + b_i x``.

    Zero-inertia joints get ``aU = +inf``, ``aL = -inf``, ``b = 0`` (they never bind ``sddot``).
    """
    zero = np.abs(m) <= _ZERO_INERTIA
    safe = np.where(zero, 1.0, m)
    b = np.where(zero, 0.0, -c / safe)
    a_hi = (tau_max - g) / safe
    a_lo = (tau_min - g) / safe
    a_up = np.where(zero, np.inf, np.where(m > 0, a_hi, a_lo))
    a_low = np.where(zero, -np.inf, np.where(m > 0, a_lo, a_hi))
    return a_up, a_low, b


def _vlc_squared(m, c, g, tau_min, tau_max) -> np.ndarray:
    """The velocity limit curve in ``x = sdot²``, in closed form at every ``s`` (5.17).

    The admissible ``x`` at one ``s`` is where every lower bound is below every upper bound,
    ``alpha_i(x) <= beta_j(x)`` for all pairs ``(i, j)``: a linear inequality in ``x`` per pair. With the
    gravity torques inside the limits it holds at ``x = 0``, so each pair whose lines converge
    (``b_i > b_j``) caps ``x`` at ``(aU_j - aL_i) / (b_i - b_j)``. A zero-inertia joint caps ``x``
    where its torque ``nu_i x + gamma_i`` reaches a limit. The VLC is the smallest cap (``inf`` if none).
    """
    a_up, a_low, b = _bound_coefficients(m, c, g, tau_min, tau_max)
    zero = np.abs(m) <= _ZERO_INERTIA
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


def velocity_limit_curve(robot: DeltaRobot, path, s, tau_max=None) -> np.ndarray:
    """The velocity limit curve: the largest admissible pseudo-velocity at each ``s`` (5.17).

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
    jp = _joint_path(robot, path)
    s = np.atleast_1d(np.asarray(s, dtype=float))
    tmin, tmax = _limits(robot, tau_max)
    m, c, g = _path_data(robot, jp, s)[3:]
    _check_gravity(g, tmin, tmax, s)
    return np.sqrt(_vlc_squared(m, c, g, tmin, tmax))


def _time_from_nodes(s: np.ndarray, sdot: np.ndarray) -> np.ndarray:
    """Time stamps with constant pseudo-acceleration per interval, ``Δt = 2 Δs / (sdot_k + sdot_k+1)`` (5.30)."""
    with np.errstate(divide="ignore"):
        dt = 2.0 * np.diff(s) / (sdot[:-1] + sdot[1:])
    return np.concatenate([[0.0], np.cumsum(dt)])


def _node_torques(m, c, g, s, sdot):
    """Torques (5.6) at the nodes with each interval's constant pseudo-acceleration (5.29)."""
    x = sdot**2
    sdd = np.diff(x) / (2.0 * np.diff(s))
    sdd_nodes = np.concatenate([sdd, sdd[-1:]])
    return m * sdd_nodes[:, None] + c * x[:, None] + g, sdd


# ====================================================================== phase-plane method
_OFF_LO = (-np.inf, 0.0)  # an inactive line u >= -inf
_OFF_HI = (np.inf, 0.0)  # an inactive line u <= +inf


def _zero_inertia_cap(m, c, g, tau_min, tau_max) -> np.ndarray:
    """The cap on ``x = sdot²`` of the zero-inertia joints, where ``nu_i x + gamma_i`` reaches a limit."""
    zero = np.abs(m) <= _ZERO_INERTIA
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.where(c > 0, (tau_max - g) / c, (tau_min - g) / c)
    cap = np.where(zero & (c != 0), cap, np.inf)
    return cap.min(axis=1)


def _interval_lines(a_up, a_low, b, xcap, h):
    """The torque limits at both ends of every interval, as lines in the ``(x, u)`` plane.

    On interval ``k`` the pseudo-acceleration ``u`` is constant, ``x = sdot_k²`` and
    ``y = sdot_{k+1}² = x + 2 h_k u``. At node ``k`` the limits read ``aL_i + b_i x <= u <= aU_i + b_i x``;
    at node ``k + 1`` they read the same with ``y`` for ``x``, i.e. ``(1 - 2 h b_i) u`` between two lines
    in ``x``. Every constraint is thus ``u >= alpha + beta x`` (a lower line) or ``u <= alpha + beta x``
    (an upper line). A zero-inertia joint caps ``x`` (node k) or ``y`` (node k + 1) directly.

    Returns ``lo`` (n, P, 2) and ``hi`` (n, Q, 2) arrays of ``(alpha, beta)``; inactive lines are
    ``(-inf, 0)`` resp. ``(inf, 0)``.
    """
    n = len(h)
    h2 = (2.0 * h)[:, None]
    lo = [np.stack([a_low[:-1], b[:-1]], axis=-1)]
    hi = [np.stack([a_up[:-1], b[:-1]], axis=-1)]
    bn = b[1:]
    d = 1.0 - h2 * bn
    d = np.where(np.abs(d) < 1e-12, 1e-12, d)
    from_lower = np.stack([a_low[1:] / d, bn / d], axis=-1)
    from_upper = np.stack([a_up[1:] / d, bn / d], axis=-1)
    pos = (d > 0)[..., None]
    lo.append(np.where(pos, from_lower, _OFF_LO))
    hi.append(np.where(pos, _OFF_HI, from_lower))
    hi.append(np.where(pos, from_upper, _OFF_HI))
    lo.append(np.where(pos, _OFF_LO, from_upper))
    # y >= 0 and the zero-inertia cap at node k + 1
    lo.append(np.stack([np.zeros(n), -1.0 / h2[:, 0]], axis=-1)[:, None, :])
    cap_line = np.stack([xcap[1:] / h2[:, 0], -1.0 / h2[:, 0]], axis=-1)
    hi.append(np.where(np.isfinite(xcap[1:])[:, None], cap_line, _OFF_HI)[:, None, :])
    return np.concatenate(lo, axis=1), np.concatenate(hi, axis=1)


def _largest_x(lo, hi):
    """Largest ``x >= 0`` for which some ``u`` lies above every lower and below every upper line.

    ``(x, u) = (0, 0)`` is feasible (the robot can stand still), so the feasible ``x`` form an interval
    ``[0, x*]``; ``x*`` is the first crossing of a lower line rising faster than an upper line.
    """
    ap, bp = lo[:, :, None, 0], lo[:, :, None, 1]
    aq, bq = hi[:, None, :, 0], hi[:, None, :, 1]
    ok = (bp > bq) & np.isfinite(ap) & np.isfinite(aq)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = np.where(ok, (aq - ap) / (bp - bq), np.inf)
    return cross.reshape(len(lo), -1).min(axis=1)


def _switching_curve(lo, hi, xcap, h):
    """The switching curve on the grid: one backward and one forward integration (§5.1.3).

    *Backward*: integrate the maximal deceleration from ``(s_f, 0)``; where the curve runs into the VLC
    it is continued along the VLC, and it leaves the VLC again at the next switching point on its
    left, from which it is the backward deceleration curve of that switching point (Step 2 of the
    thesis). The result ``K`` is the highest ``x = sdot²`` at each node from which the robot can
    still stop at the end: the envelope of the backward curves of the end point and of every
    switching point. One step solves "largest ``x_k`` with a constant ``u`` that meets the limits at
    both ends and arrives at most at ``K_{k+1}``", in closed form (:func:`_largest_x`).

    *Forward*: integrate the maximal acceleration from ``(0, 0)``; where it meets ``K`` it follows
    that deceleration curve through the switching point, then accelerates again.

    Returns ``x`` at the nodes, the constant ``u`` of every interval and which intervals decelerate
    along a backward curve.
    """
    n = len(h)
    h2 = 2.0 * h
    static = np.minimum(_largest_x(lo, hi), xcap[:-1])
    # the line u <= (K - x) / (2h) against every lower line: x <= A K + B
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = lo[:, :, 1] + 1.0 / h2[:, None]
        ok = (denom > 0) & np.isfinite(lo[:, :, 0])
        A = np.where(ok, (1.0 / h2[:, None]) / denom, 0.0)
        B = np.where(ok, -lo[:, :, 0] / denom, np.inf)
    A_l, B_l, st = A.tolist(), B.tolist(), static.tolist()
    K = [0.0] * (n + 1)
    for k in range(n - 1, -1, -1):
        kn = K[k + 1]
        K[k] = max(0.0, min(st[k], min(a * kn + bb for a, bb in zip(A_l[k], B_l[k]))))
    # forward integration, clipped to K
    lo_l = [[(a, bb) for a, bb in row if a > -np.inf] for row in lo.tolist()]
    hi_l = [[(a, bb) for a, bb in row if a < np.inf] for row in hi.tolist()]
    x = [0.0] * (n + 1)
    u = [0.0] * n
    decel = [False] * n
    worst = 0.0
    for k in range(n):
        xk = x[k]
        u_torque = min((a + bb * xk for a, bb in hi_l[k]), default=np.inf)
        u_back = (K[k + 1] - xk) / h2[k]
        u_low = max((a + bb * xk for a, bb in lo_l[k]), default=-np.inf)
        uk = min(u_torque, u_back)
        decel[k] = u_back <= u_torque
        if uk < u_low:  # only by rounding: x_k <= K_k guarantees a feasible step
            worst = max(worst, u_low - uk)
            uk = u_low
        y = min(max(xk + h2[k] * uk, 0.0), K[k + 1])
        u[k] = (y - xk) / h2[k]
        x[k + 1] = y
    return np.array(x), np.array(u), np.array(decel), np.array(K), worst


def phase_plane(robot: DeltaRobot, path, n: int = 50, tau_max=None) -> Trajectory:
    """Time-optimal timing by the phase-plane method (Bobrow; Shin and McKay; thesis §5.1).

    In the phase plane ``(s, sdot)`` the fastest motion accelerates as hard as the torques allow,
    ``sddot = beta`` (5.18), and brakes as hard as they allow, ``sddot = alpha`` (5.19), switching between
    the two at switching points (§5.1.3, Figs. 5.1-5.2): where a braking curve meets the velocity limit
    curve tangentially, at a corner of the VLC, or where a joint's inertia along the path ``mu_i(s)``
    changes sign (frequent on a Delta robot). The result is bang-bang: at every instant some actuator
    is at its torque limit.

    Discretization: ``n + 1`` equally spaced nodes; on each interval the pseudo-acceleration is
    constant (5.29), and a step is admissible when the torques (5.6) meet their limits at *both* ends
    of the interval -- the same discrete model as :func:`dp_path`, so that the two can be compared.
    The time follows from the nodes with (5.30). See :func:`_switching_curve` for how the backward
    curves from the end and from all switching points are integrated in one sweep.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals.
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).

    Returns
    -------
    Trajectory
        ``method = "phase-plane"``. ``info`` holds ``vlc`` (the VLC at the nodes, m/s), ``controllable``
        (the envelope of the braking curves, m/s), ``decelerating`` (per interval: braking along such a
        curve), ``switching_s`` and ``switching_kind`` (the switching points on the VLC and what
        caused them: ``"tangent"``, ``"zero-inertia"`` or ``"discontinuity"``), ``meeting_s`` (where an
        accelerating curve meets a braking curve) and ``zero_inertia_s`` (where some ``mu_i`` changes
        sign).

    Raises
    ------
    ValueError
        If the torque limits cannot hold the robot against gravity somewhere on the path, or the
        path cannot be traversed at all.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> traj = phase_plane(DeltaRobot(), path, n=20)
    >>> float(traj.sdot[0]), float(traj.sdot[-1])
    (0.0, 0.0)
    >>> phase_plane(DeltaRobot(tau_max=0.5), path)
    Traceback (most recent call last):
    ...
    ValueError: the torque limits cannot hold the robot on this path: at s = 0.0000 m joint 2 needs -0.709 N m against gravity alone, outside [-0.500, 0.500] N m
    """
    n = _check_int(n, "n", 1)
    if n < 2:
        raise ValueError("phase_plane needs n >= 2 intervals: on a single interval the pseudo-acceleration is "
                         "constant, so a motion that starts and ends at rest never moves (its time is infinite)")
    jp = _joint_path(robot, path)
    tmin, tmax = _limits(robot, tau_max)
    s = np.linspace(0.0, jp.length, n + 1)
    q, dq, _, m, c, g = _path_data(robot, jp, s)
    _check_gravity(g, tmin, tmax, s)
    xmax = _vlc_squared(m, c, g, tmin, tmax)
    if np.min(xmax[1:-1]) <= 0.0:
        k = int(np.argmin(xmax[1:-1])) + 1
        raise ValueError(f"the path cannot be traversed: the velocity limit curve touches zero at s = {s[k]:.4f} m")
    a_up, a_low, b = _bound_coefficients(m, c, g, tmin, tmax)
    xcap = _zero_inertia_cap(m, c, g, tmin, tmax)
    h = np.diff(s)
    lo, hi = _interval_lines(a_up, a_low, b, xcap, h)
    x, u, decel, K, worst = _switching_curve(lo, hi, xcap, h)
    if not np.all(x[1:-1] > 0):
        k = int(np.argmin(x[1:-1])) + 1
        raise ValueError(f"the path cannot be traversed: the robot would have to stop at s = {s[k]:.4f} m")
    sdot = np.sqrt(x)
    t = _time_from_nodes(s, sdot)
    tau = m * np.concatenate([u, u[-1:]])[:, None] + c * x[:, None] + g
    # switching points: where braking along a backward curve turns into accelerating (on the VLC),
    # and where an accelerating curve meets a braking one
    change = np.flatnonzero(decel[1:] != decel[:-1]) + 1
    on_vlc = change[decel[change - 1]]
    meeting = change[~decel[change - 1]]
    sign_change = np.flatnonzero(np.any(np.sign(m[1:]) != np.sign(m[:-1]), axis=1))
    zero_s = []
    for k in sign_change:
        for i in np.flatnonzero(np.sign(m[k + 1]) != np.sign(m[k])):
            zero_s.append(s[k] + h[k] * m[k, i] / (m[k, i] - m[k + 1, i]))
    kinds = []
    for k in on_vlc:
        near = np.any(np.abs(sign_change - k) <= 1) if len(sign_change) else False
        lo_k, hi_k = max(k - 1, 0), min(k + 1, n)
        jump = abs(np.sqrt(xmax[hi_k]) - np.sqrt(xmax[lo_k])) > 0.1 * np.sqrt(xmax[k])
        kinds.append("zero-inertia" if near else ("discontinuity" if jump else "tangent"))
    info = {
        "vlc": np.sqrt(xmax),
        "controllable": np.sqrt(K),
        "decelerating": decel,
        "switching_s": s[on_vlc],
        "switching_kind": kinds,
        "meeting_s": s[meeting],
        "zero_inertia_s": np.array(sorted(zero_s)),
        "tau_max": tmax,
    }
    msg = f"{len(on_vlc)} switching point(s) on the velocity limit curve"
    if worst > 1e-9 * max(1.0, float(np.max(np.abs(u)))):
        msg += f" (rounding: a step needed {worst:.2e} m/s^2 of slack)"
    return _assemble_trajectory("phase-plane", s, sdot, q, dq, m, c, g, tmax, info, t=t, tau=tau, message=msg, sddot=u)


# ====================================================================== dynamic programming
def _velocity_grid(sdot_max, vlc: np.ndarray, n_v: int, reachable=None) -> np.ndarray:
    """The pseudo-velocity grid ``[0, sdot_max]`` with ``n_v`` values.

    ``sdot_max=None``: the peak ``reachable()`` returns (+1 %); ``"vlc"``: the VLC's maximum (+1 %).
    """
    if sdot_max is None or (isinstance(sdot_max, str) and sdot_max == "vlc"):
        finite = vlc[np.isfinite(vlc)]
        top = float(np.max(finite)) if finite.size else np.inf
        if sdot_max is None and reachable is not None:
            top = min(top, reachable())
        if not np.isfinite(top):
            raise ValueError("the velocity limit curve is unbounded on the whole path; give sdot_max")
        sdot_max = 1.01 * top
    elif isinstance(sdot_max, str):
        raise ValueError(f"sdot_max must be a number, 'vlc' or None, got {sdot_max!r}")
    sdot_max = float(sdot_max)
    if not (np.isfinite(sdot_max) and sdot_max > 0):
        raise ValueError(f"sdot_max must be positive and finite, got {sdot_max!r}")
    return np.linspace(0.0, sdot_max, n_v)


def _reachable_peak(robot, jp, n, tmax):
    """The highest pseudo-velocity any admissible rest-to-rest motion reaches on the ``n``-interval grid.

    The time-optimal profile lies above every admissible one at every node (it is the upper edge of
    the set of states that can be reached from rest and still be braked to rest), so its peak bounds
    every DP grid usefully; the VLC's maximum can be far higher where the robot can never get that fast.
    """
    return lambda: float(np.max(phase_plane(robot, jp, n=n, tau_max=tmax).sdot))


def _bellman(stage_cost, n_s: int, n_v: int):
    """Backward Bellman recursion (5.31) over the stages; ``stage_cost(k)`` is the (n_v, n_v) cost of
    going from velocity index a at node k to b at node k + 1 (``inf``: inadmissible). Rest at the end
    (index 0) and at the start. Returns the optimal index sequence or None."""
    cost_to_go = np.full(n_v, np.inf)
    cost_to_go[0] = 0.0
    pointer = np.zeros((n_s, n_v), dtype=int)
    for k in range(n_s - 1, -1, -1):
        total = stage_cost(k) + cost_to_go[None, :]
        pointer[k] = np.argmin(total, axis=1)
        cost_to_go = total[np.arange(n_v), pointer[k]]
    if not np.isfinite(cost_to_go[0]):
        return None, np.inf
    idx = np.zeros(n_s + 1, dtype=int)
    for k in range(n_s):
        idx[k + 1] = pointer[k, idx[k]]
    return idx, float(cost_to_go[0])


def _velocity_ok(dq: np.ndarray, v: np.ndarray, joint_velocity_max) -> np.ndarray:
    """(n_nodes, n_v) mask: joint velocities ``f' sdot`` within their limits."""
    if joint_velocity_max is None:
        return np.ones((len(dq), len(v)), dtype=bool)
    qd_max = np.broadcast_to(np.asarray(joint_velocity_max, dtype=float), (3,))
    if not (np.all(np.isfinite(qd_max)) and np.all(qd_max > 0)):
        raise ValueError(f"joint velocity limits must be positive and finite, got {joint_velocity_max!r}")
    return np.all(np.abs(dq[:, None, :] * v[None, :, None]) <= qd_max * (1 + 1e-12), axis=2)


def dp_path(
    robot: DeltaRobot,
    path,
    n_s: int = 50,
    n_v: int = 50,
    sdot_max: float | None = None,
    weight: float = 1.0,
    joint_velocity_max=None,
    tau_max=None,
) -> Trajectory:
    """Dynamic programming over the path parameter (Shin and McKay; thesis §5.2.1, Algorithm 4).

    The path is cut into ``n_s`` intervals (``n_s + 1`` nodes) and the pseudo-velocity into ``n_v``
    values ``0 = sdot[1] < ... < sdot[n_v] = sdot_max`` (5.28). Between neighbouring nodes the
    pseudo-acceleration is constant, ``sddot_k = (sdot_{k+1}² - sdot_k²) / (2 Δs)`` (5.29), and the
    step takes ``Δt_k = 2 Δs / (sdot_k + sdot_{k+1})`` (5.30). A transition is admissible when the
    torques (5.25) meet their limits at both ends of the interval (and the joint velocities theirs, if
    given). The cost (5.24) is ``∫ (λ + (1 - λ) Σ_i u_i²) dt`` with ``u_i = tau_i / tau_max_i``
    (dimensionless torques; per interval ``Δt`` times ``λ`` plus ``(1 - λ)`` times the mean of
    ``Σ u²`` at the two ends). Bellman's recursion (5.31) runs backward from rest at the end and is
    vectorized over the ``n_v x n_v`` transitions of each stage.

    Rest at both ends: the first and the last interval start resp. end at ``sdot = 0`` (a step from
    rest to rest would take infinite time and is inadmissible).

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n_s : int
        Number of intervals along the path.
    n_v : int
        Number of pseudo-velocity values (including 0 and ``sdot_max``).
    sdot_max : float, "vlc" or None
        Top of the velocity grid in m/s. None (default): the highest pseudo-velocity that an admissible
        motion from rest to rest reaches on these nodes (the peak of the phase-plane solution; no
        admissible profile exceeds it anywhere), +1 %. ``"vlc"``: the maximum of the VLC on the
        nodes, +1 % -- safe too, but much coarser where the VLC soars above anything reachable (on
        nearly straight stretches). The thesis' 5 m/s would cut off this model's optimum, which
        peaks at about 6 m/s on the examples.
    weight : float
        ``λ`` in (5.24): 1 time-optimal, 0 minimal effort.
    joint_velocity_max : float or array_like (3,), optional
        Limit of ``|qdot_i|`` in rad/s (5.23); none by default.
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).

    Returns
    -------
    Trajectory
        ``method = "dp-path"``; ``info`` holds ``cost``, ``effort`` (``∫ Σ u² dt`` of the solution),
        ``grid`` (the velocity values), ``weight``, ``vlc`` (the VLC at the nodes).

    Raises
    ------
    ValueError
        Bad arguments, torque limits that cannot hold the robot, or no admissible sequence on the grid.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> fast = dp_path(robot, path, n_s=30, n_v=100)
    >>> best = phase_plane(robot, path, n=30)
    >>> bool(best.total_time <= fast.total_time < 1.05 * best.total_time)
    True
    >>> gentle = dp_path(robot, path, n_s=30, n_v=100, weight=0.2)
    >>> bool(gentle.info["effort"] < fast.info["effort"] and gentle.total_time > fast.total_time)
    True
    """
    n_s = _check_int(n_s, "n_s", 1)
    n_v = _check_int(n_v, "n_v", 2)
    if not (np.isfinite(weight) and 0.0 <= weight <= 1.0):
        raise ValueError(f"weight must lie in [0, 1], got {weight!r}")
    jp = _joint_path(robot, path)
    tmin, tmax = _limits(robot, tau_max)
    s = np.linspace(0.0, jp.length, n_s + 1)
    q, dq, _, m, c, g = _path_data(robot, jp, s)
    _check_gravity(g, tmin, tmax, s)
    vlc = np.sqrt(_vlc_squared(m, c, g, tmin, tmax))
    v = _velocity_grid(sdot_max, vlc, n_v, _reachable_peak(robot, jp, n_s, tmax))
    x = v**2
    ds = jp.length / n_s
    vel_ok = _velocity_ok(dq, v, joint_velocity_max)
    slack = 1e-9 * tmax
    u = (x[None, :] - x[:, None]) / (2 * ds)  # (a, b): constant sddot from v[a] to v[b]
    with np.errstate(divide="ignore"):
        dt = 2 * ds / (v[:, None] + v[None, :])

    def torques(k):
        """Torques at both ends of interval k for every transition, two (3, n_v, n_v) arrays."""
        ta = m[k][:, None, None] * u[None] + (c[k][:, None] * x[None, :] + g[k][:, None])[:, :, None]
        tb = m[k + 1][:, None, None] * u[None] + (c[k + 1][:, None] * x[None, :] + g[k + 1][:, None])[:, None, :]
        return ta, tb

    def admissible(ta, tb, k):
        lo, hi = (tmin - slack)[:, None, None], (tmax + slack)[:, None, None]
        ok = np.all((ta >= lo) & (ta <= hi) & (tb >= lo) & (tb <= hi), axis=0)
        return ok & vel_ok[k][:, None] & vel_ok[k + 1][None, :] & np.isfinite(dt)

    def effort(ta, tb):
        ua = np.sum((ta / tmax[:, None, None]) ** 2, axis=0)
        ub = np.sum((tb / tmax[:, None, None]) ** 2, axis=0)
        return 0.5 * (ua + ub)

    def stage_cost(k):
        ta, tb = torques(k)
        per_time = weight if weight == 1.0 else weight + (1 - weight) * effort(ta, tb)
        return np.where(admissible(ta, tb, k), dt * per_time, np.inf)

    idx, cost = _bellman(stage_cost, n_s, n_v)
    if idx is None:
        raise ValueError(
            f"dp_path found no admissible motion on the {n_s + 1} x {n_v} grid up to sdot_max = {v[-1]:.3f} m/s; "
            "refine the velocity grid (n_v) or the path grid (n_s)"
        )
    return _assemble_trajectory(
        "dp-path", s, v[idx], q, dq, m, c, g, tmax,
        {"cost": cost, "grid": v, "weight": weight, "vlc": vlc, "sdot_max": float(v[-1])},
    )


def _assemble_trajectory(method, s, sdot, q, dq, m, c, g, tmax, info, t=None, tau=None, reference=None, message="",
                   sddot=None):
    """Assemble a Trajectory from node velocities (and, optionally, the method's own times, torques and sddot)."""
    node_tau, sdd = _node_torques(m, c, g, s, sdot)
    tau = node_tau if tau is None else tau
    sdd = sdd if sddot is None else sddot
    t = _time_from_nodes(s, sdot) if t is None else t
    dt = np.diff(t)
    u2 = np.sum((tau / tmax) ** 2, axis=1)
    # effort of each interval: the mean of sum u² at its two ends (the last node shares the last interval's)
    info = dict(info)
    info.setdefault("effort", float(np.sum(dt * 0.5 * (u2[:-1] + u2[1:]))))
    info.setdefault("tau_max", tmax)
    return Trajectory(
        total_time=float(t[-1]),
        t=t,
        s=s,
        sdot=sdot,
        sddot=sdd,
        theta=q,
        dtheta=dq * sdot[:, None],
        tau=tau,
        method=method,
        reference=reference,
        message=message,
        info=info,
    )


def select_reference_joint(robot: DeltaRobot, path, n: int = 50) -> tuple[int, np.ndarray]:
    """The thesis' joint selection criterion (5.44) for Singh and Leu's dynamic programming.

    Among the non-stationary joints take the one with the smallest sum of absolute differences
    between successive joint angles at the ``n + 1`` nodes, ``Σ_k |q_i[k+1] - q_i[k]|`` -- provided
    the sums are comparable (the thesis' proviso: a joint whose sum is far below the others' moves so
    little that its velocity is a poor clock). A joint counts as stationary if it stands still (moves
    less than 1e-9 rad) over some interval while the robot moves.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals.

    Returns
    -------
    (joint, sums)
        ``joint`` in 1..3; ``sums`` the three sums in rad (the thesis' Tables 5.1-5.2 list theirs
        without a unit).

    Raises
    ------
    ValueError
        If every joint is stationary somewhere.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> joint, sums = select_reference_joint(DeltaRobot(), path, n=50)
    >>> joint == int(np.argmin(sums)) + 1
    True
    """
    n = _check_int(n, "n", 1)
    jp = _joint_path(robot, path)
    return _criterion(jp.q(np.linspace(0.0, jp.length, n + 1)))


def _criterion(q: np.ndarray) -> tuple[int, np.ndarray]:
    """(5.44) on the joint angles ``q`` at the nodes: the reference joint (1-based) and the sums."""
    steps = np.abs(np.diff(q, axis=0))
    sums = steps.sum(axis=0)
    moving = ~np.any(steps < 1e-9, axis=0)
    if not np.any(moving):
        raise ValueError("every joint is stationary somewhere on the path; no reference joint qualifies")
    candidates = np.flatnonzero(moving)
    return int(candidates[np.argmin(sums[candidates])]) + 1, sums


def dp_joint(
    robot: DeltaRobot,
    path,
    n_s: int = 50,
    n_v: int = 50,
    reference: int | str | None = None,
    qdot_max=None,
    sdot_max: float | None = None,
    at_turning: str = "path",
    clock_tol: float = 0.05,
    tau_max=None,
    other_joints: str = "thesis",
) -> Trajectory:
    """Dynamic programming in joint space (Singh and Leu, with the thesis' modification; §5.2.2, Algorithm 5).

    One reference joint ``i`` is the clock. At the ``n_s + 1`` nodes its angles ``q_i[k]`` are known
    from the path and its velocity is the DP state; between two nodes it moves with constant
    acceleration (5.40), so a step takes (5.41)

        Δt_k = 2 (q_i[k+1] - q_i[k]) / (qdot_i[k] + qdot_i[k+1]).

    Every other joint must cover its own step in the same ``Δt_k``. Two ways to make it do so
    (``other_joints``):

    * ``"thesis"`` (default), the thesis' (5.42): every joint moves with constant acceleration in
      ``Δt_k``. It arrives at node ``k + 1`` with its velocity on the path, ``f_m' sdot_{k+1}``
      (``sdot = qdot_i / f_i'``), so it must leave node ``k`` with
      ``qdot_m[k] = 2 (q_m[k+1] - q_m[k]) / Δt_k - qdot_m[k+1]`` and accelerate by
      ``(qdot_m[k+1] - qdot_m[k]) / Δt_k`` (5.40). The torques (5.37) follow from the inverse
      dynamics with these velocities and accelerations. In the first interval (5.42) would let the
      other joints leave the start with a velocity although the robot is at rest; there they stay
      on the path as with ``"path"``. Elsewhere ``qdot_m[k]`` is in general not the velocity
      ``f_m' sdot_k`` with which the joint arrived at node ``k`` from the interval before: the motion
      has small velocity jumps at the nodes (``info["velocity_jump"]``: the largest, as a fraction of
      the peak joint speed; they shrink like the grid spacing), which make the DP slightly optimistic.
    * ``"path"``: the other joints stay on the path. As long as ``q_i`` is monotone the path is a
      function of it, so their velocities follow from it, ``qdot_m = f_m' sdot``, and so do their
      accelerations, ``qddot = f'' sdot² + f' sddot`` with ``sddot = (qddot_i - f_i'' sdot²) / f_i'``.
      No jumps, but where ``f_i'`` changes quickly the constant ``qddot_i`` forces a poor profile of
      ``sdot`` (chapter 5: +6.4 % on the spiral at 50 x 50 against +2.9 % for ``"thesis"``).
    * ``"thesis-literal"``: (5.42) in every interval, the first one included, as the formula reads.
      The other joints then leave the start with a velocity although the robot is at rest: a
      relaxation that breaks the rest condition, offered only to study the thesis' numbers (with
      it the DP can come out below the phase-plane time on the same nodes). ``info["start_jump"]``
      is the largest velocity at the start, as a fraction of the peak joint speed.

    The thesis' modification: the torques of *all* joints are checked at both ends of the interval,
    and the velocities of all joints against ``qdot_max``. The cost is the time; Bellman's recursion
    (5.43) is vectorized over each stage's ``n_v x n_v`` transitions.

    The velocity grid of the reference joint at node ``k`` spans the range the path allows there,
    ``qdot_i = f_i'(s_k) sdot`` for ``n_v`` values of ``sdot`` in ``[0, sdot_max]`` (a grid uniform in
    ``qdot_i`` would leave almost no resolution where the joint nearly stands still).

    Where the reference joint turns round inside an interval (``f_i'`` changes sign) the path is no
    function of ``q_i`` and (5.41) is meaningless; where it nearly stands still,
    ``sddot = (qddot_i - f_i'' sdot²) / f_i'`` is so ill-conditioned that the grid hardly contains an
    admissible transition and the method crawls (times many times the optimum). The reference joint
    is no clock there -- the failure the joint selection criterion (5.44) is meant to avoid. Such an
    interval (turning round, or ``|f_i'| < clock_tol max |f_i'|`` at one of its ends) is handled as
    ``at_turning`` says: ``"path"`` (default) times it by the path parameter like :func:`dp_path`
    (constant ``sddot``, ``Δt = 2 Δs / (sdot_k + sdot_{k+1})``) and lists it in ``info["turning_s"]``;
    ``"reject"`` makes all its transitions inadmissible (the method then fails on any path on which
    the reference joint turns round, which on a Delta robot means most paths).

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n_s, n_v : int
        Intervals along the path and velocity values per node.
    reference : int, "all" or None
        The reference joint (1, 2, 3); None: :func:`select_reference_joint`; ``"all"``: solve with
        each joint and return the fastest (the times of all three in ``info["by_reference"]``).
    qdot_max : float or array_like (3,), optional
        Joint velocity limits in rad/s (5.35); none by default.
    sdot_max : float, "vlc" or None
        Top of the pseudo-velocity range, as in :func:`dp_path`.
    at_turning : {"path", "reject"}
    clock_tol : float
        Below this fraction of its largest speed along the path the reference joint counts as
        standing still (``clock_tol=0`` only flags intervals where it turns round).
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).
    other_joints : {"thesis", "path", "thesis-literal"}
        How the other joints cover their steps, see above. The velocity jumps of ``"thesis"`` relax
        the problem, so its time is not bound to stay above the phase-plane time on the same nodes
        (the thesis' own Table 5.2 has its DP with joint 1 below its phase-plane method).

    Returns
    -------
    Trajectory
        ``method = "dp-joint"``, ``reference`` the joint used; ``t`` from the steps (5.41).
        ``info``: ``velocity_jump`` and ``velocity_jumps`` (``"thesis"`` only: the largest jump as a
        fraction of the peak joint speed, and every joint's jump at every node in rad/s),
        ``sums`` (criterion 5.44, rad), ``turning_s`` (centres of the intervals where the
        reference joint turns round or nearly stands still).

    Raises
    ------
    ValueError
        Bad arguments or no admissible motion on the grid (e.g. ``at_turning="reject"`` and the
        reference joint turns round).

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> traj = dp_joint(robot, path, n_s=30, n_v=80, reference="all")
    >>> sorted(traj.info["by_reference"])
    [1, 2, 3]
    >>> bool(traj.total_time < 1.1 * phase_plane(robot, path, n=30).total_time)
    True

    (5.42) taken literally from the start lets the other joints leave the start moving:

    >>> literal = dp_joint(robot, path, n_s=30, n_v=80, reference=3, other_joints="thesis-literal")
    >>> bool(literal.info["start_jump"] > 0.01)
    True
    """
    n_s = _check_int(n_s, "n_s", 1)
    n_v = _check_int(n_v, "n_v", 2)
    if at_turning not in ("path", "reject"):
        raise ValueError(f"at_turning must be 'path' or 'reject', got {at_turning!r}")
    if other_joints not in ("path", "thesis", "thesis-literal"):
        raise ValueError(f"other_joints must be 'path', 'thesis' or 'thesis-literal', got {other_joints!r}")
    if not (np.isfinite(clock_tol) and 0.0 <= clock_tol < 1.0):
        raise ValueError(f"clock_tol must lie in [0, 1), got {clock_tol!r}")
    jp = _joint_path(robot, path)
    tmin, tmax = _limits(robot, tau_max)
    s = np.linspace(0.0, jp.length, n_s + 1)
    q, dq, ddq, m, c, g = _path_data(robot, jp, s)
    _check_gravity(g, tmin, tmax, s)
    vlc = np.sqrt(_vlc_squared(m, c, g, tmin, tmax))
    nodes = {
        "s": s, "q": q, "dq": dq, "ddq": ddq, "m": m, "c": c, "g": g,
        "v": _velocity_grid(sdot_max, vlc, n_v, _reachable_peak(robot, jp, n_s, tmax)), "vlc": vlc, "tmin": tmin, "tmax": tmax,
        "clock_tol": float(clock_tol),
        "other_joints": other_joints,
        "quadratic": _quadratic_dynamics(robot, q) if other_joints != "path" else None,
        "qdot_max": None if qdot_max is None else np.broadcast_to(np.asarray(qdot_max, dtype=float), (3,)),
    }
    nodes["vel_ok"] = _velocity_ok(dq, nodes["v"], qdot_max)
    nodes["sums"] = np.abs(np.diff(q, axis=0)).sum(axis=0)

    if reference == "all":
        results, errors = {}, {}
        for i in (1, 2, 3):
            try:
                results[i] = _dp_joint_one(i, nodes, at_turning)
            except ValueError as err:
                errors[i] = str(err)
        if not results:
            raise ValueError("dp_joint found no admissible motion with any reference joint: " + "; ".join(errors.values()))
        best = min(results, key=lambda i: results[i].total_time)
        by_ref = {i: (results[i].total_time if i in results else None) for i in (1, 2, 3)}
        from dataclasses import replace

        return replace(results[best], info=dict(results[best].info, by_reference=by_ref, by_reference_errors=errors))
    if reference is None:
        reference = _criterion(q)[0]
    if isinstance(reference, bool) or reference not in (1, 2, 3):
        raise ValueError(f"reference must be 1, 2, 3, 'all' or None, got {reference!r}")
    return _dp_joint_one(int(reference), nodes, at_turning)


def _dp_joint_one(ref: int, nd: dict, at_turning: str) -> Trajectory:
    """Singh and Leu's DP with reference joint ``ref`` (1-based) on the prepared node data ``nd``."""
    s, q, dq, ddq, m, c, g, v = (nd[k] for k in ("s", "q", "dq", "ddq", "m", "c", "g", "v"))
    tmin, tmax, vel_ok = nd["tmin"], nd["tmax"], nd["vel_ok"]
    i = ref - 1
    n_s, n_v = len(s) - 1, len(v)
    ds = np.diff(s)
    dqi = np.diff(q[:, i])
    fi, fii = dq[:, i], ddq[:, i]
    tiny = max(nd["clock_tol"], 1e-12) * np.max(np.abs(fi))
    # the reference joint turns round (or nearly stands still) on the interval: it is no clock there
    turning = (np.sign(fi[:-1]) != np.sign(fi[1:])) | (np.minimum(np.abs(fi[:-1]), np.abs(fi[1:])) <= tiny)
    turning |= np.sign(dqi) != np.sign(fi[:-1])
    slack = 1e-9 * tmax
    lo, hi = (tmin - slack)[:, None, None], (tmax + slack)[:, None, None]
    v2 = v**2

    def stage(k):
        """Time and torques at both ends of every transition of interval k."""
        if turning[k]:
            with np.errstate(divide="ignore"):
                dt = 2 * ds[k] / (v[:, None] + v[None, :])
            if at_turning == "reject":
                dt = np.full((n_v, n_v), np.inf)
            sdd_a = sdd_b = (v2[None, :] - v2[:, None]) / (2 * ds[k])
        else:
            qa, qb = fi[k] * v, fi[k + 1] * v  # the reference joint's velocities on the two grids
            with np.errstate(divide="ignore", invalid="ignore"):
                dt = 2 * dqi[k] / (qa[:, None] + qb[None, :])  # (5.41)
            dt = np.where(np.isfinite(dt) & (dt > 0), dt, np.inf)
            qdd_i = (qb[None, :] ** 2 - qa[:, None] ** 2) / (2 * dqi[k])  # (5.40)
            literal = nd["other_joints"] == "thesis-literal"  # (5.42) from the start, breaking the rest condition
            if literal or (nd["other_joints"] == "thesis" and k > 0):  # from rest: the first interval stays on the path
                return _thesis_stage(nd, k, v, dt, lo, hi)
            # the path's acceleration that makes joint i accelerate so, at either end
            sdd_a = (qdd_i - fii[k] * v2[:, None]) / fi[k]
            sdd_b = (qdd_i - fii[k + 1] * v2[None, :]) / fi[k + 1]
        # tau = M qddot + C qdot + G with qddot = f'' sdot² + f' sddot, i.e. (5.6)
        ta = m[k][:, None, None] * sdd_a[None] + (c[k][:, None] * v2[None, :] + g[k][:, None])[:, :, None]
        tb = m[k + 1][:, None, None] * sdd_b[None] + (c[k + 1][:, None] * v2[None, :] + g[k + 1][:, None])[:, None, :]
        ok = np.isfinite(dt) & vel_ok[k][:, None] & vel_ok[k + 1][None, :]
        ok &= np.all((ta >= lo) & (ta <= hi) & (tb >= lo) & (tb <= hi), axis=0)
        return dt, ok, ta, tb

    def stage_cost(k):
        dt, ok, _, _ = stage(k)
        return np.where(ok, dt, np.inf)

    idx, cost = _bellman(stage_cost, n_s, n_v)
    turning_s = s[:-1][turning] + 0.5 * ds[turning]
    if idx is None:
        where = f"; it turns round near s = {np.round(turning_s, 3).tolist()} m" if turning.any() else ""
        raise ValueError(
            f"dp_joint found no admissible motion with reference joint {ref} on the {n_s + 1} x {n_v} grid{where}"
        )
    sdot = v[idx]
    dts = np.empty(n_s)
    tau = np.empty((n_s + 1, 3))
    for k in range(n_s):
        dt, _, ta, tb = stage(k)
        a, b = idx[k], idx[k + 1]
        dts[k] = dt[a, b]
        tau[k] = ta[:, a, b]
        tau[k + 1] = tb[:, a, b]  # overwritten by the next interval's own torque except at the end
    t = np.concatenate([[0.0], np.cumsum(dts)])
    info = {
        "cost": cost,
        "sums": nd["sums"],
        "turning_s": turning_s,
        "at_turning": at_turning,
        "grid": v,
        "vlc": nd["vlc"],
        "sdot_max": float(v[-1]),
    }
    if nd["other_joints"] != "path":
        # (5.42): the velocities with which the joints leave node k, against those they arrived with
        leave = 2 * np.diff(q, axis=0) / dts[:, None] - dq[1:] * sdot[1:, None]
        on_path = turning | (np.arange(n_s) == 0)
        jump = np.where(on_path[:, None], 0.0, np.abs(leave - dq[:-1] * sdot[:-1, None]))
        peak = max(float(np.max(np.abs(dq * sdot[:, None]))), 1e-300)
        info["velocity_jump"] = float(jump.max() / peak)
        info["velocity_jumps"] = jump
        if nd["other_joints"] == "thesis-literal":
            info["start_jump"] = 0.0 if turning[0] else float(np.max(np.abs(leave[0])) / peak)
    msg = f"reference joint {ref}" + {"thesis": ", other joints by (5.42)", "path": "",
                                      "thesis-literal": ", other joints by (5.42) from the start"}[nd["other_joints"]]
    if turning.any():
        verb = "timed by the path parameter" if at_turning == "path" else "rejected"
        msg += f"; {int(turning.sum())} interval(s) where it turns round {verb}"
    return _assemble_trajectory("dp-joint", s, sdot, q, dq, m, c, g, tmax, info, t=t, tau=tau, reference=ref, message=msg)


def _quadratic_dynamics(robot: DeltaRobot, q: np.ndarray):
    """``tau = M qddot + qdot^T K qdot + G`` at every node: ``M`` (n, 3, 3), ``K`` (n, 3, 3, 3), ``G`` (n, 3).

    The inverse dynamics (A.13) is linear in ``qddot`` and exactly quadratic in ``qdot`` (``C qdot``
    with ``C`` linear in ``qdot``), so seven evaluations per node give its coefficients;
    ``tau_l = sum_j M_lj qddot_j + sum_ij K_lij qdot_i qdot_j + G_l`` (``K`` symmetric in ``i, j``).
    """
    from .dynamics import inverse_dynamics

    n = len(q)
    z = np.zeros_like(q)
    G = inverse_dynamics(robot, q, z, z)
    eye = np.eye(3)
    M = np.stack([inverse_dynamics(robot, q, z, np.broadcast_to(eye[j], q.shape)) - G for j in range(3)], axis=2)
    quad = {}
    for i in range(3):
        for j in range(i, 3):
            a = np.broadcast_to(eye[i] + eye[j] if i != j else eye[i], q.shape)
            quad[i, j] = inverse_dynamics(robot, q, a, z) - G
    K = np.empty((n, 3, 3, 3))
    for i in range(3):
        K[:, :, i, i] = quad[i, i]
        for j in range(i + 1, 3):
            K[:, :, i, j] = K[:, :, j, i] = 0.5 * (quad[i, j] - quad[i, i] - quad[j, j])
    return M, K, G


def _thesis_stage(nd: dict, k: int, v: np.ndarray, dt: np.ndarray, lo, hi):
    """Interval ``k`` of DP in joint space with every joint at constant acceleration, (5.40)-(5.42).

    Returns ``(dt, ok, ta, tb)`` like the path version: ``ta``, ``tb`` are the torques (3, n_v, n_v)
    at both nodes from the inverse dynamics with the velocities of (5.42) and the accelerations.
    """
    q, dq = nd["q"], nd["dq"]
    M, K, G = nd["quadratic"]
    good = np.isfinite(dt)
    step = np.where(good, dt, 1.0)
    qb = dq[k + 1][None, :] * v[:, None]  # every joint's path velocity at node k+1, per b
    vk = 2 * (q[k + 1] - q[k])[None, None, :] / step[..., None] - qb[None, :, :]  # (5.42), (n_v, n_v, 3)
    acc = (qb[None, :, :] - vk) / step[..., None]
    ta = (np.einsum("lj,abj->lab", M[k], acc) + np.einsum("lij,abi,abj->lab", K[k], vk, vk, optimize=True)
          + G[k][:, None, None])
    tb = (np.einsum("lj,abj->lab", M[k + 1], acc) + np.einsum("lij,bi,bj->lb", K[k + 1], qb, qb)[:, None, :]
          + G[k + 1][:, None, None])
    ok = good & nd["vel_ok"][k + 1][None, :]
    if nd["qdot_max"] is not None:
        ok &= np.all(np.abs(vk) <= nd["qdot_max"] * (1 + 1e-12), axis=2)
    ok &= np.all((ta >= lo) & (ta <= hi) & (tb >= lo) & (tb <= hi), axis=0)
    return np.where(good, dt, np.inf), ok, ta, tb


# ====================================================================== DMOC
def dmoc(
    robot: DeltaRobot, path, n: int = 50, tau_max=None, warm_start: bool = True, nodes: str = "free", **kw
) -> Trajectory:
    """Time-optimal motion along the path by discrete mechanics and optimal control (thesis §5.3).

    The forced discrete Euler-Lagrange equations (midpoint rule, torques constant per interval) are
    the equality constraints, rest at both ends, the objective the total time; CasADi + IPOPT.
    Two ways to tie the discrete motion to the path:

    * ``nodes="free"`` (default): :func:`deltacourse.dmoc.solve_along_path`. ``n`` intervals of
      one common time step ``h`` -- the thesis' unknowns are the torques and ``h`` -- with the
      configurations on the path, ``q_k = f(s_k)``, and the ``s_k`` free. The nodes crowd where
      the motion is slow.
    * ``nodes="fixed"``: :func:`deltacourse.dmoc.solve_path`. The configurations are fixed at
      ``n + 1`` equally spaced points of the path and every interval has its own step ``h_k``.
      On paths whose optimal torques jump often, the interval torques pick up an alternating
      component (see :func:`deltacourse.dmoc.solve_fixed_nodes`) and the time converges slowly
      (spiral of chapter 5: +15 % at n = 50); ``controls="node"`` is the variant without it.

    Conversion to a :class:`Trajectory`: ``t`` is the cumulative sum of the steps; the
    pseudo-velocity at an interior node is the mean of the discrete speeds ``Δs / h`` of its two
    intervals (0 at the ends, where the robot is at rest); ``tau`` at node ``k`` is the constant torque
    of interval ``k`` (the last node repeats the last interval's; node controls are used as they are).

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
    n : int
        Number of intervals (at least 3).
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).
    warm_start : bool
        Start from :func:`phase_plane` (``"free"``: its timing on ``max(1000, 10 n)`` points, the
        nodes at equal times; ``"fixed"``: its time steps on the same nodes). Otherwise from the
        solvers' own quick phase-plane sweep.
    nodes : {"free", "fixed"}
    **kw
        Passed on: ``equal_steps``, ``max_rounds``, ``ipopt_options`` (``"free"``);
        ``controls``, ``h_guess``, ``ipopt_options`` (``"fixed"``).

    Returns
    -------
    Trajectory
        ``method = "dmoc"``; ``converged`` and ``message`` from IPOPT; ``info["solution"]`` holds the
        raw solution, ``info["nodes"]`` the choice.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> line = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> free, ref = dmoc(robot, line, n=20), phase_plane(robot, line, n=1000)
    >>> free.converged, bool(abs(free.total_time / ref.total_time - 1) < 0.01)
    (True, True)
    """
    from .dmoc import solve_along_path, solve_path

    n = _check_int(n, "n", 3)
    if nodes not in ("free", "fixed"):
        raise ValueError(f"nodes must be 'free' or 'fixed', got {nodes!r}")
    jp = _joint_path(robot, path)
    tmin, tmax = _limits(robot, tau_max)
    s_check = np.linspace(0.0, jp.length, max(1001, 10 * n + 1))
    _check_gravity(_path_data(robot, jp, s_check)[5], tmin, tmax, s_check)
    if nodes == "free":
        wrong = sorted(set(kw) - {"equal_steps", "max_rounds", "ipopt_options"})
        if wrong:
            raise ValueError(f"dmoc(nodes='free') takes no {', '.join(wrong)}")
        if warm_start and "timing" not in kw:
            ref = phase_plane(robot, jp, n=max(1000, 10 * n), tau_max=tmax)
            kw["timing"] = (ref.t, ref.s)
        sol = solve_along_path(robot, jp, n, tau_max=tmax, **kw)
        s = np.asarray(sol.s, dtype=float)
    else:
        s = np.linspace(0.0, jp.length, n + 1)
        if warm_start and "h_guess" not in kw:
            kw["h_guess"] = np.diff(phase_plane(robot, jp, n=n, tau_max=tmax).t)
        sol = solve_path(robot, jp, s, tau_max=tmax, **kw)
    h = np.asarray(sol.h, dtype=float)
    u = np.asarray(sol.u, dtype=float)
    t = np.concatenate([[0.0], np.cumsum(h)])
    speed = np.diff(s) / h
    sdot = np.concatenate([[0.0], 0.5 * (speed[:-1] + speed[1:]), [0.0]])
    tau = u if len(u) == n + 1 else np.concatenate([u, u[-1:]])
    q, dq, _, m, c, g = _path_data(robot, jp, s)
    traj = _assemble_trajectory(
        "dmoc", s, sdot, q, dq, m, c, g, tmax, {"solution": sol, "h": h, "nodes": nodes}, t=t, tau=tau,
        message=str(getattr(sol, "message", "")),
    )
    from dataclasses import replace

    return replace(traj, converged=bool(getattr(sol, "converged", True)), total_time=float(np.sum(h)))


# ====================================================================== dense re-evaluation
def evaluate_dense(robot: DeltaRobot, path, traj: Trajectory, per_interval: int = 20, tau_max=None) -> dict:
    """Re-evaluate a trajectory's torques between its nodes, with constant ``sddot`` per interval.

    Every method of this module decides at the nodes only. Between two nodes the pseudo-acceleration is
    taken constant, ``sddot_k = (sdot_{k+1}² - sdot_k²) / (2 Δs_k)`` (5.29), so ``sdot² `` grows
    linearly in ``s``; the torques (5.6) along this motion are evaluated at ``per_interval + 1``
    points of every interval. A method that checks the limits only at the nodes overshoots them in
    between; this function measures by how much.

    Parameters
    ----------
    robot : DeltaRobot
    path : CartesianPath or JointPath
        The path the trajectory was computed for.
    traj : Trajectory
    per_interval : int
        Sub-intervals per interval.
    tau_max : float or array_like (3,), optional
        Symmetric torque limit (default: the robot's).

    Returns
    -------
    dict
        ``s``, ``t``, ``sdot``, ``tau`` (dense samples, shapes (n_dense,), (n_dense,), (n_dense,), (n_dense, 3));
        ``overshoot``: the largest ``|tau_i| / tau_max_i`` (1.0 means exactly at the limit);
        ``saturated_fraction``: the share of nodes where some actuator is within 2 % of its limit
        (torques at the node with the acceleration of the interval that starts there); ``effort``:
        ``∫ Σ (tau_i / tau_max_i)² dt`` along the dense samples.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> d = evaluate_dense(robot, path, phase_plane(robot, path, n=200))
    >>> bool(0.98 < d["overshoot"] < 1.02), bool(d["saturated_fraction"] > 0.9)
    (True, True)
    """
    per_interval = _check_int(per_interval, "per_interval", 1)
    jp = _joint_path(robot, path)
    _, tmax = _limits(robot, tau_max)
    s = np.asarray(traj.s, dtype=float)
    x = np.asarray(traj.sdot, dtype=float) ** 2
    ds = np.diff(s)
    sdd = np.diff(x) / (2 * ds)
    frac = np.linspace(0.0, 1.0, per_interval + 1)[:-1]
    k = np.repeat(np.arange(len(ds)), per_interval)
    w = np.tile(frac, len(ds))
    s_d = np.concatenate([s[k] + w * ds[k], s[-1:]])
    x_d = np.concatenate([x[k] + 2 * sdd[k] * (w * ds[k]), x[-1:]])
    sdd_d = np.concatenate([sdd[k], sdd[-1:]])
    # each interval is also evaluated at its own end, with its own acceleration
    s_e = s[1:]
    x_e = x[1:]
    m, c, g = _path_data(robot, jp, np.concatenate([s_d, s_e]))[3:]
    nd = len(s_d)
    tau_d = m[:nd] * sdd_d[:, None] + c[:nd] * np.maximum(x_d, 0.0)[:, None] + g[:nd]
    tau_e = m[nd:] * sdd[:, None] + c[nd:] * x_e[:, None] + g[nd:]
    ratio = max(float(np.max(np.abs(tau_d) / tmax)), float(np.max(np.abs(tau_e) / tmax)))
    node_idx = np.concatenate([np.arange(len(ds)) * per_interval, [nd - 1]])
    node_tau = tau_d[node_idx]
    node_tau[-1] = tau_e[-1]
    saturated = np.any(np.abs(node_tau) >= 0.98 * tmax, axis=1)
    sdot_d = np.sqrt(np.maximum(x_d, 0.0))
    t_d = _time_from_nodes(s_d, sdot_d)
    u2 = np.sum((tau_d / tmax) ** 2, axis=1)
    return {
        "s": s_d,
        "t": t_d,
        "sdot": sdot_d,
        "tau": tau_d,
        "overshoot": ratio,
        "saturated_fraction": float(np.mean(saturated)),
        "effort": float(np.sum(np.diff(t_d) * 0.5 * (u2[:-1] + u2[1:]))),
    }
