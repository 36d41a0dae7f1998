"""Dynamics of the Delta robot (course §3.1, thesis App. A.1): Codourey's virtual-work model and the Lagrangian.

Hypotheses (Codourey): the forearms' rotational inertia is neglected, there is no friction and no
elasticity, and each forearm rod's mass is split, a share ``rho = 2/3`` at the elbow and ``1 - rho`` at
the plate (the robot's field ``r``). With the lumped quantities of :class:`~deltacourse.robot.DeltaRobot`
(``ib``, ``m_nt``, ``m_arm``, ``r_gb``) the principle of virtual work gives

    tau + J^T F_g + Gamma_Gb = I_b thetaddot + J^T m_nt Pddot,   Pddot = J thetaddot + Jdot thetadot      (3.4)

hence ``tau = M(theta) thetaddot + C(theta, thetadot) thetadot + G(theta)`` with
``M = I_b 1 + m_nt J^T J``, ``C = m_nt J^T Jdot`` and ``G = -J^T F_g - Gamma_Gb`` ((3.5)-(3.6), thesis
(A.13)-(A.15)).

The energies of the same lumped masses are ``T = m_nt |Pdot|^2 / 2 + I_b |thetadot|^2 / 2`` and
``V = m_nt g P_z - m_arm g r_Gb sum_i sin(theta_i)``; the Euler-Lagrange equations of ``ℒ = T - V``
reproduce the virtual-work model exactly, which :func:`inverse_dynamics_lagrangian` lets one check ((3.7)-(3.8)).

Equation numbers are the course's, with the thesis' beside.

Every function accepts one state (arrays of shape (3,)) or a batch (shape (n, 3)).

Examples
--------
>>> import numpy as np
>>> from deltacourse import DeltaRobot
>>> robot = DeltaRobot()
>>> th, dth, ddth = np.array([0.1, 0.3, 0.2]), np.array([1.0, -2.0, 0.5]), np.array([10.0, 0, -5])
>>> tau_vw = inverse_dynamics(robot, th, dth, ddth)
>>> tau_el = inverse_dynamics_lagrangian(robot, th, dth, ddth)
>>> bool(np.max(np.abs(tau_vw - tau_el)) < 1e-9)
True
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from ._checks import count, instance, positive
from .kinematics import _as_batch, fk_symbolic

if TYPE_CHECKING:
    from .robot import DeltaRobot

__all__ = [
    "mass_matrix",
    "coriolis_matrix",
    "gravity_vector",
    "inverse_dynamics",
    "forward_dynamics",
    "energies",
    "lagrangian_symbolic",
    "inverse_dynamics_lagrangian",
    "Simulation",
    "simulate",
]


def _pair(theta, dtheta):
    th, single = _as_batch(theta, "theta")
    dth, _ = _as_batch(dtheta, "dtheta")
    if th.shape != dth.shape:
        raise ValueError(f"theta and dtheta must have the same shape, got {th.shape} and {dth.shape}")
    return th, dth, single


def mass_matrix(robot: DeltaRobot, theta) -> np.ndarray:
    """Mass matrix ``M(theta) = I_b 1 + m_nt J^T J`` (3.6), thesis (A.13).

    Parameters
    ----------
    robot : DeltaRobot
    theta : array_like, shape (3,) or (n, 3)

    Returns
    -------
    numpy.ndarray, shape (3, 3) or (n, 3, 3), symmetric positive definite.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> M = mass_matrix(DeltaRobot(), [0.0, 0.0, 0.0])
    >>> bool(np.allclose(M, M.T)) and bool(np.all(np.linalg.eigvalsh(M) > 0))
    True
    """
    th, single = _as_batch(theta, "theta")
    jac = robot.jacobian(th)
    m = robot.ib * np.eye(3)[None] + robot.m_nt * np.einsum("nki,nkj->nij", jac, jac)
    return m[0] if single else m


def coriolis_matrix(robot: DeltaRobot, theta, dtheta) -> np.ndarray:
    """Velocity-product matrix ``C(theta, thetadot) = m_nt J^T Jdot`` (3.6), thesis (A.13).

    ``C(theta, thetadot) thetadot`` is quadratic in ``thetadot``.

    Returns
    -------
    numpy.ndarray, shape (3, 3) or (n, 3, 3)
    """
    th, dth, single = _pair(theta, dtheta)
    ks = robot.kinematics_state(th, dth)
    c = robot.m_nt * np.einsum("nki,nkj->nij", ks["J"], ks["Jdot"])
    return c[0] if single else c


def gravity_vector(robot: DeltaRobot, theta) -> np.ndarray:
    """Gravity torques ``G(theta) = -J^T F_g - Gamma_Gb`` (3.6), thesis (A.13), ``F_g = m_nt (0, 0, -g)`` (3.1).

    ``Gamma_Gb,i = g r_Gb m_arm cos(theta_i)`` is the torque of the arm's own weight about its motor
    axis, positive in the direction of increasing ``theta_i`` (downward).

    Examples
    --------
    Holding the plate at home takes the same negative torque on every arm (it is pulled down):

    >>> from deltacourse import DeltaRobot
    >>> G = gravity_vector(DeltaRobot(), [0.0, 0.0, 0.0])
    >>> bool(np.allclose(G, G[0])) and bool(G[0] < 0)
    True
    """
    th, single = _as_batch(theta, "theta")
    jac = robot.jacobian(th)
    g_plate = robot.m_nt * robot.g * jac[:, 2, :]  # -J^T F_g = m_nt g J^T e_z
    g_arm = robot.g * robot.r_gb * robot.m_arm * np.cos(th)
    out = g_plate - g_arm
    return out[0] if single else out


def inverse_dynamics(robot: DeltaRobot, theta, dtheta, ddtheta) -> np.ndarray:
    """Torques of the virtual-work model ``tau = M thetaddot + C thetadot + G`` (3.5), thesis (A.13)-(A.15).

    Parameters
    ----------
    robot : DeltaRobot
    theta, dtheta, ddtheta : array_like, shape (3,) or (n, 3)
        Joint angles (rad), velocities (rad/s) and accelerations (rad/s^2).

    Returns
    -------
    numpy.ndarray, same shape: motor torques in N m.

    Examples
    --------
    At rest the torques are the gravity torques:

    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th = np.array([0.2, 0.4, 0.1])
    >>> bool(np.allclose(inverse_dynamics(robot, th, np.zeros(3), np.zeros(3)), gravity_vector(robot, th)))
    True
    """
    th, dth, single = _pair(theta, dtheta)
    ddth, _ = _as_batch(ddtheta, "ddtheta")
    if ddth.shape != th.shape:
        raise ValueError(f"ddtheta must have the shape of theta {th.shape}, got {ddth.shape}")
    ks = robot.kinematics_state(th, dth)
    jac = ks["J"]
    pddot = np.einsum("nij,nj->ni", jac, ddth) + ks["Jdot_thetadot"]
    f_plate = robot.m_nt * (pddot - np.array([0.0, 0.0, -robot.g]))  # m_nt Pddot - F_g
    tau = robot.ib * ddth + np.einsum("nki,nk->ni", jac, f_plate) - robot.g * robot.r_gb * robot.m_arm * np.cos(th)
    return tau[0] if single else tau


def forward_dynamics(robot: DeltaRobot, theta, dtheta, tau) -> np.ndarray:
    """Joint accelerations ``thetaddot = M^{-1} (tau - C thetadot - G)``.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th, dth = np.array([0.1, 0.3, 0.2]), np.array([1.0, -2.0, 0.5])
    >>> ddth = forward_dynamics(robot, th, dth, [5.0, -3.0, 1.0])
    >>> np.allclose(inverse_dynamics(robot, th, dth, ddth), [5.0, -3.0, 1.0])
    True
    """
    th, dth, single = _pair(theta, dtheta)
    tq, _ = _as_batch(tau, "tau")
    bias = inverse_dynamics(robot, th, dth, np.zeros_like(th))
    out = np.linalg.solve(mass_matrix(robot, th), (tq - bias)[..., None])[..., 0]
    return out[0] if single else out


def energies(robot: DeltaRobot, theta, dtheta) -> tuple:
    """Kinetic and potential energy ``(T, V)`` of the lumped-mass model in J (3.7).

    ``T = m_nt |Pdot|^2 / 2 + I_b |thetadot|^2 / 2``,
    ``V = m_nt g P_z - m_arm g r_Gb sum_i sin(theta_i)``.

    (The thesis' (A.16)-(A.23) are not consistent with its own virtual-work model: A.22 uses ``m_a``
    where the forearm mass belongs, and the heights' signs differ. These are the consistent forms.)

    Returns
    -------
    (T, V) : floats for one state, arrays of shape (n,) for a batch.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> T, V = energies(DeltaRobot(), [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    >>> float(T), round(float(V), 4)
    (0.0, -1.5697)
    """
    th, dth, single = _pair(theta, dtheta)
    ks = robot.kinematics_state(th, dth)
    t = 0.5 * robot.m_nt * np.sum(ks["pdot"] ** 2, axis=1) + 0.5 * robot.ib * np.sum(dth**2, axis=1)
    v = robot.m_nt * robot.g * ks["p"][:, 2] - robot.m_arm * robot.g * robot.r_gb * np.sum(np.sin(th), axis=1)
    return (float(t[0]), float(v[0])) if single else (t, v)


def lagrangian_symbolic(robot: DeltaRobot, q, qdot):
    """The Lagrangian ``ℒ = T - V`` as a CasADi expression of joint angles and velocities.

    The plate position is the symbolic forward kinematics, its velocity ``Pdot = (dP/dtheta) thetadot``
    by automatic differentiation, so no Jacobian formula enters: it is an independent route to the
    equations of motion.
    """
    for name, x in (("q", q), ("qdot", qdot)):
        instance(x, name, (ca.SX, ca.MX), "a CasADi symbol of the 3 joint angles (SX or MX; numbers: energies)")
    p = fk_symbolic(robot, q)
    pdot = ca.jtimes(p, q, qdot)
    t = 0.5 * robot.m_nt * ca.dot(pdot, pdot) + 0.5 * robot.ib * ca.dot(qdot, qdot)
    v = robot.m_nt * robot.g * p[2] - robot.m_arm * robot.g * robot.r_gb * ca.sum1(ca.sin(q))
    return t - v


@lru_cache(maxsize=16)
def _euler_lagrange_function(robot: DeltaRobot):
    """CasADi function tau(q, qd, qdd) = d/dt dL/dqd - dL/dq, built once per robot."""
    q = ca.SX.sym("q", 3)
    qd = ca.SX.sym("qd", 3)
    qdd = ca.SX.sym("qdd", 3)
    lag = lagrangian_symbolic(robot, q, qd)
    dl_dqd = ca.gradient(lag, qd)
    dl_dq = ca.gradient(lag, q)
    ddt = ca.jacobian(dl_dqd, qd) @ qdd + ca.jacobian(dl_dqd, q) @ qd
    return ca.Function("euler_lagrange", [q, qd, qdd], [ddt - dl_dq])


def inverse_dynamics_lagrangian(robot: DeltaRobot, theta, dtheta, ddtheta) -> np.ndarray:
    """Torques from the Euler-Lagrange equations ``d/dt dL/dthetadot - dL/dtheta = tau`` (3.8).

    The derivatives of ``ℒ = T - V`` are taken by CasADi's automatic differentiation of the symbolic
    forward kinematics. The result equals :func:`inverse_dynamics` to rounding error.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> tau = inverse_dynamics_lagrangian(robot, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    >>> np.allclose(tau, gravity_vector(robot, [0.0, 0.0, 0.0]))
    True
    """
    th, dth, single = _pair(theta, dtheta)
    ddth, _ = _as_batch(ddtheta, "ddtheta")
    if ddth.shape != th.shape:
        raise ValueError(f"ddtheta must have the shape of theta {th.shape}, got {ddth.shape}")
    f = _euler_lagrange_function(robot).map(len(th))
    out = np.array(f(th.T, dth.T, ddth.T)).T
    return out[0] if single else out


@dataclass(frozen=True)
class Simulation:
    """Result of :func:`simulate`.

    Attributes
    ----------
    t : (m,) time stamps in s
    theta, dtheta, tau : (m, 3) joint angles, velocities and applied torques
    kinetic, potential : (m,) energies T and V in J
    work : (m,) work done by the motors since t[0], ``int tau . thetadot dt``
    """

    t: np.ndarray
    theta: np.ndarray
    dtheta: np.ndarray
    tau: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    work: np.ndarray

    @property
    def energy_residual(self) -> np.ndarray:
        """``(T + V) - (T0 + V0) - W``: zero for an exact simulation (energy balance)."""
        e = self.kinetic + self.potential
        return e - e[0] - self.work


def simulate(
    robot: DeltaRobot,
    theta0,
    dtheta0,
    torque: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | np.ndarray,
    t_final: float,
    n_out: int = 201,
    rtol: float = 1e-10,
    atol: float = 1e-12,
) -> Simulation:
    """Integrate the forward dynamics for given motor torques (SciPy's DOP853).

    Parameters
    ----------
    robot : DeltaRobot
    theta0, dtheta0 : array_like, shape (3,)
        Initial joint angles and velocities.
    torque : callable ``torque(t, theta, dtheta) -> (3,)`` or array_like (3,)
        Motor torques (a constant array or a feedback law).
    t_final : float
        End time in s.
    n_out : int
        Number of output samples.
    rtol, atol : float
        Tolerances of the integrator.

    Returns
    -------
    Simulation
        The motion, the torques, the energies and the motors' work (integrated alongside the state,
        so that ``energy_residual`` measures the integration error).

    Raises
    ------
    deltacourse.UnreachableError
        If the motion leaves the assembly (the plate cannot follow the arms).

    Examples
    --------
    Holding the gravity torque keeps the robot at rest:

    >>> from deltacourse import DeltaRobot
    >>> robot = DeltaRobot()
    >>> th0 = np.array([0.3, 0.3, 0.3])
    >>> sim = simulate(robot, th0, np.zeros(3), gravity_vector(robot, th0), 0.1, n_out=5)
    >>> bool(np.allclose(sim.theta, th0, atol=1e-9))
    True
    """
    th0, _ = _as_batch(theta0, "theta0")
    dth0, _ = _as_batch(dtheta0, "dtheta0")
    t_final = positive(t_final, "t_final")
    n_out = count(n_out, "n_out", 2, 1_000_000, "sample the motion more coarsely")
    if callable(torque):
        law = torque
    else:
        const, _ = _as_batch(torque, "torque")

        def law(t, th, dth):
            return const[0]

    def rhs(t, y):
        th, dth = y[0:3], y[3:6]
        tq = np.asarray(law(t, th, dth), dtype=float)
        ddth = forward_dynamics(robot, th, dth, tq)
        return np.concatenate([dth, ddth, [tq @ dth]])

    t_eval = np.linspace(0.0, t_final, n_out)
    y0 = np.concatenate([th0[0], dth0[0], [0.0]])
    sol = solve_ivp(rhs, (0.0, t_final), y0, method="DOP853", t_eval=t_eval, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"simulation failed: {sol.message}")
    th, dth, work = sol.y[0:3].T, sol.y[3:6].T, sol.y[6]
    tau = np.array([law(t, a, b) for t, a, b in zip(sol.t, th, dth)], dtype=float)
    kin, pot = energies(robot, th, dth)
    return Simulation(t=sol.t, theta=th, dtheta=dth, tau=tau, kinetic=kin, potential=pot, work=work)
