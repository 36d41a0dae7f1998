"""Feedback along a plan (deltacourse.control): closed forms of the error, model errors, saturation."""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

import deltacourse as dc
from deltacourse import control as ctl
from deltacourse import examples
from deltacourse.paths import CartesianPath
from deltacourse.trajectory import phase_plane

ROBOT = dc.DeltaRobot()


@cache
def _plan(name: str, margin: float, n: int = 100):
    path = examples.spiral_path() if name == "spiral" else examples.path2()
    traj = phase_plane(ROBOT, path, n=n, tau_max=margin * ROBOT.tau_max)
    return path, traj, ctl.plan_reference(ROBOT, path, traj)


def test_reference_is_the_plan_between_its_nodes():
    """theta_ref(t) = f(s(t)) with constant sddot: its velocity and acceleration are its derivatives."""
    path, traj, ref = _plan("helix", 0.8)
    th, dth, _ = ref.evaluate(traj.t)
    assert np.allclose(th, traj.theta, atol=1e-12) and np.allclose(dth, traj.dtheta, atol=1e-9)
    k = 37  # inside one interval everything is smooth: central differences of the reference
    t = np.linspace(traj.t[k], traj.t[k + 1], 11)[1:-1]
    h = 1e-6
    (_, da, dda), (p, dp, _), (m, dm, _) = ref.evaluate(t), ref.evaluate(t + h), ref.evaluate(t - h)
    assert np.allclose((p - m) / (2 * h), da, rtol=1e-6, atol=1e-6)
    assert np.allclose((dp - dm) / (2 * h), dda, rtol=1e-5, atol=1e-3)
    # the torques of the exact inverse dynamics along the reference are the plan's at the nodes
    th, dth, ddth = ref.evaluate(traj.t[:-1])
    assert np.allclose(ROBOT.inverse_dynamics(th, dth, ddth), traj.tau[:-1], atol=1e-8)


def test_exact_model_on_a_plan_with_margin_tracks_within_1e_3_rad_and_never_saturates():
    _, _, ref = _plan("spiral", 0.8)
    run = ctl.track(ROBOT, ref)
    assert run.converged and run.law == "computed-torque"
    assert run.max_error < 1e-6  # the issue asks for 1e-3 rad; the exact model leaves only the RK4 error
    assert run.saturation == 0.0
    assert np.all(np.abs(run.tau) < 0.9 * ROBOT.tau_max)


def test_a_trajectory_is_followed_along_the_path_it_timed():
    """track(robot, trajectory) is track(robot, plan_reference(robot, path, trajectory)), for every method."""
    path, traj, ref = _plan("helix", 0.8, n=60)
    direct, via = ctl.track(ROBOT, traj), ctl.track(ROBOT, ref)
    assert np.array_equal(direct.theta, via.theta) and np.array_equal(direct.t, via.t)
    other = dc.trajectory.dp_path(ROBOT, path, n_s=40, n_v=60, tau_max=0.8 * ROBOT.tau_max)
    assert other.path is not None and ctl.track(ROBOT, other).max_error < 1e-6
    with pytest.raises(ValueError, match="does not know its path"):
        ctl.track(ROBOT, dataclasses.replace(traj, path=None))


def test_computed_torque_error_follows_the_linear_error_equation_while_moving():
    """eddot + 2 zeta w edot + w² e = 0 along a moving plan, from an initial error (closed form)."""
    _, _, ref = _plan("helix", 0.8)
    e0 = np.array([0.01, -0.005, 0.002])
    w, zeta = 30.0, 0.5
    kp, kd = ctl.gains(w, zeta)
    run = ctl.track(ROBOT, ref, kp=kp, kd=kd, theta0=ref.evaluate([0.0])[0][0] + e0)
    wd = w * np.sqrt(1 - zeta**2)
    t = run.t[:, None]
    exact = e0 * np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta * w / wd * np.sin(wd * t))
    assert run.saturation == 0.0
    assert np.max(np.abs(run.error - exact)) < 1e-8


def test_model_error_on_a_time_optimal_plan_saturates_and_a_margin_recovers_it():
    heavy = ctl.with_mass_error(ROBOT, 0.1)
    light = ctl.with_mass_error(ROBOT, -0.1)
    _, _, full = _plan("spiral", 1.0)
    _, _, margin = _plan("spiral", 0.9)
    exact = ctl.track(ROBOT, full)
    over = ctl.track(ROBOT, full, model=heavy)
    under = ctl.track(ROBOT, full, model=light)
    eased = ctl.track(ROBOT, margin, model=heavy)
    assert exact.saturation > 0.0  # a time-optimal plan touches the limits even with the exact model
    assert over.saturation > 0.5 and over.max_error > 0.3
    assert under.max_error > 10 * exact.max_error
    assert eased.saturation < 0.05
    assert eased.max_error < 0.2 * over.max_error


