"""Path planning in the plate's plane (ch. 4): geometry, exact optimum, PRM, GA."""

import math

import numpy as np
import pytest

from deltacourse.planning import (
    WORKSPACE_XY,
    Circle,
    Polygon,
    Rectangle,
    build_roadmap,
    ga,
    is_collision_free,
    path_length,
    prm,
    segments_collision_free,
    shortest_path,
    smooth_path,
)

START, GOAL = (-0.08, -0.08), (0.08, 0.08)
BOUNDS = ((-0.11074, 0.11074), (-0.11074, 0.11074))
EX1 = [Rectangle((0.0, 0.0), (0.02, 0.02))]
EX2 = [Rectangle((0.02, 0.0), (0.04, 0.02)), Circle((-0.04, 0.0), 0.02)]
GA_EX1 = dict(generations=200, population=15, elitism=0.2, mutation=0.015, crossover=0.75)  # Table 4.1
GA_EX2 = dict(generations=50, population=25, elitism=0.16, mutation=0.015, crossover=0.75)  # Table 4.4
RING = [  # closed frame around (0.05, 0.05)
    Rectangle((0.03, 0.03), (0.035, 0.07)),
    Rectangle((0.065, 0.03), (0.07, 0.07)),
    Rectangle((0.03, 0.03), (0.07, 0.035)),
    Rectangle((0.03, 0.065), (0.07, 0.07)),
]


def test_workspace_constant_is_the_d4_500_box():
    assert np.allclose(WORKSPACE_XY, BOUNDS)


# --------------------------------------------------------------------------- exact optimum
def test_exact_example1():
    res = shortest_path(START, GOAL, EX1, BOUNDS)
    assert res.success and res.method == "exact"
    assert abs(res.length - 0.22806) < 1e-5
    assert abs(res.length - (math.hypot(0.08, 0.10) + math.hypot(0.08, 0.06))) < 1e-12
    assert len(res.points) == 3
    corner = res.points[1]
    assert np.allclose(corner, (0.0, 0.02)) or np.allclose(corner, (0.02, 0.0))
    assert is_collision_free(res.points, EX1)


def test_exact_circle_tangent_arc_tangent():
    disc = [Circle((0.0, 0.0), 0.03)]
    res = shortest_path(START, GOAL, disc, BOUNDS)
    assert abs(res.length - 0.234276) < 1e-6
    d, r = math.hypot(0.08, 0.08), 0.03
    closed_form = 2 * math.sqrt(d * d - r * r) + r * 2 * math.asin(r / d)
    assert abs(res.length - closed_form) < 1e-12
    # the sampled arc hugs the circle from outside: free, a little longer than the exact arc
    assert is_collision_free(res.points, disc)
    assert res.length <= path_length(res.points) < res.length * (1 + 1e-4)
    assert np.allclose(res.points[[0, -1]], [START, GOAL])


def test_exact_with_clearance_matches_closed_form():
    """Clearance c rounds the square's corner (0, 0.02) into an arc of radius c."""
    c = 0.005
    res = shortest_path(START, GOAL, EX1, BOUNDS, clearance=c)
    C, S, G = np.array([0.0, 0.02]), np.array(START), np.array(GOAL)
    d1, d2 = np.linalg.norm(S - C), np.linalg.norm(G - C)
    alpha = math.acos((S - C) @ (G - C) / (d1 * d2))
    turn = math.pi - alpha + math.asin(c / d1) + math.asin(c / d2)
    expected = math.sqrt(d1**2 - c**2) + math.sqrt(d2**2 - c**2) + c * turn
    assert abs(res.length - expected) < 1e-12
    assert is_collision_free(res.points, EX1, clearance=c * (1 - 1e-9))
    assert not is_collision_free(res.points, EX1, clearance=c * 1.01)


def test_polygon_and_rectangle_give_the_same_optimum():
    square = Polygon([(0.0, 0.0), (0.0, 0.02), (0.02, 0.02), (0.02, 0.0)])  # clockwise on purpose
    for c in (0.0, 0.003):
        a = shortest_path(START, GOAL, EX1, BOUNDS, clearance=c).length
        b = shortest_path(START, GOAL, [square], BOUNDS, clearance=c).length
        assert abs(a - b) < 1e-12


def test_example2_optimum_depends_on_clearance():
    straight = math.hypot(0.16, 0.16)
    at0 = shortest_path(START, GOAL, EX2, BOUNDS).length  # the diagonal only grazes a corner
    assert abs(at0 - straight) < 1e-12
    lengths = [shortest_path(START, GOAL, EX2, BOUNDS, clearance=c).length for c in (0.001, 0.002, 0.005)]
    assert straight < lengths[0] < lengths[1] < lengths[2] < 0.2270


