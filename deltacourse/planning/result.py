"""What a planner is given and what it returns: :class:`Query` and :class:`PlanResult`.

Every planner checks its arguments once, into a :class:`Query` (start, goal, obstacles, bounds,
clearance), and passes that on; every planner returns a :class:`PlanResult` with the package's
success convention ``converged`` / ``message``. The shortest-route search on a weighted graph
(Dijkstra), which the roadmap and the tangent graph share, is here too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from .geometry import (
    GRAZING_TOL,
    ArrayLike,
    Circle,
    _as_bounds,
    _as_clearance,
    _as_obstacles,
    _as_point,
    _as_points,
    _in_bounds,
    _segments_free,
)


def _check_endpoint(p: np.ndarray, name: str, obstacles: tuple, clearance: float, bounds: np.ndarray | None) -> None:
    if bounds is not None and not _in_bounds(p, bounds):
        raise ValueError(f"{name} {tuple(p.tolist())} lies outside the bounds {bounds.tolist()}")
    for i, o in enumerate(obstacles):
        if o.contains(p, clearance):
            raise ValueError(f"{name} {tuple(p.tolist())} lies inside obstacle {i} ({o!r}) at clearance {clearance}")


@dataclass(frozen=True, eq=False)
class Query:
    """A checked planning problem: from ``start`` to ``goal`` among ``obstacles`` in ``bounds``.

    Build it with :meth:`checked`, which validates every argument and raises ``ValueError`` if an
    end point lies outside the bounds or inside an obstacle inflated by the clearance.

    Attributes
    ----------
    start, goal : (2,) arrays
        End points (m).
    obstacles : tuple of Shape
    bounds : (2, 2) array
        ``((xmin, xmax), (ymin, ymax))`` (m).
    clearance : float
        Safety margin ``delta >= 0`` (m).

    Examples
    --------
    >>> from deltacourse.planning.geometry import Rectangle
    >>> q = Query.checked((-0.08, -0.08), (0.08, 0.08), [Rectangle((0, 0), (0.02, 0.02))],
    ...                   ((-0.1, 0.1), (-0.1, 0.1)), 0.0)
    >>> q.free([(-0.08, -0.08), (-0.08, -0.08)], [(0.08, 0.08), (-0.08, 0.08)]).tolist()
    [False, True]
    """

    start: np.ndarray
    goal: np.ndarray
    obstacles: tuple
    bounds: np.ndarray
    clearance: float

    @classmethod
    def checked(cls, start: ArrayLike, goal: ArrayLike, obstacles, bounds, clearance: float) -> Query:
        """Validate the arguments of a planner and check that both end points are free."""
        s = _as_point(start, "start")
        g = _as_point(goal, "goal")
        obs = _as_obstacles(obstacles)
        b = _as_bounds(bounds)
        c = _as_clearance(clearance)
        _check_endpoint(s, "start", obs, c, b)
        _check_endpoint(g, "goal", obs, c, b)
        return cls(s, g, obs, b, c)

    @property
    def coincide(self) -> bool:
        """Start and goal are the same point (within :data:`GRAZING_TOL`): the path is that point."""
        return bool(np.linalg.norm(self.goal - self.start) <= GRAZING_TOL)

    def free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Which segments ``[a_i, b_i]`` stay in the bounds and clear of the inflated obstacles."""
        return _segments_free(_as_points(a, "a"), _as_points(b, "b"), self.obstacles, self.clearance, self.bounds)


@dataclass(frozen=True, eq=False)
class PlanResult:
    """Outcome of a planner.

    Attributes
    ----------
    points : (m, 2) array
        Polyline from start to goal; an empty ``(0, 2)`` array when ``converged`` is False.
    length : float
        Path length in m (``inf`` on failure). For :func:`shortest_path` this is
        the exact length with exact arc lengths; ``points`` samples the arcs.
    method : str
        ``"prm"``, ``"ga"``, ``"rrt"``, ``"rrt*"`` or ``"exact"``.
    converged : bool
        False when no path was found ("no path" is a result, not an exception).
        :attr:`success` is the same flag under its older name.
    message : str
        What happened, in words: the route found, or the reason for failure.
    raw_length : float or None
        Length before smoothing (PRM) or before removing redundant via points (GA).
    n_evaluations : int
        Collision-checked candidate paths / edges, a rough measure of effort.
    history : array or None
        GA: best feasible fitness (4.1) in the initial population and after each generation;
        RRT*: the best length after each sample.
    roadmap : Roadmap, Tree or None
        PRM: the roadmap the query ran on; RRT, RRT*: the final tree.
    clearance : float
        Clearance the path was planned with.
    """

    points: np.ndarray
    length: float
    method: str
    converged: bool
    message: str = ""
    raw_length: float | None = None
    n_evaluations: int = 0
    history: np.ndarray | None = None
    roadmap: object | None = None  # a Roadmap (defined in .roadmap, which imports this module)
    clearance: float = 0.0

    @property
    def success(self) -> bool:
        """True if a path was found: the same as :attr:`converged` (read-only)."""
        return self.converged


