"""Tests of deltacourse.dmoc: the discrete mechanics and its optimal control (thesis §5.3).

Textbook systems with closed-form answers first, then the Delta robot along a given path.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from deltacourse.dmoc import (
    DMOCSolution,
    del_residual,
    del_residuals,
    discrete_inverse_dynamics,
    discrete_lagrangian,
    discretize,
    end_residual,
    integrate_del,
    node_velocities,
    on_curve,
    solve_fixed_nodes,
    solve_on_path,
    solve_rest_to_rest,
    start_residual,
)
from deltacourse.dynamics import inverse_dynamics
from deltacourse.trajectory.dmoc_path import _delta_mechanics
from deltacourse.trajectory.dmoc_path import _solve_fixed as solve_path
from deltacourse.trajectory.dmoc_path import _solve_free as solve_along_path


# ---------------------------------------------------------------------------- systems
def double_integrator(m: float):
    return lambda q, v: 0.5 * m * v[0] ** 2


def oscillator(omega: float):
    return lambda q, v: 0.5 * v[0] ** 2 - 0.5 * omega**2 * q[0] ** 2


def pendulum(q, v):  # unit mass and length, q measured from the hanging position
    return 0.5 * v[0] ** 2 + 9.81 * ca.cos(q[0])


M1 = M2 = 1.0
L1 = L2 = 0.5


def two_link_arm(q, v):
    """Planar arm in a vertical plane, point masses at the ends of both links."""
    c1, s1 = ca.cos(q[0]), ca.sin(q[0])
    c12, s12 = ca.cos(q[0] + q[1]), ca.sin(q[0] + q[1])
    v1 = L1 * v[0] * ca.vertcat(c1, s1)
    v2 = v1 + L2 * (v[0] + v[1]) * ca.vertcat(c12, s12)
    kinetic = 0.5 * M1 * ca.dot(v1, v1) + 0.5 * M2 * ca.dot(v2, v2)
    potential = 9.81 * (-M1 * L1 * c1 - M2 * (L1 * c1 + L2 * c12))
    return kinetic - potential


# ---------------------------------------------------------------------------- the discretization
def test_discrete_lagrangian_is_the_midpoint_rule():
    lag = oscillator(2.0)
    sys = discretize(lag, 1)
    qa, qb, h = 0.3, 0.5, 0.1
    mid, vel = (qa + qb) / 2, (qb - qa) / h
    expected = h * (0.5 * vel**2 - 0.5 * 4.0 * mid**2)
    assert float(sys.Ld(qa, qb, h)) == pytest.approx(expected, rel=1e-14)
    assert float(discrete_lagrangian(lambda q, v: 0.5 * v**2 - 2.0 * q**2, qa, qb, h)) == pytest.approx(expected)
    eps = 1e-6  # the symbolic gradients against central differences
    d1 = (float(sys.Ld(qa + eps, qb, h)) - float(sys.Ld(qa - eps, qb, h))) / (2 * eps)
    d2 = (float(sys.Ld(qa, qb + eps, h)) - float(sys.Ld(qa, qb - eps, h))) / (2 * eps)
    assert float(sys.D1Ld(qa, qb, h)) == pytest.approx(d1, rel=1e-8)
    assert float(sys.D2Ld(qa, qb, h)) == pytest.approx(d2, rel=1e-8)


def test_del_equations_of_the_double_integrator_in_closed_form():
    m, h = 2.0, 0.1
    lag = double_integrator(m)
    rng = np.random.default_rng(1)
    qp, q, qn, ua, ub = rng.normal(size=5)
    r = del_residual(lag, [qp], [q], [qn], h, h, [ua], [ub])
    assert r[0] == pytest.approx(m * (2 * q - qp - qn) / h + h / 2 * (ua + ub), rel=1e-12)
    # boundary conditions (5.57), (5.58): momentum m (q1 - q0)/h - h u0/2 = 0 at rest, etc.
    assert start_residual(lag, [qp], [q], h, [ua])[0] == pytest.approx(-m * (q - qp) / h + h / 2 * ua)
    assert end_residual(lag, [qp], [q], h, [ub])[0] == pytest.approx(m * (q - qp) / h + h / 2 * ub)
    # a symbolic call returns a CasADi expression
    x = ca.SX.sym("x")
    assert isinstance(del_residual(lag, [0.0], x, [1.0], h, h, [0.0], [0.0]), ca.SX)


def test_non_scalar_or_bad_lagrangian_is_rejected():
    with pytest.raises(ValueError, match="scalar"):
        discretize(lambda q, v: ca.vertcat(v[0], v[0]), 1)
    with pytest.raises(ValueError, match="callable"):
        discretize("not a function", 1)
    with pytest.raises(ValueError, match="dof"):
        discretize(double_integrator(1.0), 0)


# ---------------------------------------------------------------------------- variational integrator
def _observed_order(errors, steps):
    return float(np.log(errors[0] / errors[1]) / np.log(steps[0] / steps[1]))


def test_integrate_del_is_second_order_for_the_harmonic_oscillator():
    omega, t_end = 2.0, 3.0
    errors, steps = [], [0.02, 0.01]
    for h in steps:
        n = int(round(t_end / h))
        q = integrate_del(oscillator(omega), [1.0], [np.cos(omega * h)], h, n)
        t = h * np.arange(n + 1)
        errors.append(np.max(np.abs(q[:, 0] - np.cos(omega * t))))
    assert 1.8 <= _observed_order(errors, steps) <= 2.2
    assert errors[1] < 1e-3


def test_integrate_del_is_second_order_with_forcing():
    # qddot + w^2 q = F cos(W t), q(0) = 1, qdot(0) = 0; u_k held constant on each interval
    w, big_w, f, t_end = 2.0, 3.0, 1.5, 3.0
    a = f / (w**2 - big_w**2)

    def exact(t):
        return (1 - a) * np.cos(w * t) + a * np.cos(big_w * t)

    errors, steps = [], [0.02, 0.01]
    for h in steps:
        n = int(round(t_end / h))
        u = f * np.cos(big_w * h * (np.arange(n) + 0.5))[:, None]
        q = integrate_del(oscillator(w), [1.0], [exact(h)], h, n, forces=u)
        errors.append(np.max(np.abs(q[:, 0] - exact(h * np.arange(n + 1)))))
    assert 1.8 <= _observed_order(errors, steps) <= 2.2


def test_node_velocities_from_the_legendre_transform():
    # double integrator with u = 1 from rest: q = t^2/2 exactly, velocities t at the nodes
    h, n = 0.1, 6
    t = h * np.arange(n + 1)
    q = (t**2 / 2)[:, None]
    v = node_velocities(double_integrator(1.0), q, np.ones((n, 1)), h)
    assert np.allclose(v[:, 0], t, atol=1e-12)


# ---------------------------------------------------------------------------- rest to rest, textbook optima
M, D, UMAX = 2.0, 0.5, 3.0
T_STAR = 2 * np.sqrt(M * D / UMAX)  # bang-bang minimum time


def test_min_time_double_integrator_even_n_is_exact():
    # midpoint DEL + constant controls integrate the double integrator exactly; with n even the
    # switch of the bang-bang optimum falls on a node, so the discrete optimum is T* itself
    sol = solve_rest_to_rest(double_integrator(M), [0.0], [D], 40, UMAX)
    assert isinstance(sol, DMOCSolution)
    assert sol.converged and sol.message == "Solve_Succeeded"
    assert abs(sol.total_time - T_STAR) / T_STAR < 1e-6
    assert np.allclose(sol.u[:20, 0], UMAX, rtol=1e-6) and np.allclose(sol.u[20:, 0], -UMAX, rtol=1e-6)
    assert np.allclose(sol.h, sol.h[0])  # equal steps
    assert sol.q.shape == (41, 1) and sol.u.shape == (40, 1) and sol.h.shape == (40,)
    assert sol.max_residual < 1e-10 and sol.cost == pytest.approx(sol.total_time)
    assert sol.iterations > 0 and sol.solve_time > 0 and sol.build_time > 0
    assert sol.t[-1] == pytest.approx(sol.total_time)


def test_min_time_double_integrator_odd_n_converges_with_order_two():
    # with n odd the switch lies inside an interval: measured error ~ 1/(2 n^2)
    errs = []
    for n in (21, 41):
        sol = solve_rest_to_rest(double_integrator(M), [0.0], [D], n, UMAX)
        assert sol.converged
        errs.append((sol.total_time - T_STAR) / T_STAR)
    assert errs[0] > errs[1] > 0
    assert 1.8 <= _observed_order(errs, [1 / 21, 1 / 41]) <= 2.2
    assert errs[1] < 1e-3


def test_min_effort_double_integrator():
    # continuous optimum: u linear in t, cost 12 m^2 d^2 / T^3; discrete (measured, exact):
    # cost * n^2 / (n^2 - 1), controls within O(1/n^2) of the linear law at the interval midpoints
    duration = 1.5
    j_star = 12 * M**2 * D**2 / duration**3
    errs_u = []
    for n in (10, 20):
        sol = solve_rest_to_rest(double_integrator(M), [0.0], [D], n, 100.0, objective="effort", duration=duration)
        assert sol.converged and sol.objective == "effort"
        rel = (sol.cost - j_star) / j_star
        assert rel == pytest.approx(1 / (n**2 - 1), rel=1e-6)
        assert np.allclose(sol.h, duration / n) and sol.total_time == pytest.approx(duration)
        tm = (np.arange(n) + 0.5) * duration / n
        u_star = 6 * M * D / duration**2 * (1 - 2 * tm / duration)
        errs_u.append(np.max(np.abs(sol.u[:, 0] - u_star)))
    assert 1.8 <= _observed_order(errs_u, [1 / 10, 1 / 20]) <= 2.2


def test_two_link_arm_min_time():
    umax = np.array([20.0, 10.0])
    sol = solve_rest_to_rest(two_link_arm, [0.0, 0.0], [1.0, 0.5], 20, umax)
    assert sol.converged
    assert np.all(np.abs(sol.u) <= umax + 1e-9)
    assert np.max(np.abs(del_residuals(two_link_arm, sol.q, sol.u, sol.h))) <= 1e-8
    assert np.allclose(sol.q[0], [0.0, 0.0]) and np.allclose(sol.q[-1], [1.0, 0.5])
    saturated = np.any(np.abs(sol.u) >= umax * (1 - 1e-6), axis=1)
    assert saturated.mean() >= 0.8  # bang-bang: some joint at its limit in most intervals
    assert 0.40 < sol.total_time < 0.50  # measured 0.4482 s (n = 20)
    # free per-interval steps can only do better (measured 0.4444 s)
    free = solve_rest_to_rest(two_link_arm, [0.0, 0.0], [1.0, 0.5], 20, umax, equal_steps=False)
    assert free.converged and free.total_time <= sol.total_time + 1e-9
    assert free.max_residual <= 1e-8


def test_two_link_arm_min_effort_and_node_bounds():
    umax = np.array([20.0, 10.0])
    q_hi = np.array([1.2, 0.55])
    sol = solve_rest_to_rest(
        two_link_arm, [0.0, 0.0], [1.0, 0.5], 16, umax, objective="effort", duration=1.0, q_bounds=(-1.0, q_hi)
    )
    assert sol.converged
    assert sol.max_residual <= 1e-8
    assert np.all(sol.q[1:-1] <= q_hi + 1e-8)
    assert np.all(np.abs(sol.u) <= umax + 1e-9)
    assert sol.cost == pytest.approx(float(np.sum(sol.h * np.sum(sol.u**2, axis=1))))


def test_warm_start_from_a_solution():
    sol = solve_rest_to_rest(two_link_arm, [0.0, 0.0], [1.0, 0.5], 12, [20.0, 10.0])
    again = solve_rest_to_rest(two_link_arm, [0.0, 0.0], [1.0, 0.5], 12, [20.0, 10.0], initial_guess=sol)
    assert again.converged
    assert again.total_time == pytest.approx(sol.total_time, rel=1e-7)
    assert again.iterations <= sol.iterations


def test_iteration_limit_reports_failure_without_raising():
    sol = solve_rest_to_rest(pendulum, [0.0], [1.0], 10, 12.0, ipopt_options={"max_iter": 2})
    assert sol.converged is False
    assert sol.message == "Maximum_Iterations_Exceeded"
    assert sol.iterations == 2


def test_impossible_problem_reports_failure():
    # holding the pendulum horizontal needs 9.81 N m; 1 N m cannot, and 0.2 s is far too short to swing
    sol = solve_rest_to_rest(pendulum, [np.pi / 2], [np.pi / 2], 10, 1.0, objective="effort", duration=0.2)
    assert sol.converged is False
    assert sol.message and sol.message != "Solve_Succeeded"


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(q0=[0.0], qf=[np.nan]), "non-finite"),
        (dict(q0=[0.0], qf=[1.0, 2.0]), "shape"),
        (dict(n=1), "n must"),
        (dict(n=2.5), "n must"),
        (dict(u_max=0.0), "u_max"),
        (dict(u_max=-1.0), "u_max"),
        (dict(u_max=[1.0, 2.0]), "u_max"),
        (dict(u_max=np.inf), "u_max"),
        (dict(objective="energy"), "objective"),
        (dict(objective="effort"), "duration"),
        (dict(objective="effort", duration=-1.0), "duration"),
        (dict(duration=1.0), "duration"),
        (dict(qf=[0.0]), "coincide"),
        (dict(h_bounds=(0.1, 0.01)), "h_bounds"),
        (dict(q_bounds=(1.0, 0.0)), "q_bounds"),
        (dict(initial_guess={"q": np.zeros((3, 1))}), "initial_guess"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = dict(lagrangian=double_integrator(1.0), q0=[0.0], qf=[1.0], n=6, u_max=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        solve_rest_to_rest(**args)


def test_fixed_nodes_double_integrator_and_non_quadratic_lagrangian():
    q = np.linspace(0.0, 1.0, 11)[:, None]
    for controls in ("interval", "node"):
        sol = solve_fixed_nodes(double_integrator(1.0), q, 1.0, np.full(10, 0.2), controls=controls)
        assert sol.converged and sol.controls == controls
        assert sol.total_time == pytest.approx(2.0, rel=1e-6)

    # a Lagrangian that is not quadratic in the velocity takes the full symbolic route
    def relativistic(q, v):
        return -ca.sqrt(1 - v[0] ** 2)

    sys = discretize(relativistic, 1)
    assert on_curve._step_coefficients(sys, q * 0.1, np.full(10, 0.5)) is None
    sol = solve_fixed_nodes(sys, q * 0.1, 1.0, np.full(10, 0.5))
    assert sol.converged and sol.max_residual < 1e-8


# ---------------------------------------------------------------------------- the Delta robot
class LinePath:
    """A straight Cartesian segment in joint space, with analytic f' and f'' (built for the tests)."""

    def __init__(self, robot, a, b):
        self.robot = robot
        self.a, self.b = np.asarray(a, float), np.asarray(b, float)
        self.length = float(np.linalg.norm(self.b - self.a))
        self.e = (self.b - self.a) / self.length

    def q(self, s):
        return self.robot.ik(self.a + np.outer(s, self.e))

    def dq(self, s):
        th = self.q(s)
        rhs = np.broadcast_to(self.e, th.shape)[..., None]
        return np.linalg.solve(self.robot.jacobian(th), rhs)[..., 0]

    def ddq(self, s):  # 0 = c'' = J f'' + Jdot f'
        th, d = self.q(s), self.dq(s)
        ks = self.robot.kinematics_state(th, d)
        return -np.linalg.solve(ks["J"], ks["Jdot_thetadot"][..., None])[..., 0]


