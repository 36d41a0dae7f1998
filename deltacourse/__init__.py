"""deltacourse: path planning and trajectory optimization for the Delta parallel robot.

The package behind the open course that follows Z. Shareef, *Path Planning and Trajectory
Optimization of Delta Parallel Robot* (Universität Paderborn, 2015). One module per chapter topic:

* :mod:`deltacourse.robot` -- the D4-500, kinematics, Jacobian, singularities (ch. 3)
* :mod:`deltacourse.dynamics` -- virtual-work and Lagrangian dynamics, simulation (App. A.1)
* :mod:`deltacourse.planning` -- PRM, genetic algorithm, exact shortest paths (ch. 4)
* :mod:`deltacourse.paths` -- smooth Cartesian paths and their joint-space images (ch. 5)
* :mod:`deltacourse.trajectory` -- phase-plane, dynamic programming, DMOC along a path (ch. 5)
* :mod:`deltacourse.dmoc` -- discrete mechanics and optimal control for any Lagrangian system
* :mod:`deltacourse.sppto` -- simultaneous path planning and trajectory optimization (ch. 6)
* :mod:`deltacourse.viz` -- meshcat scenes and matplotlib figures
* :mod:`deltacourse.explorer` -- interactive studies, live in Jupyter, precomputed in the static book
* :mod:`deltacourse.timing` -- wall-clock timing for the course's speed figures
* :mod:`deltacourse.examples` -- the thesis' examples

>>> import deltacourse as dc
>>> robot = dc.DeltaRobot()
>>> round(float(robot.fk([0, 0, 0])[2]), 6)
-0.340441
"""

from .robot import DeltaRobot, UnreachableError, thesis_tables

__version__ = "0.1.0"

__all__ = ["DeltaRobot", "UnreachableError", "thesis_tables", "__version__"]
