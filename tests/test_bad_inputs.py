"""Bad inputs, in one table: every public function of the package called wrongly, and the error it must give.

Each row names the function it calls (``target``), the call, the exception and a fragment of its message
(a regular expression). The fragments are those of the package's own checks (``deltacourse._checks``):
they name the argument and what is allowed, so a row fails if its check is removed -- the call then either
succeeds with a wrong answer, or fails somewhere deeper with NumPy's or CasADi's words.

:func:`test_the_table_covers_every_public_function` keeps the table complete: every callable in the
``__all__`` of a public module (the exercises' checks have their own tests in ``test_exercises.py``), and
every public method with arguments of the classes a user builds, must have a row or a reason in
:data:`EXEMPT`. The command line has its rows at the end.
"""

from __future__ import annotations

import importlib
import inspect
import math
import os
import pkgutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from functools import cache
from types import SimpleNamespace

import casadi as ca
import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import deltacourse as dc  # noqa: E402
from deltacourse import control, dmoc, dynamics, examples, explorer, kinematics, nlp, path_dynamics, paths, timing, viz  # noqa: E402  # noqa: E402
from deltacourse import exercises as ex  # noqa: E402
from deltacourse import physics as ph  # noqa: E402
from deltacourse import planning as pl  # noqa: E402
from deltacourse import reproduce as rp  # noqa: E402
from deltacourse import sppto as sp  # noqa: E402
from deltacourse import trajectory as tr  # noqa: E402
from deltacourse.grade import cells, course, tamper, verify, wire  # noqa: E402
from deltacourse.planning.trees import Tree  # noqa: E402
from deltacourse.reproduce.report import writable_folder  # noqa: E402
from deltacourse.trajectory import dynprog, result  # noqa: E402

NAN = float("nan")
R = dc.DeltaRobot()
S2, G2 = (-0.08, -0.08), (0.08, 0.08)
B2 = pl.WORKSPACE_XY
SQ = pl.Rectangle((0.0, 0.0), (0.02, 0.02))
DISC = pl.Circle((-0.04, 0.0), 0.02)
TRI = pl.Polygon([(0.0, 0.0), (0.02, 0.0), (0.0, 0.02)])
STAR = [(0.04 * math.cos(a), 0.04 * math.sin(a)) for a in np.linspace(0.0, 4 * math.pi, 6)[:-1]]
Z_STRETCHED = -math.sqrt(0.55**2 - 0.06**2)  # on the axis, every arm in line with its forearm
ZERO3 = np.zeros(3)


def L(q, v):  # the double integrator, a Lagrangian for the generic DMOC functions
    return 0.5 * v[0] ** 2


# ---------------------------------------------------------------------------------------------- what the rows use
@cache
def line() -> paths.CartesianPath:
    return paths.CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])


@cache
def jp() -> paths.JointPath:
    return line().joint_path(R)


@cache
def traj() -> tr.Trajectory:
    return tr.phase_plane(R, line(), 50)


@cache
def pd() -> path_dynamics.PathDynamics:
    return path_dynamics.PathDynamics.on_grid(R, line(), 10)


@cache
def sppto_solution() -> sp.SPPTOSolution:
    return sp.sppto(R, *examples.sppto(1), n=10)


@cache
def mechanics() -> dmoc.DiscreteMechanics:
    return dmoc.discretize(L, 1)


@cache
def tree() -> Tree:
    return pl.rrt((-0.05, 0.0), (0.05, 0.0), [], B2, seed=0).roadmap


@cache
def roadmap() -> pl.Roadmap:
    return pl.build_roadmap([SQ], B2, n_nodes=50, k=5, seed=0)


@cache
def scene() -> viz.Scene:
    return viz.pose_scene(R, ZERO3)


@cache
def static_study():
    return explorer.explorer(lambda a: print(a), a=explorer.slider("a", [1.0, 2.0]), static=True)


@cache
def still() -> control.Reference:
    return control.still_reference([0.3, 0.3, 0.3], 0.01)


@cache
def no_course() -> str:
    """A folder without ``nbgrader_config.py`` (removed when the tests end)."""
    folder = tempfile.TemporaryDirectory(prefix="no-course-")
    no_course.keep = folder
    return folder.name


def _send(message) -> None:
    """``wire.send`` into a pipe of its own (never onto a descriptor the test runner uses)."""
    read, write = os.pipe()
    try:
        wire.send(write, message)
    finally:
        os.close(read), os.close(write)


def _receive(data: bytes):
    """What a ``wire.Receiver`` reads from a pipe that holds ``data`` (and then ends)."""
    read, write = os.pipe()
    try:
        os.write(write, data)
        os.close(write)
        return wire.Receiver(read).next(time.monotonic() + 5.0)
    finally:
        os.close(read)


def _nested(depth: int) -> list:
    """A list in a list ... ``depth`` deep."""
    value = [0]
    for _ in range(depth - 1):
        value = [value]
    return value


def _figure_axes():
    from matplotlib.figure import Figure

    return Figure().add_subplot()


@dataclass(frozen=True)
class Case:
    """One row: what is called (``target``), how, the exception and a fragment of its message."""

    target: object
    call: object
    error: type
    match: str
    label: str = ""

    @property
    def id(self) -> str:
        name = getattr(self.target, "__qualname__", str(self.target))
        return f"{name}: {self.label}" if self.label else name


def C(target, call, error, match, label=""):
    return Case(target, call, error, match, label)


V, T = ValueError, TypeError

# ---------------------------------------------------------------------------------------------- the robot
ROBOT = [
    C(dc.DeltaRobot, lambda: dc.DeltaRobot(la=-0.1), V, "la must be a positive finite number"),
    C(dc.DeltaRobot, lambda: dc.DeltaRobot(payload=NAN), V, "payload must be a finite number >= 0", "payload"),
    C(dc.DeltaRobot, lambda: dc.DeltaRobot(la="abc"), V, "la must be a positive finite number, got 'abc'", "str"),
    C(dc.DeltaRobot, lambda: dc.DeltaRobot(r=1.5), V, r"r must be a finite number in \[0, 1\]", "r"),
    C(dc.DeltaRobot, lambda: dc.DeltaRobot(workspace=((0, 1), (0, 1))), V, r"workspace must have shape \(3, 2\)", "ws"),
    C(dc.DeltaRobot.ik, lambda: R.ik([NAN, 0, -0.4]), V, "p contains non-finite values"),
    C(dc.DeltaRobot.ik, lambda: R.ik("abc"), V, "p must be an array of real numbers", "ik str"),
    C(dc.DeltaRobot.fk, lambda: R.fk([0.0, 0.0]), V, r"theta must have shape \(3,\) or \(m, 3\)"),
    C(dc.DeltaRobot.elbows, lambda: R.elbows([0, 0, np.inf]), V, "theta contains non-finite values"),
    C(dc.DeltaRobot.plate_joints, lambda: R.plate_joints(None), V, "p must be an array of real numbers"),
    C(dc.DeltaRobot.is_reachable, lambda: R.is_reachable([[0, 0]]), V, r"p must have shape \(3,\) or \(m, 3\)"),
    C(dc.DeltaRobot.constraint_matrices, lambda: R.constraint_matrices([0, NAN, 0]), V, "theta contains non-finite"),
    C(dc.DeltaRobot.jacobian, lambda: R.jacobian([0, 0, NAN]), V, "theta contains non-finite values"),
    C(dc.DeltaRobot.kinematics_state, lambda: R.kinematics_state(ZERO3, [0, 0]), V, r"dtheta must have shape"),
    C(dc.DeltaRobot.singularity_measures, lambda: R.singularity_measures("x"), V, "theta must be an array of real"),
    C(dc.DeltaRobot.in_workspace_box, lambda: R.in_workspace_box([0, 0, NAN]), V, "p contains non-finite values"),
    C(dc.DeltaRobot.sample_workspace, lambda: R.sample_workspace(2.5), V, "n must be an integer from 1 to 1000000"),
    C(dc.DeltaRobot.sample_workspace, lambda: R.sample_workspace(10**8), V, "n must be an integer from 1", "size"),
    C(
        dc.DeltaRobot.sample_workspace,
        lambda: R.sample_workspace(5, seed=-1),
        V,
        "seed must be None, a non-negative integer",
        "seed",
    ),
    C(
        dc.DeltaRobot.workspace_slice,
        lambda: R.workspace_slice(-0.4, n=10**5),
        V,
        "n must be an integer from 2 to 1001",
    ),
    C(dc.DeltaRobot.workspace_slice, lambda: R.workspace_slice(NAN), V, "z must be a finite number", "z"),
    C(dc.DeltaRobot.inverse_dynamics, lambda: R.inverse_dynamics(ZERO3, ZERO3, [0, 0]), V, "ddtheta must have"),
    C(
        dc.DeltaRobot.inverse_dynamics_lagrangian,
        lambda: R.inverse_dynamics_lagrangian(ZERO3, [NAN] * 3, ZERO3),
        V,
        "dtheta contains non-finite",
    ),
    C(dc.DeltaRobot.energies, lambda: R.energies(ZERO3, [0, 0]), V, r"dtheta must have shape \(3,\)"),
]

