"""The Delta robot's mechanics with the plate position as the configuration, ``q = P`` (thesis §6.2).

* :func:`cartesian_lagrangian` -- ``ℒ(P, Pdot) = T - V`` through the inverse kinematics ``theta = ik(P)``;
* :func:`cartesian_mechanics` -- its midpoint discretization (6.2), thesis (6.16), from
:func:`deltacourse.dmoc.discretize`;
* :func:`generalized_force` -- the torques as forces on the plate coordinates, ``(d theta/dP)^T tau`` (6.3),
  and its inverse, the torques of given forces;
* one interval's terms in the DEL equations of its two end nodes, the piece the NLP is assembled from;
* the reachability margin of the leg closure (3.2), for robots whose workspace box is not entirely
  reachable.
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca
import numpy as np

from .._checks import instance, points
from ..dmoc import DiscreteMechanics, discretize
from ..kinematics import ik_coefficients, ik_symbolic
from ..robot import DeltaRobot


@lru_cache(maxsize=16)
def _kinematics(robot: DeltaRobot) -> tuple[ca.Function, ca.Function]:
    """CasADi functions ``theta = ik(P)`` and ``d theta / d P (P)`` (the inverse Jacobian)."""
    p = ca.SX.sym("p", 3)
    theta = ik_symbolic(robot, p)
    return ca.Function("ik", [p], [theta]), ca.Function("jinv", [p], [ca.jacobian(theta, p)])


def cartesian_lagrangian(robot: DeltaRobot, p, pdot):
    """The Lagrangian in plate coordinates, ``ℒ(P, Pdot) = T - V`` with ``theta = ik(P)`` (ch. 6.2).

    ``T = m_nt |Pdot|^2 / 2 + I_b |J^{-1}(P) Pdot|^2 / 2`` and
    ``V = m_nt g P_z - m_arm g r_Gb sum_i sin(theta_i)``, where ``J^{-1} = d theta / d P`` is the
    CasADi Jacobian of the symbolic inverse kinematics: the same energies as
    :func:`deltacourse.dynamics.lagrangian_symbolic`, written in the other coordinates.

    Parameters
    ----------
    robot : DeltaRobot
    p, pdot : CasADi expressions or array_like (3,)
        Plate position and velocity.

    Returns
    -------
    CasADi scalar (a ``DM`` for numeric input).

    Examples
    --------
    It equals ``T - V`` of the joint-space model at the corresponding state:

    >>> import numpy as np
    >>> robot = DeltaRobot()
    >>> th, dth = np.array([0.2, 0.5, 0.4]), np.array([1.0, -2.0, 0.5])
    >>> p, pdot = robot.fk(th), robot.jacobian(th) @ dth
    >>> T, V = robot.energies(th, dth)
    >>> bool(abs(float(cartesian_lagrangian(robot, p, pdot)) - (T - V)) < 1e-10)
    True
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    ik_f, jinv_f = _kinematics(robot)
    p = p if isinstance(p, (ca.SX, ca.MX, ca.DM)) else ca.DM(np.asarray(p, dtype=float))
    pdot = pdot if isinstance(pdot, (ca.SX, ca.MX, ca.DM)) else ca.DM(np.asarray(pdot, dtype=float))
    theta = ik_f(p)
    dtheta = jinv_f(p) @ pdot
    t = 0.5 * robot.m_nt * ca.dot(pdot, pdot) + 0.5 * robot.ib * ca.dot(dtheta, dtheta)
    v = robot.m_nt * robot.g * p[2] - robot.m_arm * robot.g * robot.r_gb * ca.sum1(ca.sin(theta))
    return t - v


