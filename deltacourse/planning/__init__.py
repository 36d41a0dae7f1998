"""Path planning in the plane of the travelling plate (course chapter 4; thesis ch. 4, App. A.2).

The Delta robot's plate moves at a fixed height, so planning happens in 2-D:
find a collision-free polyline from ``start`` to ``goal`` in the workspace box
``bounds = ((xmin, xmax), (ymin, ymax))`` around obstacles that are rectangles,
circles or convex polygons. A *safety clearance* ``delta >= 0`` (the argument
``clearance``) inflates every obstacle by ``delta`` (a rectangle becomes a
rounded rectangle); bounds are not inflated.

Five planners share one result type, :class:`PlanResult` (``converged``, ``message``):

* :func:`prm` -- probabilistic roadmap, learning + query phase (course §4.2; thesis App. A.2.1),
  optionally followed by :func:`smooth_path`;
* :func:`ga` -- genetic algorithm on via points with the fitness (4.1) (course §4.3; thesis App. A.2.2);
* :func:`rrt` and :func:`rrt_star` -- trees grown from the start, the rapidly-exploring random
  tree and its asymptotically optimal variant RRT* (not in the thesis);
* :func:`shortest_path` -- the exact optimum from a visibility / tangent graph,
  the yard-stick for the two heuristics.

Collision checks are exact for segments (segment-to-polygon and
segment-to-circle geometry) and vectorized over many segments. A segment that
only *touches* an obstacle (through a corner, along an edge, tangent to a
circle) counts as free up to :data:`GRAZING_TOL`; without that convention the
shortest path around a corner could never be accepted.

One module per topic, each read on its own:

* :mod:`~deltacourse.planning.inputs` -- the checks of points, bounds and clearances;
* :mod:`~deltacourse.planning.geometry` -- the obstacles (:class:`Shape`,
  :class:`Rectangle`, :class:`Polygon`, :class:`Circle`), :func:`path_length`,
  :func:`penetration_depth`, :func:`winding_numbers` and the collision checks;
* :mod:`~deltacourse.planning.result` -- :class:`Query` (a checked problem), :class:`PlanResult` and
  the Dijkstra search that the roadmap and the tangent graph share;
* :mod:`~deltacourse.planning.roadmap` -- :func:`sample_free`, :class:`Roadmap`, :func:`build_roadmap`,
  :func:`prm` and :func:`smooth_path`;
* :mod:`~deltacourse.planning.visibility` -- :func:`shortest_path`;
* :mod:`~deltacourse.planning.genetic` -- :func:`ga`;
* :mod:`~deltacourse.planning.trees` -- :func:`rrt`, :func:`rrt_star` and their :class:`~.trees.Tree`.

Examples
--------
>>> square = Rectangle((0.0, 0.0), (0.02, 0.02))
>>> res = shortest_path((-0.08, -0.08), (0.08, 0.08), [square], WORKSPACE_XY)
>>> round(res.length, 5)
0.22806
>>> is_collision_free([(-0.08, -0.08), (0.08, 0.08)], [square])
False
"""

from __future__ import annotations

from .genetic import ga
from .geometry import (
    GRAZING_TOL,
    WORKSPACE_XY,
    Circle,
    Obstacle,
    Polygon,
    Rectangle,
    Shape,
    _as_obstacles,  # noqa: F401 (private, imported by deltacourse.sppto)
    hull_support_terms,
    is_collision_free,
    path_length,
    penetration_depth,
    segments_collision_free,
    winding_numbers,
)
from .inputs import MAX_COORDINATE
from .result import PlanResult, Query
from .roadmap import Roadmap, build_roadmap, prm, sample_free, smooth_path
from .trees import rrt, rrt_star
from .visibility import shortest_path

#: The old names of :func:`sample_free` and :meth:`Roadmap.from_nodes` (the exercises import them).
_roadmap_from_nodes = Roadmap.from_nodes
_sample_free = sample_free

__all__ = [
    "GRAZING_TOL",
    "WORKSPACE_XY",
    "MAX_COORDINATE",
    "Shape",
    "Rectangle",
    "Circle",
    "Polygon",
    "Obstacle",
    "Query",
    "PlanResult",
    "Roadmap",
    "path_length",
    "hull_support_terms",
    "penetration_depth",
    "winding_numbers",
    "is_collision_free",
    "segments_collision_free",
    "sample_free",
    "smooth_path",
    "build_roadmap",
    "prm",
    "ga",
    "rrt",
    "rrt_star",
    "shortest_path",
]
