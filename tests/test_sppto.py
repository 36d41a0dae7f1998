"""Simultaneous path planning and trajectory optimization (ch. 6): DMOC in Cartesian coordinates."""

import numpy as np
import pytest

from deltacourse import UnreachableError
from deltacourse import planning as pl
from deltacourse.planning import Circle, is_collision_free, penetration_depth, shortest_path
from deltacourse.sppto import (
    THESIS_GUESSES,
    TORQUE_TOLERANCE,
    cartesian_mechanics,
    certify,
    continuation,
    fillet_polyline,
    generalized_force,
    initial_path,
    multi_start,
    path_guesses,
    refine,
    resample_polyline,
    sppto,
    thesis_guesses,
    two_step,
)

#: exact shortest paths (m) in the plane of the plate: Example 1 round the square's corner, Example 2
#: tangent, arc, tangent round the disc (thesis §6.3; its Tables 6.2 and 6.3 list 0.2281 and 0.2354 m)
EXACT = {1: 0.2280625, 2: 0.2342767}


@pytest.fixture(scope="module")
def runs(robot, sppto_example):
    """The thesis' initial sets on both examples (Tables 6.1, 6.4), N = 10, with certificates."""
    out = {}
    for k in (1, 2):
        start, goal, obstacles = sppto_example(k)
        ms = multi_start(robot, start, goal, obstacles, thesis_guesses(k), n=10, progress=False)
        certs = [certify(robot, s) for s in ms.solutions]
        out[k] = (start, goal, obstacles, ms, certs)
    return out


@pytest.mark.parametrize("k", [1, 2])
def test_thesis_sets_converge_and_are_certified(runs, k, robot):
    start, goal, obstacles, ms, certs = runs[k]
    assert len(ms.solutions) == len(THESIS_GUESSES[k]) == 5
    for sol, cert in zip(ms.solutions, certs):
        assert sol.converged, sol.summary()
        assert sol.points.shape == (11, 3) and sol.tau.shape == (10, 3) and sol.h.shape == (10,)
        np.testing.assert_allclose(sol.points[0], start, atol=0)
        np.testing.assert_allclose(sol.points[-1], goal, atol=0)
        # obstacle avoidance on the continuous straight segments, not only on the nodes
        assert is_collision_free(sol.points[:, :2], obstacles)
        assert cert.collision_free and cert.nodes_collision_free
        assert all(penetration_depth(sol.points[:, :2], o) < 1e-7 for o in obstacles)
        # torques piecewise constant and within the limits; forced DEL equations satisfied
        assert np.max(np.abs(sol.tau)) <= robot.tau_max * (1 + 1e-9)
        assert sol.max_residual < 1e-6
        assert np.all(robot.in_workspace_box(sol.points))
        # the DMOC time agrees with the time-optimal time of a C2 curve through the nodes (n = 1000), whose
        # torques hold between its nodes too
        assert abs(cert.time_ratio - 1) <= 0.10, (sol.initial.label, cert.time_ratio)
        assert cert.certified_torque_ratio <= 1 + TORQUE_TOLERANCE
        assert cert.passed, cert.message
        # (6.19) and the reported figures are consistent
        assert sol.cost == pytest.approx(sol.length + sol.total_time, rel=1e-12)
        assert sol.length == pytest.approx(np.linalg.norm(np.diff(sol.points, axis=0), axis=1).sum(), rel=1e-12)
        assert sol.total_time == pytest.approx(sol.h.sum(), rel=1e-12)


@pytest.mark.parametrize("k", [1, 2])
def test_results_are_plausible(runs, k):
    start, goal, obstacles, ms, certs = runs[k]
    best = ms.best
    assert best is not None
    assert best.cost == min(s.cost for s in ms.solutions if s.converged)
    for sol in ms.solutions:
        # a collision-free polyline can never be shorter than the exact shortest path ...
        assert sol.length >= EXACT[k] - 1e-9
        # ... and the optimum stays close to it (Ex. 1: an arc of about 0.2286 m with N = 10, book §6.2)
        assert sol.length <= EXACT[k] + 0.003
        # times of a correct model: about 0.049 s (the thesis' 0.17 s are ~3x, a known model factor)
        assert 0.045 < sol.total_time < 0.056
    cert = certs[ms.best_index]
    assert 0.045 < cert.certified_time < 0.056


