"""Tests of deltacourse.physics: the robot in MuJoCo against the course's model and against an independent one.

* ``forearms="lumped"`` must reproduce the course's equations (Codourey's virtual-work model);
* ``forearms="rods"`` is checked against a model written here and nowhere else: the Lagrangian of the rods,
  built with CasADi from the course's symbolic kinematics (each parallelogram as two uniform slender rods,
  whose centres move with the midpoint of elbow and plate joint and which turn with the rod's direction);
* planning with the multibody model is checked against toppra, given the same model's inverse dynamics;
* simulations on the engine are checked against the course's own closed loop (control.track).
"""

import sys
from functools import lru_cache
from pathlib import Path

import casadi as ca
import mujoco
import numpy as np
import pytest

from deltacourse import DeltaRobot, control, dynamics, examples, physics
from deltacourse.kinematics import _E, fk_symbolic
from deltacourse.path_dynamics import PathDynamics
from deltacourse.trajectory import convex_topp, evaluate_dense, phase_plane, time_optimal

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from toppra_reference import toppra_solver  # noqa: E402  (shared with the benchmark)

ROBOT = DeltaRobot()
MOTIONS = {"spiral": examples.spiral_path, "path2": examples.path2}


# ---------------------------------------------------------------------- the independent rods model
@lru_cache(maxsize=4)
def rods_lagrangian_torques(robot: DeltaRobot) -> ca.Function:
    """tau(theta, thetadot, thetaddot) of the robot with uniform rods, from d/dt dL/dthetadot - dL/dtheta = tau.

    T: motors and arms (uniform rods of m_a) with the elbows, turning about the motor axes; the plate and
    payload moving with P; per leg two rods of m_b: translation of their centre (E_i + P_i) / 2 and rotation
    of their direction u_i = (P_i - E_i) / L_B, T_rod = m |v_centre|² / 2 + (m L_B² / 12) |u_i'|² / 2.
    V: every mass at its height.
    """
    q, qd, qdd = (ca.SX.sym(n, 3) for n in ("q", "qd", "qdd"))
    p = fk_symbolic(robot, q)
    pd = ca.jtimes(p, q, qd)
    plate = robot.mc + robot.payload
    t_kin = 0.5 * plate * ca.dot(pd, pd)
    v_pot = plate * robot.g * p[2]
    rods = 2 * robot.mb
    arm_inertia = robot.im + robot.ma * robot.la**2 / 3 + robot.m_elbow * robot.la**2
    for i in range(3):
        e = ca.DM(_E[i])
        radial = robot.ra + robot.la * ca.cos(q[i])
        elbow = ca.vertcat(radial * e[0], radial * e[1], -robot.la * ca.sin(q[i]))
        joint = p + robot.rb * e
        centre, u = (elbow + joint) / 2, (joint - elbow) / robot.lb
        vc, ud = ca.jtimes(centre, q, qd), ca.jtimes(u, q, qd)
        t_kin += 0.5 * arm_inertia * qd[i] ** 2 + 0.5 * rods * ca.dot(vc, vc)
        t_kin += 0.5 * rods * robot.lb**2 / 12 * ca.dot(ud, ud)
        v_pot += robot.g * (rods * centre[2] - (robot.ma * robot.la / 2 + robot.m_elbow * robot.la) * ca.sin(q[i]))
    lag = t_kin - v_pot
    dl_dqd, dl_dq = ca.gradient(lag, qd), ca.gradient(lag, q)
    tau = ca.jacobian(dl_dqd, qd) @ qdd + ca.jacobian(dl_dqd, q) @ qd - dl_dq
    return ca.Function("rods", [q, qd, qdd], [tau])


def rods_reference(robot, theta, dtheta, ddtheta) -> np.ndarray:
    return np.array(rods_lagrangian_torques(robot).map(len(theta))(theta.T, dtheta.T, ddtheta.T)).T


# ---------------------------------------------------------------------- fixtures
@lru_cache(maxsize=4)
def motion(name: str, n: int = 400):
    """The thesis' motion ``name`` timed by the phase plane, and its reference sampled densely."""
    path = MOTIONS[name]()
    plan = phase_plane(ROBOT, path, n=n)
    ref = control.plan_reference(ROBOT, path, plan)
    t = np.linspace(0.0, ref.t_final, 1201)
    return path, plan, ref, t, ref.evaluate(t)


@pytest.fixture(scope="module")
def states():
    rng = np.random.default_rng(3)
    theta = ROBOT.ik(ROBOT.sample_workspace(200, seed=3))
    return theta, rng.normal(0.0, 5.0, theta.shape), rng.normal(0.0, 200.0, theta.shape)


