"""Discrete Mechanics and Optimal Control (DMOC) for Lagrangian systems (thesis §5.3).

DMOC (Marsden & West; Junge, Marsden & Ober-Blöbaum) discretizes the *variational principle*
first and derives the equations of motion afterwards: the action integral over one time step is
replaced by a discrete Lagrangian, the virtual work of the controls by discrete forces, and the
discrete Lagrange-d'Alembert principle then yields the forced discrete Euler-Lagrange (DEL)
equations. These become the equality constraints of a finite-dimensional optimization problem.

The pieces, with the thesis' equation numbers:

* discrete Lagrangian by the midpoint rule (5.20), thesis (5.49), (5.60)::

      ℒ_d(q_k, q_{k+1}) = h ℒ((q_k + q_{k+1}) / 2, (q_{k+1} - q_k) / h)

* discrete forces for a control held constant on ``[t_k, t_{k+1}]`` (5.21)::

      F^-_k = F^+_k = (h / 2) u_k

* forced DEL equations at the interior nodes ``k = 1 .. n-1`` (5.22)::

      D2 ℒ_d(q_{k-1}, q_k) + D1 ℒ_d(q_k, q_{k+1}) + F^+_{k-1} + F^-_k = 0

* discrete Legendre transforms (5.25)::

      p_k     =  D2 ℒ_d(q_{k-1}, q_k) + F^+_{k-1}
      p_{k-1} = -D1 ℒ_d(q_{k-1}, q_k) - F^-_{k-1}

* boundary conditions: the discrete momenta at the ends equal the continuous ones,
  ``p = dL/dqdot`` (5.27)::

      D2 ℒ(q_0, qdot_0) + D1 ℒ_d(q_0, q_1) + F^-_0 = 0
      -D2 ℒ(q_n, qdot_n) + D2 ℒ_d(q_{n-1}, q_n) + F^+_{n-1} = 0

  (the plain-text thesis lost the minus sign of the second one).

:func:`solve_rest_to_rest` solves rest-to-rest problems of any Lagrangian system (minimum time or
minimum effort). With the configurations constrained to a curve ``q = f(s)`` (§5.3.5) there are two
more solvers, both minimum time from rest to rest:

* :func:`solve_on_path`: the nodes are free on the curve, ``q_k = f(s_k)`` with the ``s_k`` unknown,
  and all intervals share one time step ``h`` -- the thesis' unknowns, the torques and ``h``. The
  nodes crowd where the motion is slow.
* :func:`solve_fixed_nodes`: the nodes are fixed and every interval has its own step ``h_k``.

The Delta robot along its path, with its own Lagrangian and torque limits, is
:func:`deltacourse.trajectory.dmoc`, built on these two.

All use CasADi and IPOPT, with decision variables, residuals and objective scaled to order one
(unscaled, IPOPT wanders).

On fixed nodes the thesis' interval controls have a weakness worth knowing: the DEL equations only
see the sums ``h_{k-1} u_{k-1} + h_k u_k``, and where a time-optimal torque jumps the controls pick
up an alternating ("checkerboard") component that wastes torque; the minimum time then converges
slowly (for the Delta spiral of chapter 5: 0.222 s at n = 50, 0.193 s at n = 400, against about
0.188 s). Controls at the nodes with trapezoidal forces (``controls="node"``) avoid it (0.182 s at
n = 50, 0.187 s at n = 400, from below because the bounds hold only at the nodes). Free nodes
avoid it with the thesis' own interval controls (0.1896 s at n = 50, 0.1875 s at n = 200).

The modules:

=================  ====================================================================
``discrete``       the discrete Lagrangian, forces, DEL equations, momenta; their numeric use
``solution``       :class:`DMOCSolution`, IPOPT's options and call, the solvers' input checks
``rest_to_rest``   :func:`solve_rest_to_rest`: free configurations, minimum time or effort
``on_curve``       :func:`solve_fixed_nodes`, :func:`solve_on_path`: configurations on a curve
=================  ====================================================================

Examples
--------
The double integrator ``ℒ = m qdot^2 / 2`` moved by ``d = 1`` with ``|u| <= 1`` in minimum time:
the optimum is bang-bang, ``T* = 2 sqrt(m d / u_max) = 2`` s, and with an even number of equal
steps the DMOC solution hits it (here exactly, see the tests):

>>> sol = solve_rest_to_rest(lambda q, v: 0.5 * v[0] ** 2, [0.0], [1.0], n=4, u_max=1.0)
>>> sol.converged, round(sol.total_time, 6)
(True, 2.0)
>>> sol.u[:, 0].round(6).tolist()
[1.0, 1.0, -1.0, -1.0]
"""

from .discrete import (
    DiscreteMechanics,
    Lagrangian,
    del_residual,
    del_residuals,
    discrete_forces,
    discrete_forces_trapezoid,
    discrete_inverse_dynamics,
    discrete_lagrangian,
    discrete_momenta,
    discretize,
    end_residual,
    integrate_del,
    node_velocities,
    start_residual,
)
from .on_curve import solve_fixed_nodes, solve_on_path
from .rest_to_rest import solve_rest_to_rest
from .solution import DEFAULT_IPOPT_OPTIONS, DMOCSolution
from .solution import _ipopt_options as _ipopt_options  # shared with SPPTO's solver

__all__ = [
    "Lagrangian",
    "DiscreteMechanics",
    "DMOCSolution",
    "DEFAULT_IPOPT_OPTIONS",
    "discretize",
    "discrete_lagrangian",
    "discrete_forces",
    "discrete_forces_trapezoid",
    "del_residual",
    "start_residual",
    "end_residual",
    "discrete_momenta",
    "node_velocities",
    "del_residuals",
    "discrete_inverse_dynamics",
    "integrate_del",
    "solve_rest_to_rest",
    "solve_fixed_nodes",
    "solve_on_path",
]
