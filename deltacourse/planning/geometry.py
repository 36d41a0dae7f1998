"""Geometry of the plane of the plate: input checks, the obstacles, paths and collision checks.

* the checks of obstacle lists (``TypeError``; points, bounds and clearances in :mod:`.inputs`);
* :class:`Shape`, the interface every obstacle offers (support function, ``interior_point``,
  ``contains``, ``distance``, segment tests, what it adds to a tangent graph), and the obstacles
  :class:`Rectangle`, :class:`Polygon` and :class:`Circle`;
* :func:`path_length` (the GA's fitness (4.1)), :func:`penetration_depth`, :func:`winding_numbers`;
* the exact, vectorized collision checks :func:`segments_collision_free` and :func:`is_collision_free`
  with the grazing convention of :data:`GRAZING_TOL`, on all obstacles of a scene at once (:class:`_SceneCheck`).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from .._checks import count, instance, nonnegative, positive, shown, work
from .inputs import ArrayLike, _as_bounds, _as_clearance, _as_coordinates, _as_point, _as_points, _in_range

#: Absolute tolerance (m) below which touching an obstacle is not a collision.
GRAZING_TOL = 1e-12

#: x-y box of the D4-500's workspace (Table 3.1), ((xmin, xmax), (ymin, ymax)) in m.
WORKSPACE_XY = ((-0.11074, 0.11074), (-0.11074, 0.11074))

#: the most points a sampled check takes (:func:`penetration_depth`)
MAX_SAMPLES = 10_000_000


# ----------------------------------------------------------------------------
# input validation
# ----------------------------------------------------------------------------
def _as_obstacles(obstacles) -> tuple:
    if obstacles is None:
        return ()
    if isinstance(obstacles, Shape):
        obstacles = (obstacles,)
    obs = tuple(obstacles)
    for i, o in enumerate(obs):
        if not isinstance(o, Shape):
            raise TypeError(f"obstacle {i} is a {type(o).__name__}, expected Rectangle, Circle or Polygon")
    return obs


def _in_bounds(points: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    return np.all((points >= bounds[:, 0] - GRAZING_TOL) & (points <= bounds[:, 1] + GRAZING_TOL), axis=-1)


# ----------------------------------------------------------------------------
# elementary geometry
# ----------------------------------------------------------------------------
def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...i,...i->...", u, v)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` to segments ``[a, b]`` (all broadcast, last axis 2)."""
    d = b - a
    return _point_segment_distance_xy(p[..., 0], p[..., 1], a[..., 0], a[..., 1], d[..., 0], d[..., 1])


def _point_segment_distance_xy(px, py, ax, ay, dx, dy) -> np.ndarray:
    """Distance from points ``(px, py)`` to segments ``(ax, ay) + t (dx, dy)``, ``0 <= t <= 1``, coordinate by
    coordinate: the nearest point has ``t = (p - a) . d / |d|²``, clipped (``t = 0`` on a zero-length segment)."""
    dd = dx * dx + dy * dy
    safe = np.where(dd > 0, dd, 1.0)
    t = np.where(dd > 0, np.clip(((px - ax) * dx + (py - ay) * dy) / safe, 0.0, 1.0), 0.0)
    ex, ey = px - (ax + t * dx), py - (ay + t * dy)
    return np.sqrt(ex * ex + ey * ey)


# ----------------------------------------------------------------------------
# obstacles
# ----------------------------------------------------------------------------
def hull_support_terms(nx, ny, points, radius) -> tuple:
    """The terms ``n . p_j + r`` whose maximum is the support function of a rounded hull (points ``p_j``,
    radius ``r``) in the direction ``n = (nx, ny)``; numbers, arrays or CasADi expressions alike.

    >>> hull_support_terms(0.0, 1.0, [(0.0, 0.0), (1.0, 2.0)], 0.5)
    (0.5, 2.5)
    """
    try:
        return tuple(nx * x + ny * y + radius for x, y in points)
    except (TypeError, ValueError):
        raise ValueError(f"points must be pairs (x, y), got {shown(points)}") from None