KINEMATICS = [
    C(kinematics.ik_coefficients, lambda: kinematics.ik_coefficients(R, [0, 0, -0.4], 3), V, "i .the leg: 0, 1 or 2."),
    C(kinematics.ik_coefficients, lambda: kinematics.ik_coefficients(R, None, 0), V, "p must be real numbers", "p"),
    C(kinematics.ik_roots, lambda: kinematics.ik_roots("a", 1.0, 1.0), V, "a must be real numbers"),
    C(kinematics.ik_symbolic, lambda: kinematics.ik_symbolic(R, [0, 0]), V, "must hold the three coordinates"),
    C(kinematics.fk_symbolic, lambda: kinematics.fk_symbolic(R, [0, 0]), V, "theta must be three joint angles"),
]

DYNAMICS = [
    C(dynamics.mass_matrix, lambda: dynamics.mass_matrix(R, [0, 0]), V, r"theta must have shape \(3,\)"),
    C(
        dynamics.coriolis_matrix,
        lambda: dynamics.coriolis_matrix(R, ZERO3, [0, NAN, 0]),
        V,
        "dtheta contains non-finite",
    ),
    C(dynamics.gravity_vector, lambda: dynamics.gravity_vector(R, "x"), V, "theta must be an array of real numbers"),
    C(dynamics.inverse_dynamics, lambda: dynamics.inverse_dynamics(R, ZERO3, ZERO3, [1, 2]), V, "ddtheta must have"),
    C(
        dynamics.forward_dynamics,
        lambda: dynamics.forward_dynamics(R, ZERO3, ZERO3, [1.0, NAN, 0]),
        V,
        "tau contains non-finite",
    ),
    C(dynamics.energies, lambda: dynamics.energies(R, ZERO3, [0, 0, NAN]), V, "dtheta contains non-finite values"),
    C(dynamics.lagrangian_symbolic, lambda: dynamics.lagrangian_symbolic(R, ZERO3, ZERO3), T, "q must be a CasADi"),
    C(
        dynamics.inverse_dynamics_lagrangian,
        lambda: dynamics.inverse_dynamics_lagrangian(R, [0, 0], ZERO3, ZERO3),
        V,
        r"theta must have shape",
    ),
    C(dynamics.simulate, lambda: dynamics.simulate(R, ZERO3, ZERO3, ZERO3, -1.0), V, "t_final must be a positive"),
    C(
        dynamics.simulate,
        lambda: dynamics.simulate(R, ZERO3, ZERO3, ZERO3, 0.1, n_out=10**9),
        V,
        "n_out must be an integer from 2 to 1000000",
        "n_out",
    ),
]

# ---------------------------------------------------------------------------------------------- paths
PATHS = [
    C(
        paths.CartesianPath.from_waypoints,
        lambda: paths.CartesianPath.from_waypoints([[0, 0, -0.4]]),
        V,
        "points needs at least 2 points",
    ),
    C(
        paths.CartesianPath.from_waypoints,
        lambda: paths.CartesianPath.from_waypoints([[0, 0, -0.4], [0.05, 0, -0.4]], knots_per_segment=-5),
        V,
        "knots_per_segment must be an integer from 1",
        "knots",
    ),
    C(
        paths.CartesianPath.from_waypoints,
        lambda: paths.CartesianPath.from_waypoints([[0, 0, -0.4], [0.05, 0, -0.4]], robot="D4"),
        T,
        "robot must be a DeltaRobot or None, got a str",
        "robot",
    ),
    C(
        paths.CartesianPath.from_waypoints,
        lambda: paths.CartesianPath.from_waypoints([[0, 0, -0.4], [0.05, 0, -0.4]], bc_type="smooth"),
        V,
        "bc_type 'smooth' is not an end condition",
        "bc_type",
    ),
    C(
        paths.CartesianPath.from_function,
        lambda: paths.CartesianPath.from_function("spiral"),
        T,
        "func must be a function",
    ),
    C(
        paths.CartesianPath.from_function,
        lambda: paths.CartesianPath.from_function(lambda t: t, (0, 1), n_knots=10**7),
        V,
        "n_knots must be an integer from 2 to 200000",
        "n_knots",
    ),
    C(
        paths.CartesianPath.from_function,
        lambda: paths.CartesianPath.from_function(lambda t: t, (1, NAN)),
        V,
        "t_span contains non-finite values",
        "t_span",
    ),
    C(paths.CartesianPath.position, lambda: line().position([NAN]), V, "s contains non-finite values"),
    C(paths.CartesianPath.tangent, lambda: line().tangent([1.0]), V, r"s must lie in \[0,"),
    C(paths.CartesianPath.curvature_vector, lambda: line().curvature_vector([[0.0]]), V, "s must be a scalar or a 1-D"),
    C(paths.CartesianPath.sample, lambda: line().sample(2.5), V, "n must be an integer from 1 to 10000000"),
    C(paths.CartesianPath.joint_path, lambda: line().joint_path("D4"), T, "robot must be a DeltaRobot or None"),
    C(
        paths.CartesianPath.joint_path,
        lambda: paths.CartesianPath.from_waypoints([[0, 0, -0.4], [0, 0, Z_STRETCHED]]).joint_path(R),
        V,
        "too close to a serial singularity at s = 0.1467 m",
        "boundary",
    ),
    C(
        paths.CartesianPath.joint_path,
        lambda: paths.CartesianPath.from_waypoints([[0, 0, -0.4], [0, 0, Z_STRETCHED + 1e-7]]).joint_path(R),
        V,
        "leg 3's arm and forearm are 0.077 degrees",
        "1e-7 short of the boundary",
    ),
    C(paths.JointPath, lambda: paths.JointPath("path", R), T, "path must be a CartesianPath"),
    C(paths.JointPath.derivatives, lambda: jp().derivatives([NAN]), V, "s contains non-finite values"),
    C(paths.JointPath.q, lambda: jp().q([-1.0]), V, r"s must lie in \[0,"),
    C(paths.JointPath.dq, lambda: jp().dq("a"), V, "s must be real numbers"),
    C(paths.JointPath.ddq, lambda: jp().ddq([1.0]), V, r"s must lie in \[0,"),
]

PATH_DYNAMICS = [
    C(path_dynamics.as_joint_path, lambda: path_dynamics.as_joint_path(None, line()), T, "robot must be a DeltaRobot"),
    C(
        path_dynamics.as_joint_path,
        lambda: path_dynamics.as_joint_path(dc.DeltaRobot(la=0.2, lb=0.45), jp()),
        V,
        "the joint path was made for a robot with L_A = 0.15 m",
        "another geometry",
    ),
    C(
        path_dynamics.torque_limits,
        lambda: path_dynamics.torque_limits(R, [1.0, 2.0]),
        V,
        "tau_max must be positive and finite: one number or exactly 3",
    ),
    C(
        path_dynamics.path_coefficients,
        lambda: path_dynamics.path_coefficients(R, np.zeros((2, 3)), np.zeros((3, 3)), np.zeros((2, 3))),
        V,
        "theta and dtheta must have the same shape",
    ),
    C(
        path_dynamics.torques,
        lambda: path_dynamics.torques([[1, 0, 0]], [[1, 0]], [[0, 0, 0]], 1.0, 1.0),
        V,
        "mu, nu and gamma must have one shape",
    ),
    C(
        path_dynamics.acceleration_bounds,
        lambda: path_dynamics.acceleration_bounds([[1, 0, 0]], [[0, 0, 0]], [[0, 0, 0]], [1.0, 2.0], -1, 1),
        V,
        "sdot must be one number or one per node",
    ),
    C(
        path_dynamics.bound_lines,
        lambda: path_dynamics.bound_lines([[1, 0, NAN]], [[0] * 3], [[0] * 3], -1, 1),
        V,
        "mu contains non-finite values",
    ),
    C(
        path_dynamics.zero_inertia_cap,
        lambda: path_dynamics.zero_inertia_cap("m", [[0] * 3], [[0] * 3], -1, 1),
        V,
        "mu must be real numbers",
    ),
    C(
        path_dynamics.vlc_squared,
        lambda: path_dynamics.vlc_squared([[1, 0, 0]], [[0, 0]], [[0] * 3], -1, 1),
        V,
        "mu, nu and gamma must have one shape",
    ),
    C(
        path_dynamics.interval_sddot,
        lambda: path_dynamics.interval_sddot([0, 1], [0, 1, 2]),
        V,
        "s and sdot must have one length",
    ),
    C(
        path_dynamics.coefficients_from_inverse_dynamics,
        lambda: path_dynamics.coefficients_from_inverse_dynamics(object(), *np.zeros((3, 2, 3))),
        T,
        r"dynamics.inverse_dynamics must be a function \(theta, dtheta, ddtheta\), got None",
    ),
    C(
        path_dynamics.coefficients_from_inverse_dynamics,
        lambda: path_dynamics.coefficients_from_inverse_dynamics(
            R, np.zeros((2, 3)), np.zeros((3, 3)), np.zeros((2, 3))
        ),
        V,
        r"dq must have shape \(2, 3\), got shape \(3, 3\)",
        "shapes",
    ),
    C(path_dynamics.time_from_nodes, lambda: path_dynamics.time_from_nodes([0.0], [0.0]), V, "s needs at least 2"),
    C(
        path_dynamics.path_dynamics,
        lambda: path_dynamics.path_dynamics(R, "path", [0.0]),
        T,
        "path must be a CartesianPath or a JointPath",
    ),
    C(
        path_dynamics.velocity_limit_curve,
        lambda: path_dynamics.velocity_limit_curve(R, line(), [0.0], tau_max=-1),
        V,
        "tau_max must be positive and finite",
    ),
    C(
        path_dynamics.PathDynamics.on,
        lambda: path_dynamics.PathDynamics.on(R, line(), np.zeros(10**6)),
        V,
        "the number of points in s is 1000000, more than the 200000 allowed",
    ),
    C(
        path_dynamics.PathDynamics.on_grid,
        lambda: path_dynamics.PathDynamics.on_grid(R, line(), 10**7),
        V,
        "n must be an integer from 1 to 100000",
    ),
    C(
        path_dynamics.PathDynamics.from_values,
        lambda: path_dynamics.PathDynamics.from_values(R, [0.0], [[0, 0]], [[0, 0, 0]], [[0, 0, 0]], (-ZERO3, ZERO3)),
        V,
        r"theta must have shape",
    ),
    C(path_dynamics.PathDynamics.torques, lambda: pd().torques([1.0, 2.0], 0.0), V, "sdot must be one number or one"),
    C(path_dynamics.PathDynamics.bounds, lambda: pd().bounds("fast"), V, "sdot must be real numbers"),
    C(path_dynamics.PathDynamics.node_torques, lambda: pd().node_torques([0.0, 1.0]), V, "s and sdot must have one"),
    C(
        path_dynamics.PathDynamics.check_holding,
        lambda: path_dynamics.PathDynamics.on_grid(dc.DeltaRobot(tau_max=0.5), line(), 10, hold=False).check_holding(),
        V,
        "cannot hold the robot",
    ),
]