def test_example1_default_guess_passes_the_upper_left_corner(runs):
    start, goal, obstacles, ms, _ = runs[1]
    sol = ms.best
    # the detour to the left of start -> goal wraps the corner (0, 0.02), not (0.02, 0)
    corner = Circle((0.0, 0.02), 1e-12)
    other = Circle((0.02, 0.0), 1e-12)
    xy = sol.points[:, :2]
    assert np.min(corner.segment_distance(xy[:-1], xy[1:])) < 1e-6
    assert np.min(other.segment_distance(xy[:-1], xy[1:])) > 0.01


def test_the_side_of_the_guess_decides_the_corner(robot, sppto_example):
    start, goal, obstacles = sppto_example(1)
    left = sppto(robot, start, goal, obstacles, side="left")
    right = sppto(robot, start, goal, obstacles, side="right")
    assert left.converged and right.converged
    mid_left = left.points[1:-1, :2]
    mid_right = right.points[1:-1, :2]
    assert np.mean(mid_left[:, 1] - mid_left[:, 0]) > 0 > np.mean(mid_right[:, 1] - mid_right[:, 0])
    # the robot is not symmetric about y = x: the two detours do not cost the same
    assert abs(left.cost - right.cost) > 1e-3


@pytest.mark.parametrize("k", [1, 2])
def test_sppto_beats_two_step(runs, k, robot):
    start, goal, obstacles, ms, _ = runs[k]
    best_two = None
    for fillet in (0.002, 0.005, 0.01):
        ts = two_step(robot, start, goal, obstacles, planner="shortest", fillet=fillet)
        assert ts.converged and ts.collision_free
        cert = certify(robot, ts)
        assert cert.passed, cert.message
        # its timing (time_optimal) holds the limits between the nodes; its own time is the certified one
        assert ts.trajectory.method == "time-optimal"
        assert cert.torque_ratio == ts.trajectory.peak_torque_ratio <= 1 + TORQUE_TOLERANCE
        assert cert.time_ratio == 1.0
        assert ts.length >= EXACT[k] - 1e-6
        assert ts.cost == pytest.approx(ts.length + ts.total_time)
        best_two = ts.cost if best_two is None else min(best_two, ts.cost)
    assert ms.best.cost < best_two
    # certified SPPTO cost (curve through the nodes, time-optimal time) also wins
    cert = certify(robot, ms.best)
    assert cert.certified_length + cert.certified_time < best_two


def test_two_step_ga(robot, sppto_example):
    start, goal, obstacles = sppto_example(1)
    ts = two_step(robot, start, goal, obstacles, planner="ga", fillet=0.005)
    assert ts.converged and ts.collision_free and ts.planner == "ga"
    assert EXACT[1] - 1e-6 <= ts.length < 0.235
    assert 0.05 < ts.total_time < 0.09


def test_continuation_to_n20_and_n40(robot, sppto_example):
    start, goal, obstacles = sppto_example(1)
    sols = continuation(robot, start, goal, obstacles, ns=(10, 20, 40))
    assert [s.n for s in sols] == [10, 20, 40]
    for s in sols:
        assert s.converged, s.summary()
        assert is_collision_free(s.points[:, :2], obstacles)
        cert = certify(robot, s)
        assert cert.passed, cert.message
    assert sols[2].cost == pytest.approx(sols[0].cost, rel=0.01)
    assert sols[1].initial.label == "refined from n = 10"


def test_refine_keeps_the_geometry_of_the_guess(robot, sppto_example):
    start, goal, obstacles = sppto_example(2)
    sol = sppto(robot, start, goal, obstacles, n=10, equal_steps=True)
    fine = refine(sol, 20)
    g = fine.initial
    assert g.points.shape == (21, 3) and g.tau.shape == (20, 3) and g.h.shape == (20,)
    np.testing.assert_allclose(g.points[::2], sol.points, atol=1e-15)
    assert g.h.sum() == pytest.approx(sol.total_time)
    assert fine.converged and np.allclose(fine.h, fine.h[0])


