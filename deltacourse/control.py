"""Following the optimal motion: feedback control of the Delta robot along a planned trajectory.

A plan of chapters 5 and 6 is a reference ``theta_ref(t)``, which a robot runs through a controller (thesis §2.3);
this module closes that loop in simulation. The *plant* is a :class:`~deltacourse.robot.DeltaRobot`, moved by
:func:`deltacourse.dynamics.forward_dynamics`; the *controller* computes the torques from a *model*, a robot it
believes in (by default the plant itself; other masses are a model error). With the tracking error
``e = theta - theta_ref`` (the course's tilde theta) and the gains ``K_p``, ``K_d`` (chapter 7's equations):

* computed torque (inverse dynamics, Lynch and Park §11.4), (7.2)::

      thetaddot_cmd = thetaddot_ref - K_d edot - K_p e,
      tau = M̂(theta) thetaddot_cmd + Ĉ(theta, thetadot) thetadot + Ĝ(theta)

  With the exact model the plant's equations ``M thetaddot + C thetadot + G = tau`` leave
  ``M (eddot + K_d edot + K_p e) = 0``: the error obeys the linear equation
  ``eddot + K_d edot + K_p e = 0`` (7.3), whatever the motion (:func:`gains` chooses ``K_p = omega_n²``,
  ``K_d = 2 zeta omega_n``, (7.6)).
* PD with gravity compensation (7.4): ``tau = -K_p e - K_d edot + Ĝ(theta)``; it brings a still reference to
  rest without error (the energy ``T + e^T K_p e / 2`` decreases), but lags behind a moving one.
* PD plus the planned torques (7.5): ``tau = τ̂_ref - K_p e - K_d edot`` with ``τ̂_ref`` the model's inverse dynamics
  along the reference, the torques the plan was made with; with zero gains it is the plan run open loop.

The motors saturate (:func:`saturate`): the applied torque is the law clipped to ``[-tau_max, tau_max]``.
:func:`plan_reference` turns a trajectory into ``theta_ref(t)`` and its derivatives (7.1), exact between the nodes
(constant ``sddot``, (5.11), thesis (5.29)), :func:`still_reference` holds one pose, :func:`gains` sets ``K_p``,
``K_d``; :func:`track` integrates the closed loop by RK4 with steps that end on the nodes and returns a
:class:`Tracking`.

Examples
--------
>>> import numpy as np
>>> from deltacourse import DeltaRobot
>>> from deltacourse.paths import CartesianPath
>>> from deltacourse.trajectory import phase_plane
>>> robot = DeltaRobot()
>>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
>>> plan = phase_plane(robot, path, n=40, tau_max=0.8 * robot.tau_max)   # a plan with a 20 % margin
>>> run = track(robot, plan_reference(robot, path, plan))
>>> run.converged, bool(run.max_error < 1e-6), run.saturation
(True, True, 0.0)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import lru_cache

import casadi as ca
import numpy as np

from ._checks import array, instance, limits, number, option, point, positive, work
from .dynamics import _euler_lagrange_function
from .path_dynamics import as_joint_path, torque_limits
from .robot import DeltaRobot, UnreachableError
from .trajectory import Trajectory

__all__ = [
    "Reference",
    "Tracking",
    "LAWS",
    "plan_reference",
    "still_reference",
    "gains",
    "commanded_acceleration",
    "computed_torque",
    "pd_gravity",
    "pd_feedforward",
    "law_function",
    "saturate",
    "saturation_share",
    "track",
    "with_mass_error",
]

#: the control laws of :func:`track`
LAWS = ("computed-torque", "pd-gravity", "pd-feedforward")
#: what the values of a joint-space argument are, for its messages
_ANGLES = "three numbers, one per joint"
#: the most integration steps of :func:`track` (about 0.1 ms each)
MAX_STEPS = 100_000


# ====================================================================== the reference
@dataclass(frozen=True, eq=False)
class Reference:
    """A reference motion ``theta_ref(t)`` on ``[0, t_final]``.

    Attributes
    ----------
    t_final : float
        Its duration in s.
    breaks : numpy.ndarray
        Times in ``[0, t_final]`` where the reference acceleration may jump (a plan's nodes); the
        integration steps of :func:`track` end on them.
    evaluate : callable
        ``evaluate(t, side="right") -> (theta, dtheta, ddtheta)``, each of shape (m, 3), for times ``t``
        of shape (m,); at a break ``side="left"`` gives the acceleration of the piece that ends there.
    name : str
        What it is, in words.
    """

    t_final: float
    breaks: np.ndarray
    evaluate: Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]]
    name: str = ""


def _interval_motion(s, sdot, t_nodes, t, side: str = "right") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``s(t)``, ``sdot(t)``, ``sddot(t)`` with a constant pseudo-acceleration on each interval (5.11), thesis (5.29).

    At a node ``side="right"`` takes the interval that starts there, ``"left"`` the one that ends there.
    """
    k = np.clip(np.searchsorted(t_nodes, t, side=side) - 1, 0, len(s) - 2)
    sdd = (sdot[1:] ** 2 - sdot[:-1] ** 2) / (2 * np.diff(s))
    dt = np.clip(t - t_nodes[k], 0.0, np.diff(t_nodes)[k])
    a = sdd[k]
    s_t = np.minimum(s[k] + sdot[k] * dt + 0.5 * a * dt**2, s[k + 1])
    return s_t, np.maximum(sdot[k] + a * dt, 0.0), a


def plan_reference(robot: DeltaRobot, path, trajectory: Trajectory) -> Reference:
    """A timed path as a reference: ``theta = f(s)``, ``thetadot = f' sdot``, ``thetaddot = f'' sdot² + f' sddot``.

    Between two nodes the pseudo-acceleration is the interval's constant ``sddot_k = (sdot_{k+1}² -
    sdot_k²) / (2 Δs_k)`` (5.11), thesis (5.29), so ``s(t) = s_k + sdot_k (t - t_k) + sddot_k (t - t_k)² / 2`` with the
    node times of (5.11); the path's ``f, f', f''`` are evaluated at ``s(t)`` (5.2). The
    feed-forward is then the plan's own motion between the nodes, not an interpolation of it. (For
    ``phase-plane`` and ``dp-path`` the node times are the trajectory's ``t``; for the other methods
    the nodes' velocities are replayed with constant ``sddot``.)

    Parameters
    ----------
    robot : DeltaRobot
        The robot the plan was made for (its geometry maps the path to the joints).
    path : CartesianPath or JointPath
        The path of the trajectory.
    trajectory : Trajectory
        A timing of ``path`` (e.g. :func:`deltacourse.trajectory.phase_plane`).

    Returns
    -------
    Reference

    Raises
    ------
    ValueError
        If the trajectory does not belong to the path (its last node is not the path's length), or
        it does not move.

    Examples
    --------
    >>> import numpy as np
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> from deltacourse.trajectory import phase_plane
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> plan = phase_plane(robot, path, n=20)
    >>> ref = plan_reference(robot, path, plan)
    >>> th, dth, ddth = ref.evaluate(plan.t)
    >>> bool(np.allclose(th, plan.theta)) and bool(np.allclose(dth, plan.dtheta))
    True
    """
    instance(trajectory, "trajectory", Trajectory, "a deltacourse.trajectory.Trajectory")
    jp = as_joint_path(robot, path)
    s = np.asarray(trajectory.s, dtype=float)
    sdot = np.asarray(trajectory.sdot, dtype=float)
    if abs(s[-1] - jp.length) > 1e-9 * max(1.0, jp.length) or s[0] != 0.0:
        raise ValueError(f"the trajectory runs over s in [{s[0]:g}, {s[-1]:g}] m, the path is {jp.length:g} m long")
    if not np.all(sdot[1:-1] > 0):
        raise ValueError("the trajectory stops between its ends: it cannot be followed in finite time")
    t_nodes = np.concatenate([[0.0], np.cumsum(2 * np.diff(s) / (sdot[:-1] + sdot[1:]))])

    def evaluate(t, side="right"):
        s_t, v, a = _interval_motion(s, sdot, t_nodes, np.atleast_1d(np.asarray(t, dtype=float)), side)
        q, dq, ddq = jp.derivatives(s_t)
        return q, dq * v[:, None], ddq * (v**2)[:, None] + dq * a[:, None]

    return Reference(float(t_nodes[-1]), t_nodes, evaluate, f"{trajectory.method} plan")


def still_reference(theta, duration: float) -> Reference:
    """One pose held for ``duration`` s: ``theta_ref = theta``, zero velocity and acceleration.

    Examples
    --------
    >>> ref = still_reference([0.1, 0.2, 0.3], 0.5)
    >>> th, dth, ddth = ref.evaluate([0.0, 0.25])
    >>> th.tolist(), float(abs(dth).max() + abs(ddth).max())
    ([[0.1, 0.2, 0.3], [0.1, 0.2, 0.3]], 0.0)
    """
    th = point(theta, "theta", 3, _ANGLES)
    duration = positive(duration, "duration")

    def evaluate(t, side="right"):
        m = np.atleast_1d(np.asarray(t, dtype=float)).size
        return np.tile(th, (m, 1)), np.zeros((m, 3)), np.zeros((m, 3))

    return Reference(float(duration), np.array([0.0, float(duration)]), evaluate, "still pose")


def with_mass_error(robot: DeltaRobot, error: float) -> DeltaRobot:
    """The robot with every mass and the motor inertia scaled by ``1 + error``: a model that misjudges them.

    ``error = 0.1`` believes the arms, rods, plate, elbows, payload and motors 10 % heavier than they are.

    Examples
    --------
    >>> robot = DeltaRobot(payload=0.1)
    >>> heavy = with_mass_error(robot, 0.1)
    >>> round(heavy.m_nt / robot.m_nt, 12), round(heavy.ib / robot.ib, 12), heavy.la == robot.la
    (1.1, 1.1, True)
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    f = 1.0 + number(error, "error (a share of the masses)", low=-1.0, low_open=True)
    return replace(
        robot,
        ma=robot.ma * f,
        mb=robot.mb * f,
        mc=robot.mc * f,
        m_elbow=robot.m_elbow * f,
        payload=robot.payload * f,
        im=robot.im * f,
    )


# ====================================================================== the laws
def _law_inputs(theta, dtheta, ref, kp, kd) -> tuple:
    """The arguments of a control law: CasADi symbols as they are (:func:`_closed_loop`), numbers checked --
    three joint angles and velocities, a reference of three such rows, 3 x 3 gains."""
    if isinstance(theta, ca.SX):
        return theta, dtheta, tuple(ref), kp, kd
    if isinstance(ref, (str, bytes)) or len(ref) != 3:
        raise ValueError(f"ref must be (theta_ref, dtheta_ref, ddtheta_ref), got {ref!r}")
    names = ("theta_ref", "dtheta_ref", "ddtheta_ref")
    return (
        point(theta, "theta", 3, _ANGLES),
        point(dtheta, "dtheta", 3, _ANGLES),
        tuple(point(a, name, 3, _ANGLES) for a, name in zip(ref, names)),
        array(kp, "kp", (3, 3)),
        array(kd, "kd", (3, 3)),
    )


def _model_torque(model: DeltaRobot, theta, dtheta, ddtheta):
    """The model's torques ``tau = M thetaddot + C thetadot + G`` (3.5), thesis (A.13).

    Of numbers by the model's ``inverse_dynamics`` method (a DeltaRobot's is virtual work,
    :func:`~deltacourse.dynamics.inverse_dynamics`; any model with that method will do, e.g. the multibody
    model of :mod:`deltacourse.physics`); of CasADi symbols by the Euler-Lagrange equations of a DeltaRobot's
    Lagrangian (3.8), the same torques as an expression.
    """
    if isinstance(theta, ca.SX):
        return _euler_lagrange_function(model)(theta, dtheta, ddtheta)
    return model.inverse_dynamics(theta, dtheta, ddtheta)


def _gain_matrix(k, name: str, semidefinite: bool = False) -> np.ndarray:
    """A gain as a 3 x 3 matrix: a scalar, three diagonal entries or a matrix; symmetric positive definite
    (``semidefinite=True``: zero is allowed too)."""
    a = np.asarray(k, dtype=float)
    if a.ndim == 0:
        a = a * np.eye(3)
    elif a.shape == (3,):
        a = np.diag(a)
    if a.shape != (3, 3) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a number, three numbers or a 3 x 3 matrix, got {k!r}")
    lowest = np.min(np.linalg.eigvalsh(0.5 * (a + a.T)))
    if not np.allclose(a, a.T) or lowest < 0 or (lowest == 0 and not semidefinite):
        kind = "semidefinite" if semidefinite else "definite"
        raise ValueError(f"{name} must be symmetric positive {kind}, got {k!r}")
    return a


def gains(omega_n: float, zeta: float = 1.0) -> tuple[float, float]:
    """Gains ``(K_p, K_d) = (omega_n², 2 zeta omega_n)`` of the error equation ``eddot + K_d edot + K_p e = 0``.

    Its characteristic roots ``-zeta omega_n +- omega_n sqrt(zeta² - 1)`` are set by the natural frequency
    ``omega_n`` (rad/s) and the damping ratio ``zeta``; ``zeta = 1`` is critical damping, the fastest decay
    without overshoot (Lynch and Park §11.2.2).

    Examples
    --------
    >>> gains(20.0, 1.0)
    (400.0, 40.0)
    """
    omega_n, zeta = positive(omega_n, "omega_n"), positive(zeta, "zeta")
    return omega_n**2, 2.0 * zeta * omega_n


def commanded_acceleration(theta, dtheta, ref, kp, kd) -> np.ndarray:
    """The acceleration computed torque asks for, ``thetaddot_ref - K_d edot - K_p e`` with ``e = theta - theta_ref``.

    >>> import numpy as np
    >>> commanded_acceleration(np.ones(3), np.zeros(3), (np.zeros(3), np.zeros(3), np.zeros(3)),
    ...                        np.eye(3), np.eye(3)).tolist()
    [-1.0, -1.0, -1.0]
    """
    theta, dtheta, (th_r, dth_r, ddth_r), kp, kd = _law_inputs(theta, dtheta, ref, kp, kd)
    return ddth_r - kd @ (dtheta - dth_r) - kp @ (theta - th_r)


def computed_torque(model: DeltaRobot, theta, dtheta, ref, kp, kd) -> np.ndarray:
    """Computed torque ``tau = M̂ (thetaddot_ref - K_d edot - K_p e) + Ĉ thetadot + Ĝ``, ``e = theta - theta_ref``.

    The model's inverse dynamics (3.5), thesis (A.13) at the actual state with the commanded acceleration
    ``v = thetaddot_ref - K_d edot - K_p e`` is exactly ``M̂ v + Ĉ thetadot + Ĝ``.

    Parameters
    ----------
    model : DeltaRobot
        The robot the controller believes in.
    theta, dtheta : array_like, shape (3,)
        The measured state.
    ref : tuple of three array_like (3,)
        ``(theta_ref, dtheta_ref, ddtheta_ref)``.
    kp, kd : array_like, shape (3, 3)
        Gain matrices (see :func:`track` for scalars).

    Examples
    --------
    On the reference the law is the model's inverse dynamics of the reference:

    >>> import numpy as np
    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th, dth, ddth = np.array([0.1, 0.3, 0.2]), np.array([1.0, -2.0, 0.5]), np.array([10.0, 0, -5])
    >>> tau = computed_torque(robot, th, dth, (th, dth, ddth), 400 * np.eye(3), 40 * np.eye(3))
    >>> bool(np.allclose(tau, robot.inverse_dynamics(th, dth, ddth)))
    True
    """
    return _model_torque(model, theta, dtheta, commanded_acceleration(theta, dtheta, ref, kp, kd))


def pd_gravity(model: DeltaRobot, theta, dtheta, ref, kp, kd) -> np.ndarray:
    """PD with gravity compensation ``tau = -K_p e - K_d edot + Ĝ(theta)``, ``e = theta - theta_ref``.

    Examples
    --------
    At rest on the reference it holds the robot against gravity:

    >>> import numpy as np
    >>> from deltacourse import DeltaRobot
    >>> robot, th, zero = DeltaRobot(), np.array([0.2, 0.4, 0.1]), np.zeros(3)
    >>> tau = pd_gravity(robot, th, zero, (th, zero, zero), 400 * np.eye(3), 40 * np.eye(3))
    >>> bool(np.allclose(tau, robot.inverse_dynamics(th, zero, zero)))
    True
    """
    theta, dtheta, (th_r, dth_r, _), kp, kd = _law_inputs(theta, dtheta, ref, kp, kd)
    gravity = _model_torque(model, theta, 0 * theta, 0 * theta)  # Ĝ(theta): the torque that holds it at rest
    return -kp @ (theta - th_r) - kd @ (dtheta - dth_r) + gravity


def pd_feedforward(model: DeltaRobot, theta, dtheta, ref, kp, kd) -> np.ndarray:
    """PD plus the planned torques ``tau = τ̂(theta_ref, thetadot_ref, thetaddot_ref) - K_p e - K_d edot``.

    ``τ̂`` is the model's inverse dynamics along the reference: for a plan made with that model, exactly the
    torques (5.3), thesis (5.6) it planned, between the nodes too; with zero gains the law runs the plan open loop.

    >>> import numpy as np
    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th, dth, ddth = np.array([0.1, 0.3, 0.2]), np.array([1.0, -2.0, 0.5]), np.array([10.0, 0, -5])
    >>> tau = pd_feedforward(robot, th, dth, (th, dth, ddth), 100 * np.eye(3), 2 * np.eye(3))
    >>> bool(np.allclose(tau, robot.inverse_dynamics(th, dth, ddth)))
    True
    """
    theta, dtheta, (th_r, dth_r, ddth_r), kp, kd = _law_inputs(theta, dtheta, ref, kp, kd)
    return _model_torque(model, th_r, dth_r, ddth_r) - kp @ (theta - th_r) - kd @ (dtheta - dth_r)


def law_function(law: str) -> Callable:
    """The law of that name in :data:`LAWS`: ``law(model, theta, dtheta, ref, kp, kd) -> tau`` (ValueError if none)."""
    return dict(zip(LAWS, (computed_torque, pd_gravity, pd_feedforward)))[option(law, "law", LAWS)]


def saturate(tau, tau_max) -> np.ndarray:
    """The torque the motors can give: ``tau`` clipped to ``[-tau_max, tau_max]`` per joint.

    >>> saturate([40.0, -50.0, 3.0], 35.2).tolist()
    [35.2, -35.2, 3.0]
    """
    if isinstance(tau, ca.SX):
        return ca.fmin(ca.fmax(tau, -tau_max), tau_max)
    tq = np.asarray(tau, dtype=float)
    if tq.ndim == 0 or tq.shape[-1] != 3:
        raise ValueError(f"tau must have shape (3,) or (m, 3), got shape {tq.shape}")
    return np.clip(tq, -limits(tau_max, "tau_max"), limits(tau_max, "tau_max"))


def saturation_share(t, tau_law, tau_max) -> float:
    """Share of the time during which some motor is asked for more than its limit.

    Sample ``j`` counts for the step ``[t_j, t_{j+1}]`` (the last sample for nothing): the share is
    ``sum_j Δt_j [max_i |tau_ij| / tau_max_i > 1] / (t_end - t_0)``, with ``tau`` the torque the law
    asks for before the motors clip it.

    Examples
    --------
    >>> saturation_share([0.0, 0.25, 0.75, 1.0], [[1, 0, 0], [50, 0, 0], [1, 0, 0], [99, 0, 0]], 35.2)
    0.5
    """
    tt = np.asarray(t, dtype=float)
    tl = np.asarray(tau_law, dtype=float)
    if tt.ndim != 1 or tt.size < 2 or np.any(np.diff(tt) <= 0):
        raise ValueError("t must hold at least two strictly increasing times")
    if tl.shape != (tt.size, 3):
        raise ValueError(f"tau_law must have shape ({tt.size}, 3), got {tl.shape}")
    over = np.any(np.abs(tl[:-1]) > limits(tau_max, "tau_max") * (1 + 1e-9), axis=1)
    return float(np.sum(np.diff(tt)[over]) / (tt[-1] - tt[0]))


# ====================================================================== the closed loop
@dataclass(frozen=True, eq=False)
class Tracking:
    """Result of :func:`track`: the plant's motion under feedback beside its reference.

    Attributes
    ----------
    t : numpy.ndarray, shape (m,)
        Sample times in s (the ends of the integration steps).
    theta, dtheta : numpy.ndarray, shape (m, 3)
        The plant's joint angles (rad) and velocities (rad/s).
    theta_ref, dtheta_ref : numpy.ndarray, shape (m, 3)
        The reference at ``t``.
    tau : numpy.ndarray, shape (m, 3)
        The applied (saturated) torques at the samples in N m.
    tau_law : numpy.ndarray, shape (m, 3)
        What the law asked for before the motors clipped it.
    law : str
        One of :data:`LAWS`.
    converged : bool
        False if the plant left its assembly (the simulation stops there; see ``message``).
    message : str
        What happened, in words.
    info : dict
        What a plant tells beyond its joints (the physics engine: the plate's position, the closure error).
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    theta_ref: np.ndarray
    dtheta_ref: np.ndarray
    tau: np.ndarray
    tau_law: np.ndarray
    tau_max: np.ndarray
    law: str
    converged: bool = True
    message: str = ""
    info: dict = field(default_factory=dict)

    @property
    def error(self) -> np.ndarray:
        """Tracking error ``e = theta - theta_ref`` in rad, shape (m, 3)."""
        return self.theta - self.theta_ref

    @property
    def max_error(self) -> float:
        """The largest joint error ``max |e_i|`` over the motion in rad."""
        return float(np.max(np.abs(self.error)))

    @property
    def saturation(self) -> float:
        """Share of the time during which some motor is at its limit (:func:`saturation_share`)."""
        return saturation_share(self.t, self.tau_law, self.tau_max)


def _step_times(breaks: np.ndarray, dt: float) -> np.ndarray:
    """Step ends: every interval between two breaks cut into equal steps of at most ``dt``."""
    out = [breaks[:1]]
    for a, b in zip(breaks[:-1], breaks[1:]):
        k = max(1, int(np.ceil((b - a) / dt - 1e-9)))
        out.append(a + (b - a) * np.arange(1, k + 1) / k)
    return np.concatenate(out)


def _as_reference(robot: DeltaRobot, reference) -> Reference:
    """A Reference as it is; a Trajectory along the joint path it timed (:func:`plan_reference`)."""
    if isinstance(reference, Trajectory):
        if reference.path is None:
            raise ValueError("this trajectory does not know its path: build the reference with plan_reference")
        reference = plan_reference(robot, reference.path, reference)
    if not isinstance(reference, Reference):
        raise TypeError(f"reference must be a Reference or a Trajectory, got {type(reference).__name__}")
    return reference


@lru_cache(maxsize=32)
def _closed_loop(robot: DeltaRobot, model: DeltaRobot, law: str) -> ca.Function:
    """The closed loop's right-hand side as one CasADi Function ``(x, p) -> (thetaddot, tau_law)``.

    With ``x = (theta, thetadot, theta_ref, thetadot_ref, thetaddot_ref)`` and ``p = (vec K_p, vec K_d,
    tau_max)``, ``tau_law`` is the law of ``model`` (:func:`law_function`, the same code applied
    to symbols) and ``thetaddot`` the plant's forward dynamics under the clipped torque,

        thetaddot = M(theta)^{-1} (sat(tau_law) - h(theta, thetadot)),   h = C thetadot + G,

    with ``M = d tau / d thetaddot`` and ``h = tau(theta, thetadot, 0)`` from the Euler-Lagrange torques
    ``tau(theta, thetadot, thetaddot)`` of the plant's Lagrangian (3.8), thesis (A.14). Built once per plant, model
    and law; where the plant or the model has no assembly, an output is NaN.
    """
    q, dq, qdd, th_r, dth_r, ddth_r, tmax = (ca.SX.sym(n, 3) for n in ("q", "dq", "qdd", "r", "dr", "ddr", "tm"))
    kp, kd = ca.SX.sym("kp", 3, 3), ca.SX.sym("kd", 3, 3)
    tau_law = law_function(law)(model, q, dq, (th_r, dth_r, ddth_r), kp, kd)
    tau_plant = _model_torque(robot, q, dq, qdd)  # M(q) qdd + h(q, dq)
    mass, bias = ca.jacobian(tau_plant, qdd), ca.substitute(tau_plant, qdd, ca.DM.zeros(3))
    thetaddot = ca.solve(mass, saturate(tau_law, tmax) - bias)
    x, p = ca.vertcat(q, dq, th_r, dth_r, ddth_r), ca.vertcat(ca.vec(kp), ca.vec(kd), tmax)
    return ca.Function("closed_loop", [x, p], ca.cse([thetaddot, tau_law]))


class _Evaluator:
    """``x -> function(x, p)`` for NumPy vectors, with ``p`` fixed: one simulation's own CasADi buffers.

    A plain call of a CasADi Function converts every argument to a CasADi matrix, which takes longer
    than evaluating the closed loop; the buffers hold the arrays the function reads and writes.
    """

    def __init__(self, function: ca.Function, p: np.ndarray) -> None:
        self._buffer, self._evaluate = function.buffer()  # the buffer must live as long as its evaluation
        self._x, self._p = np.zeros(function.nnz_in(0)), np.array(p, dtype=float)
        self._outs = [np.zeros(function.nnz_out(i)) for i in range(function.n_out())]
        self._buffer.set_arg(0, memoryview(self._x))
        self._buffer.set_arg(1, memoryview(self._p))
        for i, out in enumerate(self._outs):
            self._buffer.set_res(i, memoryview(out))

    def __call__(self, x) -> tuple[np.ndarray, ...]:
        self._x[:] = x
        self._evaluate()
        return tuple(out.copy() for out in self._outs)


def _rk4_step(accel, th, dth, a1, h: float, ref_mid, ref_end):
    """One step of the classical Runge-Kutta method (in its form for ``thetaddot = accel(theta, thetadot, ref)``).

    ``a1`` is the acceleration at the start of the step; the stages at the midpoint and the end see the
    reference there. Returns the new ``(theta, thetadot)``.
    """
    a2, _ = accel(th + 0.5 * h * dth, dth + 0.5 * h * a1, ref_mid)
    a3, _ = accel(th + 0.5 * h * (dth + 0.5 * h * a1), dth + 0.5 * h * a2, ref_mid)
    a4, _ = accel(th + h * (dth + 0.5 * h * a2), dth + h * a3, ref_end)
    return th + h * dth + h**2 / 6 * (a1 + a2 + a3), dth + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)


