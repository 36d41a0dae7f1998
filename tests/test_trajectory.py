"""Tests of deltacourse.trajectory against an independent solver (toppra) and against the model itself.

toppra (Pham & Pham's reachability analysis) is used here only, never by the package. It is given the
same joint path q = f(s) (a wrapper around JointPath, so it sees exactly the same arc-length
parameterization), the robot's inverse dynamics and the same torque limits; its ``Interpolation``
discretization enforces the limits at both ends of every interval with constant sddot, like the
course's methods (its default ``Collocation`` would let torques exceed the limits between nodes).
"""

import sys
from pathlib import Path

import numpy as np
import pytest

from deltacourse import DeltaRobot
from deltacourse.dmoc import on_curve
from deltacourse.paths import CartesianPath
from deltacourse.trajectory import (
    acceleration_bounds,
    dmoc,
    dp_joint,
    dp_path,
    evaluate_dense,
    path_dynamics,
    phase_plane,
    select_reference_joint,
    velocity_limit_curve,
)

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
from toppra_reference import toppra_solver  # noqa: E402  (shared with the benchmark)


# ---------------------------------------------------------------------- the independent reference
def toppra_time(jp, n: int, tau_max: float | None = None):
    """Time-optimal traversal time of ``jp`` by toppra on ``n + 1`` equally spaced gridpoints.

    The robot is the joint path's own, ``jp.robot``; the torque limit is its ``tau_max`` unless given.
    """
    pytest.importorskip("toppra")
    tau_max = jp.robot.tau_max if tau_max is None else tau_max
    total, _, sd = toppra_solver(jp.robot, jp, tau_max)(n)
    return total, sd


@pytest.fixture(scope="module")
def reference_times(spiral_joint, helix_joint):
    """toppra's times: the examples at their thesis N (50, 80) and at N = 1000."""
    return {
        ("spiral", 50): toppra_time(spiral_joint, 50)[0],
        ("spiral", 200): toppra_time(spiral_joint, 200)[0],
        ("helix", 80): toppra_time(helix_joint, 80)[0],
        ("spiral", 1000): toppra_time(spiral_joint, 1000)[0],
        ("helix", 1000): toppra_time(helix_joint, 1000)[0],
    }


# ---------------------------------------------------------------------- dynamics along the path
def test_path_dynamics_reproduce_inverse_dynamics(robot, helix_joint):
    rng = np.random.default_rng(0)
    s = rng.uniform(0, helix_joint.length, 20)
    sd, sdd = rng.uniform(0, 6, 20), rng.uniform(-300, 300, 20)
    m, c, g = path_dynamics(robot, helix_joint, s)
    q, dq, ddq = helix_joint.derivatives(s)
    tau = robot.inverse_dynamics(q, dq * sd[:, None], ddq * sd[:, None] ** 2 + dq * sdd[:, None])
    assert np.allclose(m * sdd[:, None] + c * sd[:, None] ** 2 + g, tau, atol=1e-10)


def test_acceleration_bounds_saturate_a_joint(robot, helix_joint):
    tau_max = robot.tau_max
    s = np.linspace(0, helix_joint.length, 50)
    m, c, g = path_dynamics(robot, helix_joint, s)
    sd = 0.5 * velocity_limit_curve(robot, helix_joint, s)
    lo, up = acceleration_bounds(m, c, g, sd, -tau_max, tau_max)
    assert np.all(lo < up)
    for sdd in (lo, up):
        tau = m * sdd[:, None] + c * sd[:, None] ** 2 + g
        assert np.all(np.abs(tau) <= tau_max * (1 + 1e-9))
        assert np.allclose(np.max(np.abs(tau), axis=1), tau_max)


def test_acceleration_bounds_zero_inertia():
    """A joint with m_i = 0 does not bound sddot, unless its torque is out of range (then nothing is admissible)."""
    lo, up = acceleration_bounds([[0.0, 1.0, -2.0]], [[1.0, 0, 0]], [[0.0, 0, 0]], [2.0], -10.0, 10.0)
    assert lo[0] == pytest.approx(-5.0) and up[0] == pytest.approx(5.0)
    lo, up = acceleration_bounds([[0.0, 1.0, -2.0]], [[4.0, 0, 0]], [[0.0, 0, 0]], [2.0], -10.0, 10.0)
    assert lo[0] == np.inf and up[0] == -np.inf


