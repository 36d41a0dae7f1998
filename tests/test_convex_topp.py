"""The time-optimal timing as a convex program (trajectory.convex): the phase plane's discrete problem,
solved by IPOPT in the variables b = sdot², a = sddot.

The references are independent: the phase-plane sweep (closed form per interval) and dynamic
programming on the same nodes, and the torques (5.6) recomputed from the returned profile.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from deltacourse import DeltaRobot
from deltacourse.path_dynamics import PathDynamics
from deltacourse.paths import CartesianPath
from deltacourse.trajectory import convex_topp, dp_path, phase_plane

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from toppra_reference import toppra_solver  # noqa: E402  (shared with the benchmark)

#: seeds of random paths through 5 workspace points on which the phase-plane sweep succeeds
RANDOM_SEEDS = (1, 2, 5)


def _random_path(robot, seed):
    return CartesianPath.from_waypoints(robot.sample_workspace(5, seed))


def _interval_torques(robot, path, traj):
    """The torques (5.6) at the start and at the end of every interval, with its constant sddot."""
    pd = PathDynamics.on(robot, path, traj.s)
    b = traj.sdot**2
    a = np.diff(b) / (2 * np.diff(traj.s))
    start = pd.mu[:-1] * a[:, None] + pd.nu[:-1] * b[:-1, None] + pd.gamma[:-1]
    end = pd.mu[1:] * a[:, None] + pd.nu[1:] * b[1:, None] + pd.gamma[1:]
    return start, end, pd.tau_max


def _check_trajectory(robot, path, traj, n):
    assert traj.method == "convex-topp" and traj.converged, traj.message
    assert "IPOPT" in traj.message
    assert traj.n == n and traj.tau.shape == (n + 1, 3) and traj.sddot.shape == (n,)
    assert traj.sdot[0] == 0.0 and traj.sdot[-1] == 0.0  # rest at both ends
    assert np.all(traj.sdot[1:-1] > 0)
    assert traj.t[0] == 0.0 and np.all(np.diff(traj.t) > 0)
    assert traj.total_time == traj.t[-1]
    start, end, tmax = _interval_torques(robot, path, traj)
    assert np.max(np.abs(start) / tmax) <= 1 + 1e-6
    assert np.max(np.abs(end) / tmax) <= 1 + 1e-6
    np.testing.assert_allclose(traj.tau[:-1], start, rtol=1e-9, atol=1e-9)  # node k: interval k's torque
    np.testing.assert_allclose(traj.tau[-1], end[-1], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(traj.info["b"], traj.sdot**2, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", [50, 100])
@pytest.mark.parametrize("name", ["spiral", "helix"])
def test_thesis_paths_agree_with_the_phase_plane(robot, spiral_joint, helix_joint, name, n):
    jp = {"spiral": spiral_joint, "helix": helix_joint}[name]
    traj = convex_topp(robot, jp, n=n)
    ref = phase_plane(robot, jp, n=n)
    _check_trajectory(robot, jp, traj, n)
    assert traj.total_time == pytest.approx(ref.total_time, rel=1e-3)
    # the phase plane's profile is feasible for the same program, so its optimum cannot be slower
    assert traj.total_time <= ref.total_time * (1 + 1e-7)


@pytest.mark.parametrize("seed", RANDOM_SEEDS)
def test_random_paths_agree_with_the_phase_plane(robot, seed):
    """On random paths the two agree to 0.1 % on a fine grid; on a coarse one the program is never slower.

    Near a zero-inertia point the phase plane's sweep, which takes the largest ``sdot_k`` at every
    node, can miss the optimum of its own discrete model by more than 0.1 % on a coarse grid (a lower
    ``sdot_k`` can admit a higher ``sdot_{k+1}``); the convex program finds it.
    """
    jp = _random_path(robot, seed).joint_path(robot)
    fine, ref_fine = convex_topp(robot, jp, n=1000), phase_plane(robot, jp, n=1000)
    _check_trajectory(robot, jp, fine, 1000)
    assert fine.total_time == pytest.approx(ref_fine.total_time, rel=1e-3)
    coarse, ref_coarse = convex_topp(robot, jp, n=100), phase_plane(robot, jp, n=100)
    _check_trajectory(robot, jp, coarse, 100)
    assert coarse.total_time <= ref_coarse.total_time * (1 + 1e-7)


def test_not_slower_than_dynamic_programming_on_the_same_nodes(robot, spiral_joint):
    n = 50
    traj = convex_topp(robot, spiral_joint, n=n)
    dp = dp_path(robot, spiral_joint, n_s=n, n_v=100)
    np.testing.assert_allclose(dp.s, traj.s)
    assert traj.total_time <= dp.total_time


def test_a_tighter_torque_limit_is_slower(robot, helix_joint):
    loose = convex_topp(robot, helix_joint, n=60)
    tight = convex_topp(robot, helix_joint, n=60, tau_max=0.5 * robot.tau_max)
    assert tight.total_time > loose.total_time
    assert tight.total_time == pytest.approx(phase_plane(robot, helix_joint, n=60, tau_max=17.6).total_time, rel=1e-3)
    assert np.max(np.abs(tight.tau)) <= 17.6 * (1 + 1e-6)


@pytest.mark.parametrize("n", [1, 0, 2.5, True, "50"])
def test_bad_number_of_intervals(robot, spiral_joint, n):
    with pytest.raises(ValueError, match="n"):
        convex_topp(robot, spiral_joint, n=n)


def test_bad_limits_and_paths(robot, spiral_joint):
    with pytest.raises(ValueError, match="cannot hold the robot"):
        convex_topp(DeltaRobot(tau_max=0.5), spiral_joint, n=20)
    with pytest.raises(ValueError, match="tau_max"):
        convex_topp(robot, spiral_joint, n=20, tau_max=-1.0)
    with pytest.raises(TypeError, match="CartesianPath or a JointPath"):
        convex_topp(robot, np.zeros((5, 3)), n=20)


def test_where_a_limit_falls_the_sweeps_stop_short_and_dp_does_not(robot):
    """Book §5.7: on the random path of seed 0 with n = 100 a limit of the sweep's profile falls next to a
    zero-inertia point; the phase-plane sweep stops about 2 % short of the grid's optimum, toppra's sweep with
    the same constraints stops short with it, and DP on the same nodes, an exact search of a coarser problem,
    lands between the program and the sweeps."""
    jp = _random_path(robot, 0).joint_path(robot)
    sweep, program = phase_plane(robot, jp, n=100), convex_topp(robot, jp, n=100)
    _check_trajectory(robot, jp, program, 100)
    assert 0.015 < sweep.total_time / program.total_time - 1 < 0.03
    pytest.importorskip("toppra")
    t_toppra, _, _ = toppra_solver(robot, jp)(100)
    assert t_toppra == pytest.approx(sweep.total_time, rel=1e-6)
    dp = dp_path(robot, jp, n_s=100, n_v=200)
    assert program.total_time <= dp.total_time < sweep.total_time