class Shape:
    """What every obstacle offers, whatever its form: a convex set in the plane of the plate.

    Subclasses give ``signed_distance``, ``segment_distance``, ``intersects_segments``, the
    :meth:`support_terms` of their support function, an :attr:`interior_point` and their
    :meth:`tangent_graph_features`; the rest follows.
    """

    @property
    def rounded_hull(self) -> tuple[np.ndarray, float]:
        """``(points, radius)``: the shape is the set of points within ``radius`` of the convex hull of
        ``points`` (rows). A polygon is its corners with radius 0, a disc its centre with its radius.

        >>> Circle((1.0, 0.0), 0.5).rounded_hull
        (array([[1., 0.]]), 0.5)
        """
        raise NotImplementedError

    def support_terms(self, nx, ny, points=None, radius=None) -> tuple:
        """Terms whose maximum is the support function ``h(n) = max over the shape of n . x``.

        For a unit normal ``n = (nx, ny)`` and the shape's :attr:`rounded_hull` ``(points, radius)``,
        the terms are ``n . p_j + radius``: a polygon's ``n . v`` at its corners, a disc's ``n . c + r``.
        Written with ``+`` and ``*`` only, so that ``nx, ny`` may be NumPy arrays or CasADi
        expressions: the separating-line constraints of chapter 6 (``n . x <= d`` for every point of
        the obstacle) are ``d - term >= 0`` for every term. ``points`` (a sequence of ``(x, y)``
        pairs) and ``radius`` replace the shape's own, e.g. by symbols of a program that takes the
        obstacle's position as a parameter.

        >>> [float(t) for t in Rectangle((0, 0), (1, 2)).support_terms(1.0, 0.0)]
        [0.0, 1.0, 1.0, 0.0]
        """
        own, own_radius = self.rounded_hull
        return hull_support_terms(nx, ny, own if points is None else points, own_radius if radius is None else radius)

    def support(self, directions: ArrayLike) -> np.ndarray:
        """The support function ``max over the shape of n . x`` for unit directions ``n`` (rows).

        >>> Rectangle((0, 0), (1, 2)).support([(1.0, 0.0), (0.0, -1.0)]).tolist()
        [1.0, 0.0]
        >>> Circle((1.0, 0.0), 0.5).support([(1.0, 0.0)]).tolist()
        [1.5]
        """
        n = _as_points(directions, "directions")
        return np.max(np.stack(self.support_terms(n[:, 0], n[:, 1])), axis=0)

    @property
    def interior_point(self) -> np.ndarray:
        """A point inside the shape (a disc's centre, the mean of a polygon's corners)."""
        raise NotImplementedError

    def tangent_graph_features(self, clearance: float) -> tuple[list[np.ndarray], list[tuple[np.ndarray, float]]]:
        """What the shape adds to the tangent graph of ``shortest_path`` at clearance ``delta``.

        Returns ``(points, discs)``: point nodes, and discs ``(centre, radius)`` whose tangent
        points become nodes. The shape inflated by ``delta`` is the convex hull of its discs and
        points: a disc of radius ``r`` gives one disc of radius ``r + delta``; a polygon gives its
        corners as points at ``delta = 0`` and discs of radius ``delta`` at its corners otherwise
        (a rounded polygon).

        >>> sq = Rectangle((0, 0), (1, 1))
        >>> points, discs = sq.tangent_graph_features(0.0)
        >>> len(points), discs
        (4, [])
        >>> points, discs = sq.tangent_graph_features(0.1)
        >>> points, [(c.tolist(), r) for c, r in discs[:2]]
        ([], [([0.0, 0.0], 0.1), ([1.0, 0.0], 0.1)])
        >>> Circle((1.0, 0.0), 0.5).tangent_graph_features(0.1)
        ([], [(array([1., 0.]), 0.6)])
        """
        raise NotImplementedError

    def shifted(self, dx: float, dy: float) -> Shape:
        """The same shape moved by ``(dx, dy)`` m (an obstacle dragged in chapter 6).

        >>> Rectangle((0, 0), (1, 1)).shifted(0.5, -1.0)
        Rectangle(lower=(0.5, -1.0), upper=(1.5, 0.0))
        >>> Circle((1.0, 0.0), 0.5).shifted(0.0, 2.0)
        Circle(center=(1.0, 2.0), radius=0.5)
        """
        raise NotImplementedError

    def shrunk_for_fillet(self, r: float) -> Shape:
        """The obstacle a path must clear by ``delta + r`` so that rounding its corners with radius ``r``
        keeps the clearance ``delta``: a polygon stays as it is (the fillet cuts the corner of its
        inflated outline, which is round already), a disc of radius above ``r`` shrinks by ``r``."""
        nonnegative(r, "r")
        return self

    def distance(self, points: ArrayLike) -> np.ndarray | float:
        """Distance from points to the shape (0 inside); ``points`` of shape (2,) or (..., 2)."""
        return np.maximum(self.signed_distance(points), 0.0)

    def contains(self, points: ArrayLike, clearance: float = 0.0) -> np.ndarray | bool:
        """True where a point lies *strictly* inside the shape inflated by ``clearance``.

        Points on the boundary are not contained (grazing convention).

        >>> sq = Rectangle((0, 0), (1, 1))
        >>> sq.contains([(0.5, 0.5), (1.0, 1.0), (1.05, 0.5)]).tolist()
        [True, False, False]
        >>> bool(sq.contains((1.05, 0.5), clearance=0.1))
        True
        """
        return self.signed_distance(points) < _as_clearance(clearance) - GRAZING_TOL