def test_velocity_limit_curve_is_where_bounds_cross(robot, spiral_joint):
    tau_max = robot.tau_max
    s = np.linspace(0, spiral_joint.length, 101)
    vlc = velocity_limit_curve(robot, spiral_joint, s)
    m, c, g = path_dynamics(robot, spiral_joint, s)
    lo, up = acceleration_bounds(m, c, g, vlc, -tau_max, tau_max)
    assert np.allclose(lo, up, rtol=1e-6, atol=1e-6)
    lo, up = acceleration_bounds(m, c, g, 0.999 * vlc, -tau_max, tau_max)
    assert np.all(lo <= up)
    lo, up = acceleration_bounds(m, c, g, 1.001 * vlc, -tau_max, tau_max)
    assert np.all(lo > up)


# ---------------------------------------------------------------------- phase plane vs toppra
@pytest.mark.parametrize("name", ["spiral", "helix"])
def test_phase_plane_matches_toppra(name, robot, spiral_joint, helix_joint, reference_times):
    jp = spiral_joint if name == "spiral" else helix_joint
    traj = phase_plane(robot, jp, n=1000)
    assert traj.total_time == pytest.approx(reference_times[(name, 1000)], rel=5e-3)
    assert traj.t[-1] == pytest.approx(traj.total_time)
    assert traj.sdot[0] == 0 and traj.sdot[-1] == 0 and np.all(traj.sdot[1:-1] > 0)
    # the limits hold at every node, and the motion is bang-bang
    assert np.max(np.abs(traj.tau)) <= robot.tau_max * (1 + 1e-6)
    assert np.mean(np.any(np.abs(traj.tau) >= 0.98 * robot.tau_max, axis=1)) >= 0.9
    dense = evaluate_dense(robot, jp, traj)
    assert dense["overshoot"] <= 1.02
    assert dense["saturated_fraction"] >= 0.9
    assert np.all(traj.sdot <= traj.info["vlc"] * (1 + 1e-9))


def test_phase_plane_expected_figures(robot, spiral_joint, helix_joint):
    """The course's figures for its model (Table 3.1 as printed, book §5.2 and App. A.3): the spiral
    takes ≈ 0.188 s (N = 1000) and 0.194 s (N = 50) with a peak pseudo-velocity ≈ 6.3 m/s, the helix
    ≈ 0.13 s (N = 1000), about half the thesis' times (Shareef 2015, Tables 5.1 and 5.2)."""
    fine = phase_plane(robot, spiral_joint, n=1000)
    assert fine.total_time == pytest.approx(0.188, rel=0.01)
    assert phase_plane(robot, spiral_joint, n=50).total_time == pytest.approx(0.194, rel=0.01)
    assert fine.sdot.max() == pytest.approx(6.3, rel=0.03)
    assert phase_plane(robot, helix_joint, n=1000).total_time == pytest.approx(0.13, rel=0.02)


def test_phase_plane_random_paths(robot, smooth_random_paths):
    for jp in smooth_random_paths:
        ref, sd = toppra_time(jp, 1000)
        traj = phase_plane(robot, jp, n=1000)
        assert traj.total_time == pytest.approx(ref, rel=5e-3)
        assert np.max(np.abs(traj.sdot - sd)) < 0.01 * np.max(sd)
        dense = evaluate_dense(robot, jp, traj)
        assert dense["overshoot"] <= 1.02
        assert np.mean(np.any(np.abs(traj.tau) >= 0.98 * robot.tau_max, axis=1)) >= 0.9


def test_phase_plane_coarse_grid_matches_toppra(robot, spiral_joint, reference_times):
    traj = phase_plane(robot, spiral_joint, n=50)
    assert traj.total_time == pytest.approx(reference_times[("spiral", 50)], rel=5e-3)