@pytest.fixture(scope="module")
def line(robot):
    """The 0.1 m segment from (-0.05, 0, -0.40) to (0.05, 0, -0.40) as a ``LinePath``."""
    return LinePath(robot, [-0.05, 0.0, -0.40], [0.05, 0.0, -0.40])


def test_line_path_derivatives(line):
    s, eps = np.linspace(0.01, 0.09, 5), 1e-6
    assert np.allclose((line.q(s + eps) - line.q(s - eps)) / (2 * eps), line.dq(s), atol=1e-8)
    assert np.allclose((line.dq(s + eps) - line.dq(s - eps)) / (2 * eps), line.ddq(s), atol=1e-7)


@pytest.mark.parametrize("controls", ["interval", "node"])
def test_solve_path_on_a_straight_segment(controls, robot, line):
    n = 30
    s = np.linspace(0.0, line.length, n + 1)
    sol = solve_path(robot, line, s, controls=controls)
    assert sol.converged, sol.message
    assert np.allclose(sol.q, line.q(s))
    assert sol.u.shape == ((n, 3) if controls == "interval" else (n + 1, 3))
    assert np.all(np.abs(sol.u) <= robot.tau_max + 1e-6)
    assert np.all(sol.h > 0)
    sys = _delta_mechanics(robot)
    assert np.max(np.abs(del_residuals(sys, sol.q, sol.u, sol.h))) <= 1e-8
    # 0.1 m in a few hundredths of a second (measured: 0.0356 s, node 0.0356 s)
    assert 0.02 < sol.total_time < 0.06
    saturated = np.any(np.abs(sol.u) >= robot.tau_max * (1 - 1e-6), axis=1)
    assert saturated.mean() >= 0.8


