"""The Delta robot in a physics engine (MuJoCo): the course's model checked, what its hypothesis costs, plans run.

Every torque of the course comes from Codourey's model (course §3.1, thesis App. A.1): the forearms' inertia
neglected, each
forearm's mass split between elbow and plate. This subpackage builds the robot a second time, as a
multibody model in MuJoCo, a simulator that the course did not write, in two versions:
``forearms="lumped"`` (Codourey's masses, which must reproduce the course's equations) and
``forearms="rods"`` (the parallelograms' rods with their inertia: what the hypothesis leaves out).

The modules:

=================  ====================================================================================
``model``          :func:`mjcf` (the robot as MJCF text), :func:`compiled`, :func:`assemble` (a pose's
                   closed chain in the model's coordinates), :class:`EngineSettings` (time step,
                   integrator, constraint softness, and why)
``closed_chain``   the rigid closed chain from MuJoCo's mass matrix, bias forces and closure Jacobian:
                   :func:`reduced_dynamics`, :func:`inverse_dynamics`, :func:`forward_dynamics`;
                   :func:`engine_forward_dynamics` (MuJoCo's soft solver, for comparison);
                   :class:`MultibodyModel` (a model that plans and controls like a DeltaRobot);
                   :func:`path_dynamics` (``mu, nu, gamma`` of (5.3) from it)
``simulation``     :func:`simulate`: a plan run on MuJoCo under a law of chapter 7 (:class:`Controller`),
                   returning a :class:`~deltacourse.control.Tracking`; :func:`replay` in meshcat
=================  ====================================================================================

Planning with the full model goes through the one path-dynamics layer: ``phase_plane(robot, path, n,
dynamics=MultibodyModel(robot, "rods"))``, and the same keyword for ``convex_topp`` and ``evaluate_dense``.

Examples
--------
>>> import numpy as np
>>> import deltacourse as dc
>>> robot = dc.DeltaRobot()
>>> th, dth, ddth = np.array([0.1, 0.3, 0.2]), np.array([1.0, -2.0, 0.5]), np.array([10.0, 0.0, -5.0])
>>> lumped = inverse_dynamics(robot, th, dth, ddth, forearms="lumped")
>>> bool(np.max(np.abs(lumped - robot.inverse_dynamics(th, dth, ddth))) < 1e-12)
True
>>> rods = inverse_dynamics(robot, th, dth, ddth, forearms="rods")
>>> bool(np.max(np.abs(rods - lumped)) > 1e-3)
True
"""

from .closed_chain import (
    MultibodyModel,
    admissible_velocities,
    closure_jacobian,
    closure_residual,
    engine_forward_dynamics,
    forward_dynamics,
    inverse_dynamics,
    path_dynamics,
    reduced_dynamics,
)
from .model import FOREARMS, Compiled, EngineSettings, assemble, compiled, forearm_inertia, mjcf
from .simulation import Controller, replay, simulate

__all__ = [
    "FOREARMS",
    "EngineSettings",
    "Compiled",
    "mjcf",
    "compiled",
    "assemble",
    "forearm_inertia",
    "closure_jacobian",
    "admissible_velocities",
    "closure_residual",
    "reduced_dynamics",
    "inverse_dynamics",
    "forward_dynamics",
    "engine_forward_dynamics",
    "MultibodyModel",
    "path_dynamics",
    "Controller",
    "simulate",
    "replay",
]