# ---------------------------------------------------------------------- the model and its assembly
def test_the_assembled_chains_are_closed_and_the_jacobian_is_mujocos_own(states):
    theta = states[0][:40]
    c = physics.compiled(ROBOT, "rods")
    for q in physics.assemble(ROBOT, theta):
        c.data.qpos[:] = q
        c.data.qvel[:] = 0.0
        mujoco.mj_forward(c.model, c.data)
        assert np.max(np.abs(physics.closure_residual(c))) < 1e-13
        efc = c.data.efc_J.reshape(c.data.nefc, c.model.nv)
        assert np.max(np.abs(efc - physics.closure_jacobian(c))) < 1e-13


def test_unreachable_angles_and_unknown_forearms_are_refused():
    with pytest.raises(ValueError, match="forearms"):
        physics.inverse_dynamics(ROBOT, np.zeros(3), np.zeros(3), np.zeros(3), forearms="massless")
    with pytest.raises(ValueError, match="no assembly"):
        physics.assemble(ROBOT, [0.86, -1.45, -2.88])
    with pytest.raises(ValueError, match="dtheta"):
        physics.inverse_dynamics(ROBOT, np.zeros(3), np.zeros((2, 3)), np.zeros(3))


# ---------------------------------------------------------------------- lumped: the course's equations
@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_lumped_inverse_dynamics_is_the_courses_along_the_thesis_motions(name):
    _, _, _, _, (th, dth, ddth) = motion(name)
    tau = physics.inverse_dynamics(ROBOT, th, dth, ddth, forearms="lumped")
    assert tau.shape == th.shape
    assert np.max(np.abs(tau - ROBOT.inverse_dynamics(th, dth, ddth))) < 1e-6


def test_lumped_forward_dynamics_is_the_courses_on_random_states(states):
    theta, dtheta, _ = states
    tau = np.random.default_rng(4).normal(0.0, 10.0, theta.shape)
    ddth = physics.forward_dynamics(ROBOT, theta, dtheta, tau, forearms="lumped")
    course = dynamics.forward_dynamics(ROBOT, theta, dtheta, tau)
    assert np.max(np.abs(ddth - course) / np.abs(course).max(axis=1, keepdims=True)) < 1e-10


def test_a_payload_and_another_mass_split_are_carried_into_the_lumped_model(states):
    robot = DeltaRobot(payload=0.3, r=0.5)
    theta, dtheta, ddtheta = (a[:20] for a in states)
    tau = physics.inverse_dynamics(robot, theta, dtheta, ddtheta, forearms="lumped")
    assert np.max(np.abs(tau - robot.inverse_dynamics(theta, dtheta, ddtheta))) < 1e-6


def test_mujocos_soft_solver_is_close_to_the_rigid_chain_but_not_exact(states):
    theta, dtheta, _ = (a[:50] for a in states)
    tau = np.random.default_rng(5).normal(0.0, 10.0, theta.shape)
    exact = physics.forward_dynamics(ROBOT, theta, dtheta, tau, forearms="lumped")
    soft = physics.engine_forward_dynamics(ROBOT, theta, dtheta, tau, forearms="lumped")
    rel = np.linalg.norm(soft - exact, axis=1) / np.linalg.norm(exact, axis=1)
    assert np.median(rel) < 2e-3 and np.max(rel) < 1e-2
    assert np.median(rel) > 1e-6  # the constraints are soft: an engine is not a rigid chain


# ---------------------------------------------------------------------- rods: the independent model
@pytest.mark.parametrize("name", sorted(MOTIONS))
def test_rods_inverse_dynamics_is_the_independent_rods_lagrangian(name):
    _, _, _, _, (th, dth, ddth) = motion(name)
    tau = physics.inverse_dynamics(ROBOT, th, dth, ddth, forearms="rods")
    # the bar is 2 % of tau_max; the two exact models agree to rounding
    assert np.max(np.abs(tau - rods_reference(ROBOT, th, dth, ddth))) < 1e-6


def test_rods_forward_dynamics_inverts_the_inverse_dynamics(states):
    theta, dtheta, ddtheta = (a[:30] for a in states)
    tau = physics.inverse_dynamics(ROBOT, theta, dtheta, ddtheta, forearms="rods")
    back = physics.forward_dynamics(ROBOT, theta, dtheta, tau, forearms="rods")
    assert np.max(np.abs(back - ddtheta)) < 1e-8 * np.max(np.abs(ddtheta))


def test_the_rods_differ_from_codoureys_model_by_their_inertia_not_by_gravity():
    _, _, _, _, (th, dth, ddth) = motion("spiral")
    diff = physics.inverse_dynamics(ROBOT, th, dth, ddth, forearms="rods") - ROBOT.inverse_dynamics(th, dth, ddth)
    zero = np.zeros_like(th)
    gravity = physics.inverse_dynamics(ROBOT, th, zero, zero, forearms="rods") - ROBOT.inverse_dynamics(th, zero, zero)
    # along the spiral's time-optimal motion the rods need up to a fifth of tau_max more or less ...
    assert 0.15 * ROBOT.tau_max < np.max(np.abs(diff)) < 0.3 * ROBOT.tau_max
    # ... while holding the robot differs by less than 0.5 % of it
    assert np.max(np.abs(gravity)) < 0.005 * ROBOT.tau_max


