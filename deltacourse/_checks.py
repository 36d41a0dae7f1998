"""The checks of the arguments the package's functions are given: one function per kind of check.

Every public function checks its arguments where they enter, with these functions, so that the messages
read the same everywhere: they name the argument, show the value given and say what is allowed, e.g.

    n must be an integer >= 2, got 2.5
    tau_max must be positive and finite: one number or exactly 3, got [35.2, 35.2]

Each check returns the value in the form the package computes with (an ``int``, a ``float``, a float
array) or raises ``ValueError`` (``TypeError`` where the kind of object is wrong). Sizes -- grids, samples,
steps -- have upper bounds: :func:`count` with a ``maximum`` and :func:`work` for a product of sizes say
what the bound is and how to get what was wanted.

>>> count(4.0, "n", 2)
4
>>> count(2.5, "n", 2)
Traceback (most recent call last):
...
ValueError: n must be an integer >= 2, got 2.5
>>> number(float("nan"), "clearance", low=0.0)
Traceback (most recent call last):
...
ValueError: clearance must be a finite number >= 0, got nan
>>> limits([1.0, 2.0], "tau_max").tolist()
Traceback (most recent call last):
...
ValueError: tau_max must be positive and finite: one number or exactly 3, got [1.0, 2.0]
"""

from __future__ import annotations

import keyword
import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

__all__ = [
    "shown",
    "count",
    "work",
    "number",
    "positive",
    "nonnegative",
    "fraction",
    "interval",
    "reals",
    "array",
    "point",
    "points",
    "limits",
    "option",
    "flag",
    "instance",
    "function",
    "identifier",
    "mapping",
    "seed",
]

#: how many characters of a value a message shows
_SHOWN = 80


def shown(value: Any) -> str:
    """A short text of ``value`` for a message: its ``repr``, an array by its values or (when large) its shape.

    >>> shown(np.zeros((100, 3)))
    'an array of shape (100, 3)'
    >>> shown([1.0, float("nan")])
    '[1.0, nan]'
    """
    if isinstance(value, np.ndarray):
        if value.size > 12:
            return f"an array of shape {value.shape}"
        value = value.tolist()
    text = repr(value)
    return text if len(text) <= _SHOWN else text[: _SHOWN - 3] + "..."


def _real(value: Any) -> float | None:
    """``value`` as a float if it is one real number (not a bool, a string or a complex number), else None."""
    if isinstance(value, (bool, np.bool_)):
        return None
    if isinstance(value, numbers.Real):
        return float(value)
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        return float(value)
    return None


def count(value: Any, name: str, minimum: int = 0, maximum: int | None = None, advice: str = "") -> int:
    """A number of things: an integer, or a float that is one, from ``minimum`` to ``maximum``.

    ``advice`` (what to do instead) is added to the message of a value above ``maximum``.

    >>> count(np.int64(3), "k", 1)
    3
    >>> count(10**7, "n", 2, 100_000, "fewer nodes resolve the same motion")
    Traceback (most recent call last):
    ...
    ValueError: n must be an integer from 2 to 100000, got 10000000: fewer nodes resolve the same motion
    """
    v = _real(value)
    allowed = f"an integer >= {minimum}" if maximum is None else f"an integer from {minimum} to {maximum}"
    if v is None or not math.isfinite(v) or v != int(v) or v < minimum:
        raise ValueError(f"{name} must be {allowed}, got {shown(value)}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be {allowed}, got {shown(value)}" + (f": {advice}" if advice else ""))
    return int(v)


def work(amount: float, what: str, limit: float, advice: str) -> None:
    """Refuse a computation whose size, often a product of several arguments, exceeds ``limit``.

    >>> work(2.5e9, "the number of transitions", 1e8, "take fewer velocity values")
    Traceback (most recent call last):
    ...
    ValueError: the number of transitions is 2.5e+09, more than the 1e+08 allowed: take fewer velocity values
    """
    if not amount <= limit:
        raise ValueError(f"{what} is {_size(amount)}, more than the {_size(limit)} allowed: {advice}")