def test_equal_steps(robot, sppto_example):
    start, goal, obstacles = sppto_example(1)
    sol = sppto(robot, start, goal, obstacles, equal_steps=True, tau0=20.0, h0=0.25)
    assert sol.converged
    assert np.ptp(sol.h) == 0.0
    assert certify(robot, sol).passed


def test_node_only_constraints_cut_the_corner(robot, sppto_example):
    """With constraints on the nodes alone the segments between them cut into the square (book §6.1)."""
    start, goal, obstacles = sppto_example(1)
    sq = obstacles[0]
    nodes = sppto(robot, start, goal, obstacles, avoid="nodes")
    assert not nodes.converged and "segment enters an obstacle" in nodes.message
    assert not any(bool(sq.contains(p)) for p in nodes.points[:, :2])  # every node is outside ...
    assert penetration_depth(nodes.points[:, :2], sq) > 0.005  # ... but a segment cuts > 5 mm into the square
    assert nodes.length < EXACT[1]  # "shorter than the shortest path": a sure sign of cheating
    cert = certify(robot, nodes)
    assert cert.nodes_collision_free and not cert.collision_free and not cert.passed


def test_not_converged_is_reported_not_raised(robot, sppto_example):
    start, goal, obstacles = sppto_example(1)
    sol = sppto(robot, start, goal, obstacles, ipopt_options={"max_iter": 3})
    assert not sol.converged
    assert sol.message == "Maximum_Iterations_Exceeded"
    assert sol.iterations == 3


def test_bad_input(robot, sppto_example):
    start, goal, obstacles = sppto_example(1)
    with pytest.raises(ValueError, match="start .* inside obstacle 0"):
        sppto(robot, [0.01, 0.01, -0.34042], goal, obstacles)
    with pytest.raises(ValueError, match="goal .* inside obstacle 0"):
        sppto(robot, start, goal, [Circle((0.08, 0.08), 0.01)])
    with pytest.raises(UnreachableError, match="goal"):
        sppto(robot, start, [0.0, 0.0, -0.7], obstacles)
    with pytest.raises(ValueError, match="goal .* outside the workspace box"):
        sppto(robot, start, [0.15, 0.0, -0.40], obstacles)
    with pytest.raises(ValueError, match="start must be a 3-D point"):
        sppto(robot, start[:2], goal, obstacles)
    with pytest.raises(ValueError, match="non-finite"):
        sppto(robot, start, [np.nan, 0.0, -0.4], obstacles)
    with pytest.raises(ValueError, match="n must be"):
        sppto(robot, start, goal, obstacles, n=1)
    with pytest.raises(ValueError, match="h0"):
        sppto(robot, start, goal, obstacles, h0=-0.1)
    with pytest.raises(ValueError, match="tau0"):
        sppto(robot, start, goal, obstacles, tau0=np.ones((4, 3)))
    with pytest.raises(ValueError, match="path0"):
        sppto(robot, start, goal, obstacles, path0=np.ones((5, 4)))
    with pytest.raises(ValueError, match="warm_start"):
        sppto(robot, start, goal, obstacles, warm_start={"points": np.zeros((3, 3))})
    with pytest.raises(ValueError, match="weight"):
        sppto(robot, start, goal, obstacles, weight_length=0.0, weight_time=0.0)
    with pytest.raises(ValueError, match="guess 0"):
        multi_start(robot, start, goal, obstacles, [(1.0, 2.0, 3.0)], progress=False)
    with pytest.raises(ValueError, match="start .* inside obstacle"):
        two_step(robot, [0.01, 0.01, -0.34042], goal, obstacles)


def test_path_guesses_and_multi_start_best(robot, sppto_example):
    start, goal, obstacles = sppto_example(2)
    guesses = path_guesses(robot, start, goal, obstacles, ga_options={"generations": 20})
    labels = [g["label"] for g in guesses]
    assert labels[:2] == ["shortest path", "GA path"]
    ms = multi_start(robot, start, goal, obstacles, guesses[:2], n=10, progress=False)
    assert all(s.converged for s in ms.solutions)
    assert ms.converged and ms.message == "2 of 2 converged"
    assert ms.best is ms.solutions[ms.best_index]
    assert [row["label"] for row in ms.table()] == labels[:2]