def test_phase_plane_reports_switching_points(robot, spiral_joint):
    traj = phase_plane(robot, spiral_joint, n=400)
    sw = traj.info["switching_s"]
    assert len(sw) >= 1 and len(traj.info["switching_kind"]) == len(sw)
    assert set(traj.info["switching_kind"]) <= {"tangent", "zero-inertia", "discontinuity"}
    assert np.all((sw > 0) & (sw < spiral_joint.length))
    assert len(traj.info["zero_inertia_s"]) > 0  # m_i(s) changes sign on the spiral


# ---------------------------------------------------------------------- dynamic programming
@pytest.mark.parametrize("name, n", [("spiral", 50), ("helix", 80)])
def test_dp_path_close_to_optimum(name, n, robot, spiral_joint, helix_joint, reference_times):
    jp = spiral_joint if name == "spiral" else helix_joint
    traj = dp_path(robot, jp, n_s=n, n_v=n)
    ref = reference_times[(name, n)]
    # the grid is a subset of the discrete problem toppra solves exactly: never faster, and close
    assert ref * (1 - 1e-6) <= traj.total_time <= 1.03 * ref
    assert np.max(np.abs(traj.tau)) <= robot.tau_max * (1 + 1e-6)
    assert traj.sdot[0] == 0 and traj.sdot[-1] == 0
    assert traj.method == "dp-path" and traj.reference is None


def test_dp_path_energy_optimal(robot, helix_joint):
    fast = dp_path(robot, helix_joint, n_s=40, n_v=40, weight=1.0)
    gentle = dp_path(robot, helix_joint, n_s=40, n_v=40, weight=0.2)
    assert gentle.info["effort"] < fast.info["effort"]
    assert gentle.total_time > fast.total_time


def test_dp_path_joint_velocity_limit(robot, helix_joint):
    free = dp_path(robot, helix_joint, n_s=40, n_v=40)
    qd_max = 0.8 * np.max(np.abs(free.dtheta))
    slow = dp_path(robot, helix_joint, n_s=40, n_v=40, joint_velocity_max=qd_max)
    assert np.max(np.abs(slow.dtheta)) <= qd_max * (1 + 1e-9)
    assert slow.total_time > free.total_time


def test_dp_path_sdot_max_options(robot, helix_joint):
    low = dp_path(robot, helix_joint, n_s=40, n_v=40, sdot_max=5.0)  # the thesis' value binds
    auto = dp_path(robot, helix_joint, n_s=40, n_v=40)
    assert np.max(low.sdot) <= 5.0 + 1e-12 and low.total_time > auto.total_time
    assert dp_path(robot, helix_joint, n_s=40, n_v=40, sdot_max="vlc").total_time > 0


def test_select_reference_joint(robot, spiral_joint, helix_joint):
    for jp in (spiral_joint, helix_joint):
        joint, sums = select_reference_joint(robot, jp, 50)
        q = jp.q(np.linspace(0, jp.length, 51))
        assert np.allclose(sums, np.abs(np.diff(q, axis=0)).sum(axis=0))
        assert joint == int(np.argmin(sums)) + 1


@pytest.mark.parametrize("name, n", [("spiral", 50), ("helix", 80)])
def test_dp_joint_with_criterion(name, n, robot, spiral_joint, helix_joint, reference_times):
    """The criterion's joint with the thesis' (5.42): within 5 % of toppra at the thesis' N
    (measured +2.9 % and +1.6 %), and not below the continuous optimum (measured +5.9 %, +2.3 %)."""
    jp = spiral_joint if name == "spiral" else helix_joint
    traj = dp_joint(robot, jp, n_s=n, n_v=n)
    assert traj.reference == select_reference_joint(robot, jp, n)[0]
    assert traj.total_time == pytest.approx(reference_times[(name, n)], rel=0.05)
    assert traj.total_time >= reference_times[(name, 1000)]
    assert np.max(np.abs(traj.tau)) <= robot.tau_max * (1 + 1e-6)
    assert traj.t[-1] == pytest.approx(traj.total_time)
    # the velocities of (5.42) jump at the nodes: a few per cent of the peak speed at most here
    assert 0.0 < traj.info["velocity_jump"] <= 0.1  # measured 0.040 and 0.012
    # rest at the start holds for every joint: the first interval keeps the other joints on the path
    assert np.all(traj.info["velocity_jumps"][0] == 0.0)
    assert "(5.42)" in traj.message