@lru_cache(maxsize=16)
def cartesian_mechanics(robot: DeltaRobot) -> DiscreteMechanics:
    """The midpoint discretization (6.2), thesis (6.16) of :func:`cartesian_lagrangian`, via
    :func:`deltacourse.dmoc.discretize`.

    Cached per robot (the Lagrangian callable is built once, so ``discretize``'s own cache hits too).
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    return discretize(lambda q, v: cartesian_lagrangian(robot, q, v), 3)


@lru_cache(maxsize=16)
def _force_function(robot: DeltaRobot) -> ca.Function:
    """CasADi ``force(P_a, P_b, tau) = (d theta/dP)^T(Pbar) tau`` of one interval (6.3), thesis (6.17)."""
    _, jinv_f = _kinematics(robot)
    pa, pb, u = ca.SX.sym("pa", 3), ca.SX.sym("pb", 3), ca.SX.sym("u", 3)
    return ca.Function("force", [pa, pb, u], [jinv_f((pa + pb) / 2).T @ u])


@lru_cache(maxsize=16)
def _interval_terms(robot: DeltaRobot) -> ca.Function:
    """CasADi ``e(z)`` of one interval, ``z = (P_k, P_{k+1}, u_k, h_k)`` (10 numbers): its terms in the
    forced DEL equations of its two end nodes, ``(D1 ℒ_d + F^-_k, D2 ℒ_d + F^+_k)`` (6 numbers, (6.2)-(6.3), thesis
    (6.16)-(6.17)).

    The equation (the thesis' (6.8)) of an interior node ``k`` is the sum of the last three terms of interval ``k - 1``
    and the first three of interval ``k``. At rest the momentum ``dℒ/dPdot`` is zero, so the boundary
    conditions (the thesis' (6.9)-(6.12)) are the first three terms of the first interval and the last three of the
    last one. Common subexpressions are merged: the inverse kinematics of the midpoint enters the
    discrete Lagrangian and the force.
    """
    d_ld = cartesian_mechanics(robot).interval_function
    z = ca.SX.sym("z", 10)
    pa, pb, u, h = z[:3], z[3:6], z[6:9], z[9]
    d1, d2 = d_ld(pa, pb, h)
    f = h / 2 * _force_function(robot)(pa, pb, u)
    return ca.Function("interval_terms", [z], [ca.cse(ca.vertcat(d1 + f, d2 + f))])


def generalized_force(robot: DeltaRobot, p_a, p_b, tau) -> np.ndarray:
    """Generalized force of the motor torques on the interval ``[P_a, P_b]``, ``(d theta/dP)^T(Pbar) tau`` (6.3),
    thesis (6.17).

    Virtual work: ``tau . delta theta = tau . (d theta/dP) delta P``, so the torques act on the plate
    coordinates as ``F = (d theta/dP)^T tau``; the midpoint rule evaluates ``d theta/dP`` at
    ``Pbar = (P_a + P_b) / 2``. The discrete forces are then ``F^-_k = F^+_k = (h_k / 2) F``.

    Parameters
    ----------
    robot : DeltaRobot
    p_a, p_b : array_like (3,) or (m, 3)
        The interval's end nodes.
    tau : array_like (3,) or (m, 3)
        Joint torques in N m.

    Returns
    -------
    numpy.ndarray, same shape as ``tau``: the force in N.

    Examples
    --------
    With ``Pdot = J thetadot`` the force is ``J^{-T} tau``, the familiar static map ``tau = J^T F``:

    >>> import numpy as np
    >>> robot = DeltaRobot()
    >>> p, tau = np.array([0.01, -0.02, -0.4]), np.array([3.0, -1.0, 2.0])
    >>> f = generalized_force(robot, p, p, tau)
    >>> bool(np.allclose(robot.jacobian(robot.ik(p)).T @ f, tau))
    True
    """
    instance(robot, "robot", DeltaRobot, "a DeltaRobot")
    a, b, u2 = points(p_a, "p_a", 3), points(p_b, "p_b", 3), points(tau, "tau", 3)
    single = np.ndim(tau) == 1
    m = max(len(a), len(b), len(u2))
    if any(len(x) not in (1, m) for x in (a, b, u2)):
        raise ValueError(f"p_a, p_b and tau must hold one row or {m} rows each, got {len(a)}, {len(b)}, {len(u2)}")
    a, b, u2 = (np.broadcast_to(x, (m, 3)) for x in (a, b, u2))
    out = np.array(_force_function(robot).map(m)(a.T, b.T, u2.T)).T
    return out[0] if single else out


def _torques_from_forces(robot: DeltaRobot, points: np.ndarray, forces: np.ndarray) -> np.ndarray:
    """Invert :func:`generalized_force` interval by interval: ``tau = (d theta/dP)^{-T}(Pbar) F``."""
    _, jinv_f = _kinematics(robot)
    mid = (points[:-1] + points[1:]) / 2
    jinv = np.array(jinv_f.map(len(mid))(mid.T)).reshape(3, len(mid), 3, order="F").transpose(1, 0, 2)
    return np.linalg.solve(np.transpose(jinv, (0, 2, 1)), forces[..., None])[..., 0]


def _reach_ratio(robot: DeltaRobot, p):
    """``K_i / sqrt(a_i^2 + b_i^2)`` of the closure (3.2) per leg (|.| <= 1 where reachable)."""
    out = []
    for i in range(3):
        a, b, k = ik_coefficients(robot, p, i)
        out.append(k / ca.sqrt(a**2 + b**2))
    return ca.vertcat(*out)


@lru_cache(maxsize=16)
def _box_reachable(robot: DeltaRobot) -> bool:
    """Is the whole workspace box reachable? (checked on a 21 x 21 x 21 grid, edges included)."""
    ws = np.asarray(robot.workspace, dtype=float)
    g = [np.linspace(lo, hi, 21) for lo, hi in ws]
    pts = np.stack(np.meshgrid(*g, indexing="ij"), axis=-1).reshape(-1, 3)
    return bool(np.all(robot.is_reachable(pts)))