# ---------------------------------------------------------------------------------------------- planning
PLANNING = [
    C(pl.Polygon, lambda: pl.Polygon(STAR), V, "vertices wind 2 times around it: its edges cross"),
    C(pl.Polygon, lambda: pl.Polygon([(0, 0), (1, 0), (NAN, 1)]), V, "Polygon.vertices contains non-finite", "nan"),
    C(pl.Polygon, lambda: pl.Polygon([(0, 0), (1, 0), (2, 0)]), V, "strictly convex", "collinear"),
    C(pl.Polygon, lambda: pl.Polygon([(0, 0), (1, 0)]), V, "at least 3 vertices", "two"),
    C(pl.Rectangle, lambda: pl.Rectangle((0, 0), (1e300, 1)), V, "beyond the 1e\\+06 m the plane of the plate allows"),
    C(pl.Rectangle, lambda: pl.Rectangle((0, 0), (0, 1)), V, "lower < upper", "empty"),
    C(pl.Circle, lambda: pl.Circle((0, 0), -0.01), V, "Circle.radius must be a positive finite number"),
    C(pl.Rectangle.shifted, lambda: SQ.shifted(NAN, 0.0), V, r"\(dx, dy\) contains non-finite"),
    C(pl.Polygon.shifted, lambda: TRI.shifted(1e300, 0.0), V, "beyond the 1e\\+06 m"),
    C(pl.Circle.shifted, lambda: DISC.shifted(0.0, np.inf), V, r"\(dx, dy\) contains non-finite"),
    C(pl.Shape.contains, lambda: SQ.contains((NAN, 0)), V, "points contains non-finite values", "rectangle nan"),
    C(pl.Shape.contains, lambda: DISC.contains((NAN, 0)), V, "points contains non-finite values", "circle nan"),
    C(pl.Shape.contains, lambda: TRI.contains((NAN, 0)), V, "points contains non-finite values", "polygon nan"),
    C(
        pl.Shape.contains,
        lambda: SQ.contains((0.03, 0.01), clearance=-0.02),
        V,
        "clearance must be a finite number >= 0",
        "rectangle clearance < 0",
    ),
    C(
        pl.Shape.contains,
        lambda: DISC.contains((0.0, 0.0), clearance=-0.02),
        V,
        "clearance must be a finite number",
        "circle clearance < 0",
    ),
    C(
        pl.Shape.contains,
        lambda: TRI.contains((0.03, 0.0), clearance=-0.02),
        V,
        "clearance must be a finite number",
        "polygon clearance < 0",
    ),
    C(pl.Shape.distance, lambda: SQ.distance((0.0, 0.0, 0.0)), V, r"points must be 2-D points \(x, y\)"),
    C(pl.Circle.signed_distance, lambda: DISC.signed_distance("here"), V, "points must be 2-D points"),
    C(pl.Circle.segment_distance, lambda: DISC.segment_distance([(0, 0)], [(NAN, 1)]), V, "b contains non-finite"),
    C(
        pl.Circle.intersects_segments,
        lambda: DISC.intersects_segments([(0, 0)], [(1, 1)], -1.0),
        V,
        "clearance must be a finite number >= 0",
    ),
    C(pl.Circle.tangent_graph_features, lambda: DISC.tangent_graph_features(-0.1), V, "clearance must be"),
    C(pl.Circle.shrunk_for_fillet, lambda: DISC.shrunk_for_fillet("r"), V, "r must be a finite number >= 0"),
    C(pl.Shape.support, lambda: SQ.support([["a", "b"]]), V, "directions must be an array of real numbers"),
    C(pl.Shape.support_terms, lambda: SQ.support_terms(1.0, 0.0, points=[1.0]), V, r"points must be pairs \(x, y\)"),
    C(pl.Shape.tangent_graph_features, lambda: SQ.tangent_graph_features(NAN), V, "clearance must be a finite number"),
    C(pl.Shape.shifted, lambda: DISC.shifted("x", 0.0), V, r"\(dx, dy\) must be a 2-D point"),
    C(pl.Shape.shrunk_for_fillet, lambda: SQ.shrunk_for_fillet(-1.0), V, "r must be a finite number >= 0"),
    C(
        pl.Rectangle.signed_distance,
        lambda: SQ.signed_distance((0.0, 0.0, 0.0)),
        V,
        r"points must be 2-D points \(x, y\)",
    ),
    C(pl.Rectangle.segment_distance, lambda: TRI.segment_distance([(0, 0)], [(1, NAN)]), V, "b contains non-finite"),
    C(
        pl.Rectangle.intersects_segments,
        lambda: SQ.intersects_segments([(0, 0)], [(1, 1)], clearance=-1),
        V,
        "clearance must be a finite number >= 0",
    ),
    C(pl.Rectangle.tangent_graph_features, lambda: TRI.tangent_graph_features(-0.1), V, "clearance must be a finite"),
    C(pl.hull_support_terms, lambda: pl.hull_support_terms(1.0, 0.0, "ab", 0.1), V, r"points must be pairs \(x, y\)"),
    C(pl.path_length, lambda: pl.path_length([(0, 0), (NAN, 1)]), V, "points contains non-finite values"),
    C(
        pl.penetration_depth,
        lambda: pl.penetration_depth([(-1, 0.5), (2, 0.5)], SQ, per_segment=0),
        V,
        "per_segment must be an integer from 1",
    ),
    C(
        pl.penetration_depth,
        lambda: pl.penetration_depth([(-1, 0.5), (2, 0.5)], "square"),
        T,
        "obstacle must be a Rectangle, Circle or Polygon",
        "obstacle",
    ),
    C(
        pl.winding_numbers,
        lambda: pl.winding_numbers([(0, 0), (1, 1)], [(0, 0), (1, 2)], [SQ]),
        V,
        "path and reference must have the same end points",
    ),
    C(
        pl.is_collision_free,
        lambda: pl.is_collision_free([(0, 0), (1, 1)], [SQ], clearance=-1),
        V,
        "clearance must be a finite number >= 0",
    ),
    C(
        pl.segments_collision_free,
        lambda: pl.segments_collision_free([(0, 0)], [(1, 1), (2, 2)], [SQ]),
        V,
        "a and b must have the same shape",
    ),
    C(pl.sample_free, lambda: pl.sample_free(0, 10, [SQ], 0.0, B2), T, "rng must be a numpy Generator"),
    C(
        pl.sample_free,
        lambda: pl.sample_free(np.random.default_rng(0), 10**9, [SQ], 0.0, B2),
        V,
        "n must be an integer from 0 to 100000",
        "size",
    ),
    C(pl.smooth_path, lambda: pl.smooth_path([S2, G2], [SQ], filter_passes=1.5), V, "filter_passes must be an integer"),
    C(pl.build_roadmap, lambda: pl.build_roadmap([SQ], B2, n_nodes=10**7), V, "n_nodes must be an integer from 1 to"),
    C(
        pl.build_roadmap,
        lambda: pl.build_roadmap([SQ], B2, seed="abc"),
        V,
        "seed must be None, a non-negative integer",
        "seed",
    ),
    C(pl.prm, lambda: pl.prm(S2, G2, [SQ], B2, n_nodes=2.7), V, "n_nodes must be an integer from 1 to 100000"),
    C(
        pl.prm,
        lambda: pl.prm((1e300, 0), (0, 0), [], ((-1e301, 1e301), (-1e301, 1e301))),
        V,
        "start has a coordinate of 1e\\+300 m",
        "1e300",
    ),
    C(pl.prm, lambda: pl.prm(S2, G2, [pl.Polygon(STAR)], B2), V, "its edges cross", "pentagram"),
    C(pl.ga, lambda: pl.ga(S2, G2, [SQ], B2, generations=2.5), V, "generations must be an integer from 0"),
    C(
        pl.ga,
        lambda: pl.ga(S2, G2, [SQ], B2, generations=10**5, population=10**4),
        V,
        "the number of segments to check",
        "size",
    ),
    C(pl.ga, lambda: pl.ga(S2, G2, [SQ], B2, mutation=NAN), V, r"mutation must be a finite number in \[0, 1\]", "nan"),
    C(pl.rrt, lambda: pl.rrt(S2, G2, [SQ], B2, max_samples=10**7), V, "max_samples must be an integer from 1"),
    C(
        pl.rrt,
        lambda: pl.rrt(S2, G2, [SQ], B2, goal_bias=1.0),
        V,
        r"goal_bias must be a finite number in \[0, 1\)",
        "goal_bias",
    ),
    C(pl.rrt_star, lambda: pl.rrt_star(S2, G2, [SQ], B2, radius=0), V, "radius must be a positive finite number"),
    C(pl.rrt_star, lambda: pl.rrt_star(S2, G2, [SQ], B2, step=-0.01), V, "step must be a positive", "step"),
    C(
        pl.shortest_path,
        lambda: pl.shortest_path(S2, G2, [DISC], B2, arc_step=1e-9),
        V,
        r"arc_step must be a finite number in \[0.001, 0.785398\]",
    ),
    C(
        pl.shortest_path,
        lambda: pl.shortest_path(
            S2,
            G2,
            [
                pl.Rectangle((x, y), (x + 0.004, y + 0.004))
                for x in np.linspace(-0.09, 0.09, 10)
                for y in np.linspace(-0.09, 0.09, 10)
            ],
            B2,
            clearance=0.001,
        ),
        V,
        "the number of tangent points on the graph's 400 discs",
        "100 squares",
    ),
    C(pl.shortest_path, lambda: pl.shortest_path(S2, G2, [SQ], ((0, 1), (1, 0))), V, "xmin < xmax", "bounds"),
    C(pl.Query.checked, lambda: pl.Query.checked(S2, G2, [SQ], B2, clearance=NAN), V, "clearance must be a finite"),
    C(
        pl.Query.free,
        lambda: pl.Query.checked(S2, G2, [], B2, 0.0).free([(0, 0)], [(1, "a")]),
        V,
        "b must be an array of real numbers",
    ),
    C(
        pl.Roadmap.from_nodes,
        lambda: pl.Roadmap.from_nodes([(0, 0), (1, 1)], [], B2, k=-1),
        V,
        "k must be an integer from 0 to 1000",
    ),
    C(pl.Roadmap.query, lambda: roadmap().query(S2, (NAN, 0.0)), V, "goal contains non-finite values"),
    C(Tree.route, lambda: tree().route(10**6), V, r"i \(a node of the tree\) must be an integer from 0 to"),
]