def test_node_controls_are_not_slower_along_a_path(robot):
    # interval controls pick up an alternating mode that wastes torque (see solve_fixed_nodes)
    line = LinePath(robot, [0.02, 0.01, -0.40], [0.03, 0.02, -0.41])
    s = np.linspace(0.0, line.length, 26)
    t_int = solve_path(robot, line, s).total_time
    t_node = solve_path(robot, line, s, controls="node").total_time
    assert t_node <= t_int  # measured 0.01561 s against 0.01816 s (n = 25)


def test_solve_path_with_cartesian_path_and_h_guess(robot, line):
    paths = pytest.importorskip("deltacourse.paths")
    path = paths.CartesianPath.from_waypoints([[-0.05, 0.0, -0.40], [0.05, 0.0, -0.40]])
    jp = path.joint_path(robot)
    s = np.linspace(0.0, path.length, 31)
    ref = solve_path(robot, line, s)
    sol = solve_path(robot, jp, s, h_guess=ref.h * 1.3)
    assert sol.converged
    assert sol.total_time == pytest.approx(ref.total_time, rel=1e-6)


def test_solve_path_infeasible_torque_limit(robot, line):
    s = np.linspace(0.0, line.length, 11)
    sol = solve_path(robot, line, s, tau_max=0.5)  # too weak to hold the plate against gravity
    assert sol.converged is False and sol.message != "Solve_Succeeded"