class _ConvexShape(Shape):
    """Shared geometry of convex polygons; subclasses provide ``corners`` (CCW)."""

    corners: np.ndarray

    @property
    def rounded_hull(self) -> tuple[np.ndarray, float]:
        return self.corners.copy(), 0.0

    @property
    def interior_point(self) -> np.ndarray:
        return self.corners.mean(axis=0)

    def tangent_graph_features(self, clearance: float) -> tuple[list[np.ndarray], list[tuple[np.ndarray, float]]]:
        if _as_clearance(clearance) > 0:
            return [], [(v.copy(), clearance) for v in self.corners]
        return [v.copy() for v in self.corners], []

    @cached_property
    def _halfplanes(self) -> tuple[np.ndarray, np.ndarray]:
        v = self.corners
        e = np.roll(v, -1, axis=0) - v
        n = np.stack([e[:, 1], -e[:, 0]], axis=1)  # outward normal of a CCW polygon
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        return n, _dot(n, v)  # inside: n . x <= c

    def signed_distance(self, points: ArrayLike) -> np.ndarray | float:
        """Euclidean distance to the polygon, negative inside (depth below the boundary).

        >>> Rectangle((0, 0), (1, 1)).signed_distance([(2.0, 0.5), (0.5, 0.25)]).tolist()
        [1.0, -0.25]
        """
        p = _as_coordinates(points)
        n, c = self._halfplanes
        depth = (p @ n.T - c).max(axis=-1)  # = -(distance to boundary) inside
        v = self.corners
        w = np.roll(v, -1, axis=0)
        outside = _point_segment_distance(p[..., None, :], v, w).min(axis=-1)
        return np.where(depth <= 0, depth, outside)

    def _clip(self, a: np.ndarray, b: np.ndarray, shrink: float) -> np.ndarray:
        """Cyrus-Beck clipping: does segment [a, b] meet the polygon shrunk by ``shrink``?"""
        n, c = self._halfplanes
        d = b - a
        num = (c - shrink)[None, :] - a @ n.T  # (m, k): need t * den <= num
        den = d @ n.T
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = num / den
        enter = np.where(den < 0, ratio, -np.inf).max(axis=1)
        leave = np.where(den > 0, ratio, np.inf).min(axis=1)
        parallel_out = np.any((den == 0) & (num < 0), axis=1)
        t0 = np.maximum(enter, 0.0)
        t1 = np.minimum(leave, 1.0)
        overlap = (t0 <= t1) if shrink < 0 else (t0 < t1)  # closed test / open (interior) test
        return overlap & ~parallel_out

    def segment_distance(self, a: ArrayLike, b: ArrayLike) -> np.ndarray:
        """Exact distance from each segment ``[a_i, b_i]`` to the polygon (0 if they meet).

        >>> sq = Rectangle((0, 0), (1, 1))
        >>> sq.segment_distance([(-1, 2.0), (-1, -1)], [(3, 2.0), (2, 2)]).round(12).tolist()
        [1.0, 0.0]
        """
        a = _as_points(a, "a")
        b = _as_points(b, "b")
        v = self.corners
        meet = self._clip(a, b, -GRAZING_TOL)
        ends = np.minimum(self.distance(a), self.distance(b))
        corners = _point_segment_distance(v[None, :, :], a[:, None, :], b[:, None, :]).min(axis=1)
        return np.where(meet, 0.0, np.minimum(ends, corners))

    def intersects_segments(self, a: ArrayLike, b: ArrayLike, clearance: float = 0.0) -> np.ndarray:
        """True where segment ``[a_i, b_i]`` enters the polygon inflated by ``clearance``.

        At clearance 0 a segment through a corner or along an edge is *not* a hit.

        >>> sq = Rectangle((0, 0), (1, 1))
        >>> sq.intersects_segments([(-1, -1), (-1, 1), (-0.1, 0.8)], [(2, 2), (2, 1), (0.3, 1.2)]).tolist()
        [True, False, True]
        >>> sq.intersects_segments([(-1, 1)], [(2, 1)], clearance=0.01).tolist()
        [True]
        """
        a = _as_points(a, "a")
        b = _as_points(b, "b")
        clearance = _as_clearance(clearance)
        hit = self._clip(a, b, GRAZING_TOL)
        if clearance > GRAZING_TOL:
            rest = ~hit
            if rest.any():
                hit[rest] = self.segment_distance(a[rest], b[rest]) < clearance - GRAZING_TOL
        return hit