def test_no_obstacles_gives_the_straight_line():
    s, g = (-0.1, 0.03), (0.09, -0.05)
    d = math.dist(s, g)
    ex = shortest_path(s, g, [], BOUNDS)
    assert ex.points.shape == (2, 2) and abs(ex.length - d) < 1e-15
    assert abs(prm(s, g, [], BOUNDS, seed=1).length - d) < 1e-12
    assert abs(ga(s, g, [], BOUNDS, generations=20, seed=1).length - d) < 1e-9


def test_goal_walled_in_returns_failure_not_exception():
    goal = (0.05, 0.05)
    results = [
        shortest_path(START, goal, RING, BOUNDS),
        prm(START, goal, RING, BOUNDS, n_nodes=100, max_rounds=2),
        ga(START, goal, RING, BOUNDS, generations=5, init_batches=2),
    ]
    for res in results:
        assert not res.success
        assert res.points.shape == (0, 2) and res.length == math.inf
        assert res.message


# --------------------------------------------------------------------------- collision checks
def test_segment_crossing_a_corner_is_caught_although_both_nodes_are_free():
    sq = EX1[0]
    pts = np.array([(-0.005, 0.01), (0.01, 0.03)])
    assert not sq.contains(pts).any()
    assert not is_collision_free(pts, EX1)
    # a path *through* the corner or *along* an edge touches only: free at clearance 0, not with a margin
    assert is_collision_free([START, (0.0, 0.02), GOAL], EX1)
    along = [(-0.01, 0.02), (0.03, 0.02)]
    assert is_collision_free(along, EX1)
    assert not is_collision_free(along, EX1, clearance=1e-6)
    assert is_collision_free([(0.01, 0.021)], EX1, clearance=0.0009)       # a single point
    assert not is_collision_free([(0.01, 0.021)], EX1, clearance=0.0011)


def test_bounds_are_checked():
    assert is_collision_free([(0.1, 0.1), (0.11074, -0.11074)], [], bounds=BOUNDS)
    assert not is_collision_free([(0.1, 0.1), (0.12, 0.0)], [], bounds=BOUNDS)


def test_segment_distance_agrees_with_dense_sampling():
    rng = np.random.default_rng(7)
    shapes = [Rectangle((-0.02, -0.01), (0.03, 0.02)), Circle((0.01, -0.02), 0.015),
              Polygon([(-0.03, -0.03), (0.02, -0.04), (0.04, 0.01), (-0.01, 0.03)])]
    a = rng.uniform(-0.08, 0.08, (200, 2))
    b = rng.uniform(-0.08, 0.08, (200, 2))
    t = np.linspace(0.0, 1.0, 2001)
    samples = a[:, None, :] + t[None, :, None] * (b - a)[:, None, :]
    for shape in shapes:
        exact = shape.segment_distance(a, b)
        sampled = shape.distance(samples.reshape(-1, 2)).reshape(samples.shape[:2]).min(axis=1)
        step = np.linalg.norm(b - a, axis=1) / 2000
        assert np.all(exact <= sampled + 1e-15)
        assert np.all(sampled - exact <= step + 1e-15)
        hit = shape.intersects_segments(a, b, clearance=0.004)
        assert np.array_equal(hit, exact < 0.004)
        assert np.array_equal(~hit, segments_collision_free(a, b, [shape], clearance=0.004))


# --------------------------------------------------------------------------- random scenes
def _random_scene(seed):
    """1-4 random rectangles / circles, start and goal free, the straight line blocked."""
    rng = np.random.default_rng(seed)
    obstacles = []
    for _ in range(rng.integers(1, 5)):
        if rng.random() < 0.5:
            lo = rng.uniform(-0.09, 0.07, 2)
            obstacles.append(Rectangle(tuple(lo), tuple(lo + rng.uniform(0.01, 0.05, 2))))
        else:
            obstacles.append(Circle(tuple(rng.uniform(-0.08, 0.08, 2)), float(rng.uniform(0.005, 0.03))))
    clearance = 0.0 if seed % 2 == 0 else 0.002
    for _ in range(1000):
        s, g = rng.uniform(-0.1, 0.1, (2, 2))
        if any(o.contains(p, clearance) for o in obstacles for p in (s, g)):
            continue
        if not is_collision_free([s, g], obstacles, clearance):
            break
    return s, g, obstacles, clearance