# ---------------------------------------------------------------------------------------------- timing a path
TRAJECTORY = [
    C(tr.phase_plane, lambda: tr.phase_plane(R, line(), n=10**7), V, "n must be an integer from 1 to 100000"),
    C(tr.phase_plane, lambda: tr.phase_plane(None, line(), 50), T, "robot must be a DeltaRobot, got None", "None"),
    C(
        tr.phase_plane,
        lambda: tr.phase_plane(R, line(), 50, tau_max=[1.0, 2.0]),
        V,
        "tau_max must be positive and finite: one number or exactly 3",
        "tau_max",
    ),
    C(
        tr.phase_plane,
        lambda: tr.phase_plane(dc.DeltaRobot(la=0.2, lb=0.45), jp(), 50),
        V,
        "the joint path was made for a robot with L_A = 0.15 m",
        "another robot",
    ),
    C(tr.dp_path, lambda: tr.dp_path(R, line(), n_s=10**7), V, "n_s must be an integer from 2 to 100000"),
    C(tr.dp_path, lambda: tr.dp_path(R, line(), n_s=1), V, "n_s must be an integer from 2", "n_s = 1"),
    C(tr.dp_path, lambda: tr.dp_path(R, line(), n_s=100, n_v=5000), V, "the number of transitions", "grid"),
    C(
        tr.dp_path,
        lambda: tr.dp_path(R, line(), 20, 20, weight=1.5),
        V,
        r"weight must be a finite number in \[0, 1\]",
        "weight",
    ),
    C(tr.dp_joint, lambda: tr.dp_joint(R, line(), 20, 20, reference=4), V, r"reference must be one of \(1, 2, 3"),
    C(tr.dp_joint, lambda: tr.dp_joint(R, line(), 100, 1000), V, "the number of transitions", "grid"),
    C(
        tr.dp_joint,
        lambda: tr.dp_joint(R, line(), 20, 20, qdot_max=[1.0, 2.0]),
        V,
        "qdot_max must be positive",
        "qdot_max",
    ),
    C(tr.select_reference_joint, lambda: tr.select_reference_joint(R, line(), n=0), V, "n must be an integer from 1"),
    C(tr.dmoc, lambda: tr.dmoc(R, line(), n=3), V, "nothing is left to minimize the time", "n = 3"),
    C(tr.dmoc, lambda: tr.dmoc(R, line(), n=10**7), V, "n must be an integer from 3 to 1000", "size"),
    C(
        tr.dmoc,
        lambda: tr.dmoc(R, line(), n=20, nodes="moving"),
        V,
        r"nodes must be one of \('free', 'fixed'\)",
        "nodes",
    ),
    C(
        tr.dmoc,
        lambda: tr.dmoc(R, line(), 20, ipopt_options={"no_such_option": 1}),
        V,
        "ipopt_options are not accepted: No such IPOPT option: no_such_option",
        "ipopt",
    ),
    C(tr.convex_topp, lambda: tr.convex_topp(R, line(), n=10**7), V, "n must be an integer from 1 to 10000"),
    C(
        tr.convex_topp,
        lambda: tr.convex_topp(R, line(), 50, tau_max=[1.0, 2.0]),
        V,
        "tau_max must be positive",
        "tau_max",
    ),
    C(tr.time_optimal, lambda: tr.time_optimal(R, line(), n=10**7), V, "n must be an integer from 1 to 10000"),
    C(
        tr.time_optimal,
        lambda: tr.time_optimal(R, line(), 20, tol=1.5),
        V,
        r"tol must be a finite number in \(0, 1\), got 1.5",
        "tol",
    ),
    C(tr.time_optimal, lambda: tr.time_optimal("D4", line(), 20), T, "robot must be a DeltaRobot", "robot"),
    C(
        tr.evaluate_dense,
        lambda: tr.evaluate_dense(R, line(), traj(), per_interval=10**4),
        V,
        "per_interval must be an integer from 1 to 1000",
    ),
    C(tr.evaluate_dense, lambda: tr.evaluate_dense(R, line(), "traj"), T, "traj must be a Trajectory", "traj"),
    C(tr.path_dynamics, lambda: tr.path_dynamics(R, line(), [NAN]), V, "s contains non-finite values"),
    C(
        tr.acceleration_bounds,
        lambda: tr.acceleration_bounds([[1, 0]], [[0, 0]], [[0, 0]], 1.0, -1, 1),
        V,
        "must have one shape",
    ),
    C(tr.velocity_limit_curve, lambda: tr.velocity_limit_curve(R, line(), [0.0, 5.0]), V, r"s must lie in \[0,"),
    C(dynprog.bellman, lambda: dynprog.bellman(None, 3, 3), T, "stage_cost must be a function"),
    C(dynprog.velocity_grid, lambda: dynprog.velocity_grid(-1.0, np.ones(3), 5), V, "sdot_max must be positive"),
    C(
        dynprog.velocity_ok,
        lambda: dynprog.velocity_ok(np.ones((3, 3)), np.ones(5), -1),
        V,
        "joint_velocity_max must be positive and finite",
    ),
    C(
        result.assemble_trajectory,
        lambda: result.assemble_trajectory("x", pd(), np.zeros(3), {}),
        V,
        "s and sdot must have one length",
    ),
    C(result.refuted, lambda: result.refuted("traj", "why"), T, "traj must be a Trajectory"),
    C(
        result.grid_dynamics,
        lambda: result.grid_dynamics(R, line(), 1, None, "time_optimal"),
        V,
        "time_optimal needs n >= 2 intervals",
    ),
    C(
        result.grid_dynamics,
        lambda: result.grid_dynamics(R, line(), 2.5, None, "time_optimal"),
        V,
        "n must be an integer from 1 to 100000, got 2.5",
        "n = 2.5",
    ),
    C(
        result.peak_points_per_interval,
        lambda: result.peak_points_per_interval(0),
        V,
        "n must be an integer >= 1, got 0",
    ),
    C(result.check_count, lambda: result.check_count("3", "n", 1), V, "n must be an integer >= 1, got '3'"),
]

