"""Tree planners: the rapidly-exploring random tree (RRT) and its asymptotically optimal variant RRT*.

The course teaches them in its sections 4.6 and 4.7.

Neither is in the thesis; they are the other family of sampling-based planners beside the PRM.
A tree grows from the start, one random sample at a time:

* :func:`_samples` draws the samples: uniform in the free space (:func:`~.roadmap.sample_free`), for
  the RRT with probability ``goal_bias`` the goal instead;
* :func:`_nearest` finds the tree's node nearest to a sample, :func:`_steer` moves from it towards the
  sample by at most the step ``eta``;
* :func:`_extend` adds the new node if the segment to it is free (LaValle 1998, 2006); the segments
  are checked by the scene's :class:`~.geometry._SceneCheck`, built once per run;
* RRT* (Karaman & Frazzoli 2011) takes the nodes within the shrinking radius
  ``r = min(r_0 (log n / n)^(1/2), eta)`` of the new node ((4.3) of the course, :func:`_radius`), joins the
  new node to the one of them that gives it the shortest route from the start (:func:`_choose_parent`),
  and hands every neighbour a shorter route through the new node where there is one (:func:`_rewire_mask`,
  :func:`_rewire`); the steered segment and the segments to all neighbours are checked in one batch;
* the goal is joined exactly, from a node within ``eta`` of it that sees it (:func:`_goal_links`).

:func:`rrt` returns the first path found; :func:`rrt_star` keeps improving until the sample budget
is spent and returns the shortest path into the goal region. Both return a
:class:`~.result.PlanResult` whose ``roadmap`` is the final :class:`Tree`; RRT*'s ``history`` holds
the best length after every sample (``inf`` before the first path).

The nearest nodes are found by brute force over the tree's preallocated node array, one vectorized
distance computation per query: the tree grows by one node per sample, and at the sizes used here
that is faster than rebuilding a k-d tree.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from .._checks import count, fraction, positive
from .._checks import seed as check_seed
from .geometry import ArrayLike, Obstacle, _SceneCheck, path_length
from .result import PlanResult, Query, _failure, _trivial, _verified
from .roadmap import sample_free

__all__ = ["Tree", "rrt", "rrt_star"]

#: Samples drawn per call of :func:`sample_free`: a fixed chunk, so that a run with a larger budget
#: sees the same first samples as one with a smaller budget (same seed).
_CHUNK = 64

#: The collision check of a run: which segments ``[a_i, b_i]`` (rows of two ``(m, 2)`` arrays) are free.
_FreeCheck = Callable[[np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True, eq=False)
class Tree:
    """A planner's tree at the end of its run.

    Attributes
    ----------
    nodes : (n, 2) array
        The nodes (m); ``nodes[0]`` is the start.
    parent : (n,) int array
        Index of each node's parent; ``-1`` for the root.
    cost : (n,) array
        Length of the route from the start to each node along the tree (m).
    n_samples : int
        Samples drawn before the run stopped.

    Examples
    --------
    >>> t = Tree(np.array([[0.0, 0.0], [0.03, 0.04]]), np.array([-1, 0]), np.array([0.0, 0.05]), 1)
    >>> t.n_nodes, t.route(1).tolist()
    (2, [[0.0, 0.0], [0.03, 0.04]])
    """

    nodes: np.ndarray
    parent: np.ndarray
    cost: np.ndarray
    n_samples: int

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    def edges(self) -> tuple[np.ndarray, np.ndarray]:
        """The tree's edges as two arrays of end points ``(parents, children)``, for drawing."""
        child = np.flatnonzero(self.parent >= 0)
        return self.nodes[self.parent[child]], self.nodes[child]

    def route(self, i: int) -> np.ndarray:
        """The nodes from the root to node ``i`` along the tree."""
        order = [count(i, "i (a node of the tree)", 0, self.n_nodes - 1)]
        while self.parent[order[-1]] >= 0:
            order.append(int(self.parent[order[-1]]))
        return self.nodes[order[::-1]]