def test_cartesian_dynamics_pieces(robot):
    sysm = cartesian_mechanics(robot)
    assert sysm is cartesian_mechanics(robot)  # cached
    # the generalized force maps back to the torques through J^T (virtual work, (6.17))
    rng = np.random.default_rng(0)
    pa = robot.sample_workspace(4, seed=1)
    pb = pa + rng.normal(scale=0.01, size=pa.shape)
    pb = np.clip(pb, np.array(robot.workspace)[:, 0], np.array(robot.workspace)[:, 1])
    tau = rng.uniform(-30, 30, size=(4, 3))
    f = generalized_force(robot, pa, pb, tau)
    for k in range(4):
        j = robot.jacobian(robot.ik((pa[k] + pb[k]) / 2))
        np.testing.assert_allclose(j.T @ f[k], tau[k], rtol=1e-9, atol=1e-9)


def test_solution_velocities_vanish_at_the_ends(runs):
    sol = runs[1][3].best
    v = sol.velocities()
    assert v.shape == (11, 3)
    np.testing.assert_allclose(v[[0, -1]], 0.0, atol=1e-7)
    assert np.max(np.linalg.norm(v, axis=1)) > 2.0  # m/s: a fast motion in between


def test_geometry_helpers(planning_example):
    start, goal, (sq,), bounds = planning_example(1)
    p = initial_path([-0.08, -0.08, -0.34], [0.08, 0.08, -0.34], [sq], n=10, side="right")
    assert is_collision_free(p[:, :2], [sq]) and p[5, 0] > p[5, 1]
    assert np.allclose(initial_path([-0.08, 0.05, -0.34], [0.08, 0.05, -0.34], [sq], n=4)[:, 1], 0.05)
    exact = shortest_path(start, goal, [sq], bounds)
    r = resample_polyline(exact.points, 10)
    assert r.shape == (11, 2) and any(np.allclose(x, [0.0, 0.02]) or np.allclose(x, [0.02, 0.0]) for x in r)
    f = fillet_polyline([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], 0.2)
    assert np.allclose(f[0], [0, 0]) and np.allclose(f[-1], [1, 1]) and len(f) > 5
    assert np.linalg.norm(np.diff(f, axis=0), axis=1).sum() == pytest.approx(2 - 0.4 + np.pi * 0.1, abs=1e-3)


def test_the_certificate_requires_the_timed_curve_to_avoid_the_obstacles(robot, sppto_example):
    """A disc placed where the C² curve through the nodes bulges out, clear of every straight segment:
    the segments pass, the curve whose time certifies the solution does not, so the certificate fails."""
    import dataclasses

    from deltacourse.paths import CartesianPath
    from deltacourse.sppto import _distinct

    start, goal, obstacles = sppto_example(1)
    sol = sppto(robot, start, goal, obstacles, n=10)
    assert certify(robot, sol).passed
    pts = np.asarray(sol.points)
    curve = CartesianPath.from_waypoints(_distinct(pts), robot)
    dense = curve.position(np.linspace(0.0, curve.length, 4001))[:, :2]
    # the curve's point farthest from the polygon through the nodes
    w = np.linspace(0.0, 1.0, 401)[:, None]
    poly = np.concatenate([a + w * (b - a) for a, b in zip(pts[:-1, :2], pts[1:, :2])])
    gap = np.min(np.linalg.norm(dense[:, None] - poly[None], axis=2), axis=1)
    far = int(np.argmax(gap))
    assert gap[far] > 1e-5
    disc = Circle(tuple(dense[far]), 0.4 * gap[far])
    moved = dataclasses.replace(sol, problem=dataclasses.replace(sol.problem, obstacles=(disc,)))
    cert = certify(robot, moved)
    assert cert.collision_free and not cert.spline_collision_free
    assert not cert.passed and "C² curve" in cert.message