# ---------------------------------------------------------------------------------------------- DMOC, NLP
DMOC = [
    C(dmoc.discretize, lambda: dmoc.discretize("abc", 1), V, "lagrangian must be a callable"),
    C(
        dmoc.discrete_lagrangian,
        lambda: dmoc.discrete_lagrangian(L, [0.0], [1.0], -0.1),
        V,
        "h must be a positive finite number",
    ),
    C(dmoc.discrete_forces, lambda: dmoc.discrete_forces([1.0], 0.0), V, "h must be a positive finite number"),
    C(
        dmoc.discrete_forces_trapezoid,
        lambda: dmoc.discrete_forces_trapezoid([1.0], "u", 0.1),
        V,
        "u_k1 must be real numbers",
    ),
    C(
        dmoc.del_residual,
        lambda: dmoc.del_residual(L, [0.0], [0.1], [0.2], 0.1, -0.1, [1.0], [1.0]),
        V,
        "h must be a positive finite number",
    ),
    C(dmoc.start_residual, lambda: dmoc.start_residual(L, [0.0], [0.1], 0.0, [1.0]), V, "h must be a positive"),
    C(dmoc.end_residual, lambda: dmoc.end_residual(L, [0.9], [1.0], NAN, [1.0]), V, "h must be a positive"),
    C(
        dmoc.discrete_momenta,
        lambda: dmoc.discrete_momenta(L, np.zeros((3, 1)), np.zeros((2, 1)), 0.0),
        V,
        "time steps h must be positive and finite",
    ),
    C(
        dmoc.node_velocities,
        lambda: dmoc.node_velocities(L, np.zeros((3, 1)), np.zeros((2, 1)), -1.0),
        V,
        "time steps h must be positive",
    ),
    C(
        dmoc.del_residuals,
        lambda: dmoc.del_residuals(L, np.zeros((3, 1)), np.zeros((2, 1)), [0.1, 0.1, 0.1]),
        V,
        r"h must be a scalar or have shape \(2,\)",
    ),
    C(
        dmoc.discrete_inverse_dynamics,
        lambda: dmoc.discrete_inverse_dynamics(L, np.zeros((3, 1)), NAN),
        V,
        "time steps h must be positive and finite",
    ),
    C(
        dmoc.integrate_del,
        lambda: dmoc.integrate_del(L, [0.0], [0.0], 0.1, 10**8),
        V,
        "n must be an integer from 1 to 10000000",
    ),
    C(
        dmoc.solve_rest_to_rest,
        lambda: dmoc.solve_rest_to_rest(L, [0.0], [1.0], n=10**6, u_max=1.0),
        V,
        "n must be an integer from 2 to 2000",
    ),
    C(
        dmoc.solve_rest_to_rest,
        lambda: dmoc.solve_rest_to_rest(L, [0.0], [1.0], n=6, u_max=[1.0, 2.0]),
        V,
        "u_max must be positive and finite: one number or exactly 1",
        "u_max",
    ),
    C(
        dmoc.solve_fixed_nodes,
        lambda: dmoc.solve_fixed_nodes(L, np.linspace(0, 1, 2)[:, None], 1.0, [0.5]),
        V,
        "q_nodes needs at least 3 nodes",
    ),
    C(
        dmoc.solve_fixed_nodes,
        lambda: dmoc.solve_fixed_nodes(
            lambda q, v: 0.5 * (v[0] ** 2 + v[1] ** 2), np.zeros((3, 2)) + [[0, 0], [0.5, 0.5], [1, 1]], 1.0, [0.5, 0.5]
        ),
        V,
        "nothing is left to minimize",
        "no freedom",
    ),
    C(
        dmoc.solve_on_path,
        lambda: dmoc.solve_on_path(L, lambda s: s[:, None], [0.0, 0.5, 1.0], 1.0, 0.3, max_rounds=2.5),
        V,
        "max_rounds must be an integer from 1 to 1000",
    ),
    C(
        dmoc.DiscreteMechanics.residual_matrix,
        lambda: mechanics().residual_matrix("Q", "U", "H"),
        V,
        "Q must be real numbers",
    ),
    C(
        dmoc.DiscreteMechanics.residuals_from_gradients,
        lambda: mechanics().residuals_from_gradients([[0.0, NAN]], [[0.0, 0.0]], [[1.0, 1.0]], [[0.1, 0.1]], 0.0, 0.0),
        V,
        "d1 contains non-finite",
    ),
    C(nlp.Variables.of, lambda: nlp.Variables.of(u=(-1, 3)), V, "the block 'u' has a negative shape"),
    C(nlp.Variables.pack, lambda: nlp.Variables.of(u=(1, 2)).pack({"v": 1.0}), V, "no value for the block 'u'"),
    C(nlp.Variables.unpack, lambda: nlp.Variables.of(u=(1, 2)).unpack(np.zeros(3)), V, "expected a vector of 2"),
    C(nlp.Variables.split, lambda: nlp.Variables.of(u=(1, 2)).split(ca.SX.sym("w", 3)), V, "expected a vector of 2"),
    C(nlp.Variables.symbols, lambda: nlp.Variables.of(u=(1, 2)).symbols("SX"), V, "kind must be casadi.SX or"),
    C(
        nlp.Block.scale_array,
        lambda: nlp.Block("u", (2, 2), scale=[1.0, 2.0, 3.0]).scale_array(),
        V,
        "the scale of the block 'u' must fit its shape",
    ),
    C(
        nlp.Block.as_matrix,
        lambda: nlp.Block("u", (2, 2)).as_matrix(np.zeros(3), "the guess"),
        V,
        "the guess of the block 'u' must have shape",
    ),
    C(nlp.options_key, lambda: nlp.options_key(5), V, "options must be a mapping"),
    C(
        nlp.ipopt_solver,
        lambda: nlp.ipopt_solver("x", {"x": ca.SX.sym("x"), "f": ca.SX(0)}, {"ipopt.tol": -1.0}),
        V,
        "ipopt_options are not accepted",
    ),
    C(
        nlp.call_solver,
        lambda: nlp.call_solver(
            nlp.ipopt_solver(
                "x",
                {"x": ca.SX.sym("x"), "f": ca.SX(0)},
                {"print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes"},
            ),
            x0="a",
        ),
        V,
        "x0 must be real numbers",
    ),
]

# ---------------------------------------------------------------------------------------------- SPPTO
SPPTO = [
    C(sp.sppto, lambda: sp.sppto(None, *examples.sppto(1)), T, "robot must be a DeltaRobot, got None"),
    C(sp.sppto, lambda: sp.sppto(R, *examples.sppto(1), n=10**5), V, "n must be an integer from 2 to 100", "size"),
    C(
        sp.sppto,
        lambda: sp.sppto(R, *examples.sppto(1), h_bounds=(0.1, 0.01)),
        V,
        r"h_bounds must be a pair \(lower, upper\)",
        "h_bounds",
    ),
    C(sp.sppto, lambda: sp.sppto(R, *examples.sppto(1), tau0="20"), V, "tau0 must be real numbers", "tau0"),
    C(
        sp.SPPTOProblem.checked,
        lambda: sp.SPPTOProblem.checked(R, [0, 0, -0.4], [0.05, 0, -0.4], [], avoid="all"),
        V,
        r"avoid must be one of \('segments', 'nodes', 'none'\)",
    ),
    C(sp.refine, lambda: sp.refine("abc", 20), T, "solution must be an SPPTOSolution"),
    C(sp.continuation, lambda: sp.continuation(R, *examples.sppto(1), ns=10), V, "ns must be a sequence of numbers"),
    C(sp.multi_start, lambda: sp.multi_start(R, *examples.sppto(1), guesses="ab"), V, "guesses must be a sequence"),
    C(
        sp.multi_start,
        lambda: sp.multi_start(R, *examples.sppto(1), guesses=[("a", "b")]),
        V,
        r"guess 0 must be a pair \(tau0, h0\) of numbers",
        "strings",
    ),
    C(
        sp.certify,
        lambda: sp.certify(R, sppto_solution(), time_tolerance=NAN),
        V,
        "time_tolerance must be a finite number >= 0, got nan",
    ),
    C(sp.certify, lambda: sp.certify(R, sppto_solution(), time_tolerance=-0.1), V, "time_tolerance must be", "< 0"),
    C(sp.certify, lambda: sp.certify(None, sppto_solution()), T, "robot must be a DeltaRobot", "robot"),
    C(
        sp.certify,
        lambda: sp.certify(R, "solution"),
        T,
        "solution must be an SPPTOSolution or a TwoStepSolution",
        "solution",
    ),
    C(sp.two_step, lambda: sp.two_step(R, *examples.sppto(1), planner="rrt"), V, r"planner must be one of"),
    C(sp.two_step, lambda: sp.two_step(R, *examples.sppto(1), spacing=1e-9), V, "the number of waypoints", "spacing"),
    C(sp.fillet_polyline, lambda: sp.fillet_polyline([[0, 0], [1, 0], [1, 1]], -0.1), V, "radius must be a finite"),
    C(
        sp.initial_path,
        lambda: sp.initial_path([0, 0, -0.4], [0.05, 0, -0.4], [], side="up"),
        V,
        r"side must be one of \('left', 'right'\)",
    ),
    C(sp.resample_polyline, lambda: sp.resample_polyline([[0, 0], [1, NAN]], 4), V, "points contains non-finite"),
    C(sp.thesis_guesses, lambda: sp.thesis_guesses(3), V, r"example must be one of \(1, 2\)"),
    C(sp.path_guesses, lambda: sp.path_guesses(None, [0, 0, -0.4], [0.05, 0, -0.4], []), T, "robot must be a Delta"),
    C(sp.cartesian_lagrangian, lambda: sp.cartesian_lagrangian(None, [0, 0, -0.4], ZERO3), T, "robot must be a Delta"),
    C(sp.cartesian_mechanics, lambda: sp.cartesian_mechanics("D4"), T, "robot must be a DeltaRobot"),
    C(
        sp.generalized_force,
        lambda: sp.generalized_force(R, [[0, 0, -0.4]], [[0, 0, -0.41]], [[1.0, 2.0]]),
        V,
        r"tau must have shape \(3,\) or \(m, 3\)",
    ),
    C(
        sp.SPPTOSolution.path,
        lambda: sp.SPPTOSolution.path("solution"),
        AttributeError,
        "points",
        "a method of a result",
    ),
]

