"""Reading the 2-D obstacles of a planar planning problem, for the scenes and the figures alike.

Obstacles are duck-typed, so that those of :mod:`deltacourse.planning` and any simple namespace
work: a rectangle has corner points ``.lower`` / ``.upper``, a circle ``.center`` / ``.radius``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._checks import positive, reals


def _xy(obj: Any, name: str) -> np.ndarray:
    """The point ``obj.<name>`` as a flat float array of 2 or 3 finite coordinates."""
    a = reals(getattr(obj, name), f"{name} of {obj!r}").ravel()
    if a.size not in (2, 3):
        raise ValueError(f"{name} of {obj!r} must have 2 or 3 coordinates")
    return a


def _path_points(points, name: str = "points", empty: bool = False) -> np.ndarray:
    """A path to draw: at least one point (none with ``empty``) of 2 or 3 finite coordinates, shape ``(k, 2)`` or
    ``(k, 3)``."""
    pts = reals(points, name)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise ValueError(f"{name} must have shape (k, 2) or (k, 3), got {pts.shape}")
    if not (len(pts) or empty):
        raise ValueError(f"{name} is empty: there is nothing to draw")
    return pts


def _radius(obj: Any) -> float:
    """A circle's radius, a positive finite number."""
    return positive(obj.radius, f"radius of {obj!r}")


def _obstacle_kind(obj: Any) -> str:
    """``"box"`` for a rectangle, ``"circle"`` for a circle; a ``TypeError`` for anything else."""
    if hasattr(obj, "lower") and hasattr(obj, "upper"):
        return "box"
    if hasattr(obj, "center") and hasattr(obj, "radius"):
        return "circle"
    raise TypeError(f"obstacle {obj!r} has neither .lower/.upper (rectangle) nor .center/.radius (circle)")