def test_a_two_step_timing_with_the_limits_at_the_nodes_only_fails_its_certificate(robot, sppto_example):
    """The 2 mm arcs of the shortest path change the curvature within a few intervals: timed by the phase
    plane (limits at the nodes), the motion needs far more torque between the nodes than the motors have,
    and the certificate says so; the default timing (time_optimal) passes, a little slower."""
    start, goal, obstacles = sppto_example(1)
    nodes = two_step(robot, start, goal, obstacles, fillet=0.002, timing="phase-plane")
    fine = two_step(robot, start, goal, obstacles, fillet=0.002)
    bad, good = certify(robot, nodes), certify(robot, fine)
    assert nodes.trajectory.method == "phase-plane" and fine.trajectory.method == "time-optimal"
    assert bad.smooth_torque_ratio <= 1 + 1e-6 < 1.1 < bad.torque_ratio  # fine at the nodes, not between them
    assert not bad.passed and "between the nodes" in bad.message
    assert good.passed, good.message
    assert bad.certified_time == pytest.approx(good.certified_time, rel=1e-12)  # the same certified timing
    assert nodes.total_time < fine.total_time == good.certified_time
    with pytest.raises(ValueError, match="timing"):
        two_step(robot, start, goal, obstacles, timing="dp")


def test_certificate_ok_is_a_read_only_alias_of_passed(runs):
    cert = runs[1][4][0]
    assert cert.passed is True and cert.ok is cert.passed
    with pytest.raises(AttributeError):
        cert.ok = False


def test_the_decision_vector_is_laid_out_by_name(robot, sppto_example):
    """One layout (deltacourse.nlp.Variables) gives the NLP's unknowns; the cache says whether it built."""
    from deltacourse.sppto import SPPTOProblem
    from deltacourse.sppto.program import _cached_nlp

    start, goal, obstacles = sppto_example(1)
    problem = SPPTOProblem.checked(robot, start, goal, obstacles, clearance=1e-3, weight_time=0.7)
    nlp, built = _cached_nlp(problem, 3)
    layout = [(b.name, b.shape, float(np.unique(b.scale_array())[0])) for b in nlp.variables.blocks]
    assert layout == [
        ("p", (3, 2), 0.1),
        ("tau", (3, 3), robot.tau_max),
        ("h", (1, 3), 0.01),
        ("phi", (1, 3), 1.0),
        ("d", (1, 3), 0.1),
    ]
    assert nlp.solver.size_in(0) == (nlp.variables.size, 1)
    assert built and nlp.build_time > 0
    again, built_again = _cached_nlp(problem, 3)
    assert again is nlp and not built_again
    # a cached solver reports no build time in the solution
    sol = sppto(robot, start, goal, obstacles, n=3, clearance=1e-3, weight_time=0.7, ipopt_options=None)
    assert sol.build_time == 0.0


def test_one_built_program_serves_moved_obstacles_weights_and_clearance(robot, sppto_example):
    """Obstacles, clearance and weights are parameters of the NLP: changing them builds nothing, and the
    solution follows the new values (the old path cuts the moved square, the new one clears it)."""
    start, goal, obstacles = sppto_example(1)
    base = sppto(robot, start, goal, obstacles, n=6)
    assert base.converged
    (sq,) = obstacles
    dx = -0.005  # towards the path, which passes the corner (0, 0.02)
    moved = [sq.shifted(dx, 0.0)]
    assert not pl.is_collision_free(base.points[:, :2], moved)
    warm = sppto(robot, start, goal, moved, n=6, warm_start=base)
    cold = sppto(robot, start, goal, moved, n=6)
    for sol in (warm, cold):
        assert sol.converged and sol.build_time == 0.0
        assert pl.is_collision_free(sol.points[:, :2], moved)
    # both are local optima of a nonconvex program; the warm start (IPOPT's barrier parameter starting small)
    # stays near where it started, which can be a neighbouring optimum
    assert warm.cost == pytest.approx(cold.cost, rel=2e-3)
    # warm-started at its own solution, a problem ends there at once
    again = sppto(robot, start, goal, obstacles, n=6, warm_start=base)
    assert again.cost == pytest.approx(base.cost, rel=1e-7) and again.iterations < base.iterations / 2
    # a four-cornered polygon has the rectangle's structure: the same program, the same solution
    quad = [pl.Polygon(sq.corners).shifted(dx, 0.0)]
    assert sppto(robot, start, goal, quad, n=6).cost == pytest.approx(cold.cost, rel=1e-9)
    # weights: a dearer metre gives a path no longer and a motion no faster
    heavy = sppto(robot, start, goal, obstacles, n=6, weight_length=2.0, warm_start=base)
    assert heavy.converged and heavy.build_time == 0.0
    assert heavy.cost == pytest.approx(2.0 * heavy.length + heavy.total_time, rel=1e-12)
    assert heavy.length <= base.length + 1e-9 and heavy.total_time >= base.total_time - 1e-9
    # clearance
    wide = sppto(robot, start, goal, obstacles, n=6, clearance=0.003, warm_start=base)
    assert wide.converged and wide.build_time == 0.0
    assert wide.min_distance >= 0.003 - 1e-7 and base.min_distance < 0.003


