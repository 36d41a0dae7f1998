"""Simultaneous path planning and trajectory optimization (SPPTO) with DMOC in Cartesian space (thesis ch. 6).

The classical pipeline first plans a geometric path (ch. 4) and then times it (ch. 5). Chapter 6 of
the thesis does both at once: the DMOC problem of §5.3 is written with the plate position as the
configuration, ``q = P`` (the thesis' (6.18)), so that the nodes of the discrete motion *are* the path, and the
obstacles enter as inequality constraints (the thesis' (6.4)-(6.5)). One NLP then decides where the path goes, how
fast it is traversed and which torques drive it.

The discrete problem solved here (``n`` intervals, nodes ``P_0 = start .. P_n = goal``)
-----------------------------------------------------------------------------------------------
* **Lagrangian in Cartesian coordinates.** With ``theta = ik(P)`` and ``J^{-1} = d theta / d P``::

      ℒ(P, Pdot) = m_nt |Pdot|^2 / 2 + I_b |J^{-1}(P) Pdot|^2 / 2 - V(P),
      V(P) = m_nt g P_z - m_arm g r_Gb sum_i sin(theta_i(P)),

  the lumped-mass energies of :mod:`deltacourse.dynamics` expressed through the inverse
  kinematics (:func:`cartesian_lagrangian`). Its midpoint discretization (6.2), thesis (6.16) and the derivatives
  ``D1 ℒ_d``, ``D2 ℒ_d`` come from :func:`deltacourse.dmoc.discretize`.
* **Generalized forces.** The motor torques do the virtual work
  ``tau . delta theta = tau . (d theta/dP) delta P``, so in P-coordinates they act as the generalized
  force ``F = (d theta/dP)^T tau``. With the midpoint rule, (6.3), the matrix is evaluated at the
  interval's midpoint ``Pbar_k = (P_k + P_{k+1}) / 2`` and the discrete forces are
  ``F^-_k = F^+_k = (h_k / 2) (d theta/dP)^T(Pbar_k) u_k`` (:func:`generalized_force`).
* **Constraints** (the thesis' (6.6)-(6.14)): the forced discrete Euler-Lagrange equations at the interior nodes,
  the discrete Legendre boundary conditions for rest at both ends (both from
  :meth:`deltacourse.dmoc.DiscreteMechanics.residual_matrix`, fed with the transformed forces),
  ``|u_i| <= tau_max``, every node inside the workspace box of Table 3.1 (for the D4-500 the whole
  box is reachable, so the inverse kinematics exists everywhere; a margin constraint
  ``|K_i| <= (1 - 1e-3) sqrt(a_i^2 + b_i^2)`` on each leg's closure (3.2) guards robots whose box is
  not), and obstacle avoidance.
* **Obstacle avoidance on the continuous path.** The obstacles are 2-D (in the plate's plane, extruded
  in ``z``). A constraint on the nodes alone is not enough: with ``n = 10`` the straight segment
  between two admissible nodes cuts 7-8 mm into the square of Example 1. So each segment ``k`` and
  each obstacle ``j`` get their own *separating line* ``n_kj . x = d_kj`` with
  ``n_kj = (cos psi_kj, sin psi_kj)``, ``psi_kj`` and ``d_kj`` being extra unknowns of the NLP::

      n . P_k - d >= delta,   n . P_{k+1} - d >= delta  (both ends of the segment on one side)
      n . v - d <= 0   for every vertex v of a polygon   (the obstacle on the other side)
      n . centre - d <= -r                               (a disc of radius r on the other side)

  By the separating-hyperplane theorem such a line exists exactly when the segment keeps the
  distance ``delta`` (the clearance) from the convex obstacle, so the constraint is neither
  conservative nor leaky. ``avoid="nodes"`` keeps one line per node instead (the node-only
  formulation, to show what goes wrong), ``avoid="none"`` drops the obstacles.
* **Objective** (6.4): ``Phi = w_len sum_k |P_{k+1} - P_k| + w_time sum_k h_k``, the length smoothed as
  ``sqrt(|d|^2 + eps^2)`` with ``eps = 1e-4 m`` (the reported ``length`` is the exact one).

Scaling: positions in units of 0.1 m, torques as ``u / tau_max``, time steps as ``h / 0.01 s`` (the
scales of the decision vector's named blocks, :mod:`deltacourse.sppto.program`), each momentum
residual divided by the impulse ``0.01 s * tau_max / L_A``, obstacle margins in cm.

Time steps: free per interval by default, within ``h_bounds`` (0.1 ms ... 1 s) and within a factor
``step_ratio = 2`` of their mean. Without that factor the optimizer exploits the discretization:
it crowds several nodes into a millimetre near the start with tiny steps and then covers 80 mm in
one 20 ms step, and the DMOC time drifts up to 10 % below the phase-plane time of the same path.
``equal_steps=True`` uses the thesis' single ``h`` (fewest iterations, slightly higher cost).

Initial guesses (Tables 6.1 and 6.4) give one torque for every joint and interval and one time step;
the thesis does not print its path guess (it is only drawn in Figs. 6.3 and 6.6). Here the default
path guess is :func:`initial_path`: the straight line from start to goal bent sideways by a sine
bump just large enough to clear the obstacles, to the *left* of the direction start -> goal (in
Example 1 it passes the corner (0, 0.02)). The side matters: the optimizer keeps the corner the
guess passes, and the two detours of Example 1 are not equally fast, because the robot is not
symmetric about the line ``y = x``. ``path0`` replaces the guess (e.g. the exact shortest path or a
GA path, :func:`path_guesses`); ``warm_start`` passes a whole previous solution.

Also here: :func:`multi_start` (the thesis' sensitivity study), :func:`refine` and
:func:`continuation` (warm starts in ``n``), :func:`two_step` (the conventional plan-then-time
method for comparison) and :func:`certify`, which judges any solution the same way.

The modules
-----------
================  ==========================================================================
``model``         the mechanics: :func:`cartesian_lagrangian`, :func:`cartesian_mechanics` (6.2),
                  :func:`generalized_force` (6.3) and its inverse
``problem``       :class:`SPPTOProblem` (the checked arguments), :class:`SPPTOGuess`,
                  :class:`SPPTOSolution` and the checks of a returned solution
``guesses``       :func:`initial_path`, :func:`resample_polyline`, :func:`thesis_guesses`,
                  :func:`path_guesses`, the guess of one solve, the separating lines' start
``program``       the NLP: decision vector by name (``p``, ``tau``, ``h``, ``phi``, ``d``), constraints
                  (the thesis' (6.6)-(6.14)), objective (6.4), the cache of built solvers, the IPOPT call
``solve``         :func:`sppto` (check, guess, solve, read), :func:`refine`, :func:`continuation`
``multistart``    :func:`multi_start`, :class:`MultiStartResult`
``twostep``       :func:`two_step`, :func:`fillet_polyline`, :class:`TwoStepSolution`
``certificate``   :func:`certify`, :class:`Certificate`
``common``        argument checks and small helpers the others share
================  ==========================================================================

Examples
--------
>>> import numpy as np
>>> from deltacourse import DeltaRobot
>>> from deltacourse.planning import Rectangle
>>> robot = DeltaRobot()
>>> start, goal = [-0.08, -0.08, -0.34042], [0.08, 0.08, -0.34042]
>>> sol = sppto(robot, start, goal, [Rectangle((0.0, 0.0), (0.02, 0.02))], n=10, equal_steps=True)
>>> sol.converged, round(sol.length, 3), round(sol.total_time, 3)
(True, 0.228, 0.05)
"""