def test_dp_joint_velocity_jumps_shrink(robot, spiral_joint):
    coarse = dp_joint(robot, spiral_joint, n_s=50, n_v=50, reference=3)
    fine = dp_joint(robot, spiral_joint, n_s=200, n_v=200, reference=3)
    jc, jf = coarse.info["velocity_jumps"], fine.info["velocity_jumps"]
    assert jc.shape == (50, 3) and jf.shape == (200, 3)
    # the typical jump falls faster than the spacing (measured 0.0035 -> 0.0002 of the peak speed)
    peak_c, peak_f = np.abs(coarse.dtheta).max(), np.abs(fine.dtheta).max()
    assert np.median(jf[jf > 0]) / peak_f < 0.25 * np.median(jc[jc > 0]) / peak_c
    assert fine.info["velocity_jump"] < coarse.info["velocity_jump"]


def test_dp_joint_on_the_path(robot, spiral_joint, helix_joint, reference_times):
    """other_joints="path": no velocity jumps, never faster than the exact optimum on the same nodes;
    on the spiral its clock costs 6.4 % at 50 x 50 (the 5 % of the thesis' variant is missed) and
    3 % at 200 x 200."""
    for jp, name, n, tol in ((spiral_joint, "spiral", 200, 0.05), (helix_joint, "helix", 80, 0.05)):
        traj = dp_joint(robot, jp, n_s=n, n_v=n, other_joints="path")
        assert "velocity_jump" not in traj.info and "(5.42)" not in traj.message
        ref = reference_times[(name, n)]
        assert ref <= traj.total_time <= (1 + tol) * ref
    slow = dp_joint(robot, spiral_joint, n_s=50, n_v=50, other_joints="path")
    assert slow.total_time > dp_joint(robot, spiral_joint, n_s=50, n_v=50).total_time
    with pytest.raises(ValueError, match="other_joints"):
        dp_joint(robot, spiral_joint, n_s=10, n_v=10, other_joints="free")


def test_dp_joint_literal_thesis_variant_breaks_the_rest_condition(robot, spiral_joint):
    """other_joints="thesis-literal": (5.42) from the start; the other joints leave the start moving and
    the DP can undercut the phase-plane time on the same nodes (spiral, joint 1: 0.1920 s < 0.1934 s)."""
    literal = dp_joint(robot, spiral_joint, n_s=50, n_v=50, reference=1, other_joints="thesis-literal")
    thesis = dp_joint(robot, spiral_joint, n_s=50, n_v=50, reference=1)
    assert literal.info["start_jump"] > 0.01 and "start_jump" not in thesis.info
    assert literal.total_time < phase_plane(robot, spiral_joint, n=50).total_time < thesis.total_time
    assert "from the start" in literal.message


def test_dp_joint_thesis_variant_checks_every_velocity(robot, helix_joint):
    # the joint-velocity limit holds for the velocities of (5.42) with which the joints leave each node
    qd = 12.0
    traj = dp_joint(robot, helix_joint, n_s=40, n_v=40, reference=1, qdot_max=qd)
    free = dp_joint(robot, helix_joint, n_s=40, n_v=40, reference=1)
    assert traj.total_time > free.total_time
    assert np.abs(traj.dtheta).max() <= qd * (1 + 1e-9)
    dts = np.diff(traj.t)
    leave = 2 * np.diff(traj.theta, axis=0) / dts[:, None] - traj.dtheta[1:]
    timed_by_s = np.isin(traj.s[:-1] + 0.5 * np.diff(traj.s), traj.info["turning_s"])
    assert np.abs(leave[~timed_by_s]).max() <= qd * (1 + 1e-9)


