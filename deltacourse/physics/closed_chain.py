"""The exact equations of the closed chain, from MuJoCo's mass matrix, bias forces and closure Jacobian (course §3.3).

MuJoCo describes the robot by the twelve joint values ``q`` of its open tree (:mod:`.model`) with

    M_tree(q) qddot + c_tree(q, qdot) = (tau, 0) + chi_q^T F_chi,          chi(q) = 0         (3.11)

where ``M_tree`` is the tree's mass matrix (``mj_fullM``, with the motors' armature), ``c_tree`` its bias
forces, Coriolis, centrifugal and gravity (``qfrc_bias``), the motor torques ``tau`` act on the three motor
hinges, ``chi(q)`` stacks the nine closure equations (rod end minus plate joint, per leg) and ``F_chi`` the
forces in the joints the connects stand for. The constraint's Jacobian ``chi_q`` is the difference of the
Jacobians of the two coincident points, rod end and plate joint (``mj_jac``; MuJoCo assembles the same rows
as ``efc_J``).

A rigid closed chain keeps ``chi_q qdot = 0``. With ``q = (theta, q_p)`` split into the motors and the nine
passive joints, and ``chi_q = [chi_theta, chi_p]`` alike, every admissible velocity is ``qdot = N thetadot``
with ``N = [1; -chi_p^{-1} chi_theta]``, and differentiating once more, ``qddot = N thetaddot + Ndot
thetadot`` with ``Ndot thetadot = [0; -chi_p^{-1} chidot_q qdot]`` (``mj_jacDot``). Since ``N^T (tau, 0) =
tau`` and ``N^T chi_q^T = 0``, multiplying the equations by ``N^T`` removes the unknown ``F_chi`` and leaves
three equations for the three motors (Kane's, or Maggi's, form):

    tau = M thetaddot + c,      M = N^T M_tree N,      c = N^T (M_tree Ndot thetadot + c_tree)       (3.12)

the closed chain's mass matrix and bias torques (for Codourey's masses the ``M`` and ``C thetadot + G`` of
(3.5)-(3.6)). Nothing of MuJoCo's soft constraint solver enters: the constraint is rigid here.
:func:`reduced_dynamics` evaluates ``M`` and ``c``, :func:`inverse_dynamics` and :func:`forward_dynamics`
use them, and :class:`MultibodyModel` binds them to one robot, so that the package's planners and controllers
can use the multibody model wherever they take a model with an ``inverse_dynamics`` method.
:func:`engine_forward_dynamics` asks MuJoCo's own solver instead, to show what its soft constraints do.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .._checks import array, flag, instance
from ..kinematics import _as_batch
from ..path_dynamics import PathDynamics
from ..robot import DeltaRobot
from .model import Compiled, EngineSettings, _model_arguments, assemble, compiled

#: what the functions that read MuJoCo's data take
_COMPILED = "a Compiled model (deltacourse.physics.compiled)"

__all__ = [
    "closure_jacobian",
    "admissible_velocities",
    "closure_residual",
    "reduced_dynamics",
    "inverse_dynamics",
    "forward_dynamics",
    "engine_forward_dynamics",
    "MultibodyModel",
    "path_dynamics",
]


def _states(theta, dtheta, third=None, third_name: str = "ddtheta"):
    th, single = _as_batch(theta, "theta")
    dth, _ = _as_batch(dtheta, "dtheta")
    if dth.shape != th.shape:
        raise ValueError(f"theta and dtheta must have the same shape, got {th.shape} and {dth.shape}")
    if third is None:
        return th, dth, None, single
    x, _ = _as_batch(third, third_name)
    if x.shape != th.shape:
        raise ValueError(f"{third_name} must have the shape of theta {th.shape}, got {x.shape}")
    return th, dth, x, single


def closure_residual(c: Compiled) -> np.ndarray:
    """The closure equations ``chi(q)``, rod end minus plate joint, at the data's positions, shape (3, 3) in m.

    Needs the sites' positions (``mj_kinematics`` or any later stage of MuJoCo's pipeline).
    """
    instance(c, "c", Compiled, _COMPILED)
    return c.data.site_xpos[c.rod_end] - c.data.site_xpos[c.plate_joint]


def closure_jacobian(c: Compiled, derivative: bool = False) -> np.ndarray:
    """``chi_q`` (9 x 12), or with ``derivative=True`` its time derivative ``chidot_q``, at the data's state.

    Row block ``i`` is the Jacobian of rod end ``i`` minus that of plate joint ``i``, two coincident points on
    their two bodies (``mj_jac``; ``mj_jacDot`` for the derivative, which needs the velocities' stage,
    ``mj_comVel``).
    """
    instance(c, "c", Compiled, _COMPILED)
    derivative = flag(derivative, "derivative")
    m, d = c.model, c.data
    jac = mujoco.mj_jacDot if derivative else mujoco.mj_jac
    out, a, b = np.zeros((9, m.nv)), np.zeros((3, m.nv)), np.zeros((3, m.nv))
    for i in range(3):
        point = d.site_xpos[c.rod_end[i]].copy()
        jac(m, d, a, None, point, int(c.forearm[i]))
        jac(m, d, b, None, point, c.plate)
        out[3 * i : 3 * i + 3] = a - b
    return out


def admissible_velocities(c: Compiled, phi: np.ndarray | None = None) -> np.ndarray:
    """``N = [1; -chi_p^{-1} chi_theta]`` (12 x 3): the joint velocities ``qdot = N thetadot`` of the closed chain.

    At the data's positions (after ``mj_kinematics`` and ``mj_comPos``); ``phi`` is ``chi_q`` if already known.
    """
    instance(c, "c", Compiled, _COMPILED)
    chi_q = closure_jacobian(c) if phi is None else array(phi, "phi", (9, c.model.nv))
    n_mat = np.zeros((c.model.nv, 3))
    n_mat[c.motor] = np.eye(3)
    n_mat[c.passive] = -np.linalg.solve(chi_q[:, c.passive], chi_q[:, c.motor])
    return n_mat


def _reduce(c: Compiled, qpos: np.ndarray, dtheta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(M, c)`` of the closed chain (3.12) at one assembled pose ``qpos`` and motor velocities ``dtheta``."""
    m, d = c.model, c.data
    d.qpos[:] = qpos
    d.qvel[:] = 0.0
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    mujoco.mj_crb(m, d)  # the mass matrix qM, with the armature
    chi_q = closure_jacobian(c)
    n_mat = admissible_velocities(c, chi_q)
    d.qvel[:] = n_mat @ dtheta
    mujoco.mj_comVel(m, d)
    ndot_dtheta = np.zeros(m.nv)
    ndot_dtheta[c.passive] = -np.linalg.solve(chi_q[:, c.passive], closure_jacobian(c, derivative=True) @ d.qvel)
    m_tree = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, m_tree)
    c_tree = np.zeros(m.nv)
    mujoco.mj_rne(m, d, 0, c_tree)  # c_tree(q, qdot): Coriolis, centrifugal, gravity (qfrc_bias)
    return n_mat.T @ m_tree @ n_mat, n_mat.T @ (m_tree @ ndot_dtheta + c_tree)