class _Growing:
    """The tree while it grows: preallocated arrays for ``capacity`` nodes and each node's children."""

    def __init__(self, root: np.ndarray, capacity: int) -> None:
        self.xy = np.empty((2, capacity))  # the x and the y of the nodes, each contiguous for distances()
        self.nodes = self.xy.T  # the same memory, one node per row
        self.nodes[0] = root
        self.parent = np.full(capacity, -1, dtype=int)
        self.cost = np.zeros(capacity)
        self.children: list[set[int]] = [set()]
        self.n = 1

    def distances(self, x: np.ndarray) -> np.ndarray:
        """Distances from ``x`` to every node (brute force, one vectorized pass)."""
        dx, dy = self.xy[0, : self.n] - x[0], self.xy[1, : self.n] - x[1]
        return np.sqrt(dx * dx + dy * dy)

    def add(self, x: np.ndarray, parent: int, cost: float) -> int:
        i = self.n
        self.nodes[i], self.parent[i], self.cost[i] = x, parent, cost
        self.children.append(set())
        self.children[parent].add(i)
        self.n += 1
        return i

    def reparent(self, j: int, new_parent: int, new_cost: float) -> None:
        """Hang node ``j`` on ``new_parent``; the costs of its whole subtree drop by the same amount."""
        self.children[self.parent[j]].discard(j)
        self.children[new_parent].add(j)
        self.parent[j] = new_parent
        drop = self.cost[j] - new_cost
        stack = [j]
        while stack:
            k = stack.pop()
            self.cost[k] -= drop
            stack.extend(self.children[k])

    def frozen(self, n_samples: int) -> Tree:
        n = self.n
        return Tree(self.nodes[:n].copy(), self.parent[:n].copy(), self.cost[:n].copy(), int(n_samples))


# ----------------------------------------------------------------------------
# the steps
# ----------------------------------------------------------------------------
def _samples(rng: np.random.Generator, q: Query, goal_bias: float) -> Iterator[np.ndarray]:
    """Endless stream of samples: uniform in the free space; with probability ``goal_bias`` the goal."""
    while True:
        batch = sample_free(rng, _CHUNK, q.obstacles, q.clearance, q.bounds)
        to_goal = rng.random(_CHUNK) < goal_bias
        for x, g in zip(batch, to_goal):
            yield q.goal if g else x


def _steer(x_from: np.ndarray, x_to: np.ndarray, step: float) -> np.ndarray:
    """The point reached from ``x_from`` towards ``x_to`` by at most ``step``: ``x_to`` itself if closer.

    >>> _steer(np.array([0.0, 0.0]), np.array([0.375, 0.5]), 0.3125).tolist()
    [0.1875, 0.25]
    >>> _steer(np.array([0.0, 0.0]), np.array([0.03, 0.04]), 0.1).tolist()
    [0.03, 0.04]
    """
    d = x_to - x_from
    dist = math.hypot(d[0], d[1])
    if dist <= step:
        return x_to.copy()
    return x_from + (step / dist) * d


def _nearest(tree: _Growing, x: np.ndarray) -> tuple[int, float]:
    """The tree's node nearest to ``x`` and its distance."""
    dist = tree.distances(x)
    i = int(np.argmin(dist))
    return i, float(dist[i])


def _extend(tree: _Growing, x: np.ndarray, free: _FreeCheck, step: float) -> int | None:
    """RRT's extend: steer from the nearest node towards ``x``; add the new node if the segment is free."""
    near, dist = _nearest(tree, x)
    x_new = _steer(tree.nodes[near], x, step)
    if dist == 0.0 or not free(tree.nodes[near][None], x_new[None])[0]:
        return None
    return tree.add(x_new, near, tree.cost[near] + min(dist, step))


def _radius(n: int, r0: float, step: float) -> float:
    """RRT*'s neighbourhood radius ``r = min(r_0 (log n / n)^(1/2), eta)`` (4.3) for a tree of ``n`` nodes.

    >>> round(_radius(1000, 0.3, 0.05), 5)
    0.02493
    """
    return min(r0 * math.sqrt(math.log(n) / n), step)


