"""Time-optimal motion along a given path (thesis ch. 5): phase plane, dynamic programming, DMOC.

The path is fixed, ``q = f(s)`` with ``s`` the arc length of the plate's path; only the timing
``s(t)`` is free. With ``qdot = f' sdot`` and ``qddot = f'' sdot² + f' sddot`` (5.2), thesis (5.2)-(5.3) the
equations of motion ``tau = M qddot + C qdot + G`` become, along the path,

    tau = mu(s) sddot + nu(s) sdot² + gamma(s),   mu = M f',  nu = M f'' + C(q, f') f',  gamma = G      (5.3)

and every torque limit ``tau_min <= tau_i <= tau_max`` turns into a bound on the pseudo-acceleration,
``alpha(s, sdot) <= sddot <= beta(s, sdot)`` (5.5)-(5.6). Where the bounds cross, ``alpha = beta``,
lies the velocity limit curve (VLC, 5.17): no admissible motion is faster.

Methods (all return a :class:`Trajectory`):

* :func:`phase_plane` -- Bobrow's / Shin and McKay's numerical integration with switching points (§5.1);
* :func:`dp_path` -- dynamic programming on a grid of (s, sdot) (Shin and McKay, §5.2.1, App. A.3.1);
* :func:`dp_joint` -- dynamic programming over the velocity of one reference joint (Singh and Leu with
  the thesis' modification, §5.2.2, App. A.3.2), the reference chosen by
  :func:`select_reference_joint` (criterion 5.44);
* :func:`dmoc` -- discrete mechanics and optimal control (§5.3) along the path;
* :func:`convex_topp` -- the phase plane's discrete problem as a convex program in ``(sdot², sddot)``
  (Verscheure et al. 2009), solved by IPOPT;
* :func:`time_optimal` -- that program with the torque limits imposed between the nodes too, where the
  motion needs it: the fastest timing whose torques hold along the whole motion.

:func:`evaluate_dense` re-evaluates any trajectory between its nodes, assuming a constant
pseudo-acceleration per interval, and measures how far the torques overshoot their limits there; every
:class:`Trajectory` states that figure as ``peak_torque_ratio``. The methods that check the limits at the
nodes only exceed them in between (by about 5 % on the thesis' spiral); ``time_optimal`` does not.

All of them read the path dynamics from one place, :class:`deltacourse.path_dynamics.PathDynamics`.
The modules:

=================  ====================================================================
``result``         :class:`Trajectory`, how a method's nodes become one, :func:`evaluate_dense`
``phaseplane``     :func:`phase_plane`: the switching curve in closed form per interval
``dynprog``        :func:`dp_path` and Bellman's recursion that both dynamic programs use
``dynprog_joint``  :func:`dp_joint`, :func:`select_reference_joint`
``dmoc_path``      :func:`dmoc`: the robot's DMOC along the path (on :mod:`deltacourse.dmoc`)
``convex``         :func:`convex_topp`: the time-optimal timing as a convex program
``optimal``        :func:`time_optimal`: the convex program with the limits between the nodes
=================  ====================================================================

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

from ..path_dynamics import acceleration_bounds, path_dynamics, velocity_limit_curve
from .convex import convex_topp
from .dmoc_path import dmoc
from .dynprog import dp_path
from .dynprog_joint import dp_joint, select_reference_joint
from .optimal import time_optimal
from .phaseplane import phase_plane
from .result import Trajectory, evaluate_dense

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
    "convex_topp",
    "time_optimal",
    "evaluate_dense",
]
