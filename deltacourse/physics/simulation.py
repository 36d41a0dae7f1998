"""A plan executed on MuJoCo: the plant is the multibody model, the controller one of chapter 7's laws.

:func:`simulate` steps MuJoCo's own integrator (:class:`~deltacourse.physics.model.EngineSettings`) with its
soft closure constraints. The law of :mod:`deltacourse.control`, with the controller's model, is evaluated
by MuJoCo's control callback at each of the four stages of every Runge-Kutta step, from the motor angles
and velocities of that stage, and clipped to the motors' limit: a continuous controller, as in
:func:`~deltacourse.control.track`, so that what differs from the course's own simulation is the plant and
nothing else. The steps end on the plan's nodes, where the reference acceleration jumps. The result is a
:class:`~deltacourse.control.Tracking` with what only the engine knows in ``info``: the plate's position
and how far the chains are from closed.

:func:`replay` shows such a run as a recorded meshcat scene (no server).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace
from functools import lru_cache

import casadi as ca
import mujoco
import numpy as np

from .._checks import instance, point
from ..control import (
    _ANGLES,
    LAWS,
    Reference,
    Tracking,
    _as_reference,
    _Evaluator,
    _gain_matrix,
    _step_times,
    _tracking,
    law_function,
    saturate,
)
from ..path_dynamics import torque_limits
from ..paths import CartesianPath
from ..robot import DeltaRobot
from ..trajectory import Trajectory
from ..viz import animate
from .closed_chain import MultibodyModel, admissible_velocities, closure_residual
from .model import Compiled, EngineSettings, _model_arguments, assemble, compiled

__all__ = ["Controller", "simulate", "replay"]

#: a closure error (m) beyond which the chains count as torn apart and the simulation stops
TORN = 1e-3


@dataclass(frozen=True)
class Controller:
    """A control law of chapter 7 with its gains and the model it believes in.

    Attributes
    ----------
    law : {"computed-torque", "pd-gravity", "pd-feedforward"}
        See :data:`deltacourse.control.LAWS`.
    kp, kd : float, array_like (3,) or (3, 3)
        Gains as :func:`deltacourse.control.track` takes them (for ``"pd-feedforward"`` zero runs the plan open
        loop).
    model : DeltaRobot or MultibodyModel, optional
        What the controller computes its torques with; default: Codourey's model of the simulated robot.

    Examples
    --------
    >>> Controller("pd-feedforward", kp=100.0, kd=2.0).law
    'pd-feedforward'
    """

    law: str = "computed-torque"
    kp: object = 400.0
    kd: object = 40.0
    model: DeltaRobot | MultibodyModel | None = None

    def __post_init__(self) -> None:
        law_function(self.law)
        zero_ok = self.law == "pd-feedforward"
        _gain_matrix(self.kp, "kp", zero_ok), _gain_matrix(self.kd, "kd", zero_ok)
        if self.model is not None:
            instance(self.model, "model", (DeltaRobot, MultibodyModel), "a DeltaRobot or a MultibodyModel")


@lru_cache(maxsize=32)
def _law(model: DeltaRobot, law: str) -> ca.Function:
    """The law of a DeltaRobot model as one CasADi Function ``(x, p) -> tau_law``, built once per model and law.

    ``x = (theta, thetadot, theta_ref, thetadot_ref, thetaddot_ref)``, ``p = (vec K_p, vec K_d)``: the same
    code as :func:`deltacourse.control.law_function`'s, applied to symbols.
    """
    q, dq, th_r, dth_r, ddth_r = (ca.SX.sym(n, 3) for n in ("q", "dq", "r", "dr", "ddr"))
    kp, kd = ca.SX.sym("kp", 3, 3), ca.SX.sym("kd", 3, 3)
    tau = law_function(law)(model, q, dq, (th_r, dth_r, ddth_r), kp, kd)
    return ca.Function("law", [ca.vertcat(q, dq, th_r, dth_r, ddth_r), ca.vertcat(ca.vec(kp), ca.vec(kd))], [tau])


def _set_state(c: Compiled, qpos: np.ndarray, dtheta: np.ndarray) -> None:
    """Put the data at the assembled pose ``qpos``, moving with the closed chain (``qdot = N thetadot``)."""
    c.data.qpos[:] = qpos
    mujoco.mj_kinematics(c.model, c.data)
    mujoco.mj_comPos(c.model, c.data)
    c.data.qvel[:] = admissible_velocities(c) @ dtheta


def _plant(robot: DeltaRobot, forearms: str, settings: EngineSettings) -> Compiled:
    """A model and data of its own for one simulation (the cached ones serve the equations)."""
    shared = compiled(robot, forearms, settings)
    model = copy.deepcopy(shared.model)
    return replace(shared, model=model, data=mujoco.MjData(model))


class _Memo:
    """A model whose torques along the reference are computed in one batch (the multibody model is slow per call).

    ``inverse_dynamics`` of a state that is a row of the table returns its torques from the batch; any other
    state goes to the model.
    """

    def __init__(self, model, rows: np.ndarray) -> None:
        self._model = model
        tau = model.inverse_dynamics(rows[:, :3], rows[:, 3:6], rows[:, 6:9])
        self._table = {row.tobytes(): v for row, v in zip(rows, tau)}

    def inverse_dynamics(self, theta, dtheta, ddtheta):
        key = np.concatenate([theta, dtheta, ddtheta]).tobytes()
        hit = self._table.get(key)
        return self._model.inverse_dynamics(theta, dtheta, ddtheta) if hit is None else hit


def simulate(
    robot: DeltaRobot,
    plan: Trajectory | Reference,
    controller: Controller | str = "computed-torque",
    *,
    forearms: str = "rods",
    settings: EngineSettings | None = None,
    tau_max=None,
    theta0=None,
    dtheta0=None,
) -> Tracking:
    """Run a plan on the MuJoCo model of the robot under a control law of chapter 7.

    Parameters
    ----------
    robot : DeltaRobot
        The robot; the plant is its MuJoCo model (:func:`~deltacourse.physics.mjcf`).
    plan : Trajectory or Reference
        A timing of a path by any method (followed along the joint path it timed, as
        :func:`deltacourse.control.track` does), or a reference of :mod:`deltacourse.control`.
    controller : Controller or str
        The law, its gains and its model; a law's name means that law with :class:`Controller`'s default
        gains and Codourey's model of ``robot``.
    forearms : {"lumped", "rods"}
        The plant's forearms (:mod:`deltacourse.physics.model`).
    settings : EngineSettings, optional
        MuJoCo's time step, integrator and constraint softness (default: :class:`EngineSettings`).
    tau_max : float or array_like (3,), optional
        The motors' limit (default: the robot's).
    theta0, dtheta0 : array_like (3,), optional
        Initial state (default: the reference's at ``t = 0``); the chains start closed.

    Returns
    -------
    Tracking
        At the start of every step (and at the end): the motor angles and velocities, the reference, the
        torques asked for and applied. ``info`` holds ``plate`` (the plate's centre in MuJoCo, (m, 3), m),
        ``plate_ref`` (where the reference puts it), ``plate_error`` (their distance, (m,), m), ``closure``
        (the largest closure error of the three legs, (m,), m) and ``settings``. ``converged`` is False if
        the chains came apart (a closure error above 1 mm) or the state stopped being finite.

    Examples
    --------
    Holding a pose with PD and gravity compensation from the course's model, on the lumped plant:

    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.control import still_reference
    >>> robot = DeltaRobot()
    >>> run = simulate(robot, still_reference([0.3, 0.3, 0.3], 0.05), "pd-gravity", forearms="lumped")
    >>> run.converged, bool(run.max_error < 1e-6), bool(run.info["closure"].max() < 1e-9)
    (True, True, True)
    """
    _model_arguments(robot, forearms, settings)
    settings = EngineSettings() if settings is None else settings
    if isinstance(controller, str):
        controller = Controller(controller)
    instance(controller, "controller", Controller, f"a Controller or a law's name {LAWS}")
    theta0 = None if theta0 is None else point(theta0, "theta0", 3, _ANGLES)
    dtheta0 = None if dtheta0 is None else point(dtheta0, "dtheta0", 3, _ANGLES)
    reference = _as_reference(robot, plan)
    c = _plant(robot, forearms, settings)
    _, tmax = torque_limits(robot, tau_max)
    zero_ok = controller.law == "pd-feedforward"
    kp, kd = _gain_matrix(controller.kp, "kp", zero_ok), _gain_matrix(controller.kd, "kd", zero_ok)
    model = robot if controller.model is None else controller.model
    if isinstance(model, DeltaRobot):
        fast = _Evaluator(_law(model, controller.law), np.concatenate([kp.ravel("F"), kd.ravel("F")]))

        def law(x):
            return fast(x)[0]
    else:
        rule = law_function(controller.law)

        def law(x):
            return rule(believed, x[:3], x[3:6], (x[6:9], x[9:12], x[12:15]), kp, kd)

    t = _step_times(np.asarray(reference.breaks, dtype=float), settings.timestep)
    h = np.diff(t)
    n = len(t)
    # the reference at the RK4 stages of step j: its start t_j (row j of r), its midpoint (row n + j) and, seen
    # from inside the step, its end t_{j+1} (row j of r_end), as control.track takes it
    r = np.hstack(reference.evaluate(np.concatenate([t, t[:-1] + 0.5 * h])))
    r_end = np.hstack(reference.evaluate(t[1:], side="left"))
    th = r[0, :3] if theta0 is None else theta0
    dth = r[0, 3:6] if dtheta0 is None else dtheta0
    m, d = c.model, c.data
    _set_state(c, assemble(robot, th), dth)
    if not isinstance(model, DeltaRobot):
        believed = _Memo(model, np.vstack([r, r_end]))

    step = [0]  # the step being taken

    def control(model, data):
        """MuJoCo's control callback, called at each of the four stages of an RK4 step: the law, clipped."""
        if data is not d:
            return
        j = step[0]
        if abs(data.time - t[j]) <= 1e-12:
            ref = r[j]
        elif abs(data.time - (t[j] + 0.5 * h[j])) <= 1e-12:
            ref = r[n + j]
        else:
            ref = r_end[j]
        data.ctrl[:] = saturate(law(np.concatenate([data.qpos[c.motor], data.qvel[c.motor], ref])), tmax)

    theta, dtheta, tau_law = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    plate, closure = np.empty((n, 3)), np.empty(n)
    home = np.array([0.0, 0.0, robot.home_z])
    converged, last = True, n
    message = f"{controller.law} along the {reference.name or 'reference'} on MuJoCo ({forearms}), {n - 1} steps"
    mujoco.set_mjcb_control(control)
    try:
        for j in range(n):
            mujoco.mj_kinematics(m, d)
            gap = float(np.max(np.linalg.norm(closure_residual(c), axis=1)))
            theta[j], dtheta[j] = d.qpos[c.motor], d.qvel[c.motor]
            plate[j], closure[j] = d.qpos[9:12] + home, gap
            if not (gap < TORN and np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
                converged, last = False, j
                message = f"the chains came apart at t = {t[j]:.4f} s (closure error {gap:.2e} m)"
                break
            tau_law[j] = law(np.concatenate([theta[j], dtheta[j], r[j]]))
            if j == n - 1:
                break
            step[0] = j
            d.time = t[j]
            m.opt.timestep = h[j]
            mujoco.mj_step(m, d)
    finally:
        mujoco.set_mjcb_control(None)
    if last < 2:
        raise ValueError(f"the initial state cannot be simulated: {message}")
    ref_plate = robot.fk(r[:last, :3])
    info = {
        "plate": plate[:last],
        "plate_ref": ref_plate,
        "plate_error": np.linalg.norm(plate[:last] - ref_plate, axis=1),
        "closure": closure[:last],
        "settings": settings,
    }
    return _tracking(t, theta, dtheta, r, tau_law, tmax, controller.law, converged, message, last, info)


def replay(robot: DeltaRobot, run: Tracking, path=None, slowdown: float = 8.0, **kwargs):
    """The simulated motion as a recorded meshcat scene (:func:`deltacourse.viz.animate`), looping, no server.

    ``path`` (a CartesianPath or points (k, 3)) is drawn as the planned line, and the plate's simulated path
    as the trace; further keywords go to :func:`~deltacourse.viz.animate`.

    Examples
    --------
    >>> from deltacourse import DeltaRobot
    >>> from deltacourse.paths import CartesianPath
    >>> from deltacourse.trajectory import phase_plane
    >>> robot = DeltaRobot()
    >>> path = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    >>> run = simulate(robot, phase_plane(robot, path, n=20, tau_max=25.0), "computed-torque")
    >>> replay(robot, run, path).n_frames > 10
    True
    """
    instance(run, "run", Tracking, "a Tracking (what simulate returns)")
    if isinstance(path, CartesianPath):
        path = path.position(np.linspace(0.0, path.length, 300))
    kwargs.setdefault("title", f"{run.law} on MuJoCo, {slowdown:g}x slower")
    return animate(robot, run.t, run.theta, path=path, trace=True, slowdown=slowdown, **kwargs)
