"""The exact shortest path: Dijkstra on a visibility / tangent graph, the yard-stick of ch. 4.

:func:`shortest_path` builds the graph in four steps, one function each:

1. :func:`_graph_nodes` -- point nodes (start, goal, the free polygon corners) and discs (circles,
   rounded corners), from each obstacle's :meth:`~deltacourse.planning.Shape.tangent_graph_features`;
2. :func:`_tangent_segments`, :func:`_straight_edges`, :func:`_arc_edges` -- the tangent segments
   between them and the arcs along the discs that are free;
3. :func:`_search` -- Dijkstra from the start to the goal;
4. :func:`_polyline` -- the route as a polyline, arcs sampled by tangent polylines.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .._checks import number, work
from .geometry import ArrayLike, Obstacle, _in_bounds
from .result import PlanResult, Query, _failure, _route, _trivial, _verified, _weighted_graph

#: the finest sampling of an arc in a path's points, rad (the polyline then lies 1.25e-7 R outside the arc)
MIN_ARC_STEP = 1e-3
#: the largest tangent graph: candidate segments x obstacles, and tangent points on the discs (each about
#: 0.15 ms for its arcs); either takes some seconds at the bound
MAX_GRAPH_WORK = 50_000_000
MAX_TANGENT_POINTS = 40_000


def _arc_polyline(center: np.ndarray, radius: float, phi0: float, sweep: float, step: float) -> np.ndarray:
    """Points that follow an arc from angle ``phi0`` through signed ``sweep``, start excluded.

    The intermediate vertices lie on radius ``R / cos(delta / 2)``, so every
    segment of the polyline is *tangent* to the circle: the polyline never cuts
    into the disc (a chordal polyline would). Its last point is exactly on the arc.
    """
    n = max(1, int(math.ceil(abs(sweep) / step - 1e-9)))
    if sweep == 0.0:
        n = 0
    delta = sweep / n if n else 0.0
    ang = phi0 + (np.arange(n) + 0.5) * delta
    rr = radius / math.cos(delta / 2.0) if n else radius
    mid = center + rr * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    end = center + radius * np.array([math.cos(phi0 + sweep), math.sin(phi0 + sweep)])
    return np.vstack([mid, end[None]])


class _Arc(NamedTuple):
    """An arc edge: from node ``node`` along disc ``disc``, from angle ``phi0`` through ``sweep`` (rad)."""

    node: int
    disc: int
    phi0: float
    sweep: float


@dataclass
class _TangentGraph:
    """The graph of :func:`shortest_path` while it is built.

    Nodes: first the point nodes (start = 0, goal = 1, free corners), then the tangent points on
    the ``discs`` ``(centre, radius)``; ``on_disc[i]`` is ``(disc index, angle)`` of tangent point
    ``i`` and ``(-1, 0.0)`` for a point node. ``candidates`` are the tangent segments ``(i, j)``
    to be checked; ``edges`` maps ``(i, j)``, ``i < j``, to ``(length, arc)``, ``arc`` an
    :class:`_Arc` or None for a straight edge.
    """

    discs: list[tuple[np.ndarray, float]]
    coords: list[np.ndarray]
    on_disc: list[tuple[int, float]]
    candidates: list[tuple[int, int]] = field(default_factory=list)
    edges: dict[tuple[int, int], tuple[float, _Arc | None]] = field(default_factory=dict)
    n_checked: int = 0

    def tangent_node(self, di: int, phi: float) -> int:
        """Add the point at angle ``phi`` on disc ``di`` as a node; returns its index."""
        ctr, R = self.discs[di]
        self.coords.append(ctr + R * np.array([math.cos(phi), math.sin(phi)]))
        self.on_disc.append((di, phi))
        return len(self.coords) - 1

    def add_edge(self, i: int, j: int, w: float, arc: _Arc | None = None) -> None:
        """Edge ``i - j`` of length ``w``, straight or along ``arc`` (of two edges the shorter one wins)."""
        key = (i, j) if i < j else (j, i)
        if key not in self.edges or w < self.edges[key][0]:
            self.edges[key] = (w, arc)


# ----------------------------------------------------------------------------
# 1. nodes
# ----------------------------------------------------------------------------
def _graph_nodes(q: Query) -> tuple[np.ndarray, list[tuple[np.ndarray, float]]]:
    """Point nodes (start, goal, then the corners in bounds and outside the other obstacles) and discs."""
    point_nodes = [q.start, q.goal]
    discs: list[tuple[np.ndarray, float]] = []
    for o in q.obstacles:
        points, new_discs = o.tangent_graph_features(q.clearance)
        point_nodes.extend(points)
        discs.extend(new_discs)
    P = np.array(point_nodes)
    keep = _in_bounds(P, q.bounds)
    for o in q.obstacles:
        keep &= ~o.contains(P, q.clearance)
    keep[:2] = True
    return P[keep], discs


# ----------------------------------------------------------------------------
# 2. edges: tangent segments and arcs
# ----------------------------------------------------------------------------
def _point_disc_tangents(graph: _TangentGraph, P: np.ndarray) -> None:
    """The two tangents from every point node to every disc that does not contain it."""
    for i in range(len(P)):
        for di, (ctr, R) in enumerate(graph.discs):
            dvec = P[i] - ctr
            d = math.hypot(*dvec)
            if d < R * (1 - 1e-12):
                continue
            th = math.atan2(dvec[1], dvec[0])
            al = math.acos(min(1.0, R / d))
            for sgn in (1.0, -1.0):
                graph.candidates.append((i, graph.tangent_node(di, th + sgn * al)))


def _disc_disc_tangents(graph: _TangentGraph) -> None:
    """The outer and inner common tangents of every pair of discs."""
    discs = graph.discs
    for d1 in range(len(discs)):
        c1, r1 = discs[d1]
        for d2 in range(d1 + 1, len(discs)):
            c2, r2 = discs[d2]
            dvec = c2 - c1
            d = math.hypot(*dvec)
            th = math.atan2(dvec[1], dvec[0])
            if d > abs(r1 - r2) + 1e-15:
                be = math.acos(max(-1.0, min(1.0, (r1 - r2) / d)))
                for sgn in (1.0, -1.0):
                    graph.candidates.append(
                        (graph.tangent_node(d1, th + sgn * be), graph.tangent_node(d2, th + sgn * be))
                    )
            if d > r1 + r2:
                be = math.acos((r1 + r2) / d)
                for sgn in (1.0, -1.0):
                    graph.candidates.append(
                        (graph.tangent_node(d1, th + sgn * be), graph.tangent_node(d2, th + sgn * be + math.pi))
                    )


def _tangent_segments(P: np.ndarray, discs: list[tuple[np.ndarray, float]]) -> _TangentGraph:
    """The graph's nodes and candidate segments: point - point, point - disc, disc - disc."""
    graph = _TangentGraph(discs, list(P), [(-1, 0.0)] * len(P))
    n_p = len(P)
    graph.candidates.extend((i, j) for i in range(n_p) for j in range(i + 1, n_p))
    _point_disc_tangents(graph, P)
    _disc_disc_tangents(graph)
    return graph


