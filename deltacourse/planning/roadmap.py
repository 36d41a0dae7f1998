"""Probabilistic roadmap (course §4.2; thesis App. A.2.1) and the smoothing of its routes.

* learning phase (Algorithm 1): :func:`sample_free` draws collision-free nodes,
  :meth:`Roadmap.from_nodes` links each to its k nearest neighbours, :func:`build_roadmap` does both;
* query phase (Algorithm 2): :meth:`Roadmap.query`, Dijkstra from start to goal;
* :func:`prm` learns, queries and grows the roadmap until the query succeeds;
* :func:`smooth_path` shortens a route: shortcutting and the low-order filter of ch. 4.1.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.spatial import cKDTree

from .._checks import count, instance
from .._checks import seed as check_seed
from .geometry import (
    ArrayLike,
    Obstacle,
    _as_bounds,
    _as_clearance,
    _as_obstacles,
    _as_points,
    _segments_free,
    is_collision_free,
    path_length,
)
from .result import PlanResult, Query, _failure, _route, _trivial, _verified, _weighted_graph

#: the most nodes of a roadmap (a million links to check at k = 10), and of neighbours of a node
MAX_NODES = 100_000
MAX_NEIGHBOURS = 1000
#: what to do instead of a larger roadmap
_FEWER = "a roadmap that size covers the plane more finely than any obstacle needs; take fewer nodes"


# ----------------------------------------------------------------------------
# smoothing
# ----------------------------------------------------------------------------
def _shortcut(p: np.ndarray, obstacles: tuple, clearance: float, bounds: np.ndarray | None) -> np.ndarray:
    """Greedy shortcutting: from node i jump to the farthest node j visible from it."""
    out = [p[0]]
    i, m = 0, len(p)
    while i < m - 1:
        cand = np.arange(m - 1, i + 1, -1)  # farthest first; i + 1 is the path's own segment
        j = i + 1
        if cand.size:
            free = _segments_free(np.repeat(p[i][None], cand.size, axis=0), p[cand], obstacles, clearance, bounds)
            if free.any():
                j = int(cand[np.argmax(free)])
        out.append(p[j])
        i = j
    return np.array(out)


def _filter_pass(p: np.ndarray, obstacles: tuple, clearance: float, bounds: np.ndarray | None) -> np.ndarray:
    """One pass of the low-order moving average (1/4, 1/2, 1/4), vertex by vertex.

    A vertex moves to the filtered position only if its two segments stay free.
    Moving a vertex towards the midpoint of its neighbours never lengthens the
    path (``|x - a| + |x - b|`` is convex and minimal on ``[a, b]``).
    """
    q = p.copy()
    for i in range(1, len(q) - 1):
        cand = 0.25 * q[i - 1] + 0.5 * q[i] + 0.25 * q[i + 1]
        a = np.array([q[i - 1], cand])
        b = np.array([cand, q[i + 1]])
        if _segments_free(a, b, obstacles, clearance, bounds).all():
            q[i] = cand
    return q


def smooth_path(
    points: ArrayLike, obstacles: Iterable[Obstacle], clearance: float = 0.0, bounds=None, filter_passes: int = 3
) -> np.ndarray:
    """Shorten a collision-free polyline without ever introducing a collision.

    1. Greedy shortcutting: keep the start, jump to the farthest node that is
       visible from the current one, repeat.
    2. The low-order smoothing filter mentioned in ch. 4.1 (sharp PRM corners):
       ``filter_passes`` passes of a 3-point moving average of the via points,
       each vertex accepted only if its segments stay collision-free (so the
       path gets shorter or stays equal, never longer, never colliding).
    3. Shortcutting once more.

    Parameters
    ----------
    points : (m, 2) array_like
        A collision-free polyline (``ValueError`` otherwise).
    obstacles, clearance, bounds
        As in :func:`is_collision_free`.
    filter_passes : int
        Number of moving-average passes (0 = shortcutting only).

    Returns
    -------
    (m', 2) ndarray
        Same end points, ``m' <= m`` in general, never longer, still collision-free.

    Examples
    --------
    >>> from deltacourse.planning import Rectangle, is_collision_free, path_length
    >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
    >>> zigzag = [(-0.08, -0.08), (-0.05, 0.0), (-0.02, 0.04), (0.03, 0.05), (0.08, 0.08)]
    >>> smooth = smooth_path(zigzag, [sq])
    >>> path_length(smooth) < path_length(zigzag), is_collision_free(smooth, [sq])
    (True, True)
    """
    p = _as_points(points)
    obs = _as_obstacles(obstacles)
    c = _as_clearance(clearance)
    b = None if bounds is None else _as_bounds(bounds)
    filter_passes = count(filter_passes, "filter_passes", 0, 1000, "each pass moves the nodes less")
    if not is_collision_free(p, obs, c, b):
        raise ValueError("smooth_path needs a collision-free path")
    if len(p) <= 2:
        return p.copy()
    p = _shortcut(p, obs, c, b)
    for _ in range(filter_passes):
        p = _filter_pass(p, obs, c, b)
    return _shortcut(p, obs, c, b)


# ----------------------------------------------------------------------------
# learning phase (Algorithm 1, App. A.2.1.1)
# ----------------------------------------------------------------------------
def sample_free(
    rng: np.random.Generator,
    n: int,
    obstacles: Iterable[Obstacle],
    clearance: float,
    bounds,
    max_draws: int | None = None,
) -> np.ndarray:
    """Steps 1-2 of the learning phase: ``n`` uniform samples in ``bounds`` outside every obstacle.

    Rejection sampling: batches of uniform points in the box, those inside an obstacle inflated
    by ``clearance`` thrown away, until ``n`` are left (``ValueError`` after ``max_draws`` draws,
    default ``1000 n``).

    Parameters
    ----------
    rng : numpy.random.Generator
        The random stream (``numpy.random.default_rng(seed)``).
    n : int
        Number of samples.
    obstacles, clearance, bounds
        The scene, as in :func:`build_roadmap`.
    max_draws : int, optional
        Largest number of points drawn.

    Returns
    -------
    (n, 2) ndarray

    Examples
    --------
    >>> from deltacourse.planning import Circle, WORKSPACE_XY
    >>> disc = Circle((0.0, 0.0), 0.05)
    >>> nodes = sample_free(np.random.default_rng(0), 50, [disc], 0.01, WORKSPACE_XY)
    >>> nodes.shape, bool(disc.contains(nodes, 0.01).any())
    ((50, 2), False)
    """
    obstacles, bounds, clearance = _as_obstacles(obstacles), _as_bounds(bounds), _as_clearance(clearance)
    instance(rng, "rng", np.random.Generator, "a numpy Generator (numpy.random.default_rng(seed))")
    n = count(n, "n", 0, MAX_NODES, _FEWER)
    max_draws = 1000 * max(n, 1) if max_draws is None else count(max_draws, "max_draws", 1)
    out, drawn, have = [], 0, 0
    while have < n:
        if drawn >= max_draws:
            raise ValueError(f"could not sample {n} collision-free points in {drawn} draws: the free space is tiny")
        batch = max(2 * (n - have), 32)
        q = rng.uniform(bounds[:, 0], bounds[:, 1], size=(batch, 2))
        drawn += batch
        ok = np.ones(batch, dtype=bool)
        for o in obstacles:
            ok &= ~o.contains(q, clearance)
        q = q[ok][: n - have]
        out.append(q)
        have += len(q)
    return np.concatenate(out) if out else np.empty((0, 2))


def _knn_pairs(nodes: np.ndarray, k: int) -> np.ndarray:
    """Step 3: the index pairs ``(i, j)``, ``i < j``, where one node is among the k nearest of the other."""
    n = len(nodes)
    kk = min(k + 1, n)
    _, idx = cKDTree(nodes).query(nodes, k=kk)
    i = np.repeat(np.arange(n), kk - 1)
    j = idx[:, 1:].ravel()
    pairs = np.unique(np.sort(np.stack([i, j], axis=1), axis=1), axis=0)
    return pairs[pairs[:, 0] != pairs[:, 1]]


@dataclass(frozen=True, eq=False)
class Roadmap:
    """A probabilistic roadmap G = (W, E): collision-free nodes and collision-free edges.

    Attributes
    ----------
    nodes : (n, 2) array
        The configurations W.
    graph : scipy.sparse.csr_matrix, (n, n)
        Symmetric adjacency matrix; entry (i, j) is the length of edge (i, j) in E.
    obstacles, bounds, k, clearance
        The scene and parameters the roadmap was learned with.
    n_checked : int
        Number of candidate k-NN links that were collision-checked.
    """

    nodes: np.ndarray
    graph: csr_matrix
    obstacles: tuple
    bounds: tuple
    k: int
    clearance: float
    n_checked: int = 0

    @classmethod
    def from_nodes(
        cls, nodes: ArrayLike, obstacles: Iterable[Obstacle], bounds, k: int = 10, clearance: float = 0.0
    ) -> Roadmap:
        """Steps 3-5 of the learning phase: k-nearest-neighbour edges that are collision-free.

        Node ``i`` is linked to its ``k`` nearest other nodes (``scipy.spatial.cKDTree``); a link
        is an edge if it is collision-free (inflated obstacles, bounds), weighted by its length.

        Examples
        --------
        >>> from deltacourse.planning import Rectangle, WORKSPACE_XY
        >>> nodes = [(-0.05, 0.01), (0.05, 0.01), (0.0, 0.05)]
        >>> rm = Roadmap.from_nodes(nodes, [Rectangle((-0.01, -0.05), (0.01, 0.03))], WORKSPACE_XY, k=2)
        >>> rm.n_edges, sorted(map(tuple, np.transpose(rm.graph.nonzero()).tolist()))
        (2, [(0, 2), (1, 2), (2, 0), (2, 1)])
        """
        nodes, obstacles = _as_points(nodes, "nodes"), _as_obstacles(obstacles)
        bounds, clearance = _as_bounds(bounds), _as_clearance(clearance)
        k = count(k, "k", 0, MAX_NEIGHBOURS)
        count(len(nodes), "the number of nodes", 0, MAX_NODES, _FEWER)
        n = len(nodes)
        if n >= 2 and k >= 1:
            pairs = _knn_pairs(nodes, k)
            ok = _segments_free(nodes[pairs[:, 0]], nodes[pairs[:, 1]], obstacles, clearance, bounds)
            e = pairs[ok]
            w = np.maximum(np.linalg.norm(nodes[e[:, 0]] - nodes[e[:, 1]], axis=1), 1e-300)
            graph = coo_matrix(
                (np.concatenate([w, w]), (np.concatenate([e[:, 0], e[:, 1]]), np.concatenate([e[:, 1], e[:, 0]]))),
                shape=(n, n),
            ).tocsr()
            checked = len(pairs)
        else:
            graph, checked = csr_matrix((n, n)), 0
        return cls(nodes, graph, obstacles, tuple(map(tuple, bounds.tolist())), int(k), clearance, checked)

    @property
    def n_nodes(self) -> int:
        return len(self.nodes)

    @property
    def n_edges(self) -> int:
        return self.graph.nnz // 2

    def _visible_neighbours(self, tree: cKDTree, p: np.ndarray, kq: int, q: Query) -> tuple[np.ndarray, np.ndarray]:
        """Indices of those of the ``kq`` nearest nodes that ``p`` sees, and their distances to it."""
        _, idx = tree.query(p, k=kq)
        idx = np.atleast_1d(idx)
        nb = self.nodes[idx]
        ok = q.free(np.repeat(p[None], len(idx), axis=0), nb)
        return idx[ok], np.linalg.norm(nb[ok] - p, axis=1)

    def _with_endpoints(self, q: Query) -> tuple[csr_matrix | None, str]:
        """The graph with start (node n) and goal (node n + 1) linked to the visible ones of their k nearest nodes.

        Returns None and the reason if start or goal sees none of them.
        """
        n = self.n_nodes
        kq = min(self.k, n)
        tree = cKDTree(self.nodes)
        rows, cols, vals = [], [], []
        for name, p, idx_self in (("start", q.start, n), ("goal", q.goal, n + 1)):
            idx, dist = self._visible_neighbours(tree, p, kq, q)
            if not idx.size:
                return None, f"no path in the roadmap: the {name} sees none of its {kq} nearest nodes"
            rows.append(np.full(idx.size, idx_self))
            cols.append(idx)
            vals.append(dist)
        g0 = self.graph.tocoo()
        rows, cols = np.concatenate([g0.row, *rows, *cols]), np.concatenate([g0.col, *cols, *rows])
        return _weighted_graph(rows, cols, np.concatenate([g0.data, *vals, *vals]), n + 2), ""

    def query(self, start: ArrayLike, goal: ArrayLike, smooth: bool = True) -> PlanResult:
        """Query phase (Algorithm 2, App. A.2.1.2).

        ``start`` and ``goal`` are connected to their k nearest roadmap nodes
        (nearest first). Algorithm 2 stops at the first visible one; we keep
        *every* visible one of the k, which never lengthens the path and keeps
        a single small roadmap component from cutting the query off. Dijkstra
        (``scipy.sparse.csgraph.dijkstra``) then finds the shortest route;
        with ``smooth=True`` it is shortened by :func:`smooth_path`.
        A failed query returns ``converged=False``, ``points`` of shape (0, 2) and
        ``length = inf``.

        >>> from deltacourse.planning import Rectangle, WORKSPACE_XY
        >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
        >>> rm = build_roadmap([sq], WORKSPACE_XY, n_nodes=200, k=10, seed=0)
        >>> res = rm.query((-0.08, -0.08), (0.08, 0.08))
        >>> res.success, 0.228 < res.length < 0.235
        (True, True)
        """
        q = Query.checked(start, goal, self.obstacles, self.bounds, self.clearance)
        if q.coincide:
            return replace(_trivial("prm", q), roadmap=self)
        n = self.n_nodes
        if n == 0:
            return _failure("prm", "the roadmap has no nodes", q.clearance, roadmap=self)
        graph, why = self._with_endpoints(q)
        if graph is None:
            return _failure("prm", why, q.clearance, roadmap=self)
        order = _route(graph, n, n + 1)
        if order is None:
            return _failure(
                "prm", "no path in the roadmap: start and goal lie in different components", q.clearance, roadmap=self
            )
        pts = np.vstack([self.nodes, q.start, q.goal])[order]
        raw = path_length(pts)
        if smooth:
            pts = smooth_path(pts, q.obstacles, q.clearance, q.bounds)
        length = path_length(pts)
        msg = (
            f"route through {len(order) - 2} nodes of a roadmap of {n} nodes / {self.n_edges} edges, "
            f"raw length {raw:.5f} m"
        )
        if smooth:
            msg += f", smoothed {length:.5f} m"
        result = PlanResult(
            pts,
            length,
            "prm",
            True,
            msg,
            raw_length=raw,
            n_evaluations=self.n_checked,
            roadmap=self,
            clearance=q.clearance,
        )
        return _verified(result, q)


def build_roadmap(
    obstacles: Iterable[Obstacle], bounds, n_nodes: int = 200, k: int = 10, clearance: float = 0.0, seed: int | None = 0
) -> Roadmap:
    """Learning phase of the PRM (Algorithm 1, App. A.2.1.1).

    ``n_nodes`` uniform random collision-free configurations (:func:`sample_free`), each linked
    to its ``k`` nearest neighbours (:meth:`Roadmap.from_nodes`, ``scipy.spatial.cKDTree``);
    links that hit an obstacle are dropped, the others weighted by their length.

    Parameters
    ----------
    obstacles : iterable of Rectangle, Circle, Polygon
    bounds : ((xmin, xmax), (ymin, ymax))
        Sampling box (m).
    n_nodes : int
        Number ``n_nodes`` of sampled configurations (nodes).
    k : int
        Neighbours ``k`` examined per node.
    clearance : float
        Safety margin ``delta`` (m) for nodes and links.
    seed : int or None
        Seed of ``numpy.random.default_rng``.

    Returns
    -------
    Roadmap

    Examples
    --------
    >>> from deltacourse.planning import Circle, WORKSPACE_XY
    >>> rm = build_roadmap([Circle((0.0, 0.0), 0.03)], WORKSPACE_XY, n_nodes=100, k=6, seed=1)
    >>> rm.n_nodes, rm.graph.shape, rm.n_edges > 200
    (100, (100, 100), True)
    """
    obs = _as_obstacles(obstacles)
    b = _as_bounds(bounds)
    c = _as_clearance(clearance)
    n_nodes, k = count(n_nodes, "n_nodes", 1, MAX_NODES, _FEWER), count(k, "k", 1, MAX_NEIGHBOURS)
    rng = np.random.default_rng(check_seed(seed))
    nodes = sample_free(rng, n_nodes, obs, c, b)
    return Roadmap.from_nodes(nodes, obs, b, k, c)


# ----------------------------------------------------------------------------
# learning + query (the PRM planner)
# ----------------------------------------------------------------------------
def _learn_and_query(
    rng: np.random.Generator, q: Query, n_nodes: int, k: int, max_rounds: int, smooth: bool
) -> tuple[PlanResult, int]:
    """Learn a roadmap and query it; while the query fails, add ``n_nodes`` nodes and query again.

    Returns the last query's result and the number of growth rounds before it (at most
    ``max_rounds - 1``).
    """
    nodes = sample_free(rng, n_nodes, q.obstacles, q.clearance, q.bounds)
    for rnd in range(max_rounds):
        res = Roadmap.from_nodes(nodes, q.obstacles, q.bounds, k, q.clearance).query(q.start, q.goal, smooth)
        if res.converged or rnd == max_rounds - 1:
            return res, rnd
        nodes = np.vstack([nodes, sample_free(rng, n_nodes, q.obstacles, q.clearance, q.bounds)])


def prm(
    start: ArrayLike,
    goal: ArrayLike,
    obstacles: Iterable[Obstacle],
    bounds,
    n_nodes: int = 200,
    k: int = 10,
    seed: int | None = 0,
    clearance: float = 0.0,
    smooth: bool = True,
    max_rounds: int = 4,
) -> PlanResult:
    """Plan with a probabilistic roadmap: :func:`build_roadmap` then :meth:`Roadmap.query`.

    If the query fails, the roadmap grows by another ``n_nodes`` random nodes
    (same random stream) and is queried again, for at most ``max_rounds``
    rounds in all; then ``converged=False`` comes back with an explanation.

    Parameters
    ----------
    start, goal : (2,) array_like
        End points (m); ``ValueError`` if outside ``bounds`` or inside an obstacle.
    obstacles, bounds, n_nodes, k, clearance, seed
        As in :func:`build_roadmap`.
    smooth : bool
        Post-process the Dijkstra route with :func:`smooth_path`.
    max_rounds : int
        Learning + query rounds before giving up.

    Returns
    -------
    PlanResult
        ``method="prm"``; ``raw_length`` is the Dijkstra route's length,
        ``roadmap`` the (possibly grown) roadmap, ``n_evaluations`` the number
        of links checked while learning.

    Examples
    --------
    >>> from deltacourse.planning import Rectangle, WORKSPACE_XY, is_collision_free
    >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
    >>> res = prm((-0.08, -0.08), (0.08, 0.08), [sq], WORKSPACE_XY, seed=3)
    >>> res.success, is_collision_free(res.points, [sq]), res.length <= res.raw_length
    (True, True, True)
    """
    q = Query.checked(start, goal, obstacles, bounds, clearance)
    n_nodes, k = count(n_nodes, "n_nodes", 1, MAX_NODES, _FEWER), count(k, "k", 1, MAX_NEIGHBOURS)
    max_rounds = count(max_rounds, "max_rounds", 1, MAX_NODES // n_nodes, "the roadmap would outgrow MAX_NODES")
    rng = np.random.default_rng(check_seed(seed))
    if q.coincide:
        return _trivial("prm", q)
    res, rnd = _learn_and_query(rng, q, n_nodes, k, max_rounds, smooth)
    if not res.converged:
        return replace(res, message=f"no path after {max_rounds} rounds ({res.roadmap.n_nodes} nodes): {res.message}")
    return replace(res, message=res.message + f" (after {rnd} growth round(s))") if rnd else res