def test_halving_the_step_changes_nothing_that_matters():
    _, _, ref = _plan("helix", 1.0, n=60)
    heavy = ctl.with_mass_error(ROBOT, 0.1)
    a = ctl.track(ROBOT, ref, model=heavy, dt=5e-4)
    b = ctl.track(ROBOT, ref, model=heavy, dt=1.25e-4)
    assert abs(a.max_error - b.max_error) < 1e-3 * b.max_error
    assert abs(a.saturation - b.saturation) < 0.01


def test_pd_with_gravity_compensation_brings_a_still_reference_to_rest():
    theta = ROBOT.ik([0.03, -0.02, -0.42])
    e0 = np.array([0.02, -0.01, 0.015])
    run = ctl.track(ROBOT, ctl.still_reference(theta, 0.6), law="pd-gravity", kp=200.0, kd=4.0, theta0=theta + e0)
    assert run.converged and run.saturation == 0.0
    assert np.max(np.abs(run.error[-1])) < 1e-6 * np.max(np.abs(e0)) + 1e-9
    assert np.max(np.abs(run.dtheta[-1])) < 1e-5
    # the energy T + e^T Kp e / 2 never grows (a Lyapunov function of PD + gravity)
    kin, _ = ROBOT.energies(run.theta, run.dtheta)
    lyap = kin + 0.5 * 200.0 * np.sum(run.error**2, axis=1)
    assert np.all(np.diff(lyap) <= 1e-9)
    # without gravity compensation the same gains leave a steady error G / Kp
    sag = ctl.track(ROBOT, ctl.still_reference(theta, 0.6), law="pd-gravity", kp=200.0, kd=4.0,
                    model=dc.DeltaRobot(g=1e-12), theta0=theta)  # fmt: skip
    assert np.max(np.abs(sag.error[-1])) > 1e-3


def test_gains_and_saturation_share():
    assert ctl.gains(10.0, 0.7) == pytest.approx((100.0, 14.0))
    t = np.array([0.0, 0.1, 0.4, 1.0])
    tau = np.array([[0.0, 0, 0], [0, 40.0, 0], [0, 0, -10.0], [99.0, 0, 0]])
    assert ctl.saturation_share(t, tau, 35.2) == pytest.approx(0.3)
    assert ctl.saturation_share(t, tau, [35.2, 50.0, 35.2]) == 0.0


def test_bad_input_raises():
    _, traj, ref = _plan("helix", 0.8)
    with pytest.raises(ValueError, match="law must be one of"):
        ctl.track(ROBOT, ref, law="pid")
    with pytest.raises(ValueError, match="kp must be symmetric positive definite"):
        ctl.track(ROBOT, ref, kp=-1.0)
    with pytest.raises(ValueError, match="kd must be a number, three numbers or a 3 x 3 matrix"):
        ctl.track(ROBOT, ref, kd=[1.0, 2.0])
    with pytest.raises(ValueError, match="dt must be a positive"):
        ctl.track(ROBOT, ref, dt=0.0)
    with pytest.raises(ValueError, match="theta0 contains non-finite values"):
        ctl.track(ROBOT, ref, theta0=[0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="tau_max must be positive"):
        ctl.track(ROBOT, ref, tau_max=0.0)
    with pytest.raises(TypeError, match="reference must be a Reference or a Trajectory"):
        ctl.track(ROBOT, traj.theta)
    other = CartesianPath.from_waypoints([[-0.05, 0, -0.40], [0.05, 0.02, -0.38]])
    with pytest.raises(ValueError, match="the path is"):
        ctl.plan_reference(ROBOT, other, traj)
    with pytest.raises(ValueError, match="duration must be a positive"):
        ctl.still_reference([0.1, 0.2, 0.3], -1.0)
    with pytest.raises(ValueError, match=r"error \(a share of the masses\) must be a finite number > -1"):
        ctl.with_mass_error(ROBOT, -1.0)
    with pytest.raises(ValueError, match="omega_n must be a positive"):
        ctl.gains(0.0)