# ---------------------------------------------------------------------------------------------- control, examples
CONTROL = [
    C(control.track, lambda: control.track(R, traj(), dt=1e-9), V, "the number of steps of 1e-09 s"),
    C(
        control.track,
        lambda: control.track(R, traj(), dt="0.001"),
        V,
        "dt must be a positive finite number, got '0",
        "dt str",
    ),
    C(control.track, lambda: control.track(R, traj(), tau_max=[1.0, 2.0]), V, "tau_max must be positive", "tau_max"),
    C(control.track, lambda: control.track(R, traj(), law="pid"), V, "law must be one of", "law"),
    C(control.track, lambda: control.track(R, traj(), model="exact"), T, "model must be a DeltaRobot", "model"),
    C(control.plan_reference, lambda: control.plan_reference(R, line(), "plan"), T, "trajectory must be a deltacourse"),
    C(control.still_reference, lambda: control.still_reference([0, NAN, 0], 1.0), V, "theta contains non-finite"),
    C(control.gains, lambda: control.gains(0.0), V, "omega_n must be a positive finite number"),
    C(
        control.commanded_acceleration,
        lambda: control.commanded_acceleration(ZERO3, ZERO3, (ZERO3, ZERO3), np.eye(3), np.eye(3)),
        V,
        r"ref must be \(theta_ref, dtheta_ref, ddtheta_ref\)",
    ),
    C(
        control.computed_torque,
        lambda: control.computed_torque(R, [0, 0, NAN], ZERO3, (ZERO3,) * 3, np.eye(3), np.eye(3)),
        V,
        "theta contains non-finite values",
    ),
    C(
        control.pd_gravity,
        lambda: control.pd_gravity(R, ZERO3, ZERO3, (ZERO3,) * 3, np.eye(2), np.eye(3)),
        V,
        r"kp must have shape \(3, 3\)",
    ),
    C(
        control.pd_feedforward,
        lambda: control.pd_feedforward(R, ZERO3, ZERO3, (ZERO3, ZERO3, [0, NAN, 0]), np.eye(3), np.eye(3)),
        V,
        "ddtheta_ref contains non-finite values",
    ),
    C(control.law_function, lambda: control.law_function("pid"), V, r"law must be one of \('computed-torque'"),
    C(control.saturate, lambda: control.saturate([40.0, 0.0], 35.2), V, r"tau must have shape \(3,\) or \(m, 3\)"),
    C(
        control.saturation_share,
        lambda: control.saturation_share([0.0, 1.0], np.zeros((2, 3)), -1.0),
        V,
        "tau_max must be positive",
    ),
    C(control.with_mass_error, lambda: control.with_mass_error(R, -1.0), V, r"error \(a share of the masses\)"),
    C(examples.planning, lambda: examples.planning(3), V, "the thesis has Examples 1 and 2"),
    C(examples.sppto, lambda: examples.sppto("1"), V, "the thesis has Examples 1 and 2"),
    C(examples.spiral_path, lambda: examples.spiral_path("D4"), T, "robot must be a DeltaRobot or None"),
    C(examples.path2, lambda: examples.path2(dc.DeltaRobot(la=0.05, lb=0.1)), dc.UnreachableError, "out of reach"),
    C(examples.thesis_table, lambda: examples.thesis_table("table_9"), KeyError, "no table 'table_9'"),
    C(timing.best_of, lambda: timing.best_of(lambda: 1, repeat=0), V, "repeat must be an integer from 1 to 1000"),
]

# ---------------------------------------------------------------------------------------------- the physics engine
FOREARMS = r"forearms must be one of \('lumped', 'rods'\)"
COMPILED = "c must be a Compiled model"

PHYSICS = [
    C(ph.EngineSettings, lambda: ph.EngineSettings(timestep=-1e-4), V, "timestep must be a positive finite number"),
    C(ph.EngineSettings, lambda: ph.EngineSettings(integrator="Verlet"), V, "integrator must be one of", "integrator"),
    C(
        ph.EngineSettings,
        lambda: ph.EngineSettings(impedance=1.0),
        V,
        r"impedance must be a finite number in \(0, 1\), got 1.0",
        "impedance",
    ),
    C(ph.EngineSettings, lambda: ph.EngineSettings(diagexact="no"), V, "diagexact must be True or False", "flag"),
    C(ph.mjcf, lambda: ph.mjcf(R, "massless"), V, FOREARMS),
    C(ph.mjcf, lambda: ph.mjcf(None), T, "robot must be a DeltaRobot, got None", "robot"),
    C(ph.mjcf, lambda: ph.mjcf(R, settings="fast"), T, "settings must be an EngineSettings or None", "settings"),
    C(ph.compiled, lambda: ph.compiled(R, ["rods"]), V, FOREARMS, "unhashable"),
    C(ph.compiled, lambda: ph.compiled("D4"), T, "robot must be a DeltaRobot, got a str", "robot"),
    C(ph.assemble, lambda: ph.assemble(R, [0.0, NAN, 0.0]), V, "theta contains non-finite values"),
    C(ph.assemble, lambda: ph.assemble(None, ZERO3), T, "robot must be a DeltaRobot", "robot"),
    C(ph.forearm_inertia, lambda: ph.forearm_inertia(R, "massless"), V, FOREARMS),
    C(ph.closure_jacobian, lambda: ph.closure_jacobian("c"), T, COMPILED),
    C(
        ph.closure_jacobian,
        lambda: ph.closure_jacobian(ph.compiled(R), derivative="yes"),
        V,
        "derivative must be True or False",
        "derivative",
    ),
    C(
        ph.admissible_velocities,
        lambda: ph.admissible_velocities(ph.compiled(R), np.zeros((9, 3))),
        V,
        r"phi must have shape \(9, 12\)",
    ),
    C(ph.closure_residual, lambda: ph.closure_residual(None), T, COMPILED),
    C(ph.reduced_dynamics, lambda: ph.reduced_dynamics(R, ZERO3, ZERO3, forearms="massless"), V, FOREARMS),
    C(
        ph.inverse_dynamics,
        lambda: ph.inverse_dynamics(R, ZERO3, ZERO3, [0, 0]),
        V,
        r"ddtheta must have shape",
        "MuJoCo",
    ),
    C(
        ph.inverse_dynamics,
        lambda: ph.inverse_dynamics(None, ZERO3, ZERO3, ZERO3),
        T,
        "robot must be a",
        "MuJoCo robot",
    ),
    C(
        ph.forward_dynamics,
        lambda: ph.forward_dynamics(R, ZERO3, ZERO3, [NAN, 0, 0]),
        V,
        "tau contains non-finite",
        "MuJoCo",
    ),
    C(
        ph.engine_forward_dynamics,
        lambda: ph.engine_forward_dynamics(R, ZERO3, ZERO3, ZERO3, settings=[1e-4]),
        T,
        "settings must be an EngineSettings or None, got a list",
    ),
    C(ph.MultibodyModel, lambda: ph.MultibodyModel(R, "massless"), V, FOREARMS),
    C(ph.MultibodyModel, lambda: ph.MultibodyModel("D4"), T, "robot must be a DeltaRobot, got a str", "robot"),
    C(ph.path_dynamics, lambda: ph.path_dynamics(R, line(), [0.0], forearms="massless"), V, FOREARMS, "MuJoCo"),
    C(ph.Controller, lambda: ph.Controller("pid"), V, "law must be one of"),
    C(ph.Controller, lambda: ph.Controller(model="D4"), T, "model must be a DeltaRobot or a MultibodyModel", "model"),
    C(ph.simulate, lambda: ph.simulate(R, still(), forearms="massless"), V, FOREARMS, "MuJoCo"),
    C(
        ph.simulate,
        lambda: ph.simulate(R, still(), theta0=[0, NAN, 0]),
        V,
        "theta0 contains non-finite",
        "MuJoCo theta0",
    ),
    C(
        ph.simulate,
        lambda: ph.simulate(R, still(), controller=3),
        T,
        "controller must be a Controller",
        "MuJoCo controller",
    ),
    C(ph.simulate, lambda: ph.simulate(None, still()), T, "robot must be a DeltaRobot, got None", "MuJoCo robot"),
    C(ph.replay, lambda: ph.replay(R, "run"), T, r"run must be a Tracking \(what simulate returns\), got a str"),
]

# ---------------------------------------------------------------------------------------------- grading a class
SEED62 = r"seed must be a non-negative integer \(below 2\*\*62\)"