def _straight_edges(graph: _TangentGraph, X: np.ndarray, q: Query) -> np.ndarray:
    """Add the free candidate segments as edges; returns which nodes they use."""
    cand = np.array(graph.candidates, dtype=int).reshape(-1, 2)
    si, sj = cand[:, 0], cand[:, 1]
    graph.n_checked = len(si)
    ok = q.free(X[si], X[sj]) if len(si) else np.zeros(0, bool)
    for i, j in zip(si[ok], sj[ok]):
        graph.add_edge(int(i), int(j), float(np.linalg.norm(X[i] - X[j])))
    used = np.zeros(len(X), dtype=bool)
    used[si[ok]] = True
    used[sj[ok]] = True
    return used


def _arc_is_free(q: Query, poly: np.ndarray, ctr: np.ndarray, R: float, a0: float, sweep: float) -> bool:
    """An arc is free if its sample points and its circumscribed polyline ``poly`` are."""
    t = np.linspace(0, 1, len(poly) + 1)
    samples = ctr + R * np.stack([np.cos(a0 + sweep * t), np.sin(a0 + sweep * t)], axis=1)
    if not _in_bounds(samples, q.bounds).all():
        return False
    if any(bool(o.contains(samples, q.clearance).any()) for o in q.obstacles):
        return False
    return bool(q.free(poly[:-1], poly[1:]).all())