@pytest.mark.parametrize(
    "s_nodes, kwargs, match",
    [
        (np.linspace(0, 0.1, 3), {}, "at least 4"),
        (np.array([0.0, 0.02, 0.01, 0.1]), {}, "increasing"),
        (np.array([0.0, 0.02, np.nan, 0.1]), {}, "non-finite"),
        (np.linspace(0, 0.1, 11), {"tau_max": 0.0}, "tau_max"),
        (np.linspace(0, 0.1, 11), {"h_guess": np.ones(3)}, "h_guess"),
        (np.linspace(0, 0.1, 11), {"controls": "edges"}, "controls"),
    ],
)
def test_solve_path_bad_input(s_nodes, kwargs, match, robot, line):
    with pytest.raises(ValueError, match=match):
        solve_path(robot, line, s_nodes, **kwargs)


def test_solve_path_rejects_a_path_without_derivatives(robot, line):
    class NoDerivatives:
        def q(self, s):
            return line.q(s)

    with pytest.raises(ValueError, match="dq"):
        solve_path(robot, NoDerivatives(), np.linspace(0, 0.1, 11))


# a slow, smooth rest-to-rest motion of the Delta in joint space (quintic time law)
TH_A, TH_B, T_MOVE = np.array([0.1, 0.4, 0.25]), np.array([0.5, 0.2, 0.6]), 0.5