def reduced_dynamics(robot: DeltaRobot, theta, dtheta, forearms: str = "lumped") -> tuple[np.ndarray, np.ndarray]:
    """The closed chain's ``M(theta)`` and ``c(theta, thetadot)``, with ``tau = M thetaddot + c`` (3.12).

    Parameters
    ----------
    robot : DeltaRobot
    theta, dtheta : array_like, shape (3,) or (n, 3)
    forearms : {"lumped", "rods"}

    Returns
    -------
    (M, c) : shapes (3, 3) and (3,), or (n, 3, 3) and (n, 3)

    Examples
    --------
    The lumped model's mass matrix is the course's ``I_b 1 + m_nt J^T J`` (3.6):

    >>> from deltacourse import DeltaRobot, dynamics
    >>> robot, th = DeltaRobot(), np.array([0.1, 0.4, 0.2])
    >>> mass, bias = reduced_dynamics(robot, th, np.zeros(3))
    >>> bool(np.allclose(mass, dynamics.mass_matrix(robot, th), rtol=1e-12, atol=1e-15))
    True
    """
    _model_arguments(robot, forearms, None)
    th, dth, _, single = _states(theta, dtheta)
    c = compiled(robot, forearms)
    q = assemble(robot, th)
    out = [_reduce(c, qk, vk) for qk, vk in zip(q, dth)]
    mass, h = np.array([o[0] for o in out]), np.array([o[1] for o in out])
    return (mass[0], h[0]) if single else (mass, h)


def inverse_dynamics(robot: DeltaRobot, theta, dtheta, ddtheta, forearms: str = "lumped") -> np.ndarray:
    """Motor torques of the closed chain in MuJoCo, ``tau = M thetaddot + c`` (3.12, the module's reduced form).

    Parameters
    ----------
    robot : DeltaRobot
    theta, dtheta, ddtheta : array_like, shape (3,) or (n, 3)
        Joint angles, velocities and accelerations.
    forearms : {"lumped", "rods"}
        Codourey's lumped forearm masses, or the rods with their inertia.

    Returns
    -------
    numpy.ndarray, same shape: torques in N m.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th, dth, ddth = np.array([0.1, 0.3, 0.2]), np.array([1.0, -2.0, 0.5]), np.array([10.0, 0, -5])
    >>> lumped = inverse_dynamics(robot, th, dth, ddth, forearms="lumped")
    >>> bool(np.max(np.abs(lumped - robot.inverse_dynamics(th, dth, ddth))) < 1e-12)
    True
    """
    _model_arguments(robot, forearms, None)
    th, dth, ddth, single = _states(theta, dtheta, ddtheta)
    mass, h = reduced_dynamics(robot, th, dth, forearms)
    tau = np.einsum("nij,nj->ni", mass, ddth) + h
    return tau[0] if single else tau