def _arc_edges(graph: _TangentGraph, X: np.ndarray, used: np.ndarray, q: Query, step: float) -> None:
    """Add the free arcs between neighbouring used tangent points on each disc as edges."""
    by_disc: dict[int, list[tuple[float, int]]] = {}
    for idx in np.flatnonzero(used):
        di, phi = graph.on_disc[idx]
        if di >= 0:
            by_disc.setdefault(di, []).append((phi % (2 * math.pi), int(idx)))
    for di, lst in by_disc.items():
        if len(lst) < 2:
            continue
        lst.sort()
        ctr, R = graph.discs[di]
        for k in range(len(lst)):
            (a0, i0), (a1, i1) = lst[k], lst[(k + 1) % len(lst)]
            sweep = (a1 - a0) % (2 * math.pi)
            if len(lst) == 2 and k == 1 and sweep == 0.0:
                continue
            poly = np.vstack([X[i0][None], _arc_polyline(ctr, R, a0, sweep, step)])
            graph.n_checked += 1
            if _arc_is_free(q, poly, ctr, R, a0, sweep):
                graph.add_edge(i0, i1, R * sweep, _Arc(i0, di, a0, sweep))


# ----------------------------------------------------------------------------
# 3. search and 4. the polyline
# ----------------------------------------------------------------------------
def _search(graph: _TangentGraph, n: int) -> list[int] | None:
    """Dijkstra from the start (node 0) to the goal (node 1); None if the goal is unreachable."""
    keys = np.array(list(graph.edges.keys()), dtype=int).reshape(-1, 2)
    w = np.array([v[0] for v in graph.edges.values()], dtype=float)
    return _route(_weighted_graph(keys[:, 0], keys[:, 1], w, n), 0, 1)


def _polyline(graph: _TangentGraph, X: np.ndarray, order: list[int], step: float) -> tuple[np.ndarray, float]:
    """The route through the nodes ``order`` as points (arcs sampled) and its exact length."""
    pts = [X[0][None]]
    length = 0.0
    for u, v in zip(order[:-1], order[1:]):
        wgt, arc = graph.edges[(u, v) if u < v else (v, u)]
        length += wgt
        if arc is None:
            pts.append(X[v][None])
        else:
            ctr, R = graph.discs[arc.disc]
            if u == arc.node:
                arc_pts = _arc_polyline(ctr, R, arc.phi0, arc.sweep, step)
            else:
                arc_pts = _arc_polyline(ctr, R, arc.phi0 + arc.sweep, -arc.sweep, step)
            arc_pts[-1] = X[v]
            pts.append(arc_pts)
    pts = np.vstack(pts)
    keep = np.ones(len(pts), dtype=bool)  # drop repeated points (zero-length edges)
    keep[1:] = np.linalg.norm(np.diff(pts, axis=0), axis=1) > 0
    keep[-1] = True
    return pts[keep], float(length)