def _quintic(t):
    x = t / T_MOVE
    sig = 10 * x**3 - 15 * x**4 + 6 * x**5
    dsig = (30 * x**2 - 60 * x**3 + 30 * x**4) / T_MOVE
    ddsig = (60 * x - 180 * x**2 + 120 * x**3) / T_MOVE**2
    d = TH_B - TH_A
    return TH_A + np.outer(sig, d), np.outer(dsig, d), np.outer(ddsig, d)


def test_delta_del_residual_of_a_smooth_motion_is_second_order(robot):
    # insert the continuous inverse-dynamics torques: (residual at node k) / h = O(h^2)
    sys = _delta_mechanics(robot)
    errs, steps = [], []
    for n in (40, 80):
        h = T_MOVE / n
        t = np.linspace(0.0, T_MOVE, n + 1)
        q, dq, ddq = _quintic(t)
        tau = inverse_dynamics(robot, q, dq, ddq)
        r = del_residuals(sys, q, tau, h)  # node torques: r_k = DEL + h tau(t_k)
        errs.append(np.max(np.abs(r[1:-1])) / h)
        steps.append(h)
    assert 1.7 <= _observed_order(errs, steps) <= 2.3  # measured 1.91
    assert errs[1] < 1e-3  # N m


def test_delta_discrete_torques_converge_to_the_inverse_dynamics(robot):
    sys = _delta_mechanics(robot)
    e_node, e_avg, e_int, steps = [], [], [], []
    for n in (40, 80):
        h = T_MOVE / n
        t = np.linspace(0.0, T_MOVE, n + 1)
        q, dq, ddq = _quintic(t)
        tau_nodes = inverse_dynamics(robot, q, dq, ddq)
        tm = (t[:-1] + t[1:]) / 2
        tau_mid = inverse_dynamics(robot, *_quintic(tm))
        u_node = discrete_inverse_dynamics(sys, q, h, controls="node")
        u_int = discrete_inverse_dynamics(sys, q, h)
        e_node.append(np.max(np.abs(u_node[1:-1] - tau_nodes[1:-1])))
        e_avg.append(np.max(np.abs((u_int[:-1] + u_int[1:]) / 2 - tau_nodes[1:-1])))
        e_int.append(np.max(np.abs(u_int - tau_mid)))
        steps.append(h)
    # node controls and node averages of interval controls: order 2 (measured 1.91 and 1.91)
    assert 1.7 <= _observed_order(e_node, steps) <= 2.3
    assert 1.7 <= _observed_order(e_avg, steps) <= 2.3
    # the interval controls themselves carry an alternating error of first order (measured 1.03)
    assert 0.8 <= _observed_order(e_int, steps) <= 1.2
    assert e_int[1] < 0.01