def test_quadratic_dynamics_reproduce_the_inverse_dynamics(robot):
    from deltacourse.dynamics import inverse_dynamics
    from deltacourse.trajectory.dynprog_joint import _quadratic_dynamics

    rng = np.random.default_rng(3)
    q = np.array([robot.ik(p) for p in robot.sample_workspace(20, seed=4)])
    M, K, G = _quadratic_dynamics(robot, q)
    v, a = rng.normal(0, 8, (20, 3)), rng.normal(0, 200, (20, 3))
    tau = np.einsum("nlj,nj->nl", M, a) + np.einsum("nlij,ni,nj->nl", K, v, v) + G
    assert np.allclose(tau, inverse_dynamics(robot, q, v, a), rtol=1e-12, atol=1e-10)
    assert np.allclose(K, np.swapaxes(K, 2, 3))


def test_dp_joint_all_references(robot, helix_joint):
    best = dp_joint(robot, helix_joint, n_s=40, n_v=40, reference="all")
    times = best.info["by_reference"]
    assert set(times) == {1, 2, 3}
    assert best.total_time == pytest.approx(min(t for t in times.values() if t is not None))
    assert times[best.reference] == pytest.approx(best.total_time)


def test_dp_joint_turning_points(robot, helix_joint):
    """Every joint turns round on the helix: rejecting those intervals leaves no admissible motion."""
    traj = dp_joint(robot, helix_joint, n_s=40, n_v=40, reference=1)
    assert len(traj.info["turning_s"]) > 0 and "turns round" in traj.message
    with pytest.raises(ValueError, match="turns round"):
        dp_joint(robot, helix_joint, n_s=40, n_v=40, reference=1, at_turning="reject")


def test_phase_plane_may_bring_the_robot_to_rest_at_a_node(robot):
    """On this random path the 40-interval grid, with the limits at both ends of every interval, leaves no
    speed at one node: the robot brakes to rest there and starts again. toppra on the same grid all but
    stops there too (measured 2e-4 m/s) and takes the same time (measured 1.3e-5 apart)."""
    path = CartesianPath.from_waypoints(robot.sample_workspace(4, seed=6), robot)
    jp = path.joint_path(robot)
    traj = phase_plane(robot, jp, n=40)
    assert "the robot comes to rest at s = 0.1681 m" in traj.message
    assert np.count_nonzero(traj.sdot[1:-1] == 0) == 1 and np.all(np.isfinite(traj.t))
    assert traj.total_time == pytest.approx(toppra_time(jp, 40)[0], rel=1e-4)


# ---------------------------------------------------------------------- DMOC
@pytest.mark.parametrize("name, n", [("spiral", 50), ("helix", 80)])
def test_dmoc_close_to_optimum(name, n, robot, spiral_joint, helix_joint, reference_times):
    """The thesis' grid sizes: within 3 % of toppra on the same N (measured -2.0 % and -0.8 %)."""
    jp = spiral_joint if name == "spiral" else helix_joint
    traj = dmoc(robot, jp, n=n)
    assert traj.converged, traj.message
    assert traj.method == "dmoc" and traj.info["nodes"] == "free"
    assert traj.total_time == pytest.approx(reference_times[(name, n)], rel=0.03)
    # and within 1 % of the converged optimum (measured +0.80 % and -0.06 %)
    assert traj.total_time == pytest.approx(reference_times[(name, 1000)], rel=0.01)
    assert traj.t[-1] == pytest.approx(traj.total_time)
    assert np.allclose(np.diff(traj.t), traj.t[1])  # one common time step
    assert np.all(np.diff(traj.s) > 0) and traj.s[-1] == pytest.approx(jp.length)
    assert np.max(np.abs(traj.tau)) <= robot.tau_max * (1 + 1e-6)
    sol = traj.info["solution"]
    assert sol.max_residual <= 1e-9  # N m s, with the exact joint angles on the path


def test_dmoc_converges_on_the_spiral(robot, spiral_joint, reference_times):
    # n = 200: measured -0.33 % against toppra at n = 1000 (n = 50: +0.80 %)
    traj = dmoc(robot, spiral_joint, n=200)
    assert traj.converged, traj.message
    assert traj.total_time == pytest.approx(reference_times[("spiral", 1000)], rel=0.005)