@dataclass(frozen=True)
class Rectangle(_ConvexShape):
    """Axis-aligned rectangle given by its lower-left and upper-right corners (m).

    >>> Rectangle((0.0, 0.0), (0.02, 0.02)).corners.tolist()
    [[0.0, 0.0], [0.02, 0.0], [0.02, 0.02], [0.0, 0.02]]
    """

    lower: tuple[float, float]
    upper: tuple[float, float]

    def __post_init__(self) -> None:
        lo = _as_point(self.lower, "Rectangle.lower")
        hi = _as_point(self.upper, "Rectangle.upper")
        if not np.all(lo < hi):
            raise ValueError(f"Rectangle needs lower < upper in x and y, got {lo.tolist()}, {hi.tolist()}")
        object.__setattr__(self, "lower", (float(lo[0]), float(lo[1])))
        object.__setattr__(self, "upper", (float(hi[0]), float(hi[1])))

    def shifted(self, dx: float, dy: float) -> Rectangle:
        dx, dy = _as_point((dx, dy), "(dx, dy)")
        (x0, y0), (x1, y1) = self.lower, self.upper
        return Rectangle((x0 + dx, y0 + dy), (x1 + dx, y1 + dy))

    @cached_property
    def corners(self) -> np.ndarray:
        (x0, y0), (x1, y1) = self.lower, self.upper
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


@dataclass(frozen=True)
class Polygon(_ConvexShape):
    """Convex polygon given by its vertices (any orientation; stored counter-clockwise).

    >>> tri = Polygon([(0, 0), (0, 1), (1, 0)])      # clockwise input
    >>> tri.vertices
    ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0))
    >>> bool(tri.contains((0.2, 0.2)))
    True
    """

    vertices: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        v = _as_points(self.vertices, "Polygon.vertices")
        if len(v) < 3:
            raise ValueError(f"a Polygon needs at least 3 vertices, got {len(v)}")
        e = np.roll(v, -1, axis=0) - v
        if np.any(np.linalg.norm(e, axis=1) == 0):
            k = int(np.argmin(np.linalg.norm(e, axis=1)))
            raise ValueError(f"Polygon has repeated consecutive vertices: {k} and {(k + 1) % len(v)} at {v[k]}")
        nxt = np.roll(e, -1, axis=0)
        cross = e[:, 0] * nxt[:, 1] - e[:, 1] * nxt[:, 0]  # turn at each vertex
        if np.all(cross < 0):
            v, cross = np.roll(v[::-1], 1, axis=0), -cross  # same first vertex, counter-clockwise
        if not np.all(cross > 0):
            raise ValueError("Polygon must be strictly convex (no collinear or reflex vertices)")
        # every turn is to the left; they add up to 2 pi if the boundary goes round once (a pentagram's: 4 pi)
        winding = np.sum(np.arctan2(np.abs(cross), _dot(e, nxt))) / (2 * np.pi)
        if round(winding) != 1:
            raise ValueError(
                f"Polygon's vertices wind {round(winding)} times around it: its edges cross (a star, not a convex "
                "polygon); give the corners in order around the boundary, e.g. sorted by angle about their mean"
            )
        object.__setattr__(self, "vertices", tuple((float(x), float(y)) for x, y in v))

    def shifted(self, dx: float, dy: float) -> Polygon:
        dx, dy = _as_point((dx, dy), "(dx, dy)")
        return Polygon([(x + dx, y + dy) for x, y in self.vertices])

    @cached_property
    def corners(self) -> np.ndarray:
        return np.array(self.vertices, dtype=float)