def test_step_coefficients_are_exact_for_the_delta(robot, line):
    # the fast fixed-node constraints equal the full symbolic ones
    sys = _delta_mechanics(robot)
    s = np.linspace(0.0, line.length, 9)
    q = line.q(s)
    hg = np.full(8, 0.004)
    coef = on_curve._step_coefficients(sys, q, hg)
    assert coef is not None
    rng = np.random.default_rng(0)
    h = hg * rng.uniform(0.2, 5.0, size=8)
    u = rng.uniform(-30, 30, size=(8, 3))
    fast = np.array(on_curve._residual_matrix_fixed(sys, q, coef, ca.DM(u.T), ca.DM(h).T)).T
    assert np.allclose(fast, del_residuals(sys, q, u, h), rtol=1e-10, atol=1e-12)


def test_spiral_of_the_course_takes_about_a_fifth_of_a_second(robot, spiral_joint):
    s = np.linspace(0.0, spiral_joint.length, 51)
    sol = solve_path(robot, spiral_joint, s, controls="node")
    assert sol.converged
    assert 0.16 < sol.total_time < 0.21  # measured 0.1819 s; phase-plane 0.1934 s at N = 50


# ---------------------------------------------------------------------------- nodes free on a path
def _on_line(s):
    return np.asarray(s, dtype=float)[:, None]