# ---------------------------------------------------------------------- planning with the multibody model
def test_the_lumped_multibody_model_gives_codoureys_path_dynamics():
    path = examples.path2()
    s = np.linspace(0.0, path.length, 41)
    course = PathDynamics.on(ROBOT, path, s)
    engine = physics.path_dynamics(ROBOT, path, s, forearms="lumped")
    for a, b in zip(course.coefficients, engine.coefficients):
        assert np.max(np.abs(a - b)) < 1e-9


def test_a_plan_with_the_rods_model_is_toppras_with_the_same_model():
    pytest.importorskip("toppra")
    path = examples.path2()
    full = physics.MultibodyModel(ROBOT, "rods")
    plan = phase_plane(ROBOT, path, n=100, dynamics=full)
    total, _, _ = toppra_solver(full, path.joint_path(ROBOT))(100)
    assert abs(plan.total_time / total - 1) < 1e-3
    assert plan.total_time != pytest.approx(phase_plane(ROBOT, path, n=100).total_time, rel=1e-3)
    # the plan's torques are the rods model's: at the nodes within the limits
    assert np.max(np.abs(plan.tau)) <= ROBOT.tau_max * (1 + 1e-9)
    dense = evaluate_dense(ROBOT, path, plan, dynamics=full)
    assert dense["overshoot"] < 1.01


def test_time_optimal_with_the_rods_model_keeps_that_model_s_limits_between_the_nodes():
    """The timing's model is the one its peak torque is checked with: the rods' plan within 1.001 tau_max on the
    rods, and Codourey's model, which it was not planned with, sees another peak."""
    path = examples.path2()
    full = physics.MultibodyModel(ROBOT, "rods")
    plan = time_optimal(ROBOT, path, n=100, dynamics=full)
    assert plan.converged and plan.peak_torque_ratio <= 1.001
    dense = evaluate_dense(ROBOT, path, plan, per_interval=50, dynamics=full)
    assert dense["overshoot"] <= 1.001
    lumped = evaluate_dense(ROBOT, path, plan, per_interval=50)["overshoot"]
    assert abs(lumped - plan.peak_torque_ratio) > 0.01
    assert plan.total_time >= convex_topp(ROBOT, path, n=100, dynamics=full).total_time * (1 - 1e-9)


def test_a_model_without_inverse_dynamics_is_refused():
    with pytest.raises(TypeError, match="inverse_dynamics"):
        PathDynamics.on(ROBOT, examples.path2(), [0.0, 0.1], dynamics=object())


# ---------------------------------------------------------------------- simulations on the engine
def test_the_spiral_plan_on_the_lumped_plant_stays_on_the_path():
    _, plan, ref, _, _ = motion("spiral")
    weak = physics.Controller("pd-feedforward", kp=100.0, kd=2.0)
    run = physics.simulate(ROBOT, plan, weak, forearms="lumped")
    assert run.converged and isinstance(run, control.Tracking)
    assert np.max(run.info["plate_error"]) < 1e-4  # 0.1 mm
    assert np.max(run.info["closure"]) < 1e-6
    # without the motors' limit the engine and the course's own plant run the same motion
    free = physics.simulate(ROBOT, plan, weak, forearms="lumped", tau_max=1e6)
    course = control.track(ROBOT, ref, law="pd-feedforward", kp=100.0, kd=2.0, tau_max=1e6, dt=1e-4)
    assert np.max(np.abs(free.theta[-1] - course.theta[-1])) < 1e-6


def test_on_the_rods_plant_codoureys_plan_leaves_the_path_and_the_full_models_plan_does_not():
    path, plan, _, _, _ = motion("spiral")
    full = physics.MultibodyModel(ROBOT, "rods")
    codourey_run = physics.simulate(ROBOT, plan, physics.Controller("pd-feedforward", 100.0, 2.0), forearms="rods")
    full_plan = phase_plane(ROBOT, path, n=400, dynamics=full)
    full_run = physics.simulate(ROBOT, full_plan, physics.Controller("pd-feedforward", 100.0, 2.0, model=full))
    bad, good = np.max(codourey_run.info["plate_error"]), np.max(full_run.info["plate_error"])
    assert bad > 3e-3  # millimetres: what the hypothesis costs
    assert good < 0.1 * bad


def test_open_loop_and_the_controller_checks():
    with pytest.raises(ValueError, match="definite"):
        physics.Controller("computed-torque", kp=0.0)
    assert physics.Controller("pd-feedforward", kp=0.0, kd=0.0).kp == 0.0
    with pytest.raises(TypeError, match="controller"):
        physics.simulate(ROBOT, control.still_reference(np.zeros(3), 0.01), controller=3)
    with pytest.raises(ValueError, match="law"):
        physics.Controller("pid")