def _size(x: float) -> str:
    """A size for a message: whole numbers below ten million as they are, others in three digits."""
    return f"{int(x)}" if math.isfinite(x) and x == int(x) and abs(x) < 1e7 else f"{x:.3g}"


def _interval(low, high, low_open: bool, high_open: bool) -> str:
    if low is not None and high is not None:
        return f" in {'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    if low is not None:
        return f" {'>' if low_open else '>='} {low:g}"
    if high is not None:
        return f" {'<' if high_open else '<='} {high:g}"
    return ""


def number(
    value: Any,
    name: str,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """One finite real number, optionally within ``low``/``high`` (open ends with ``low_open``/``high_open``).

    >>> number(3, "omega_n", low=0, low_open=True)
    3.0
    >>> number("0.001", "dt", low=0, low_open=True)
    Traceback (most recent call last):
    ...
    ValueError: dt must be a positive finite number, got '0.001'
    """
    v = _real(value)
    ok = v is not None and math.isfinite(v)
    if ok and low is not None:
        ok = v > low if low_open else v >= low
    if ok and high is not None:
        ok = v < high if high_open else v <= high
    if not ok:
        if low == 0 and low_open and high is None:
            allowed = "a positive finite number"
        else:
            allowed = "a finite number" + _interval(low, high, low_open, high_open)
        raise ValueError(f"{name} must be {allowed}, got {shown(value)}")
    return v


def positive(value: Any, name: str) -> float:
    """A finite number > 0."""
    return number(value, name, low=0.0, low_open=True)


def nonnegative(value: Any, name: str) -> float:
    """A finite number >= 0."""
    return number(value, name, low=0.0)


def fraction(value: Any, name: str, high_open: bool = False) -> float:
    """A finite number in [0, 1] (``[0, 1)`` with ``high_open``)."""
    return number(value, name, low=0.0, high=1.0, high_open=high_open)


def interval(value: Any, name: str, low: float = 0.0) -> tuple[float, float]:
    """A pair ``(lower, upper)`` of finite numbers with ``low < lower < upper`` (bounds of a step, say).

    >>> interval((0.1, 0.01), "h_bounds")
    Traceback (most recent call last):
    ...
    ValueError: h_bounds must be a pair (lower, upper) with 0 < lower < upper < inf, got (0.1, 0.01)
    """
    a = _floats(value)
    if a is None or a.shape != (2,) or not (np.all(np.isfinite(a)) and low < a[0] < a[1]):
        raise ValueError(f"{name} must be a pair (lower, upper) with {low:g} < lower < upper < inf, got {shown(value)}")
    return float(a[0]), float(a[1])


def _floats(value: Any) -> np.ndarray | None:
    """``value`` as a float array, or None if it is not made of real numbers (strings, complex, objects)."""
    if value is None or isinstance(value, (str, bytes)) or np.iscomplexobj(value):
        return None
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None


def reals(value: Any, name: str, bounds: bool = False) -> np.ndarray:
    """Finite real numbers of any shape, as a float array (the caller checks the shape it allows); with
    ``bounds``, ``inf`` and ``-inf`` too (no bound), but never NaN.

    >>> reals("20", "tau0")
    Traceback (most recent call last):
    ...
    ValueError: tau0 must be real numbers, got '20'
    """
    a = _floats(value)
    if a is None:
        raise ValueError(f"{name} must be real numbers, got {shown(value)}")
    if not np.all(~np.isnan(a) if bounds else np.isfinite(a)):
        raise ValueError(f"{name} contains {'NaN' if bounds else 'non-finite values'}: {shown(value)}")
    return a


def array(value: Any, name: str, shape: Sequence[int | None], min_rows: int = 0, rows: str = "rows") -> np.ndarray:
    """A finite float array of ``shape`` (``None``: any length on that axis) with at least ``min_rows`` ``rows``.

    >>> array([[0.0, 1.0]], "points", (None, 2)).shape
    (1, 2)
    >>> array([[0.0, 1.0, 2.0]], "points", (None, 2))
    Traceback (most recent call last):
    ...
    ValueError: points must have shape (m, 2), got shape (1, 3)
    >>> array([[0.0, float("inf")]], "points", (None, 2))
    Traceback (most recent call last):
    ...
    ValueError: points contains non-finite values: [[0.0, inf]]
    """
    a = _floats(value)
    want = "(" + ", ".join("m" if k is None else str(k) for k in shape) + ("," if len(shape) == 1 else "") + ")"
    if a is None:
        raise ValueError(f"{name} must be an array of real numbers of shape {want}, got {shown(value)}")
    if a.ndim != len(shape) or any(k is not None and k != d for k, d in zip(shape, a.shape)):
        raise ValueError(f"{name} must have shape {want}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values: {shown(value)}")
    if shape and len(a) < min_rows:
        raise ValueError(f"{name} needs at least {min_rows} {rows}, got {len(a)}")
    return a


def point(value: Any, name: str, dim: int, words: str = "") -> np.ndarray:
    """One point of ``dim`` finite coordinates, a ``(dim,)`` float array (``words`` say what they are if
    they are not coordinates, e.g. ``"three joint angles"``).

    >>> point((0.1, 0.2, 0.3, 0.4), "start", 3)
    Traceback (most recent call last):
    ...
    ValueError: start must be a 3-D point (x, y, z), got shape (4,)
    """
    a = _floats(value)
    if a is None or a.shape != (dim,):
        coords = ", ".join("xyz"[:dim]) if dim <= 3 else f"{dim} numbers"
        got = f"shape {a.shape}" if a is not None else shown(value)
        raise ValueError(f"{name} must be {words or f'a {dim}-D point ({coords})'}, got {got}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values: {shown(value)}")
    return a


def points(value: Any, name: str, dim: int, min_count: int = 1) -> np.ndarray:
    """``(m, dim)`` finite coordinates with ``m >= min_count``; one point of shape ``(dim,)`` counts as ``m = 1``.

    >>> points((0.5, 1.0), "start", 2).tolist()
    [[0.5, 1.0]]
    """
    a = _floats(value)
    if a is not None and a.shape == (dim,):
        a = a[None, :]
    if a is not None and (a.ndim != 2 or a.shape[1] != dim):
        raise ValueError(f"{name} must have shape ({dim},) or (m, {dim}), got shape {a.shape}")
    if a is not None and a.size and not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values: {shown(value)}")
    return array(value if a is None else a, name, (None, dim), min_count, "points")


def limits(value: Any, name: str, size: int = 3) -> np.ndarray:
    """Symmetric limits: one number > 0 for all, or exactly ``size`` of them; a ``(size,)`` float array.

    >>> limits(2, "tau_max").tolist()
    [2.0, 2.0, 2.0]
    """
    v = _real(value)
    a = np.full(size, v) if v is not None else _floats(value)
    if a is None or a.shape != (size,) or not (np.all(np.isfinite(a)) and np.all(a > 0)):
        raise ValueError(f"{name} must be positive and finite: one number or exactly {size}, got {shown(value)}")
    return a


def option(value: Any, name: str, options: Sequence[Any]) -> Any:
    """One of ``options`` (compared with ``==``, so ``"free"`` but also ``1`` for ``1.0``).

    >>> option("pid", "law", ("computed-torque", "pd-gravity"))
    Traceback (most recent call last):
    ...
    ValueError: law must be one of ('computed-torque', 'pd-gravity'), got 'pid'
    """
    if not any(_same(value, o) for o in options):
        raise ValueError(f"{name} must be one of {tuple(options)}, got {shown(value)}")
    return value


def _same(value: Any, o: Any) -> bool:
    """``value`` is the option ``o``: equal, and a bool only to a bool (``True`` is not ``1`` here)."""
    if isinstance(value, (bool, np.bool_)) or isinstance(o, bool):
        return value is o or (isinstance(value, np.bool_) and bool(value) is o)
    try:
        return bool(value == o)
    except (TypeError, ValueError):  # an array compared with a string
        return False


def flag(value: Any, name: str) -> bool:
    """True or False (also NumPy's booleans), nothing else: ``"no"`` would count as true.

    >>> flag("no", "quick")
    Traceback (most recent call last):
    ...
    ValueError: quick must be True or False, got 'no'
    """
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {shown(value)}")
    return bool(value)


def instance(value: Any, name: str, types: type | tuple[type, ...], what: str) -> Any:
    """An object of ``types`` (``what`` names them in the message), else TypeError.

    >>> instance(None, "robot", float, "a DeltaRobot")
    Traceback (most recent call last):
    ...
    TypeError: robot must be a DeltaRobot, got None
    """
    if not isinstance(value, types):
        got = "None" if value is None else f"a {type(value).__name__}"
        raise TypeError(f"{name} must be {what}, got {got}")
    return value


def function(value: Any, name: str, signature: str = "") -> Callable:
    """A callable (``signature`` shows how it is called), else TypeError."""
    if not callable(value):
        raise TypeError(f"{name} must be a function {signature}".rstrip() + f", got {shown(value)}")
    return value


def identifier(value: Any, name: str, prefix: str = "") -> str:
    """A Python name (letters, digits and ``_``, not a keyword) that begins with ``prefix``: a name that goes
    into generated code, or that a pattern reads back.

    >>> identifier("check ik", "check", "check_")
    Traceback (most recent call last):
    ...
    ValueError: check must be a Python name beginning with 'check_', got 'check ik'
    """
    ok = isinstance(value, str) and value.isidentifier() and not keyword.iskeyword(value)
    if not (ok and value.startswith(prefix)):
        what = f"a Python name beginning with {prefix!r}" if prefix else "a Python name"
        raise ValueError(f"{name} must be {what}, got {shown(value)}")
    return value


def mapping(value: Any, name: str) -> dict:
    """A mapping (a dict of options) as a new dict; None as an empty one."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ValueError(f"{name} must be a mapping, got {shown(value)}")
    return dict(value)


def seed(value: Any, name: str = "seed", integer: bool = False) -> Any:
    """A seed of ``numpy.random.default_rng``: None, an integer >= 0 (a float that is one), or a Generator.

    With ``integer=True`` only an integer (or a float that is one) from 0 to below 2**62: a seed that offsets
    are added to (the exercises' checks draw their cases from ``seed + k``).

    >>> seed(-1)
    Traceback (most recent call last):
    ...
    ValueError: seed must be None, a non-negative integer or a numpy Generator, got -1
    >>> seed(None, integer=True)
    Traceback (most recent call last):
    ...
    ValueError: seed must be a non-negative integer (below 2**62), got None
    """
    generators = (np.random.Generator, np.random.SeedSequence, np.random.BitGenerator)
    if not integer and (value is None or isinstance(value, generators)):
        return value
    if not integer and isinstance(value, (list, tuple)) and value and all(_whole(v) for v in value):
        return [int(v) for v in value]
    if not _whole(value) or (integer and not int(value) < 2**62):
        if integer:
            allowed = "a non-negative integer (below 2**62)"
        else:
            allowed = "None, a non-negative integer or a numpy Generator"
        raise ValueError(f"{name} must be {allowed}, got {shown(value)}")
    return int(value)


def _whole(value: Any) -> bool:
    """An integer >= 0, or a float that is one."""
    v = _real(value)
    return v is not None and math.isfinite(v) and v == int(v) and v >= 0