def _choose_parent(tree: _Growing, near: np.ndarray, dist: np.ndarray, free: np.ndarray) -> tuple[int, float]:
    """Of the visible neighbours (at ``dist`` from the new point), the one that gives it the shortest route."""
    via = np.where(free, tree.cost[near] + dist, np.inf)
    k = int(np.argmin(via))
    return int(near[k]), float(via[k])


def _rewire_mask(cost_new: float, cost_near: np.ndarray, dist_near: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Which neighbours get a strictly shorter route through the new node (cost ``cost_new``).

    >>> _rewire_mask(0.1, np.array([0.3, 0.12, 0.3]), np.array([0.05, 0.05, 0.05]), np.array([True, True, False]))
    array([ True, False, False])
    """
    return free & (cost_new + dist_near < cost_near)


def _rewire(tree: _Growing, i_new: int, near: np.ndarray, dist: np.ndarray, free: np.ndarray) -> None:
    """Hang every neighbour that gets a shorter route through node ``i_new`` onto it."""
    c = tree.cost[i_new]
    better = _rewire_mask(c, tree.cost[near], dist, free)
    # a neighbour in the subtree of one rewired before it still gains: its new cost is c + (a route
    # from the new node to it) >= c + its distance, by the triangle inequality
    for j, d in zip(near[better], dist[better]):
        tree.reparent(int(j), i_new, c + float(d))


def _goal_links(tree: _Growing, i: int, goal: np.ndarray, free: _FreeCheck, step: float) -> float | None:
    """Distance from node ``i`` to the goal if the goal is within ``step`` and the segment is free."""
    d = float(np.linalg.norm(goal - tree.nodes[i]))
    if d > step or not free(tree.nodes[i][None], goal[None])[0]:
        return None
    return d


def _path(tree: Tree, i: int, goal: np.ndarray) -> np.ndarray:
    """The route start -> node ``i`` along the tree, then the goal (once, if ``i`` is not the goal)."""
    pts = tree.route(i)
    return pts if np.array_equal(pts[-1], goal) else np.vstack([pts, goal])


#: the largest sample budget of a tree (its nodes are searched by brute force: some seconds)
MAX_SAMPLES = 100_000


def _check_settings(step: float, max_samples: int, seed) -> tuple[float, int, np.random.Generator]:
    """The checked step, sample budget and the random stream of a tree planner."""
    step = positive(step, "step")
    n = count(max_samples, "max_samples", 1, MAX_SAMPLES, "a tree that large covers the plane more finely than needed")
    return step, n, np.random.default_rng(check_seed(seed))


# ----------------------------------------------------------------------------
# the planners
# ----------------------------------------------------------------------------
def rrt(
    start: ArrayLike,
    goal: ArrayLike,
    obstacles: Iterable[Obstacle],
    bounds,
    *,
    clearance: float = 0.0,
    step: float = 0.01,
    goal_bias: float = 0.05,
    max_samples: int = 5000,
    seed: int | None = 0,
) -> PlanResult:
    """Plan with a rapidly-exploring random tree (RRT, LaValle 1998, 2006); the first path found.

    The tree grows from ``start``: each sample (uniform in the free space, the goal itself with
    probability ``goal_bias``) pulls the nearest node a step of at most ``step`` towards it, and the
    new node joins the tree if that segment is free. As soon as a node lies within ``step`` of the
    goal and sees it, the goal is joined and the route along the tree is returned. Large empty
    regions have large Voronoi cells, which catch most samples: the tree grows into the unexplored
    space first (the Voronoi bias).

    Parameters
    ----------
    start, goal : (2,) array_like
        End points (m); ``ValueError`` if outside ``bounds`` or inside an obstacle.
    obstacles, bounds, clearance
        The scene, as in :func:`~deltacourse.planning.prm`.
    step : float
        Largest length ``eta`` (m) of a new edge.
    goal_bias : float
        Probability in [0, 1) that a sample is the goal.
    max_samples : int
        Sample budget, at most :data:`MAX_SAMPLES`; no path by then gives ``converged=False``.
    seed : int or None
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    PlanResult
        ``method="rrt"``; ``roadmap`` is the final :class:`Tree`, ``n_evaluations`` the number of
        collision-checked segments.

    Examples
    --------
    >>> from deltacourse.planning import Rectangle, WORKSPACE_XY, is_collision_free
    >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
    >>> res = rrt((-0.08, -0.08), (0.08, 0.08), [sq], WORKSPACE_XY, seed=1)
    >>> res.converged, is_collision_free(res.points, [sq]), res.points[-1].tolist()
    (True, True, [0.08, 0.08])
    """
    q = Query.checked(start, goal, obstacles, bounds, clearance)
    step, budget, rng = _check_settings(step, max_samples, seed)
    goal_bias = fraction(goal_bias, "goal_bias", high_open=True)
    if q.coincide:
        return _trivial("rrt", q)
    tree, free = _Growing(q.start, budget + 1), _SceneCheck(q.obstacles, q.clearance, q.bounds).free
    checks, drawn, end = 1, 0, 0 if _goal_links(tree, 0, q.goal, free, step) is not None else None
    samples = _samples(rng, q, goal_bias)
    while end is None and drawn < budget:
        drawn += 1
        i = _extend(tree, next(samples), free, step)
        checks += 1
        if i is not None:
            checks += 1
            end = i if _goal_links(tree, i, q.goal, free, step) is not None else None
    final = tree.frozen(drawn)
    if end is None:
        return _failure(
            "rrt",
            f"no path after {drawn} samples: none of the tree's {final.n_nodes} nodes came within "
            f"step {step:g} m of the goal with a free segment",
            q.clearance,
            n_evaluations=checks,
            roadmap=final,
        )
    pts = _path(final, end, q.goal)
    msg = f"first path after {drawn} samples, through {len(pts) - 2} nodes of a tree of {final.n_nodes}"
    result = PlanResult(
        pts, path_length(pts), "rrt", True, msg, n_evaluations=checks, roadmap=final, clearance=q.clearance
    )
    return _verified(result, q)


def _star_step(tree: _Growing, x: np.ndarray, free: _FreeCheck, step: float, r0: float) -> tuple[int | None, int]:
    """One sample of RRT*: steer, choose the parent among the neighbours, rewire them.

    The steered segment (nearest node -> new point) and the segments from the new point to its
    neighbours are checked in one batch; if the first is blocked the rest are not used, and only it
    counts. Returns the new node (None if none was added) and the number of segments checked.
    """
    nearest, dist = _nearest(tree, x)
    if dist == 0.0:
        return None, 0
    x_new = _steer(tree.nodes[nearest], x, step)
    d_new = tree.distances(x_new)
    near = np.flatnonzero(d_new <= _radius(tree.n + 1, r0, step))
    near = near if nearest in near else np.append(near, nearest)
    a, b = np.empty((1 + len(near), 2)), np.empty((1 + len(near), 2))
    a[0], b[0] = tree.nodes[nearest], x_new  # the steered segment,
    a[1:], b[1:] = x_new, tree.nodes[near]  # then from the new point to each neighbour
    ok = free(a, b)
    if not ok[0]:
        return None, 1
    d_near, free_near = d_new[near], ok[1:]
    parent, cost = _choose_parent(tree, near, d_near, free_near)
    i = tree.add(x_new, parent, cost)
    _rewire(tree, i, near, d_near, free_near)
    return i, 1 + len(near)


def rrt_star(
    start: ArrayLike,
    goal: ArrayLike,
    obstacles: Iterable[Obstacle],
    bounds,
    *,
    clearance: float = 0.0,
    step: float = 0.04,
    radius: float = 0.3,
    max_samples: int = 1000,
    seed: int | None = 0,
) -> PlanResult:
    """Plan with RRT* (Karaman & Frazzoli 2011): a tree that keeps shortening its routes.

    Every sample is steered from the nearest node by at most ``step`` (``eta``), as in :func:`rrt`. The
    new node then looks at every node within ``r = min(r_0 (log n / n)^(1/2), eta)`` of it (4.3), ``n``
    the number of nodes: it joins the visible one that gives it the shortest route from the start
    (choose-parent), and every visible neighbour whose route through the new node is shorter is hung
    onto it (rewire), with the costs of its subtree updated. With ``r_0`` large enough (the theorem's
    threshold grows with the square root of the free area) the best path converges to the optimum as
    the number of samples grows (asymptotic optimality). The run uses the whole sample budget and
    returns the shortest route into the goal region: a node within ``step`` of the goal that sees it,
    then the goal.

    Parameters
    ----------
    start, goal : (2,) array_like
        End points (m); ``ValueError`` if outside ``bounds`` or inside an obstacle.
    obstacles, bounds, clearance
        The scene, as in :func:`~deltacourse.planning.prm`.
    step : float
        Largest length ``eta`` (m) of a new edge, and the cap of the radius.
    radius : float
        The constant ``r_0`` (m) of the shrinking radius ``r`` (4.3).
    max_samples : int
        Sample budget, at most :data:`MAX_SAMPLES`.
    seed : int or None
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    PlanResult
        ``method="rrt*"``; ``roadmap`` is the final :class:`Tree`, ``history[k]`` the best length
        after ``k + 1`` samples (``inf`` before the first path), ``n_evaluations`` the number of
        collision-checked segments.

    Examples
    --------
    >>> from deltacourse.planning import Rectangle, WORKSPACE_XY, is_collision_free, shortest_path
    >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
    >>> res = rrt_star((-0.08, -0.08), (0.08, 0.08), [sq], WORKSPACE_XY, seed=1)
    >>> opt = shortest_path((-0.08, -0.08), (0.08, 0.08), [sq], WORKSPACE_XY).length
    >>> res.converged, is_collision_free(res.points, [sq]), 1.0 <= res.length / opt < 1.05
    (True, True, True)
    >>> bool(np.all(np.diff(res.history[np.isfinite(res.history)]) <= 0))    # never gets worse
    True
    """
    q = Query.checked(start, goal, obstacles, bounds, clearance)
    step, budget, rng = _check_settings(step, max_samples, seed)
    r0 = positive(radius, "radius")
    if q.coincide:
        return _trivial("rrt*", q)
    tree, free = _Growing(q.start, budget + 1), _SceneCheck(q.obstacles, q.clearance, q.bounds).free
    samples = _samples(rng, q, 0.0)
    ends, to_goal = np.empty(0, dtype=int), np.empty(0)  # nodes that see the goal from within step, their distances
    if (d0 := _goal_links(tree, 0, q.goal, free, step)) is not None:
        ends, to_goal = np.array([0]), np.array([d0])
    history, checks = np.full(budget, np.inf), 1
    for k in range(budget):
        i, n_checked = _star_step(tree, next(samples), free, step, r0)
        checks += n_checked
        if i is not None and (d := _goal_links(tree, i, q.goal, free, step)) is not None:
            ends, to_goal = np.append(ends, i), np.append(to_goal, d)
            checks += 1
        if len(ends):
            history[k] = np.min(tree.cost[ends] + to_goal)
    final = tree.frozen(budget)
    if not len(ends):
        return _failure(
            "rrt*",
            f"no path after {budget} samples: none of the tree's {final.n_nodes} nodes came within "
            f"step {step:g} m of the goal with a free segment",
            q.clearance,
            n_evaluations=checks,
            history=history,
            roadmap=final,
        )
    best = int(np.argmin(final.cost[ends] + to_goal))
    pts = _path(final, ends[best], q.goal)
    first = int(np.argmax(np.isfinite(history))) + 1
    msg = (
        f"best of {len(ends)} routes into the goal region after {budget} samples (first after {first}), "
        f"through {len(pts) - 2} nodes of a tree of {final.n_nodes}"
    )
    result = PlanResult(
        pts,
        path_length(pts),
        "rrt*",
        True,
        msg,
        n_evaluations=checks,
        history=history,
        roadmap=final,
        clearance=q.clearance,
    )
    return _verified(result, q)
