"""The time-optimal timing whose torques hold between the nodes (trajectory.time_optimal), and every
Trajectory's statement of its largest torque there (Trajectory.peak_torque_ratio).

The references are independent of the program: the torques along the returned motion recomputed at 50
points per interval with the Lagrangian model (CasADi's derivatives of T - V, not the virtual-work
model the path dynamics use), the convex program with the limits at the nodes only on the same grid,
and the phase-plane sweep on a fine grid (n = 4000) as the continuous optimum.
"""

from __future__ import annotations

import numpy as np
import pytest

from deltacourse import DeltaRobot
from deltacourse.trajectory import (
    Trajectory,
    convex_topp,
    dmoc,
    dp_path,
    evaluate_dense,
    phase_plane,
    time_optimal,
)
from deltacourse.trajectory.result import peak_points_per_interval

#: the acceptance of the course: within (1 + 1e-3) tau_max at 50 points per interval
PER_INTERVAL, TOL = 50, 1e-3


def lagrangian_torques(robot, jp, traj, per_interval: int = PER_INTERVAL) -> np.ndarray:
    """The torques of the motion with each interval's constant sddot at ``per_interval + 1`` points of every
    interval (both ends with that interval's acceleration), from the Euler-Lagrange equations: (N, 3)."""
    s, b = traj.s, traj.sdot**2
    ds = np.diff(s)
    a = np.diff(b) / (2 * ds)
    w = np.tile(np.linspace(0.0, 1.0, per_interval + 1), len(ds))
    k = np.repeat(np.arange(len(ds)), per_interval + 1)
    q, dq, ddq = jp.derivatives(s[k] + w * ds[k])
    bw = (1 - w) * b[k] + w * b[k + 1]
    return robot.inverse_dynamics_lagrangian(q, dq * np.sqrt(bw)[:, None], ddq * bw[:, None] + dq * a[k, None])


@pytest.fixture(scope="module")
def continuous(spiral_joint, helix_joint, smooth_random_paths):
    """The paths, by name, with the phase plane at n = 4000: the continuous optimum that the tests compare with."""
    paths = {"spiral": spiral_joint, "helix": helix_joint}
    paths.update({f"random {i}": jp for i, jp in enumerate(smooth_random_paths)})
    return {name: (jp, phase_plane(jp.robot, jp, n=4000).total_time) for name, jp in paths.items()}


@pytest.fixture(scope="module")
def timings(continuous, robot):
    """time_optimal and convex_topp at n = 200 and 1000 on every path: {(name, n): (time_optimal, convex_topp)}."""
    return {
        (name, n): (time_optimal(robot, jp, n=n), convex_topp(robot, jp, n=n))
        for name, (jp, _) in continuous.items()
        for n in (200, 1000)
    }


PATHS = ["spiral", "helix", "random 0", "random 1", "random 2"]


@pytest.mark.parametrize("name", PATHS)
def test_within_the_limits_along_the_whole_motion(robot, continuous, timings, name):
    jp, _ = continuous[name]
    n = 200
    traj, _ = timings[name, n]
    assert traj.method == "time-optimal" and traj.converged, traj.message
    assert traj.n == n and traj.sdot[0] == traj.sdot[-1] == 0.0 and np.all(traj.sdot[1:-1] > 0)
    dense = evaluate_dense(robot, jp, traj, per_interval=PER_INTERVAL)
    assert dense["overshoot"] <= 1 + TOL
    lagrange = lagrangian_torques(robot, jp, traj)
    assert np.max(np.abs(lagrange)) / robot.tau_max <= 1 + TOL
    # the independent model gives the same torques (evaluate_dense: the interior points, then the ends)
    np.testing.assert_allclose(np.max(np.abs(lagrange)) / robot.tau_max, dense["overshoot"], rtol=1e-9, atol=1e-9)
    assert traj.peak_torque_ratio <= 1 + TOL and traj.info["peak_torque_ratio"] <= 1 + TOL


@pytest.mark.parametrize("n", [200, 1000])
@pytest.mark.parametrize("name", PATHS)
def test_as_fast_as_the_grid_allows(continuous, timings, name, n):
    """Within 2 % (n = 200) and 0.5 % (n = 1000) of the continuous optimum, and never faster than the
    convex program with the limits at the nodes only on the same grid: more limits cannot be faster."""
    _, t_continuous = continuous[name]
    traj, nodes_only = timings[name, n]
    assert traj.converged and traj.peak_torque_ratio <= 1 + TOL  # n = 200: checked densely above
    assert traj.total_time >= nodes_only.total_time * (1 - 1e-9)
    assert abs(traj.total_time / t_continuous - 1) <= (0.02 if n == 200 else 0.005)


def test_the_limits_at_the_nodes_only_are_exceeded_between_them(robot, spiral_joint, timings):
    """On the spiral the node-only methods need about 5 % more torque than the motors have between the nodes
    (the issue's measurement: 1.046 at n = 50, 1.047 at n = 200, 1.017 at n = 1000); time_optimal does not,
    at a cost of a fraction of a per mille in time."""
    peaks = {n: phase_plane(robot, spiral_joint, n=n).peak_torque_ratio for n in (50, 200, 1000)}
    assert peaks[50] == pytest.approx(1.046, abs=2e-3) and peaks[200] == pytest.approx(1.047, abs=2e-3)
    assert peaks[1000] == pytest.approx(1.017, abs=2e-3)
    traj, nodes_only = timings["spiral", 200]
    assert nodes_only.peak_torque_ratio > 1.04
    assert 0 < traj.total_time / nodes_only.total_time - 1 < 1e-3
    assert traj.info["constrained_points"] > 0