def test_one_built_program_serves_a_moved_and_a_grown_disc(robot, sppto_example):
    """A disc's centre and radius are parameters too: the re-solve builds nothing and the path, which the
    length weight pulls onto the obstacle, touches the new disc (the old path cuts it)."""
    start, goal, (disc,) = sppto_example(2)
    base = sppto(robot, start, goal, [disc], n=6)
    assert base.converged
    (x, y), r = disc.center, disc.radius
    for new in (disc.shifted(-0.005, 0.005), Circle((x, y), r + 0.005)):  # towards the path; larger
        assert not is_collision_free(base.points[:, :2], [new])
        sol = sppto(robot, start, goal, [new], n=6, warm_start=base)
        assert sol.converged and sol.build_time == 0.0
        assert is_collision_free(sol.points[:, :2], [new])
        assert abs(float(new.segment_distance(sol.points[:-1, :2], sol.points[1:, :2]).min())) < 1e-6


def _program_and_point(robot, problem, n: int, seed: int) -> tuple:
    """The built program of ``problem`` on ``n`` intervals, a random point ``x`` of its unknowns (nodes near
    the straight line, torques, steps and lines anywhere sensible), its parameters ``p`` and random
    multipliers ``(lam_f, lam_g)``."""
    from deltacourse.sppto.program import _cached_nlp, _parameter_values

    nlp, _ = _cached_nlp(problem, n)
    rng = np.random.default_rng(seed)
    line = np.linspace(problem.start, problem.goal, n + 1)[1:-1]
    values = {
        "p": (line + rng.uniform(-0.01, 0.01, line.shape)).T,
        "tau": rng.uniform(-1, 1, (3, n)) * robot.tau_max,
        "h": rng.uniform(0.01, 0.05, nlp.variables.blocks[2].shape),
        "phi": rng.uniform(-np.pi, np.pi, nlp.variables.blocks[3].shape),
        "d": rng.uniform(-0.05, 0.05, nlp.variables.blocks[4].shape),
    }
    x = nlp.variables.pack(values)
    lam = (rng.uniform(0.5, 2.0), rng.normal(size=len(nlp.lbg)))
    return nlp, x, _parameter_values(problem), lam


STRUCTURES = {
    "Example 1": (1, {}),
    "Example 2, equal steps": (2, {"equal_steps": True, "clearance": 0.002}),
    "two obstacles, nodes, free steps": (0, {"avoid": "nodes", "step_ratio": None, "weight_length": 2.0}),
    "large box (reachability margin), no obstacles": (-1, {"avoid": "none"}),
}