GRADING = [
    C(
        cells.test_cell_source,
        lambda: cells.test_cell_source("ik", "ik", 1, 10),
        V,
        "check must be a Python name begin",
    ),
    C(
        cells.test_cell_source,
        lambda: cells.test_cell_source("check_ik", 'ik"); import os; ("', 1, 10),
        V,
        "function must be a Python name",
        "code in the name",
    ),
    C(cells.test_cell_source, lambda: cells.test_cell_source("check_ik", "ik", -1, 10), V, SEED62, "seed"),
    C(
        cells.test_cell_source,
        lambda: cells.test_cell_source("check_ik", "ik", 1, 0),
        V,
        "points must be a positive",
        "points",
    ),
    C(cells.read_test_cell, lambda: cells.read_test_cell(None), T, "source must be a cell's source"),
    C(cells.plan, lambda: cells.plan("release", {}), T, "release must be a notebook as JSON"),
    C(cells.grade_id, lambda: cells.grade_id("cell"), T, "cell must be a notebook's cell as JSON"),
    C(cells.is_answer, lambda: cells.is_answer(None), T, "cell must be a notebook's cell as JSON"),
    C(cells.is_test, lambda: cells.is_test([]), T, "cell must be a notebook's cell as JSON"),
    C(
        course.grade,
        lambda: course.grade(no_course(), "ch2"),
        V,
        r"is not an nbgrader course folder \(no nbgrader_config.py\)",
    ),
    C(course.grade, lambda: course.grade(no_course(), "../ch2"), V, "assignment must be an assignment's name", "name"),
    C(
        course.grade,
        lambda: course.grade(no_course(), "ch2", jobs=0),
        V,
        "jobs must be an integer from 1 to 64",
        "jobs",
    ),
    C(course.grade, lambda: course.grade(no_course(), "ch2", limits=5), T, "limits must be a deltacourse", "limits"),
    C(course.grade, lambda: course.grade(no_course(), "ch2", progress="no"), V, "progress must be True or", "flag"),
    C(course.grade, lambda: course.grade(no_course(), "ch2", students="ann"), T, "students must be a list", "str"),
    C(course.grade, lambda: course.grade(None, "ch2"), T, "course_dir must be a folder's path", "None"),
    C(tamper.findings, lambda: tamper.findings("exec('1')"), T, "cells must be a list of the cells' sources"),
    C(tamper.findings, lambda: tamper.findings(["x = 1"], ["1", "2"]), V, "labels must name every cell", "labels"),
    C(verify.Limits, lambda: verify.Limits(time_limit=0), V, r"time_limit \(seconds\) must be a finite number in"),
    C(verify.Limits, lambda: verify.Limits(memory=2**20), V, r"memory \(bytes\) must be an integer from", "memory"),
    C(verify.Worker, lambda: verify.Worker([], [], None), T, "limits must be a deltacourse.grade.verify.Limits"),
    C(verify.Worker, lambda: verify.Worker(["x = 1"], [], verify.Limits()), T, r"prefix\[0\] must be a", "prefix"),
    C(verify.hidden_inputs, lambda: verify.hidden_inputs("check_ik", 0), T, r"check must be a function \(fn, seed"),
    C(verify.hidden_inputs, lambda: verify.hidden_inputs(ex.check_ik, -1), V, SEED62, "seed"),
    C(
        verify.verdict,
        lambda: verify.verdict(ex.check_home_height, 3, {}, "home_height"),
        T,
        "outcome must be an Outcome",
    ),
    C(verify.reference_names, lambda: verify.reference_names([3]), T, "3 is not a plain Python function"),
    C(
        wire.encode,
        lambda: wire.encode(np.zeros(wire.MAX_NUMBERS + 1)),
        wire.TooLargeError,
        "the answer holds more than 1000000 numbers",
    ),
    C(wire.encode, lambda: wire.encode(_nested(wire.MAX_DEPTH + 2)), wire.TooLargeError, "nests deeper", "depth"),
    C(wire.decode, lambda: wire.decode({"t": "bogus"}), wire.WireError, "an unknown kind of value: 'bogus'"),
    C(
        wire.decode,
        lambda: wire.decode({"t": "nd", "dtype": "<f8", "shape": [2], "b64": "AAAA"}),
        wire.WireError,
        "an array whose data does not fill its shape",
        "array",
    ),
    C(wire.send, lambda: _send([1, 2]), T, r"message must be a JSON object \(a dict\), got a list"),
    C(wire.send, lambda: wire.send("fd", {}), V, "fd must be an integer >= 0, got 'fd'", "fd"),
    C(wire.Receiver, lambda: _receive(b"\x00\x00\x00\x02[]"), wire.WireError, "a message that is not a JSON object"),
    C(wire.Receiver, lambda: _receive(b"\x00\x00\x00\x03abc"), wire.WireError, "a message that is not JSON", "json"),
    C(wire.Receiver, lambda: _receive(b"\xff\xff\xff\xff"), wire.WireError, "more than 67108864", "length"),
    C(wire.Receiver, lambda: wire.Receiver(-1), V, "fd must be an integer >= 0, got -1", "fd"),
]

# -------------------------------------------------------------------------------------- explorer, viz, reproduce
EXPLORER = [
    C(explorer.slider, lambda: explorer.slider("a", [NAN, 1.0]), V, "every value of a slider must be a finite number"),
    C(explorer.slider, lambda: explorer.slider("a", [0.0, 1.0], live_step=0), V, "live_step must be a positive", "0"),
    C(
        explorer.slider,
        lambda: explorer.slider("a", [0.0, 1.0], live_step=-1),
        V,
        "live_step must be a positive",
        "< 0",
    ),
    C(explorer.choice, lambda: explorer.choice("a", "ab"), V, "options must be a sequence"),
    C(explorer.toggle, lambda: explorer.toggle("a", (False, True), labels=["on"]), V, "as many labels"),
    C(explorer.explorer, lambda: explorer.explorer(lambda: None), V, "explorer needs at least one control"),
    C(
        explorer.explorer,
        lambda: explorer.explorer(lambda a: None, a=[1, 2, 3]),
        T,
        "the control a must be a Control from slider",
        "list",
    ),
    C(
        explorer.explorer,
        lambda: explorer.explorer("draw", a=explorer.slider("a", [1, 2])),
        T,
        "draw must be a function",
        "draw",
    ),
    C(explorer.render, lambda: explorer.render("draw", {}), T, "draw must be a function"),
    C(explorer.pane, lambda: explorer.pane(static_study(), b=2.0), V, "the study has no control b"),
    C(explorer.grid, lambda: explorer.grid(0, 1, 0), V, "step must be a positive finite number"),
    C(explorer.grid, lambda: explorer.grid(0, 1, 1e-8), V, "more than the 1001 allowed", "size"),
]

VIZ = [
    C(viz.plot_path_2d, lambda: viz.plot_path_2d(_figure_axes(), [(0, 0), (NAN, 1)]), V, "points contains non-finite"),
    C(viz.plot_path_2d, lambda: viz.plot_path_2d(_figure_axes(), np.zeros((0, 2))), V, "points is empty", "empty"),
    C(
        viz.plot_obstacles,
        lambda: viz.plot_obstacles(_figure_axes(), [SimpleNamespace(center=(0, 0), radius=NAN)]),
        V,
        "radius of .* must be a positive finite number",
    ),
    C(viz.plot_scene, lambda: viz.plot_scene(_figure_axes(), [SQ], start=(NAN, 0)), V, "start contains non-finite"),
    C(viz.plot_links, lambda: viz.plot_links(_figure_axes(), [[0, 0]], [[1, 1], [2, 2]]), V, "a and b must hold as"),
    C(viz.plot_clearance, lambda: viz.plot_clearance(_figure_axes(), [], 0.01), V, "needs at least one obstacle"),
    C(viz.zoom_inset, lambda: viz.zoom_inset(_figure_axes(), []), V, "zoom_inset needs obstacles to zoom on"),
    C(viz.plot_joint_trajectory, lambda: viz.plot_joint_trajectory(None, [], np.zeros((0, 3))), V, "t is empty"),
    C(viz.plot_robot_2d, lambda: viz.plot_robot_2d(_figure_axes(), R, ZERO3, view="up"), V, "view must be one of"),
    C(viz.plot_workspace_slice, lambda: viz.plot_workspace_slice(_figure_axes(), R, NAN), V, "z must be a finite"),
    C(viz.link_transforms, lambda: viz.link_transforms(R, [0, 0]), V, "theta must be three joint angles"),
    C(viz.set_pose, lambda: viz.set_pose(viz.RecordingWindow(), R, ZERO3), T, "vis must be a meshcat Visualizer"),
    C(viz.configure_view, lambda: viz.configure_view(scene().vis, R, camera=[1, 2]), V, "camera must be a 3-D point"),
    C(viz.draw_obstacles, lambda: viz.draw_obstacles(scene().vis, [SQ], NAN), V, "z must be a finite number"),
    C(viz.draw_path, lambda: viz.draw_path(scene().vis, [(0, 0, NAN)]), V, "points contains non-finite values"),
    C(viz.draw_points, lambda: viz.draw_points(scene().vis, np.zeros((0, 3))), V, "points is empty"),
    C(viz.pose_scene, lambda: viz.pose_scene(R, [0, 0]), V, "theta must be three joint angles"),
    C(viz.animate, lambda: viz.animate(R, [0.0, 10.0], np.zeros((2, 3)), slowdown=1e6), V, "the number of frames"),
    C(viz.animate, lambda: viz.animate(R, [0.0, NAN], np.zeros((2, 3))), V, "t contains non-finite", "nan"),
    C(viz.scene_html, lambda: viz.scene_html("abc"), T, "packed_commands must be a sequence of msgpack-packed"),
    C(viz.live_viewer, lambda: viz.live_viewer(open_browser="yes").__enter__(), V, "open_browser must be True or"),
    C(viz.DeltaScene, lambda: viz.DeltaScene("vis", R), T, "vis must be a meshcat Visualizer"),
    C(viz.DeltaScene.set_pose, lambda: viz.DeltaScene(scene().vis, R).set_pose([0, 0]), V, "theta must be three"),
    C(
        viz.DeltaScene.set_frame,
        lambda: viz.DeltaScene(scene().vis, R).set_frame(None, [0, NAN, 0]),
        V,
        "theta contains non-finite",
    ),
    C(viz.DeltaScene.transforms, lambda: viz.DeltaScene(scene().vis, R).transforms("x"), V, "theta must be three"),
    C(viz.Scene.new, lambda: viz.Scene.new(height=-5), V, "height must be an integer from 1 to 10000"),
    C(viz.Scene.save, lambda: scene().save(b"scene.html"), V, "path must be the name of a file"),
    C(viz.Scene.to_html, lambda: scene().to_html(compress="yes"), V, "compress must be True or False"),
    C(viz.Scene.iframe, lambda: scene().iframe(height=0), V, "height must be an integer from 1"),
    C(viz.RecordingWindow.send, lambda: viz.RecordingWindow().send(5), T, "not a meshcat command"),
    C(viz.RecordingWindow.packed, lambda: viz.RecordingWindow().packed(compact="no"), V, "compact must be True or"),
]