@dataclass(frozen=True)
class Circle(Shape):
    """Disc with ``center`` (m) and ``radius`` (m).

    >>> disc = Circle((-0.04, 0.0), 0.02)
    >>> round(float(disc.signed_distance((0.0, 0.0))), 6)
    0.02
    >>> disc.intersects_segments([(-0.1, 0.02)], [(0.0, 0.02)]).tolist()   # tangent: free
    [False]
    """

    center: tuple[float, float]
    radius: float

    def __post_init__(self) -> None:
        c = _as_point(self.center, "Circle.center")
        r = float(_in_range(np.array([positive(self.radius, "Circle.radius")]), "Circle.radius")[0])
        object.__setattr__(self, "center", (float(c[0]), float(c[1])))
        object.__setattr__(self, "radius", r)

    def signed_distance(self, points: ArrayLike) -> np.ndarray | float:
        """Distance to the disc, negative inside; ``points`` of shape (2,) or (..., 2)."""
        p = _as_coordinates(points)
        return np.linalg.norm(p - np.asarray(self.center), axis=-1) - self.radius

    @property
    def rounded_hull(self) -> tuple[np.ndarray, float]:
        return np.array([self.center], dtype=float), self.radius

    @property
    def interior_point(self) -> np.ndarray:
        return np.asarray(self.center, dtype=float)

    def tangent_graph_features(self, clearance: float) -> tuple[list[np.ndarray], list[tuple[np.ndarray, float]]]:
        return [], [(np.asarray(self.center, dtype=float), self.radius + _as_clearance(clearance))]

    def shifted(self, dx: float, dy: float) -> Circle:
        dx, dy = _as_point((dx, dy), "(dx, dy)")
        return Circle((self.center[0] + dx, self.center[1] + dy), self.radius)

    def shrunk_for_fillet(self, r: float) -> Circle:
        r = nonnegative(r, "r")
        return Circle(self.center, self.radius - r) if self.radius > r else self

    def segment_distance(self, a: ArrayLike, b: ArrayLike) -> np.ndarray:
        """Exact distance from each segment to the disc (0 if they meet)."""
        a = _as_points(a, "a")
        b = _as_points(b, "b")
        return np.maximum(_point_segment_distance(np.asarray(self.center), a, b) - self.radius, 0.0)

    def intersects_segments(self, a: ArrayLike, b: ArrayLike, clearance: float = 0.0) -> np.ndarray:
        """True where a segment comes closer than ``radius + clearance`` to the centre."""
        a = _as_points(a, "a")
        b = _as_points(b, "b")
        clearance = _as_clearance(clearance)
        d = _point_segment_distance(np.asarray(self.center), a, b)
        return d < self.radius + clearance - GRAZING_TOL


Obstacle = Rectangle | Circle | Polygon


# ----------------------------------------------------------------------------
# paths and collision checks
# ----------------------------------------------------------------------------
def path_length(points: ArrayLike) -> float:
    """Length of a polyline, the GA's fitness (4.1): the sum of distances between consecutive nodes.

    >>> path_length([(0, 0), (3, 4), (3, 5)])
    6.0
    """
    p = _as_points(points)
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def penetration_depth(points: ArrayLike, obstacle: Obstacle, per_segment: int = 400) -> float:
    """How deep the polyline through ``points`` cuts into ``obstacle`` (m; 0 if it stays outside).

    Each segment is sampled at ``per_segment + 1`` points (``per_segment >= 1``, at most :data:`MAX_SAMPLES`
    samples in all) and the most negative signed distance is returned with its sign flipped; a single point
    is its own depth.

    >>> sq = Rectangle((0, 0), (1, 1))
    >>> penetration_depth([(-1, 0.5), (2, 0.5)], sq)
    0.5
    >>> penetration_depth([(-1, 2), (2, 2)], sq)
    0.0
    """
    p = _as_points(points)
    instance(obstacle, "obstacle", Shape, "a Rectangle, Circle or Polygon")
    per_segment = count(per_segment, "per_segment", 1, MAX_SAMPLES, "the segments' samples are that close already")
    samples = (len(p) - 1) * (per_segment + 1.0)
    work(samples, "the number of samples, segments x (per_segment + 1),", MAX_SAMPLES, "take fewer per segment")
    if len(p) == 1:
        return float(max(0.0, -float(obstacle.signed_distance(p[0]))))
    w = np.linspace(0.0, 1.0, per_segment + 1)[:, None]
    dense = (p[:-1, None, :] + w[None] * (p[1:] - p[:-1])[:, None, :]).reshape(-1, 2)
    return float(max(0.0, -np.min(obstacle.signed_distance(dense))))