def forward_dynamics(robot: DeltaRobot, theta, dtheta, tau, forearms: str = "lumped") -> np.ndarray:
    """Joint accelerations of the rigid closed chain, ``thetaddot = M^{-1} (tau - c)`` (3.12).

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th, dth = np.array([0.1, 0.3, 0.2]), np.array([1.0, -2.0, 0.5])
    >>> ddth = forward_dynamics(robot, th, dth, [5.0, -3.0, 1.0], forearms="rods")
    >>> bool(np.allclose(inverse_dynamics(robot, th, dth, ddth, forearms="rods"), [5.0, -3.0, 1.0]))
    True
    """
    _model_arguments(robot, forearms, None)
    th, dth, tq, single = _states(theta, dtheta, tau, "tau")
    mass, h = reduced_dynamics(robot, th, dth, forearms)
    out = np.linalg.solve(mass, (tq - h)[..., None])[..., 0]
    return out[0] if single else out


def engine_forward_dynamics(
    robot: DeltaRobot, theta, dtheta, tau, forearms: str = "lumped", settings: EngineSettings | None = None
) -> np.ndarray:
    """Joint accelerations as MuJoCo's own forward dynamics (``mj_forward``) computes them, soft constraints and all.

    The robot is assembled and moving consistently with its closed chain (``qdot = N thetadot``); MuJoCo's
    solver then finds the constraint forces of its soft model, whose accelerations differ from the rigid
    chain's (:func:`forward_dynamics`) by about ``1 - impedance`` of them (:class:`EngineSettings`).

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th, dth, tq = np.array([0.1, 0.3, 0.2]), np.array([1.0, -2.0, 0.5]), np.array([5.0, -3.0, 1.0])
    >>> exact = forward_dynamics(robot, th, dth, tq)
    >>> soft = engine_forward_dynamics(robot, th, dth, tq)
    >>> bool(np.max(np.abs(soft - exact)) < 1e-2 * np.max(np.abs(exact)))
    True
    """
    _model_arguments(robot, forearms, settings)
    th, dth, tq, single = _states(theta, dtheta, tau, "tau")
    c = compiled(robot, forearms, settings)
    q = assemble(robot, th)
    out = np.empty_like(th)
    for k in range(len(th)):
        m, d = c.model, c.data
        d.qpos[:] = q[k]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        d.qvel[:] = admissible_velocities(c) @ dth[k]
        d.ctrl[:] = tq[k]
        mujoco.mj_forward(m, d)
        out[k] = d.qacc[c.motor]
    return out[0] if single else out


@dataclass(frozen=True)
class MultibodyModel:
    """The robot's MuJoCo model as a dynamics model: what a planner or a controller can use instead of Codourey's.

    It has the methods of the course's models that the package calls, ``inverse_dynamics(theta, dtheta,
    ddtheta)`` and ``forward_dynamics(theta, dtheta, tau)``, so it plans
    (``PathDynamics.on(..., dynamics=model)``, ``phase_plane(..., dynamics=model)``) and controls
    (``Controller(..., model=model)``) like a :class:`~deltacourse.robot.DeltaRobot`.

    Attributes
    ----------
    robot : DeltaRobot
        Geometry, masses and limits.
    forearms : {"lumped", "rods"}

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> full = MultibodyModel(DeltaRobot(), "rods")
    >>> full.inverse_dynamics(np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3))).shape
    (2, 3)
    """

    robot: DeltaRobot
    forearms: str = "rods"

    def __post_init__(self) -> None:
        _model_arguments(self.robot, self.forearms, None)

    @property
    def tau_max(self) -> float:
        """The robot's torque limit in N m."""
        return self.robot.tau_max

    def inverse_dynamics(self, theta, dtheta, ddtheta) -> np.ndarray:
        """Torques (N m), see :func:`inverse_dynamics`."""
        return inverse_dynamics(self.robot, theta, dtheta, ddtheta, self.forearms)

    def forward_dynamics(self, theta, dtheta, tau) -> np.ndarray:
        """Accelerations (rad/s²) of the rigid chain, see :func:`forward_dynamics`."""
        return forward_dynamics(self.robot, theta, dtheta, tau, self.forearms)

    def fk(self, theta) -> np.ndarray:
        """The plate position (the robot's forward kinematics: MuJoCo's model has the same geometry)."""
        return self.robot.fk(theta)


def path_dynamics(robot: DeltaRobot, path, s, forearms: str = "rods", tau_max=None, hold: bool = True) -> PathDynamics:
    """The path dynamics ``mu, nu, gamma`` (5.3) of the MuJoCo model at the nodes ``s`` of a path.

    :meth:`PathDynamics.on` with ``dynamics=MultibodyModel(robot, forearms)``: every timing method that reads
    a :class:`~deltacourse.path_dynamics.PathDynamics` then plans with the multibody model.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> s = np.linspace(0.0, path.length, 5)
    >>> lumped = path_dynamics(robot, path, s, forearms="lumped")
    >>> bool(np.allclose(lumped.mu, PathDynamics.on(robot, path, s).mu, rtol=1e-10, atol=1e-12))
    True
    """
    return PathDynamics.on(robot, path, s, tau_max, hold, dynamics=MultibodyModel(robot, forearms))