# besides the public names, re-exported (``x as x``) the private ones that tests and benchmarks use: _build
# (the NLP builder), _NLP_CACHE (its cache), _distinct (repeated nodes removed), _force_function (6.17 in CasADi)
from .certificate import TORQUE_TOLERANCE, Certificate, certify
from .common import _distinct as _distinct
from .guesses import THESIS_GUESSES, initial_path, path_guesses, resample_polyline, thesis_guesses
from .model import _force_function as _force_function
from .model import cartesian_lagrangian, cartesian_mechanics, generalized_force
from .multistart import MultiStartResult, multi_start
from .problem import SPPTOGuess, SPPTOProblem, SPPTOSolution
from .program import _NLP_CACHE as _NLP_CACHE
from .program import DEFAULT_SPPTO_IPOPT_OPTIONS
from .program import _build as _build
from .solve import continuation, refine, sppto
from .twostep import TwoStepSolution, fillet_polyline, two_step

__all__ = [
    "THESIS_GUESSES",
    "DEFAULT_SPPTO_IPOPT_OPTIONS",
    "cartesian_lagrangian",
    "cartesian_mechanics",
    "generalized_force",
    "initial_path",
    "resample_polyline",
    "SPPTOProblem",
    "SPPTOGuess",
    "SPPTOSolution",
    "sppto",
    "refine",
    "continuation",
    "thesis_guesses",
    "path_guesses",
    "MultiStartResult",
    "multi_start",
    "fillet_polyline",
    "TwoStepSolution",
    "two_step",
    "Certificate",
    "certify",
    "TORQUE_TOLERANCE",
]