def test_dmoc_reuses_the_program_of_its_size(robot, spiral_joint, helix_joint):
    """The free-node NLP of one n is built once: the helix after the spiral, at other torque limits, only
    solves (cache hits, nothing built) and gets what a freshly built program gives."""
    programs = on_curve._window_program
    dmoc(robot, spiral_joint, n=40)
    before = programs.cache_info()
    reused = dmoc(robot, helix_joint, n=40, tau_max=0.8 * robot.tau_max)
    after = programs.cache_info()
    assert after.misses == before.misses and after.hits == before.hits + reused.info["solution"].rounds
    programs.cache_clear()
    fresh = dmoc(robot, helix_joint, n=40, tau_max=0.8 * robot.tau_max)
    assert programs.cache_info().misses == 1
    assert reused.converged and fresh.converged
    assert reused.total_time == pytest.approx(fresh.total_time, rel=1e-9)
    assert np.allclose(reused.s, fresh.s, rtol=1e-9, atol=1e-12)
    assert np.allclose(reused.tau, fresh.tau, rtol=1e-9, atol=1e-9 * robot.tau_max)
    assert np.max(np.abs(reused.tau)) <= 0.8 * robot.tau_max * (1 + 1e-6)  # the new limits, not the old


def test_dmoc_random_paths(robot, smooth_random_paths):
    # measured on these paths: within 0.7 % of toppra at n = 1000 for n = 30, 0.06 % for n = 60
    for jp in smooth_random_paths:
        best = toppra_time(jp, 1000)[0]
        for n in (30, 60):
            traj = dmoc(robot, jp, n=n)
            assert traj.converged, traj.message
            assert traj.total_time == pytest.approx(best, rel=0.01 if n == 30 else 0.003)
            assert traj.total_time == pytest.approx(toppra_time(jp, n)[0], rel=0.03)
        # a coarse grid whose windows span several spline pieces (they shrink there): still a valid
        # DMOC solution, within 10 % of the optimum (measured +0.9 % to +6.2 % on ten paths)
        coarse = dmoc(robot, jp, n=11)
        assert coarse.converged, coarse.message
        assert coarse.info["solution"].max_residual <= 1e-8
        assert np.all(np.diff(coarse.s) > 0)
        assert best * (1 - 1e-3) <= coarse.total_time <= 1.10 * best


def _polyline(robot, waypoints):
    return CartesianPath.from_waypoints(waypoints).joint_path(robot)


def test_dmoc_solves_again_with_the_exact_hessian_where_lbfgs_stalls(robot):
    """A random polyline at n = 11 on which IPOPT with L-BFGS gives up: the second solve, with the exact
    Hessian from the same start, converges to the optimum that the exact Hessian alone finds."""
    rng = np.random.default_rng(5)
    for _ in range(6):  # the sixth path of this stream
        w = np.column_stack([rng.uniform(-0.1, 0.1, (4, 2)), rng.uniform(-0.45, -0.35, 4)])
    jp = _polyline(robot, w)
    lbfgs = dmoc(robot, jp, n=11, ipopt_options={"hessian_approximation": "limited-memory"})
    assert not lbfgs.converged and lbfgs.message.startswith("Maximum_Iterations_Exceeded")
    traj, exact = dmoc(robot, jp, n=11), dmoc(robot, jp, n=11, ipopt_options={"hessian_approximation": "exact"})
    assert traj.converged and exact.converged, (traj.message, exact.message)
    assert "exact Hessian" in traj.message and "L-BFGS: Maximum_Iterations_Exceeded" in traj.message
    assert traj.total_time == pytest.approx(exact.total_time, rel=1e-9)
    assert traj.info["solution"].iterations > lbfgs.info["solution"].iterations  # both solves counted
    assert traj.info["solution"].max_residual <= 1e-8


def test_dmoc_both_solves_reported_when_both_fail(robot, helix_joint):
    traj = dmoc(robot, helix_joint, n=50, ipopt_options={"max_iter": 9})
    assert not traj.converged
    assert traj.message == "Maximum_Iterations_Exceeded (L-BFGS; with the exact Hessian: Maximum_Iterations_Exceeded)"
    assert traj.info["solution"].iterations == 18