def _failure(method: str, message: str, clearance: float, **extra) -> PlanResult:
    return PlanResult(np.empty((0, 2)), math.inf, method, False, message, clearance=clearance, **extra)


def _trivial(method: str, q: Query) -> PlanResult:
    """The result of every planner when start and goal coincide: the path from the point to itself, length 0."""
    pts = np.array([q.start, q.start])
    return PlanResult(
        pts, 0.0, method, True, "start and goal coincide: the path is that point", 0.0, clearance=q.clearance
    )


#: how deep (m) a sample of a planned path may lie inside an inflated obstacle, or beyond the bounds, before the dense
#: check of :func:`_verified` rejects it (far above the rounding of the exact tests, far below any obstacle)
DENSE_TOL = 1e-9
#: the most samples the dense check takes along a path
_DENSE_SAMPLES = 200_000


def _verified(result: PlanResult, q: Query) -> PlanResult:
    """A planner's converged ``result``, checked once more before it is returned: the exact test of every segment,
    and samples along the path, spaced at an eighth of the smallest obstacle (at most 200 000), tested with each
    obstacle's signed distance. A path either test rejects comes back with ``converged=False``."""
    if not result.converged:
        return result
    p = np.asarray(result.points, dtype=float)
    fault = (
        ""
        if len(p) < 2 or _segments_free(p[:-1], p[1:], q.obstacles, q.clearance, q.bounds).all()
        else ("a segment of it fails the exact collision test")
    )
    fault = fault or _dense_fault(p, q)
    if not fault:
        return result
    return replace(
        _failure(result.method, f"the planned path was rejected: {fault}", q.clearance),
        n_evaluations=result.n_evaluations,
        roadmap=result.roadmap,
        history=result.history,
    )


def _dense_fault(p: np.ndarray, q: Query) -> str:
    """Where samples along the polyline ``p`` lie inside an inflated obstacle or outside the bounds ("" if nowhere)."""
    sizes = [o.radius if isinstance(o, Circle) else _inner_radius(o) for o in q.obstacles]
    spacing = max(min(sizes, default=math.inf), GRAZING_TOL) / 8
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    per = np.minimum(np.ceil(seg / spacing), max(1, _DENSE_SAMPLES // max(1, len(seg)))).astype(int) if len(seg) else []
    parts = [p[:1]] + [a + np.linspace(0.0, 1.0, k + 1)[1:, None] * (b - a) for a, b, k in zip(p[:-1], p[1:], per)]
    x = np.concatenate(parts)
    lo, hi = q.bounds[:, 0] - DENSE_TOL, q.bounds[:, 1] + DENSE_TOL
    out = np.flatnonzero(np.any((x < lo) | (x > hi), axis=1))
    if len(out):
        return f"the point {x[out[0]].round(9).tolist()} on it lies outside the bounds {q.bounds.tolist()}"
    for i, o in enumerate(q.obstacles):
        depth = q.clearance - np.asarray(o.signed_distance(x))
        k = int(np.argmax(depth))
        if depth[k] > DENSE_TOL:
            return (
                f"the point {x[k].round(9).tolist()} on it lies {depth[k]:.3g} m inside obstacle {i} ({o!r}) "
                f"inflated by the clearance {q.clearance:g} m"
            )
    return ""


def _inner_radius(o) -> float:
    """The distance from a polygon's inner point to its nearest edge (a lower bound of its width / 2)."""
    return float(-o.signed_distance(o.interior_point))


# ----------------------------------------------------------------------------
# shortest route in a weighted graph (roadmap and tangent graph)
# ----------------------------------------------------------------------------
def _weighted_graph(rows: np.ndarray, cols: np.ndarray, weights: np.ndarray, n: int) -> csr_matrix:
    """Sparse ``n x n`` adjacency matrix with the given edge weights.

    Weights are kept above 1e-300: a sparse matrix cannot hold an edge of length 0.
    """
    return csr_matrix((np.maximum(weights, 1e-300), (rows, cols)), shape=(n, n))


def _route(graph: csr_matrix, source: int, target: int) -> list[int] | None:
    """Nodes of the shortest route ``source -> target`` (Dijkstra, undirected); None if unreachable."""
    dist, pred = dijkstra(graph, directed=False, indices=source, return_predecessors=True)
    if not np.isfinite(dist[target]):
        return None
    order = [target]
    while order[-1] != source:
        order.append(int(pred[order[-1]]))
    return order[::-1]