def track(
    robot: DeltaRobot,
    reference: Reference | Trajectory,
    *,
    model: DeltaRobot | None = None,
    law: str = "computed-torque",
    kp=400.0,
    kd=40.0,
    dt: float | None = None,
    tau_max=None,
    theta0=None,
    dtheta0=None,
) -> Tracking:
    """Simulate the robot following a reference under feedback, with saturating motors.

    The plant ``robot`` moves by its forward dynamics ``thetaddot = M^{-1} (tau - C thetadot - G)``;
    the controller computes ``tau`` from ``model`` (:func:`computed_torque` or :func:`pd_gravity`),
    and the motors clip it to ``±tau_max`` (:func:`saturate`). The law is evaluated at every stage of
    the classical fourth-order Runge-Kutta method (a continuous controller); law, clipping and plant
    are evaluated as one CasADi function of the state (``_closed_loop``), built once per plant, model
    and law from the robots' Lagrangians, whose equations are those of (3.5), thesis (A.13). The steps are fixed,
    at most ``dt`` long, and end on the reference's breaks, so that the reference is smooth within
    every step and RK4 keeps its order; the reference is evaluated at all stage times in one batch.

    Parameters
    ----------
    robot : DeltaRobot
        The plant.
    reference : Reference or Trajectory
        From :func:`plan_reference` or :func:`still_reference`; a :class:`~deltacourse.trajectory.Trajectory`
        of any timing method is followed along the joint path it timed (``plan_reference(robot,
        trajectory.path, trajectory)``).
    model : DeltaRobot, optional
        What the controller believes (default: the plant itself, a perfect model).
    law : {"computed-torque", "pd-gravity", "pd-feedforward"}
    kp, kd : float, array_like (3,) or (3, 3)
        Gains in 1/s² and 1/s for computed torque (gains of the error's acceleration), in N m/rad and
        N m s/rad for the two PD laws (for PD plus the planned torques zero is allowed: open loop); a
        scalar means that value times the identity.
    dt : float, optional
        Largest step in s (default 5e-4 s); at most :data:`MAX_STEPS` steps in all. The steps also end
        on the plan's nodes, so a plan of ``n`` intervals takes at least ``n`` steps. Between the nodes
        everything is smooth unless a motor saturates, and RK4's error falls like ``dt⁴``: with the
        exact model the error stays at about 1e-9 rad; with a model error, a quarter of the default
        step changes the largest error by less than 1e-4 of itself (see the tests).
    tau_max : float or array_like (3,), optional
        The motors' limit (default: the plant's ``tau_max``).
    theta0, dtheta0 : array_like (3,), optional
        Initial state (default: the reference's at ``t = 0``).

    Returns
    -------
    Tracking

    Raises
    ------
    ValueError
        For an unknown law, gains that are not symmetric positive definite, a step that is not
        positive, or an initial state that is not three finite numbers.

    Examples
    --------
    Computed torque with the exact model makes the error obey ``eddot + K_d edot + K_p e = 0``; from an
    initial error ``e0`` at rest and ``K_p = 400, K_d = 40`` (critical damping, ``omega_n = 20``)
    the error is ``e0 (1 + omega_n t) exp(-omega_n t)``:

    >>> import numpy as np
    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th = np.array([0.3, 0.3, 0.3])
    >>> run = track(robot, still_reference(th, 0.2), theta0=th + 0.01)
    >>> exact = 0.01 * (1 + 20 * run.t) * np.exp(-20 * run.t)
    >>> bool(np.max(np.abs(run.error[:, 0] - exact)) < 1e-9)
    True
    >>> track(robot, still_reference(th, 0.2), law="pid")
    Traceback (most recent call last):
    ...
    ValueError: law must be one of ('computed-torque', 'pd-gravity', 'pd-feedforward'), got 'pid'
    """
    option(law, "law", LAWS)
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    reference = _as_reference(robot, reference)
    model = robot if model is None else instance(model, "model", DeltaRobot, "a DeltaRobot")
    zero_ok = law == "pd-feedforward"  # zero gains: the plan open loop
    kp_m, kd_m = _gain_matrix(kp, "kp", zero_ok), _gain_matrix(kd, "kd", zero_ok)
    dt = 5e-4 if dt is None else positive(dt, "dt")
    _, tmax = torque_limits(robot, tau_max)
    breaks = np.asarray(reference.breaks, dtype=float)
    work(
        (breaks[-1] - breaks[0]) / dt + len(breaks),
        f"the number of steps of {dt:g} s over the reference's {breaks[-1] - breaks[0]:g} s",
        MAX_STEPS,
        "take a larger dt (RK4's error falls like dt^4: the default 5e-4 s is accurate to about 1e-9 rad)",
    )

    t = _step_times(breaks, dt)
    h = np.diff(t)
    m = len(t)
    # the RK4 stages need the reference (theta, thetadot, thetaddot in one row of 9) at t_j (row j of r), at
    # t_j + h_j / 2 (row m + j) and, seen from inside step j, at t_{j+1} (row j of r_end)
    r = np.hstack(reference.evaluate(np.concatenate([t, t[:-1] + 0.5 * h])))
    r_end = np.hstack(reference.evaluate(t[1:], side="left"))

    th = r[0, :3].copy() if theta0 is None else point(theta0, "theta0", 3, _ANGLES)
    dth = r[0, 3:6].copy() if dtheta0 is None else point(dtheta0, "dtheta0", 3, _ANGLES)

    stage = _Evaluator(_closed_loop(robot, model, law), np.concatenate([kp_m.ravel("F"), kd_m.ravel("F"), tmax]))

    def accel(q, dq, ref):
        """``(thetaddot, tau_law)`` of the plant under the law at the state ``(q, dq)`` (:func:`_closed_loop`)."""
        ddq, law_tau = stage(np.concatenate([q, dq, ref]))
        if not (np.all(np.isfinite(ddq)) and np.all(np.isfinite(law_tau))):
            robot.fk(q), model.fk(q)  # raise the UnreachableError that names q where one has no assembly
            raise UnreachableError(f"the dynamics are singular at theta {q.tolist()}")
        return ddq, law_tau

    theta, dtheta, tau_law = np.empty((m, 3)), np.empty((m, 3)), np.empty((m, 3))
    converged, message, last = True, f"{law} along the {reference.name or 'reference'}, {m - 1} RK4 steps", m
    for j in range(m):
        try:
            a1, law1 = accel(th, dth, r[j])
        except UnreachableError as err:
            converged, message, last = False, f"the plant left its assembly at t = {t[j]:.4f} s ({err})", j
            break
        theta[j], dtheta[j], tau_law[j] = th, dth, law1
        if j == m - 1:
            break
        try:
            th, dth = _rk4_step(accel, th, dth, a1, h[j], r[m + j], r_end[j])
        except UnreachableError as err:
            converged, message, last = False, f"the plant left its assembly at t = {t[j]:.4f} s ({err})", j + 1
            break
    if not converged and last < 2:
        raise ValueError(f"the initial state cannot be simulated: {message}")
    return _tracking(t, theta, dtheta, r, tau_law, tmax, law, converged, message, last)


def _tracking(t, theta, dtheta, r, tau_law, tmax, law, converged, message, last, info=None) -> Tracking:
    """The Tracking of the first ``last`` samples; ``r`` holds the reference (theta, dtheta, ...) row by row."""
    return Tracking(
        t=t[:last],
        theta=theta[:last],
        dtheta=dtheta[:last],
        theta_ref=r[:last, :3],
        dtheta_ref=r[:last, 3:6],
        tau=saturate(tau_law[:last], tmax),
        tau_law=tau_law[:last],
        tau_max=tmax,
        law=law,
        converged=converged,
        message=message,
        info={} if info is None else info,
    )