def test_dmoc_nodes_travel_over_many_rounds(robot):
    """On this polyline at n = 11 the nodes travel several gaps from the equal-time start, half a gap per
    round at most: ten rounds leave a node on the edge of its window, the default 30 reach the optimum
    (25 rounds), close to the phase plane's time on 1000 points (measured -0.5 %: DMOC on a coarse grid
    is not held to the path between its nodes)."""
    jp = _polyline(
        robot,
        [
            [0.0805, 0.0741, -0.3808],
            [0.0935, 0.0188, -0.3998],
            [0.0347, -0.0253, -0.4051],
            [-0.0634, -0.0417, -0.3532],
            [0.0441, -0.035, -0.4334],
        ],
    )
    short = dmoc(robot, jp, n=11, max_rounds=10)
    assert not short.converged and "a node on the edge of its window after 10 rounds" in short.message
    traj = dmoc(robot, jp, n=11)
    assert traj.converged, traj.message
    assert 10 < traj.info["solution"].rounds <= 30
    assert np.all(np.diff(traj.s) > 0) and traj.info["solution"].max_residual <= 1e-8
    assert traj.total_time == pytest.approx(phase_plane(robot, jp, n=1000).total_time, rel=0.02)


def test_dmoc_fixed_nodes(robot, spiral_joint, helix_joint, reference_times):
    """The fixed equally spaced nodes (one step per interval): slower where torques jump often."""
    traj = dmoc(robot, helix_joint, n=80, nodes="fixed")
    assert traj.converged and traj.info["nodes"] == "fixed"
    assert np.allclose(np.diff(traj.s), helix_joint.length / 80)
    assert traj.total_time == pytest.approx(reference_times[("helix", 80)], rel=0.03)  # measured +0.7 %
    slow = dmoc(robot, spiral_joint, n=50, nodes="fixed")
    assert slow.converged
    # measured 0.2220 s against toppra's 0.1934 s: the alternating torques of the last turn
    assert slow.total_time > 1.05 * reference_times[("spiral", 50)]
    with pytest.raises(ValueError, match="nodes"):
        dmoc(robot, helix_joint, n=20, nodes="moving")
    with pytest.raises(ValueError, match="controls"):
        dmoc(robot, helix_joint, n=20, controls="node")  # node controls exist for fixed nodes only


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize("method", [phase_plane, dp_path, dp_joint, dmoc])
def test_impossible_limits(method, robot, helix_joint):
    with pytest.raises(ValueError, match="cannot hold the robot"):
        method(robot, helix_joint, 20, tau_max=0.3)
    with pytest.raises(ValueError, match="cannot hold the robot"):
        method(DeltaRobot(tau_max=0.3), helix_joint.path, 20)
    if method is dmoc:  # also without the phase-plane warm start, for both kinds of nodes
        for nodes in ("free", "fixed"):
            with pytest.raises(ValueError, match="cannot hold the robot"):
                dmoc(robot, helix_joint, 20, tau_max=0.3, warm_start=False, nodes=nodes)


def test_bad_arguments(robot, helix_joint):
    with pytest.raises(ValueError):
        phase_plane(robot, helix_joint, n=0)
    with pytest.raises(ValueError):
        dp_path(robot, helix_joint, n_s=10, n_v=1)
    with pytest.raises(ValueError):
        dp_path(robot, helix_joint, n_s=10, n_v=10, weight=1.5)
    with pytest.raises(ValueError):
        dp_joint(robot, helix_joint, n_s=10, n_v=10, reference=4)
    with pytest.raises(ValueError):
        velocity_limit_curve(robot, helix_joint, [0.1], tau_max=-1.0)
    with pytest.raises(TypeError):
        phase_plane(robot, np.zeros((10, 3)))
    with pytest.raises(ValueError, match="no admissible motion"):
        dp_path(robot, helix_joint, n_s=10, n_v=3, sdot_max=50.0)  # a grid too coarse to start moving


def test_phase_plane_needs_two_intervals(robot, spiral_joint):
    """On one interval a constant pseudo-acceleration cannot start and end at rest: a clear error, not inf."""
    with pytest.raises(ValueError, match="n >= 2"):
        phase_plane(robot, spiral_joint, n=1)
    assert np.isfinite(phase_plane(robot, spiral_joint, n=2).total_time)