@pytest.mark.parametrize("name", STRUCTURES)
def test_assembled_derivatives_are_casadis_derivatives_of_the_program(name, robot, sppto_example):
    """IPOPT's Jacobian and Hessian of the Lagrangian are assembled from one interval's derivatives
    (``program._Intervals``); differentiating the program's own objective and constraints (CasADi's
    automatic differentiation of the whole function) gives the same matrices and sparsity patterns."""
    import casadi as ca

    from deltacourse import DeltaRobot
    from deltacourse.sppto import SPPTOProblem

    k, kw = STRUCTURES[name]
    if k > 0:
        start, goal, obstacles = sppto_example(k)
    else:
        start, goal = np.array([-0.06, 0.05, -0.42]), np.array([0.07, -0.04, -0.36])
        obstacles = [pl.Rectangle((-0.01, -0.01), (0.01, 0.02)), Circle((0.03, 0.0), 0.01)] if k == 0 else []
    rob = robot if k >= 0 else DeltaRobot(workspace=((-0.25, 0.25), (-0.25, 0.25), (-0.6, -0.2)))
    problem = SPPTOProblem.checked(rob, start, goal, obstacles, **kw)
    for n in (2, 5):
        nlp, x, p, (lam_f, lam_g) = _program_and_point(rob, problem, n, seed=n)
        X, P = ca.MX.sym("x", len(x)), ca.MX.sym("p", len(p))
        f, g = nlp.solver.oracle()(X, P)
        if k < 0:  # the reachability margin is part of this program, not of the D4-500's
            assert len(nlp.lbg) == 3 * (n + 1) + 3 * (n - 1) + 2 * n  # DEL, reachability, step ratio
        reference = ca.Function(
            "reference", [X, P], [ca.gradient(f, X), ca.jacobian(g, X), ca.hessian(lam_f * f + ca.dot(lam_g, g), X)[0]]
        )
        grad_ref, jac_ref, hess_ref = (np.array(m) for m in reference(x, p))
        grad = np.array(nlp.solver.get_function("nlp_grad_f")(x, p)[1]).ravel()
        jac = nlp.solver.get_function("nlp_jac_g")(x, p)[1]
        hess = nlp.solver.get_function("nlp_hess_l")(x, p, lam_f, lam_g)  # its upper triangle
        np.testing.assert_allclose(grad, grad_ref.ravel(), rtol=1e-12, atol=1e-12 * np.abs(grad_ref).max())
        np.testing.assert_allclose(np.array(jac), jac_ref, rtol=1e-10, atol=1e-12 * np.abs(jac_ref).max())
        np.testing.assert_allclose(np.array(hess), np.triu(hess_ref), rtol=1e-10, atol=1e-12 * np.abs(hess_ref).max())
        # the same patterns: IPOPT factors matrices of the same structure
        assert jac.sparsity() == reference.sparsity_out(1)
        assert hess.sparsity() == ca.triu(reference.sparsity_out(2))


def test_the_del_rows_of_the_program_are_the_dmoc_residuals_of_the_motion(robot, sppto_example):
    """The first ``3 (n + 1)`` constraints, summed from the intervals' terms, are the forced DEL equations and
    the rest conditions of :meth:`DiscreteMechanics.residual_matrix` with the forces (6.17), divided by the
    impulse ``0.01 s * tau_max / L_A``; the separating lines' margins follow."""
    import casadi as ca

    from deltacourse.sppto import SPPTOProblem
    from deltacourse.sppto.program import _motion

    start, goal, obstacles = sppto_example(1)
    problem = SPPTOProblem.checked(robot, start, goal, obstacles, clearance=0.001)
    n = 6
    nlp, x, p, _ = _program_and_point(robot, problem, n, seed=3)
    g = np.array(nlp.solver.get_function("nlp_g")(x, p)).ravel()
    points, tau, h, lines = _motion(nlp.variables.unpack(x), problem, n)
    forces = generalized_force(robot, points[:-1], points[1:], tau)
    r = cartesian_mechanics(robot).residual_matrix(ca.DM(points.T), ca.DM(forces.T), ca.DM(h).T)
    impulse = 0.01 * robot.tau_max / robot.la
    expected = np.array(r).ravel(order="F") / impulse
    np.testing.assert_allclose(g[: 3 * (n + 1)], expected, rtol=1e-10, atol=1e-10 * np.abs(expected).max())
    # the margins of both ends of each segment from its line, in cm (6.13)
    nx, ny, d = lines[0].T
    ends = [nx * points[:-1, 0] + ny * points[:-1, 1] - d, nx * points[1:, 0] + ny * points[1:, 1] - d]
    np.testing.assert_allclose(g[3 * (n + 1) : 3 * (n + 1) + 2 * n], (np.concatenate(ends) - 0.001) / 0.01, rtol=1e-12)