@pytest.mark.parametrize("n", [4, 8])
def test_solve_on_path_moves_the_nodes_to_the_bang_bang_motion(n):
    # double integrator along q = s from equally spaced nodes: the nodes of the exact optimum are at
    # t^2/2 and 1 - (2 - t)^2/2, far outside the first windows for n = 8 (the windows must move); for n = 4
    # the nodes next to the ends move half their gap towards the end, inside their windows (one round)
    sol = solve_on_path(double_integrator(1.0), _on_line, np.linspace(0.0, 1.0, n + 1), 1.0, 0.3)
    assert sol.converged, sol.message
    assert sol.total_time == pytest.approx(2.0, rel=1e-8)
    t = sol.t
    exact = np.where(t <= 1.0, t**2 / 2, 1.0 - (2.0 - t) ** 2 / 2)
    assert np.allclose(sol.s, exact, atol=1e-8)
    assert np.allclose(sol.u[:, 0], np.where(np.arange(n) < n // 2, 1.0, -1.0), atol=1e-6)
    assert np.allclose(sol.h, sol.h[0])  # one common step
    # n = 8: node 1 must move 3/4 of its gap towards the start, more than its window reaches
    assert (sol.rounds >= 2) if n == 8 else (sol.rounds == 1)
    assert sol.max_residual <= 1e-10


def test_solve_on_path_nodes_lie_on_a_curved_path():
    # two unit masses on the parabola q2 = q1^2 / 2 (a bead on a wire, no gravity)
    curve = lambda s: np.c_[s, 0.5 * np.asarray(s) ** 2]  # noqa: E731
    sol = solve_on_path(lambda q, v: 0.5 * (v[0] ** 2 + v[1] ** 2), curve, np.linspace(0, 1, 21), [1.0, 1.0], 0.1)
    assert sol.converged, sol.message
    assert np.all(np.diff(sol.s) > 0)
    assert np.allclose(sol.q, curve(sol.s))
    assert sol.max_residual <= 1e-9
    # at least one control saturated on (nearly) every interval: bang-bang along the curve
    assert np.mean(np.any(np.abs(sol.u) >= 1 - 1e-6, axis=1)) >= 0.9
    # not faster than the straight-line motion of one mass under both unit forces (a lower bound):
    # the component along the wire is at most sqrt(2), distance >= 1 -> T >= 2 / 2^(1/4)
    assert sol.total_time >= 2.0 / 2**0.25


def test_solve_on_path_free_steps_are_not_slower():
    equal = solve_on_path(double_integrator(1.0), _on_line, np.linspace(0.0, 1.0, 10), 1.0, 0.3)
    free = solve_on_path(double_integrator(1.0), _on_line, np.linspace(0.0, 1.0, 10), 1.0, 0.3, equal_steps=False)
    assert equal.converged and free.converged
    # n = 9 is odd: equal steps cannot switch at the middle (measured 2.0125 s); free steps can
    # (2 s; the optimum is degenerate, IPOPT stops within 2e-6 of it)
    assert 2.0 - 1e-9 <= free.total_time <= 2.0 + 1e-5
    assert equal.total_time > 2.005


@pytest.mark.parametrize(
    "args, kwargs, match",
    [
        ((_on_line, [0.0, 1.0], 1.0, 0.3), {}, "at least 3"),
        ((_on_line, [0.0, 0.6, 0.5, 1.0], 1.0, 0.3), {}, "increasing"),
        (("line", [0.0, 0.5, 1.0], 1.0, 0.3), {}, "callable"),
        ((_on_line, [0.0, 0.5, 1.0], 1.0, -0.3), {}, "h_guess"),
        ((_on_line, [0.0, 0.5, 1.0], 1.0, 0.3), {"max_rounds": 0}, "max_rounds"),
        ((_on_line, [0.0, 0.5, 1.0], 1.0, 0.3), {"u_guess": np.zeros((3, 1))}, "u_guess"),
    ],
)
def test_solve_on_path_bad_input(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        solve_on_path(double_integrator(1.0), *args, **kwargs)


def test_solve_along_path_on_a_straight_segment(robot, line):
    n = 30
    sol = solve_along_path(robot, line, n)
    assert sol.converged, sol.message
    assert sol.s[0] == 0.0 and sol.s[-1] == pytest.approx(line.length) and np.all(np.diff(sol.s) > 0)
    assert np.allclose(sol.q, line.q(sol.s))
    assert np.all(np.abs(sol.u) <= robot.tau_max * (1 + 1e-9))
    assert sol.max_residual <= 1e-8
    fixed = solve_path(robot, line, np.linspace(0.0, line.length, n + 1))
    # the fixed nodes' interval torques alternate; free nodes do not: faster (measured 3.46 vs 3.56 ms)
    assert sol.total_time < fixed.total_time
    assert np.mean(np.any(np.abs(sol.u) >= robot.tau_max * (1 - 1e-6), axis=1)) >= 0.9


def test_solve_along_path_bad_input(robot, line):
    with pytest.raises(ValueError, match="n must be"):
        solve_along_path(robot, line, 2)
    with pytest.raises(ValueError, match="timing"):
        solve_along_path(robot, line, 10, timing=([0.0, 0.1], [0.0, 0.5 * line.length]))
    timing = ([0.0, 0.05, 0.1], [0.0, 0.5 * line.length, line.length])
    with pytest.raises(ValueError, match="torques need the timing"):
        solve_along_path(robot, line, 10, torques=np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"torques must be finite with shape \(3, 3\)"):
        solve_along_path(robot, line, 10, timing=timing, torques=np.zeros((2, 3)))


def test_window_interpolants_shrink_across_a_knot():
    # a C² curve with a jump in its third derivative at s = 0.5: polynomials cannot match it across
    # the knot, so the window there shrinks towards its node; the others keep their size
    curve = lambda s: np.c_[np.asarray(s), np.maximum(np.asarray(s) - 0.5, 0.0) ** 3]  # noqa: E731
    s = np.array([0.25, 0.49, 0.75])
    lo, hi = s - 0.2, s + 0.2
    coef, degree, lo2, hi2 = on_curve._window_interpolants(curve, s, lo, hi, 1e-10)
    assert np.all((lo2 <= s) & (s <= hi2))
    assert np.allclose([lo2[0], hi2[0], lo2[2], hi2[2]], [lo[0], hi[0], lo[2], hi[2]])
    assert hi2[1] <= 0.5 + 1e-12  # the middle window no longer reaches across the knot
    x = np.linspace(-1, 1, 101)
    for k in range(3):
        mid, half = (lo2[k] + hi2[k]) / 2, (hi2[k] - lo2[k]) / 2
        fit = np.polynomial.chebyshev.chebval(x, coef[k]).T
        assert np.max(np.abs(fit - curve(mid + half * x))) <= 1e-10


def test_solve_on_path_reuses_its_program_for_the_same_size():
    # two masses on another wire with other limits: the program built for the first problem serves the
    # second (only cache hits, nothing built), and it gives what a freshly built program gives
    masses = discretize(lambda q, v: 0.5 * (v[0] ** 2 + v[1] ** 2), 2)

    def wire(a):
        return lambda s: np.c_[s, a * np.asarray(s) ** 2]

    nodes = np.linspace(0.0, 1.0, 21)
    programs = on_curve._window_program
    first = solve_on_path(masses, wire(0.5), nodes, [1.0, 1.0], 0.1)
    before = programs.cache_info()
    second = solve_on_path(masses, wire(1.0), nodes, [0.7, 1.3], 0.1)
    after = programs.cache_info()
    assert after.misses == before.misses and after.hits == before.hits + second.rounds
    programs.cache_clear()
    fresh = solve_on_path(masses, wire(1.0), nodes, [0.7, 1.3], 0.1)
    assert programs.cache_info().misses == 1 and programs.cache_info().hits == fresh.rounds - 1
    assert first.converged and second.converged and fresh.converged
    assert abs(second.total_time / first.total_time - 1) > 0.01  # another problem indeed
    assert second.total_time == pytest.approx(fresh.total_time, rel=1e-9)
    for a, b in ((second.s, fresh.s), (second.h, fresh.h), (second.u, fresh.u)):
        assert np.allclose(a, b, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("n, equal_steps", [(13, True), (10, False), (4, True)])
def test_window_program_constraints_and_jacobian(n, equal_steps):
    # the program of a round evaluates the intervals in chunks of ten and the rest one by one, and hands
    # IPOPT a Jacobian assembled from each interval's symbolic derivatives: its constraints must be the DEL
    # residuals at the nodes of the interpolants, its Jacobian CasADi's own differentiation of them
    arm = discretize(two_link_arm, 2)
    degree = on_curve._WINDOW_DEGREE
    solver = on_curve._window_program(arm, n, degree, equal_steps, ()).solver
    rng = np.random.default_rng(n)
    coef = rng.normal(0.0, 0.2, (n + 1, degree + 1, 2)) / (1.0 + np.arange(degree + 1))[None, :, None] ** 2
    x = np.concatenate([[0.0], rng.uniform(-0.9, 0.9, n - 1), [0.0]])
    coef[[0, -1], 1:] = 0.0  # the fixed ends: constant interpolants
    u_max, h_ref = np.array([3.0, 2.0]), 0.05
    u = rng.uniform(-1.0, 1.0, (2, n))
    h = rng.uniform(0.8, 1.2, 1 if equal_steps else n)
    z = on_curve._window_variables(n, 2, equal_steps).pack({"x": x[1:-1], "u": u, "h": h})
    p = on_curve._window_parameters(n, 2, degree).pack(
        {"coef": np.concatenate(list(coef), axis=1), "u_max": u_max, "h_ref": h_ref, "t_guess": 1.0}
    )
    g = np.array(solver.get_function("nlp_g")(z, p)).ravel()
    q = np.array([np.polynomial.chebyshev.chebval(x[k], coef[k]) for k in range(n + 1)])
    steps = h_ref * np.broadcast_to(h, (n,))
    residuals = del_residuals(arm, q, (u * u_max[:, None]).T, steps) / (h_ref * u_max)
    assert np.allclose(g, residuals.ravel(), rtol=1e-12, atol=1e-12 * np.abs(residuals).max())
    g2, jac = solver.get_function("nlp_jac_g")(z, p)
    reference = solver.get_function("nlp_g").jacobian()(z, p, g2)[0]
    assert np.allclose(np.array(g2).ravel(), g, rtol=1e-13, atol=1e-13)
    jac, reference = np.array(ca.densify(jac)), np.array(ca.densify(reference))
    assert np.abs(reference).max() > 1.0
    assert np.allclose(jac, reference, rtol=1e-10, atol=1e-10 * np.abs(reference).max())