def winding_numbers(path: ArrayLike, reference: ArrayLike, obstacles: Iterable[Obstacle]) -> tuple[int, ...]:
    """On which side of each obstacle ``path`` passes, compared with ``reference`` (same start and goal).

    The loop "``path`` forward, ``reference`` backward" is closed; its winding number about a point
    inside each obstacle (a circle's centre, the mean of a polygon's corners) is 0 if the two paths
    pass that obstacle on the same side and +-1 (or more) if they pass it on different sides. All
    zeros: the two paths are homotopic among the obstacles, e.g. a planner's run lies in the same
    class as the exact optimum; anything else marks another class (a local minimum, or a tie).

    Parameters
    ----------
    path, reference : (m, 2) array_like
        Polylines with the same end points (m); neither may pass through an obstacle's inner point.
    obstacles : iterable of Rectangle, Circle, Polygon

    Returns
    -------
    tuple of int
        One winding number per obstacle.

    Examples
    --------
    >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
    >>> above = [(-0.08, -0.08), (0.0, 0.02), (0.08, 0.08)]     # passes the square on its upper left
    >>> below = [(-0.08, -0.08), (0.02, 0.0), (0.08, 0.08)]     # and on its lower right
    >>> winding_numbers(above, below, [sq]), winding_numbers(above, above, [sq])   # loop clockwise: -1
    ((-1,), (0,))
    """
    p, r = _as_points(path, "path"), _as_points(reference, "reference")
    scale = max(1.0, float(np.max(np.abs(np.vstack([p, r])))))
    ends = np.abs(np.stack([p[0] - r[0], p[-1] - r[-1]]))
    if np.max(ends) > 1e-9 * scale:
        raise ValueError(
            f"path and reference must have the same end points, got {p[0].tolist()} -> {p[-1].tolist()} and "
            f"{r[0].tolist()} -> {r[-1].tolist()}"
        )
    loop = np.vstack([p, r[::-1], p[:1]])
    out = []
    for i, o in enumerate(_as_obstacles(obstacles)):
        if np.min(_point_segment_distance(o.interior_point, loop[:-1], loop[1:])) <= 1e-12 * scale:
            raise ValueError(f"path or reference passes through the inner point {o.interior_point} of obstacle {i}")
        d = loop - o.interior_point
        turn = np.angle(np.exp(1j * np.diff(np.arctan2(d[:, 1], d[:, 0])))).sum()
        out.append(int(np.round(turn / (2 * np.pi))))
    return tuple(out)


def segments_collision_free(
    a: ArrayLike, b: ArrayLike, obstacles: Iterable[Obstacle], clearance: float = 0.0, bounds=None
) -> np.ndarray:
    """Vectorized check of many independent segments ``[a_i, b_i]``; returns a bool array.

    >>> sq = Rectangle((0, 0), (1, 1))
    >>> segments_collision_free([(-1, -1), (-1, 2)], [(2, 2), (2, 2)], [sq]).tolist()
    [False, True]
    """
    a = _as_points(a, "a")
    b = _as_points(b, "b")
    if a.shape != b.shape:
        raise ValueError(f"a and b must have the same shape, got {a.shape} and {b.shape}")
    return _segments_free(
        a, b, _as_obstacles(obstacles), _as_clearance(clearance), None if bounds is None else _as_bounds(bounds)
    )