@pytest.mark.parametrize("seed", range(20))
def test_random_scene_every_path_is_free_and_no_shorter_than_the_optimum(seed):
    s, g, obstacles, c = _random_scene(seed)
    best = shortest_path(s, g, obstacles, BOUNDS, clearance=c)
    assert best.success
    assert is_collision_free(best.points, obstacles, max(c - 1e-9, 0.0), BOUNDS)
    assert best.length <= path_length(best.points) <= best.length * (1 + 1e-4)
    for res in (prm(s, g, obstacles, BOUNDS, seed=seed, clearance=c),
                prm(s, g, obstacles, BOUNDS, seed=seed, clearance=c, smooth=False),
                ga(s, g, obstacles, BOUNDS, seed=seed, clearance=c)):
        assert res.success, res.message
        assert np.allclose(res.points[[0, -1]], [s, g])
        assert is_collision_free(res.points, obstacles, c, BOUNDS)
        assert res.length >= best.length - 1e-9
        assert abs(res.length - path_length(res.points)) < 1e-12


# --------------------------------------------------------------------------- GA and PRM quality
@pytest.mark.parametrize("obstacles, params, clearance", [
    (EX1, GA_EX1, 0.0),
    (EX2, GA_EX2, 0.0),     # optimum = the straight line touching the rectangle's corner
    (EX2, GA_EX2, 0.001),   # 1 mm clearance: the path has to bend round the rounded corner
])
def test_ga_best_of_five_within_half_a_percent(obstacles, params, clearance):
    opt = shortest_path(START, GOAL, obstacles, BOUNDS, clearance=clearance).length
    runs = [ga(START, GOAL, obstacles, BOUNDS, seed=k, clearance=clearance, **params) for k in range(5)]
    lengths = np.array([r.length for r in runs])
    assert all(r.success and is_collision_free(r.points, obstacles, clearance, BOUNDS) for r in runs)
    assert lengths.min() >= opt - 1e-9
    assert lengths.min() <= 1.005 * opt


def test_ga_without_the_straightening_operator_still_works():
    opt = shortest_path(START, GOAL, EX1, BOUNDS).length
    runs = [ga(START, GOAL, EX1, BOUNDS, seed=k, straighten=False, **GA_EX1) for k in range(5)]
    assert all(is_collision_free(r.points, EX1) for r in runs)
    assert opt - 1e-9 <= min(r.length for r in runs) <= 1.01 * opt


def test_ga_history_and_bookkeeping():
    res = ga(START, GOAL, EX1, BOUNDS, seed=3, **GA_EX1)
    assert res.method == "ga" and res.success
    assert res.history.shape == (201,)
    assert np.all(np.diff(res.history) <= 0)           # elitism keeps the best
    assert res.history[-1] == pytest.approx(res.raw_length, abs=0)
    assert abs(res.length - res.raw_length) < 1e-11     # the post-step does not shorten
    assert res.n_evaluations == 15 + 200 * (15 - 3)
    assert res.history[0] > res.history[-1]


def test_ga_roadmap_initialisation_fallback():
    res = ga(START, GOAL, EX1, BOUNDS, seed=0, init_batches=0, **GA_EX1)
    assert res.success and "roadmap" in res.message
    assert is_collision_free(res.points, EX1, bounds=BOUNDS)


@pytest.mark.parametrize("obstacles", [EX1, EX2], ids=["ex1", "ex2"])
def test_prm_best_of_five_smoothed_within_two_percent(obstacles):
    opt = shortest_path(START, GOAL, obstacles, BOUNDS).length
    runs = [prm(START, GOAL, obstacles, BOUNDS, n_nodes=200, k=10, seed=k) for k in range(5)]
    assert all(r.success and is_collision_free(r.points, obstacles, bounds=BOUNDS) for r in runs)
    assert all(opt - 1e-9 <= r.length <= r.raw_length + 1e-15 for r in runs)
    assert min(r.length for r in runs) <= 1.02 * opt


def test_dense_prm_approaches_the_optimum():
    c = 0.002
    opt = shortest_path(START, GOAL, EX2, BOUNDS, clearance=c).length
    res = prm(START, GOAL, EX2, BOUNDS, n_nodes=3000, k=15, seed=0, clearance=c)
    assert opt - 1e-9 <= res.length <= 1.01 * opt