def test_what_it_reports(timings):
    traj, _ = timings["spiral", 200]
    info = traj.info
    assert info["rounds"] == len(info["iterations"]) >= 1 and all(i > 0 for i in info["iterations"])
    assert info["checked_points"] >= 200 * (peak_points_per_interval(200) + 1)
    assert 0 < info["constrained_points"] <= info["constrained_limits"] - 6 * 200
    assert info["wall_time"] > 0 and info["tol"] == TOL
    np.testing.assert_allclose(info["b"], traj.sdot**2, rtol=1e-12, atol=1e-12)
    assert "round" in traj.message and "interior point" in traj.message
    # where no interior limit is needed, the result is the convex program's
    helix, helix_nodes = timings["helix", 200]
    if helix.info["constrained_points"] == 0:
        assert helix.total_time == pytest.approx(helix_nodes.total_time, rel=1e-9)


def test_the_tolerance_and_the_torque_limit(robot, helix_joint, spiral_joint):
    loose = time_optimal(robot, spiral_joint, n=100, tol=1e-2)
    tight = time_optimal(robot, spiral_joint, n=100, tol=1e-4)
    assert evaluate_dense(robot, spiral_joint, loose, per_interval=PER_INTERVAL)["overshoot"] <= 1.01
    assert evaluate_dense(robot, spiral_joint, tight, per_interval=PER_INTERVAL)["overshoot"] <= 1.0001
    assert loose.total_time <= tight.total_time * (1 + 1e-9)
    slow = time_optimal(robot, helix_joint, n=100, tau_max=0.8 * robot.tau_max)
    assert slow.peak_torque_ratio <= 1 + TOL  # of its own limit
    dense = evaluate_dense(robot, helix_joint, slow, per_interval=PER_INTERVAL)  # against the robot's
    assert 0.79 < dense["overshoot"] <= 0.8 * (1 + TOL)
    assert slow.total_time > time_optimal(robot, helix_joint, n=100).total_time


@pytest.mark.parametrize("n", [1, 0, 2.5, True, "50"])
def test_bad_number_of_intervals(robot, spiral_joint, n):
    with pytest.raises(ValueError, match="n"):
        time_optimal(robot, spiral_joint, n=n)


@pytest.mark.parametrize("tol", [0, 1.0, -1e-3, "1e-3", True, float("nan")])
def test_bad_tolerance(robot, spiral_joint, tol):
    with pytest.raises(ValueError, match="tol"):
        time_optimal(robot, spiral_joint, n=20, tol=tol)


def test_bad_limits_and_paths(robot, spiral_joint):
    with pytest.raises(ValueError, match="cannot hold the robot"):
        time_optimal(DeltaRobot(tau_max=0.5), spiral_joint, n=20)
    with pytest.raises(TypeError, match="CartesianPath or a JointPath"):
        time_optimal(robot, np.zeros((5, 3)), n=20)


# ---------------------------------------------------------------------- every Trajectory's peak torque
def test_peak_torque_ratio_is_the_dense_check(robot, spiral_joint, helix_joint):
    for traj, jp in [
        (phase_plane(robot, spiral_joint, n=50), spiral_joint),
        (dp_path(robot, helix_joint, n_s=40, n_v=40), helix_joint),
        (dmoc(robot, helix_joint, n=25, nodes="fixed"), helix_joint),
    ]:
        per = peak_points_per_interval(traj.n)
        assert traj.peak_torque_ratio == evaluate_dense(robot, jp, traj, per_interval=per)["overshoot"]
        assert traj.peak_torque_ratio >= np.max(np.abs(traj.tau)) / robot.tau_max - 1e-12  # the nodes are among them
    assert peak_points_per_interval(1000) == 10 and peak_points_per_interval(25) == 80


def test_peak_torque_ratio_uses_the_robot_that_was_timed(robot, helix_joint):
    """A payload changes the dynamics, not the joint path: the peak is that of the robot with the payload."""
    heavy = DeltaRobot(payload=1.0)
    traj = phase_plane(heavy, helix_joint, n=60)
    assert traj.robot is heavy and traj.path is helix_joint
    per = peak_points_per_interval(60)
    assert traj.peak_torque_ratio == evaluate_dense(heavy, helix_joint, traj, per_interval=per)["overshoot"]
    assert traj.peak_torque_ratio != evaluate_dense(robot, helix_joint, traj, per_interval=per)["overshoot"]


def test_peak_torque_ratio_needs_the_robot_and_the_path(robot, helix_joint):
    traj = phase_plane(robot, helix_joint, n=20)
    fields = ("total_time", "t", "s", "sdot", "sddot", "theta", "dtheta", "tau")
    bare = Trajectory(**{f: getattr(traj, f) for f in fields}, method="by hand")
    with pytest.raises(ValueError, match="robot and path"):
        _ = bare.peak_torque_ratio