class _SceneCheck:
    """A scene's obstacles stacked into arrays, to check many segments against all of them at once.

    The obstacles' own tests (``intersects_segments``), elementwise, so that a segment's answer does not
    depend on the others checked with it: a disc's distance to its centre; a polygon's Cyrus-Beck clipping
    and, with a clearance, segment distance, on one table of all polygons' edges (rows joined by
    ``reduceat``). A broad phase goes first where it is cheap (discs to check anyway) or the exact tests
    dear (a clearance): only the segments closer to a polygon's mean corner than its farthest corner plus
    the clearance plus ``margin`` (far above rounding errors) get them. A planner builds one per query.

    >>> sq, disc, tri = Rectangle((0, 0), (1, 1)), Circle((3, 0.5), 0.5), Polygon([(1.5, 1.5), (2.5, 1.8), (2, 2.5)])
    >>> a, b = np.random.default_rng(0).uniform(-1.0, 4.0, (2, 2000, 2))
    >>> for scene, c in [((sq, tri), 0.0), ((sq, tri, disc), 0.0), ((sq, tri, disc), 0.1)]:  # each path of free()
    ...     one_by_one = np.all([~o.intersects_segments(a, b, c) for o in scene], axis=0)
    ...     print(np.array_equal(_SceneCheck(scene, c, None).free(a, b), one_by_one), one_by_one.sum())
    True 1194
    True 980
    True 799
    """

    margin = 1e-6  # (m) added to a polygon's bounding radius in the broad phase

    def __init__(self, obstacles: tuple, clearance: float, bounds: np.ndarray | None) -> None:
        polygons = [o for o in obstacles if isinstance(o, _ConvexShape)]
        discs = [o for o in obstacles if isinstance(o, Circle)]
        self.others = [o for o in obstacles if not isinstance(o, _ConvexShape | Circle)]
        self.clearance, self.n_discs = clearance, len(discs)
        self.box = (-np.inf, np.inf) if bounds is None else (bounds[:, 0] - GRAZING_TOL, bounds[:, 1] + GRAZING_TOL)
        # the discs, then (broad phase) the polygons' bounding discs
        self.broad = bool(polygons) and (bool(discs) or clearance > GRAZING_TOL)
        around = [(d.center, d.radius + clearance - GRAZING_TOL) for d in discs]
        for p in polygons if self.broad else []:
            reach = np.linalg.norm(p.corners - p.interior_point, axis=1).max()
            around.append((p.interior_point, reach + clearance + self.margin))
        self.cx, self.cy = np.array([c for c, _ in around]).reshape(-1, 2).T
        self.limits = np.array([r for _, r in around])
        # exact tests: one row per polygon edge, outward normal n, offset c (inside: n . x <= c), corner v, edge e
        self.first = np.cumsum([0] + [len(p.corners) for p in polygons])[:-1]  # each polygon's first row
        if polygons:
            n = np.concatenate([p._halfplanes[0] for p in polygons])
            self.c = np.concatenate([p._halfplanes[1] for p in polygons])
            v = np.concatenate([p.corners for p in polygons])
            e = np.concatenate([np.roll(p.corners, -1, axis=0) - p.corners for p in polygons])
            (self.nx, self.ny), (self.vx, self.vy), (self.ex, self.ey) = n.T, v.T, e.T

    #: entries of the largest (segments x discs or edges) table built at once (16 MB of floats); more segments
    #: are checked in pieces of that size
    chunk = 2_000_000

    def free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Which segments ``[a_i, b_i]`` (rows of two ``(m, 2)`` arrays) stay in the bounds, clear of the scene."""
        rows = max(1, self.chunk // max(1, len(self.limits) + (len(self.c) if len(self.first) else 0)))
        if len(a) > rows:
            return np.concatenate([self._free(a[k : k + rows], b[k : k + rows]) for k in range(0, len(a), rows)])
        return self._free(a, b)

    def _free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """:meth:`free` for one piece."""
        lo, hi = self.box  # both ends in the box (which is convex), as in _in_bounds
        free = ((a >= lo) & (a <= hi) & (b >= lo) & (b <= hi)).all(axis=1)
        if len(self.limits):
            ax, ay = a[:, :1], a[:, 1:]  # columns: segments x (bounding) discs
            close = _point_segment_distance_xy(self.cx, self.cy, ax, ay, b[:, :1] - ax, b[:, 1:] - ay) < self.limits
            free &= ~close[:, : self.n_discs].any(axis=1)
        if self.broad:  # the exact tests only for the segments that come near a polygon
            near = np.flatnonzero(free & close[:, self.n_discs :].any(axis=1))
            if len(near):
                free[near] = ~self._polygon_hits(a[near], b[near]).any(axis=1)
        elif len(self.first):
            free &= ~self._polygon_hits(a, b).any(axis=1)
        for o in self.others:
            free &= ~o.intersects_segments(a, b, self.clearance)
        return free

    def _polygon_hits(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """:meth:`_ConvexShape.intersects_segments` for every segment and polygon: does segment i enter polygon j?"""
        ax, ay, bx, by = a[:, :1], a[:, 1:], b[:, :1], b[:, 1:]  # columns: segments x edges
        dx, dy = bx - ax, by - ay
        hit = self._clip(ax, ay, dx, dy, GRAZING_TOL)
        if self.clearance > GRAZING_TOL:
            hit |= self._polygon_distance(ax, ay, dx, dy, bx, by) < self.clearance - GRAZING_TOL
        return hit

    def _clip(self, ax, ay, dx, dy, shrink: float) -> np.ndarray:
        """:meth:`_ConvexShape._clip` for every segment and polygon: does segment i meet polygon j?"""
        num = (self.c - shrink) - (ax * self.nx + ay * self.ny)  # need t * den <= num
        den = dx * self.nx + dy * self.ny
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = num / den
        enter = np.maximum.reduceat(np.where(den < 0, ratio, -np.inf), self.first, axis=1)
        leave = np.minimum.reduceat(np.where(den > 0, ratio, np.inf), self.first, axis=1)
        parallel_out = np.logical_or.reduceat((den == 0) & (num < 0), self.first, axis=1)
        t0, t1 = np.maximum(enter, 0.0), np.minimum(leave, 1.0)
        overlap = (t0 <= t1) if shrink < 0 else (t0 < t1)  # closed test / open (interior) test
        return overlap & ~parallel_out

    def _polygon_distance(self, ax, ay, dx, dy, bx, by) -> np.ndarray:
        """:meth:`_ConvexShape.segment_distance` for every segment and polygon (0 where they meet)."""
        meet = self._clip(ax, ay, dx, dy, -GRAZING_TOL)
        ends = np.minimum(self._point_distance(ax, ay), self._point_distance(bx, by))
        corners = np.minimum.reduceat(_point_segment_distance_xy(self.vx, self.vy, ax, ay, dx, dy), self.first, axis=1)
        return np.where(meet, 0.0, np.minimum(ends, corners))

    def _point_distance(self, px, py) -> np.ndarray:
        """:meth:`_ConvexShape.distance` for every point and polygon (0 inside)."""
        depth = np.maximum.reduceat(px * self.nx + py * self.ny - self.c, self.first, axis=1)
        edges = _point_segment_distance_xy(px, py, self.vx, self.vy, self.ex, self.ey)
        return np.maximum(np.where(depth <= 0, depth, np.minimum.reduceat(edges, self.first, axis=1)), 0.0)


@lru_cache(maxsize=32)
def _scene_check(obstacles: tuple, clearance: float, box: tuple | None) -> _SceneCheck:
    """The :class:`_SceneCheck` of a scene, kept for the next call (``box``: the bounds as a flat tuple)."""
    return _SceneCheck(obstacles, clearance, None if box is None else np.array(box).reshape(2, 2))


def _segments_free(
    a: np.ndarray, b: np.ndarray, obstacles: tuple, clearance: float, bounds: np.ndarray | None
) -> np.ndarray:
    """Which segments ``[a_i, b_i]`` stay in the bounds and clear of the obstacles inflated by ``clearance``."""
    try:
        check = _scene_check(obstacles, clearance, None if bounds is None else tuple(bounds.ravel().tolist()))
    except TypeError:  # an obstacle that cannot be hashed: a Shape of one's own
        check = _SceneCheck(obstacles, clearance, bounds)
    return check.free(a, b)


def is_collision_free(points: ArrayLike, obstacles: Iterable[Obstacle], clearance: float = 0.0, bounds=None) -> bool:
    """True if every *segment* of the polyline avoids every obstacle (inflated by ``clearance``).

    Parameters
    ----------
    points : (m, 2) array_like
        The polyline; a single point is checked as a point.
    obstacles : iterable of Rectangle, Circle, Polygon
    clearance : float
        Safety margin in m; touching (distance exactly ``clearance``) is allowed.
    bounds : ((xmin, xmax), (ymin, ymax)), optional
        If given, every node must also lie in the box (which is convex, so the
        segments then do too).

    Returns
    -------
    bool

    Examples
    --------
    Checking the nodes alone is not enough: both nodes below are free, the
    segment between them cuts the square's corner.

    >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
    >>> pts = [(-0.005, 0.01), (0.01, 0.03)]
    >>> bool(sq.contains(np.array(pts)).any()), is_collision_free(pts, [sq])
    (False, False)
    >>> is_collision_free([(-0.08, -0.08), (0.0, 0.02), (0.08, 0.08)], [sq])   # touches the corner
    True
    """
    p = _as_points(points)
    obs = _as_obstacles(obstacles)
    c = _as_clearance(clearance)
    b = None if bounds is None else _as_bounds(bounds)
    if len(p) == 1:
        if b is not None and not _in_bounds(p[0], b):
            return False
        return not any(bool(o.contains(p[0], c)) for o in obs)
    return bool(_segments_free(p[:-1], p[1:], obs, c, b).all())