def test_roadmap_learning_phase():
    rm = build_roadmap(EX2, BOUNDS, n_nodes=150, k=8, seed=5)
    assert rm.nodes.shape == (150, 2)
    assert not any(o.contains(rm.nodes).any() for o in EX2)
    g = rm.graph.tocoo()
    assert (rm.graph != rm.graph.T).nnz == 0
    assert np.allclose(g.data, np.linalg.norm(rm.nodes[g.row] - rm.nodes[g.col], axis=1))
    assert segments_collision_free(rm.nodes[g.row], rm.nodes[g.col], EX2).all()
    assert rm.n_edges >= 150 * 8 / 2 * 0.8          # most k-NN links are free in this open scene
    again = build_roadmap(EX2, BOUNDS, n_nodes=150, k=8, seed=5)
    assert np.array_equal(rm.nodes, again.nodes)
    q = rm.query(START, GOAL, smooth=False)
    assert q.success and q.roadmap is rm and abs(q.length - q.raw_length) < 1e-15
    assert prm(START, GOAL, EX2, BOUNDS, n_nodes=150, k=8, seed=5, smooth=False).length == q.length


def test_prm_grows_a_too_sparse_roadmap():
    wall = [Rectangle((-0.005, -0.11074), (0.005, -0.005)), Rectangle((-0.005, 0.005), (0.005, 0.11074))]
    runs = [prm(START, GOAL, wall, BOUNDS, n_nodes=20, k=5, seed=s, max_rounds=8) for s in range(10)]
    grown = [r for r in runs if "growth" in r.message]
    assert grown, "20 nodes rarely see through a 1 cm gap: some seeds must grow the roadmap"
    assert all(r.roadmap.n_nodes > 20 for r in grown)
    assert all(is_collision_free(r.points, wall) for r in runs if r.success)
    assert all(r.points.shape == (0, 2) and "rounds" in r.message for r in runs if not r.success)


def test_smoothing_never_lengthens_and_never_collides():
    for seed in range(5):
        raw = prm(START, GOAL, EX2, BOUNDS, seed=seed, smooth=False, clearance=0.001)
        smooth = smooth_path(raw.points, EX2, clearance=0.001, bounds=BOUNDS)
        assert is_collision_free(smooth, EX2, 0.001, BOUNDS)
        assert path_length(smooth) <= path_length(raw.points) + 1e-15
        assert np.allclose(smooth[[0, -1]], raw.points[[0, -1]])
    with pytest.raises(ValueError, match="collision-free"):
        smooth_path([START, GOAL], EX1)


# --------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("planner", [shortest_path, prm, ga])
def test_start_or_goal_inside_an_obstacle_raises(planner):
    with pytest.raises(ValueError, match="start"):
        planner((0.01, 0.01), GOAL, EX1, BOUNDS)
    with pytest.raises(ValueError, match="goal"):
        planner(START, (0.03, 0.01), EX2, BOUNDS)
    with pytest.raises(ValueError, match="goal"):          # free, but not with the clearance
        planner(START, (0.021, 0.01), EX1, BOUNDS, clearance=0.002)
    with pytest.raises(ValueError, match="outside the bounds"):
        planner(START, (0.2, 0.0), EX1, BOUNDS)


@pytest.mark.parametrize("kwargs, match", [
    (dict(start=(0.0, 0.0, 0.0)), "start"),
    (dict(goal=(np.nan, 0.0)), "goal"),
    (dict(bounds=((0.1, -0.1), (-0.1, 0.1))), "bounds"),
    (dict(bounds=(0.1, 0.1)), "bounds"),
    (dict(clearance=-0.001), "clearance"),
])
def test_bad_arguments_raise(kwargs, match):
    args = dict(start=START, goal=GOAL, obstacles=EX1, bounds=BOUNDS) | kwargs
    for planner in (shortest_path, prm, ga):
        with pytest.raises(ValueError, match=match):
            planner(**args)


def test_bad_obstacles_and_parameters_raise():
    with pytest.raises(ValueError):
        Rectangle((0.0, 0.0), (0.0, 0.02))
    with pytest.raises(ValueError):
        Rectangle((0.0, 0.0), (0.02, np.inf))
    with pytest.raises(ValueError):
        Circle((0.0, 0.0), -0.01)
    with pytest.raises(ValueError, match="convex"):
        Polygon([(0, 0), (1, 0), (0.2, 0.2), (0, 1)])
    with pytest.raises(TypeError):
        shortest_path(START, GOAL, [((0, 0), (1, 1))], BOUNDS)
    with pytest.raises(ValueError, match="shape"):
        is_collision_free([[0.0, 0.0, 0.0]], EX1)
    with pytest.raises(ValueError, match="elitism"):
        ga(START, GOAL, EX1, BOUNDS, elitism=1.0)
    with pytest.raises(ValueError, match="mutation"):
        ga(START, GOAL, EX1, BOUNDS, mutation=1.5)
