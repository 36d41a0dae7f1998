"""Wall-clock timing for the course's speed figures.

>>> result, seconds = best_of(lambda: sum(range(1000)), repeat=3)
>>> result, seconds > 0
(499500, True)
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TypeVar

from ._checks import count, function

T = TypeVar("T")


def best_of(fn: Callable[[], T], repeat: int = 3) -> tuple[T, float]:
    """Run ``fn()`` ``repeat`` times; return its last result and the shortest wall time in seconds.

    The minimum, not the mean, is the figure least disturbed by whatever else the machine is doing.
    """
    function(fn, "fn", "fn()")
    repeat = count(repeat, "repeat", 1, 1000)
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


__all__ = ["best_of"]