def shortest_path(
    start: ArrayLike,
    goal: ArrayLike,
    obstacles: Iterable[Obstacle],
    bounds,
    clearance: float = 0.0,
    arc_step: float = math.radians(2.0),
) -> PlanResult:
    """Exact shortest collision-free path (the optimum the heuristics are measured against).

    The shortest path among convex obstacles is a taut string: straight
    segments between points where it touches the (inflated) obstacles. So it
    lies in a finite graph:

    * clearance 0: polygon corners are point nodes (visibility graph);
    * clearance delta > 0: a polygon inflated by delta is a rounded polygon, the
      convex hull of discs of radius delta at its corners; circles grow to
      ``r + delta``;
    * for every disc, the tangent points of the lines from start, goal and the
      corners, and of the four common tangents with every other disc, are nodes;
      free tangent segments and arcs between neighbouring nodes on a disc are
      edges, weighted by their exact lengths (segment length, ``R * angle``).

    Dijkstra on that graph gives the optimum. Straight edges are checked exactly
    (touching is allowed); arcs are checked through their sample points and a
    circumscribed polyline (tangent to the arc), which is also what ``points``
    returns: its vertices lie ``R (1/cos(arc_step/2) - 1)`` outside the arc
    (1.5e-4 R for 2 degrees), while ``length`` is the exact length. Bounds are
    not inflated.

    Parameters
    ----------
    start, goal : (2,) array_like
        End points (m); ``ValueError`` if outside ``bounds`` or inside an obstacle.
    obstacles : iterable of Rectangle, Circle, Polygon
    bounds : ((xmin, xmax), (ymin, ymax))
    clearance : float
        Safety margin (m).
    arc_step : float
        Largest angle (rad) between the vertices that sample an arc in ``points``, from :data:`MIN_ARC_STEP`
        to ``pi / 4`` (``length`` is exact whatever the step).

    Returns
    -------
    PlanResult
        ``method="exact"``; ``converged=False`` (with ``length = inf``) if the
        goal cannot be reached.

    Raises
    ------
    ValueError
        Bad arguments, or a scene whose tangent graph is too large to build (more than
        :data:`MAX_GRAPH_WORK` candidate segments times obstacles, or :data:`MAX_TANGENT_POINTS` tangent
        points; the message says what to do).

    Examples
    --------
    >>> from deltacourse.planning import Circle, WORKSPACE_XY, is_collision_free
    >>> disc = Circle((0.0, 0.0), 0.03)
    >>> res = shortest_path((-0.08, -0.08), (0.08, 0.08), [disc], WORKSPACE_XY)
    >>> round(res.length, 7), is_collision_free(res.points, [disc])
    (0.2342767, True)
    >>> shortest_path((-0.08, -0.08), (0.08, 0.08), [], WORKSPACE_XY).points.tolist()
    [[-0.08, -0.08], [0.08, 0.08]]
    """
    q = Query.checked(start, goal, obstacles, bounds, clearance)
    step = number(arc_step, "arc_step", MIN_ARC_STEP, math.pi / 4)
    if q.coincide:
        return _trivial("exact", q)
    nodes, discs = _graph_nodes(q)
    _graph_size(len(nodes), len(discs), len(q.obstacles))
    graph = _tangent_segments(nodes, discs)
    X = np.array(graph.coords)
    used = _straight_edges(graph, X, q)
    _arc_edges(graph, X, used, q, step)
    order = _search(graph, len(X))
    if order is None:
        return _failure("exact", "the goal is not reachable from the start", q.clearance, n_evaluations=graph.n_checked)
    pts, length = _polyline(graph, X, order, step)
    msg = (
        f"shortest path through {len(order)} nodes of a tangent graph of {len(X)} nodes / "
        f"{len(graph.edges)} edges, exact length {length:.6f} m"
    )
    result = PlanResult(
        pts, length, "exact", True, msg, raw_length=length, n_evaluations=graph.n_checked, clearance=q.clearance
    )
    return _verified(result, q)


def _graph_size(points: int, discs: int, obstacles: int) -> None:
    """Refuse a tangent graph too large to build, before it is built: its candidate segments, each checked against
    every obstacle, and its tangent points on the discs, whose arcs are checked one by one."""
    candidates = points * (points - 1) / 2 + 2 * points * discs + 2 * discs * (discs - 1)
    tangent_points = 2 * points * discs + 4 * discs * (discs - 1)
    advice = (
        "plan with fewer obstacles (merge neighbouring ones into one convex shape), at clearance 0 (a polygon's "
        "corners are then points, not discs), or with a sampling planner (prm, rrt_star)"
    )
    work(tangent_points, f"the number of tangent points on the graph's {discs} discs", MAX_TANGENT_POINTS, advice)
    work(
        candidates * max(obstacles, 1),
        f"the number of segment tests, {candidates:.3g} candidate segments x {obstacles} obstacles,",
        MAX_GRAPH_WORK,
        advice,
    )