REPRODUCE = [
    C(rp.reproduce, lambda: rp.reproduce(quick="yes"), V, "quick must be True or False"),
    C(rp.reproduce, lambda: rp.reproduce(robot="D4"), T, "robot must be a DeltaRobot or None", "robot"),
    C(rp.table_3_1, lambda: rp.table_3_1("D4"), T, "robot must be a DeltaRobot or None"),
    C(rp.tables_4, lambda: rp.tables_4(quick=1), V, "quick must be True or False"),
    C(rp.tables_5, lambda: rp.tables_5(robot=1), T, "robot must be a DeltaRobot or None"),
    C(rp.tables_6, lambda: rp.tables_6(quick="no"), V, "quick must be True or False"),
    C(rp.Reproduction.write, lambda: rp.Reproduction((), True, 0.0).write(""), V, "the output folder must be a name"),
    C(writable_folder, lambda: writable_folder(__file__), V, "is a file, not a folder"),
]

CASES = ROBOT + KINEMATICS + DYNAMICS + PATHS + PATH_DYNAMICS + PLANNING + TRAJECTORY + DMOC + SPPTO + CONTROL
CASES += PHYSICS + GRADING + EXPLORER + VIZ + REPRODUCE


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_a_bad_input_gives_its_named_error(case):
    with pytest.raises(case.error, match=case.match):
        case.call()


# ---------------------------------------------------------------------------------------------- the command line
@pytest.mark.parametrize(
    "out, match",
    [
        ("", "the output folder must be a name"),
        (__file__, "is a file, not a folder"),
        (__file__ + "/sub", "cannot be made: .* is a file, not a folder"),
    ],
    ids=["empty", "a file", "a file as a folder"],
)
def test_the_command_line_refuses_a_bad_out_before_it_computes(out, match):
    run = subprocess.run(
        [sys.executable, "-m", "deltacourse", "reproduce", "--quick", "--no-progress", "--out", out],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 2
    assert pytest.importorskip("re").search(match, run.stderr), run.stderr
    assert "reproduce" not in run.stdout  # nothing was computed: the table would be printed


# ---------------------------------------------------------------------------------------------- the table is complete
#: public callables without a row, and why
EXEMPT = {
    "deltacourse.thesis_tables": "takes no arguments",
    "deltacourse.grade.course.nbgrader_environment": "takes no arguments",
    "deltacourse.explorer.is_static": "takes no arguments",
    "deltacourse.UnreachableError": "an exception class",
    "deltacourse.dmoc.Lagrangian": "a type alias",
    "deltacourse.control.Reference": "a record built by plan_reference and still_reference (checked there)",
    "deltacourse.control.Tracking": "the record track returns",
    "deltacourse.dmoc.DMOCSolution": "the record the DMOC solvers return",
    "deltacourse.dmoc.DiscreteMechanics": "built by discretize (checked there)",
    "deltacourse.dynamics.Simulation": "the record simulate returns",
    "deltacourse.examples.PlanningExample": "a named tuple of examples.planning",
    "deltacourse.examples.SPPTOExample": "a named tuple of examples.sppto",
    "deltacourse.explorer.Control": "built by slider, choice and toggle (checked there)",
    "deltacourse.nlp.Block": "built by Variables.of (checked there)",
    "deltacourse.nlp.Variables": "built by Variables.of (checked there)",
    "deltacourse.path_dynamics.PathDynamics": "built by PathDynamics.on and on_grid (checked there)",
    "deltacourse.paths.CartesianPath": "built by from_waypoints and from_function (checked there)",
    "deltacourse.planning.Shape": "the interface of the obstacles",
    "deltacourse.planning.Query": "built by Query.checked (checked there)",
    "deltacourse.planning.PlanResult": "the record the planners return",
    "deltacourse.planning.Roadmap": "built by build_roadmap and Roadmap.from_nodes (checked there)",
    "deltacourse.planning.trees.Tree": "the tree rrt and rrt_star return",
    "deltacourse.reproduce.Row": "a record of the reproduction",
    "deltacourse.reproduce.Reproduction": "the record reproduce returns",
    "deltacourse.sppto.SPPTOProblem": "built by SPPTOProblem.checked (checked there)",
    "deltacourse.sppto.SPPTOGuess": "a record of a guess",
    "deltacourse.sppto.SPPTOSolution": "the record sppto returns",
    "deltacourse.sppto.MultiStartResult": "the record multi_start returns",
    "deltacourse.sppto.TwoStepSolution": "the record two_step returns",
    "deltacourse.sppto.Certificate": "the record certify returns",
    "deltacourse.trajectory.Trajectory": "the record every timing method returns",
    "deltacourse.viz.RecordingWindow": "takes no arguments",
    "deltacourse.viz.Scene": "built by Scene.new (checked there)",
    "deltacourse.physics.Compiled": "the record compiled returns (checked there)",
    "deltacourse.grade.cells.TestCell": "the record read_test_cell returns",
    "deltacourse.grade.cells.Step": "a record of plan",
    "deltacourse.grade.cells.Plan": "the record plan returns",
    "deltacourse.grade.course.Row": "a record of the report grade writes",
    "deltacourse.grade.course.Report": "the record grade returns",
    "deltacourse.grade.tamper.Finding": "the record findings returns",
    "deltacourse.grade.verify.Outcome": "the record Worker.run returns",
    "deltacourse.grade.wire.Opaque": "a value decode returns (any type name and text, kept as short strings)",
    "deltacourse.grade.wire.TooLargeError": "an exception class",
    "deltacourse.grade.wire.WireError": "an exception class",
}

#: classes whose public methods with arguments need rows (the classes users build or call into)
METHODS_OF = [
    dc.DeltaRobot,
    paths.CartesianPath,
    paths.JointPath,
    path_dynamics.PathDynamics,
    pl.Shape,
    pl.Rectangle,
    pl.Circle,
    pl.Polygon,
    pl.Query,
    pl.Roadmap,
    Tree,
    nlp.Block,
    nlp.Variables,
    dmoc.DiscreteMechanics,
    rp.Reproduction,
    viz.Scene,
    viz.RecordingWindow,
    viz.DeltaScene,
    sp.SPPTOProblem,
    sp.SPPTOSolution,
]


def _public_callables() -> dict[str, object]:
    """Every callable in the ``__all__`` of the package's public modules (not the exercises' checks)."""
    out = {}
    names = ["deltacourse"] + [m.name for m in pkgutil.walk_packages(dc.__path__, "deltacourse.")]
    for name in names:
        if any(part.startswith("_") for part in name.split(".")) or ".exercises" in name or "jupyter_kernel" in name:
            continue
        module = importlib.import_module(name)
        for attr in getattr(module, "__all__", []):
            obj = getattr(module, attr)
            if callable(obj) and not any(obj is o for o in out.values()):
                out[f"{name}.{attr}"] = obj
    return out


def _methods_with_arguments() -> dict[str, object]:
    """The public methods of :data:`METHODS_OF` that take arguments (besides ``self`` or ``cls``)."""
    out = {}
    for cls in METHODS_OF:
        for name, member in inspect.getmembers(cls):
            if name.startswith("_") or not (inspect.isfunction(member) or inspect.ismethod(member)):
                continue
            params = list(inspect.signature(member).parameters)
            if inspect.isfunction(member) and params and params[0] == "self":
                params = params[1:]
            if params:
                out[f"{cls.__qualname__}.{name}"] = member
    return out


def test_the_table_covers_every_public_function():
    targets = [c.target for c in CASES]

    def has_row(obj) -> bool:
        func = getattr(obj, "__func__", obj)
        return any(t is obj or getattr(t, "__func__", t) is func for t in targets)

    missing = [name for name, obj in _public_callables().items() if name not in EXEMPT and not has_row(obj)]
    missing += [name for name, obj in _methods_with_arguments().items() if not has_row(obj)]
    assert not missing, f"public functions without a row of bad input: {missing}"


def test_the_listed_calls_are_refused_at_once():
    """The sizes the issue found running for minutes are refused before any work (well under a second)."""
    import time

    for call in (
        lambda: tr.phase_plane(R, line(), n=10**7),
        lambda: tr.dmoc(R, line(), n=10**7),
        lambda: explorer.grid(0, 1, 1e-8),
        lambda: control.track(R, traj(), dt=1e-9),
    ):
        t0 = time.perf_counter()
        with pytest.raises(ValueError):
            call()
        assert time.perf_counter() - t0 < 1.0
