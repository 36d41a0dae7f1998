"""The checks of a planning problem's numbers: points, bounds and clearances in the plane of the plate.

The package's checks (:mod:`deltacourse._checks`) with the plane's own bound on coordinates,
:data:`MAX_COORDINATE`: beyond it the squares of distances overflow.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .._checks import array, nonnegative, point, shown
from .._checks import points as _points

ArrayLike = np.ndarray | Sequence[float] | Sequence[Sequence[float]]

#: the largest |coordinate| (m) of a point, a bound or an obstacle: a thousand kilometres
MAX_COORDINATE = 1e6


def _in_range(a: np.ndarray, name: str) -> np.ndarray:
    """Coordinates no farther than :data:`MAX_COORDINATE` from the origin (beyond, squares overflow)."""
    if a.size and np.max(np.abs(a)) > MAX_COORDINATE:
        raise ValueError(
            f"{name} has a coordinate of {np.max(np.abs(a)):.3g} m, beyond the {MAX_COORDINATE:g} m the plane "
            "of the plate allows: give the coordinates in metres"
        )
    return a


def _as_point(p: ArrayLike, name: str) -> np.ndarray:
    return _in_range(point(p, name, 2), name)


def _as_points(points: ArrayLike, name: str = "points") -> np.ndarray:
    return _in_range(_points(points, name, 2), name)


def _as_coordinates(points: ArrayLike, name: str = "points") -> np.ndarray:
    """Points of any batch shape ``(..., 2)``, finite (what ``contains`` and ``signed_distance`` take)."""
    try:
        a = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None or a.ndim == 0 or a.shape[-1] != 2 or np.iscomplexobj(points) or isinstance(points, str):
        raise ValueError(f"{name} must be 2-D points (x, y), shape (2,) or (..., 2), got {shown(points)}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values: {shown(points)}")
    return a


def _as_bounds(bounds) -> np.ndarray:
    b = array(bounds, "bounds", (2, 2))
    if not np.all(b[:, 0] < b[:, 1]):
        raise ValueError(f"bounds need xmin < xmax and ymin < ymax, got {b.tolist()}")
    return _in_range(b, "bounds")


def _as_clearance(clearance: float) -> float:
    return nonnegative(clearance, "clearance")
