"""What crosses between the grader and the process that runs a student's code: framed JSON, nothing else.

The grader never unpickles what the student's process sends (unpickling can run code). A message is a
4-byte length and a UTF-8 JSON object; the values a student's function returns travel as *plain data*,
:func:`encode` in the student's process and :func:`decode` in the grader:

* ``None``, ``bool``, ``int``, ``float`` (also ``nan`` and ``inf``), complex numbers and strings of at
  most :data:`MAX_TEXT` characters;
* tuples, lists, sets and dicts of those, at most :data:`MAX_DEPTH` deep;
* NumPy arrays and NumPy scalars of a numeric or boolean dtype, their dtype kept (the checks tell
  ``np.bool_`` from ``bool``), at most :data:`MAX_NUMBERS` numbers in one answer;
* anything else as an *opaque* value: its type's name and a short ``repr``, which the checks compare as
  the wrong answer it is (objects with ``__array__`` and real numbers of other types are converted first).

Examples
--------
>>> import numpy as np
>>> back = decode(encode((np.array([1.0, 2.5]), np.bool_(True), np.float64(0.5), 3, "ok", {1, 2}, None)))
>>> back[0], type(back[1]) is np.bool_, type(back[2]) is np.float64, back[3:]
(array([1. , 2.5]), True, True, (3, 'ok', {1, 2}, None))
>>> decode(encode(object()))                                     # doctest: +ELLIPSIS
<an object of type object: <object object at ...>>
>>> encode(np.zeros(MAX_NUMBERS + 1))
Traceback (most recent call last):
...
deltacourse.grade.wire.TooLargeError: the answer holds more than 1000000 numbers
"""

from __future__ import annotations

import base64
import json
import math
import numbers
import os
import select
import struct
import time
from typing import Any

import numpy as np

from .._checks import count, instance

__all__ = ["encode", "decode", "Opaque", "TooLargeError", "WireError", "send", "Receiver"]

#: the largest answer, in numbers (the checks' answers have at most a few hundred)
MAX_NUMBERS = 1_000_000
#: the longest string in an answer, and the length an opaque value's repr is cut to
MAX_TEXT = 10_000
#: how deeply tuples, lists and dicts may nest
MAX_DEPTH = 12
#: the largest message, in bytes (an answer of MAX_NUMBERS complex numbers in base64, with room)
MAX_MESSAGE = 64 * 2**20
_DTYPES = frozenset("?bBhHiIlLqQefdgFDG")  # numeric and boolean type codes; no object, string or void arrays
_HEADER = struct.Struct(">I")


class TooLargeError(ValueError):
    """An answer beyond :data:`MAX_NUMBERS`, :data:`MAX_TEXT` or :data:`MAX_DEPTH`."""


class WireError(RuntimeError):
    """A message that is not one: cut short, too long or not JSON of the expected shape."""


class Opaque:
    """An answer that is not plain data, as the grader sees it: the type's name and a short repr."""

    __slots__ = ("type_name", "text")

    def __init__(self, type_name: str, text: str):
        self.type_name, self.text = str(type_name)[:200], str(text)[:MAX_TEXT]

    def __repr__(self) -> str:
        return f"<an object of type {self.type_name}: {self.text}>"

    def __eq__(self, other) -> bool:
        return isinstance(other, Opaque) and (self.type_name, self.text) == (other.type_name, other.text)

    def __hash__(self) -> int:
        return hash((self.type_name, self.text))


# ====================================================================== values
def encode(value: Any) -> Any:
    """``value`` as JSON-ready plain data (see the module's docstring); raises :class:`TooLargeError`."""
    budget = [MAX_NUMBERS]
    return _encode(value, 0, budget)


def _spend(budget: list[int], n: int) -> None:
    budget[0] -= n
    if budget[0] < 0:
        raise TooLargeError(f"the answer holds more than {MAX_NUMBERS} numbers")


def _encode(v: Any, depth: int, budget: list[int]) -> Any:
    if depth > MAX_DEPTH:
        raise TooLargeError(f"the answer nests deeper than {MAX_DEPTH} levels")
    if v is None or isinstance(v, bool):
        return v
    if isinstance(v, int) and not isinstance(v, np.integer):
        _spend(budget, 1)
        if v.bit_length() > 256:
            return {"t": "obj", "type": "int", "repr": f"an integer of {v.bit_length()} bits"}
        return v
    if isinstance(v, float) and not isinstance(v, np.floating):
        _spend(budget, 1)
        return v if math.isfinite(v) else {"t": "float", "v": repr(v)}
    if isinstance(v, complex):
        _spend(budget, 2)
        return {"t": "complex", "re": _encode(v.real, depth + 1, budget), "im": _encode(v.imag, depth + 1, budget)}
    if isinstance(v, str):
        if len(v) > MAX_TEXT:
            raise TooLargeError(f"the answer holds a string longer than {MAX_TEXT} characters")
        return {"t": "str", "v": v}
    if isinstance(v, (np.ndarray, np.generic)):
        return _encode_array(v, budget)
    if isinstance(v, (tuple, list, set, frozenset)):
        kind = {tuple: "tuple", list: "list", set: "set", frozenset: "set"}.get(type(v))
        if kind is None:  # a subclass (a namedtuple, ...): its items, in its base's form
            kind = "tuple" if isinstance(v, tuple) else "list" if isinstance(v, list) else "set"
        _spend(budget, len(v))
        return {"t": kind, "v": [_encode(x, depth + 1, budget) for x in v]}
    if isinstance(v, dict):
        _spend(budget, len(v))
        items = list(v.items())
        return {
            "t": "dict",
            "k": [_encode(k, depth + 1, budget) for k, _ in items],
            "v": [_encode(x, depth + 1, budget) for _, x in items],
        }
    if hasattr(v, "__array__"):  # a CasADi DM, a matrix of another library: as NumPy sees it
        try:
            a = np.asarray(v)
        except Exception:  # noqa: BLE001 - an object whose conversion fails is opaque
            a = None
        if a is not None and a.dtype.char in _DTYPES:
            return _encode_array(a, budget)
    if isinstance(v, numbers.Integral):
        return _encode(int(v), depth, budget)
    if isinstance(v, numbers.Real):
        return _encode(float(v), depth, budget)
    if isinstance(v, numbers.Complex):
        return _encode(complex(v), depth, budget)
    try:
        text = repr(v)
    except Exception as exc:  # noqa: BLE001 - its repr raised
        text = f"(its repr raised {type(exc).__name__})"
    return {"t": "obj", "type": type(v).__name__, "repr": text[:400]}


def _encode_array(v, budget: list[int]) -> Any:
    a = np.asarray(v)
    if a.dtype.char not in _DTYPES:
        return {"t": "obj", "type": f"numpy array of dtype {a.dtype}", "repr": np.array2string(a.ravel()[:20])[:400]}
    _spend(budget, max(int(a.size), 1))
    a = np.array(a, order="C", copy=True)  # (ascontiguousarray would make a 0-d array 1-d)
    return {
        "t": "nd",
        "dtype": a.dtype.str,
        "shape": list(a.shape),
        "scalar": isinstance(v, np.generic),
        "b64": base64.b64encode(a.tobytes()).decode("ascii"),
    }


def decode(data: Any) -> Any:
    """The value :func:`encode` gave; raises :class:`WireError` on anything it cannot have given."""
    budget = [MAX_NUMBERS]
    try:
        return _decode(data, 0, budget)
    except (KeyError, TypeError, ValueError, struct.error) as exc:
        raise WireError(f"not an encoded answer ({type(exc).__name__}: {exc})") from None


def _decode(d: Any, depth: int, budget: list[int]) -> Any:
    if depth > MAX_DEPTH + 2:
        raise WireError("an encoded answer nests too deeply")
    if d is None or isinstance(d, (bool, int, float)):
        if not isinstance(d, bool) and d is not None:
            _spend_decode(budget, 1)
        if isinstance(d, int) and not isinstance(d, bool) and d.bit_length() > 256:
            raise WireError("an integer too large for an answer")
        return d
    if not isinstance(d, dict) or not isinstance(d.get("t"), str):
        raise WireError(f"not an encoded answer: {str(d)[:80]}")
    t = d["t"]
    if t == "float":
        text = d["v"]
        if text not in ("nan", "inf", "-inf"):
            raise WireError(f"not a special float: {text[:20]!r}")
        return float(text)
    if t == "complex":
        return complex(_decode(d["re"], depth + 1, budget), _decode(d["im"], depth + 1, budget))
    if t == "str":
        text = d["v"]
        if not isinstance(text, str) or len(text) > MAX_TEXT:
            raise WireError("a string that is not one, or too long")
        return text
    if t == "nd":
        return _decode_array(d, budget)
    if t in ("tuple", "list", "set"):
        items = d["v"]
        if not isinstance(items, list):
            raise WireError("a sequence that is not one")
        _spend_decode(budget, len(items))
        values = [_decode(x, depth + 1, budget) for x in items]
        return tuple(values) if t == "tuple" else values if t == "list" else set(values)
    if t == "dict":
        keys, values = d["k"], d["v"]
        if not isinstance(keys, list) or not isinstance(values, list) or len(keys) != len(values):
            raise WireError("a mapping that is not one")
        _spend_decode(budget, len(keys))
        return {_decode(k, depth + 1, budget): _decode(v, depth + 1, budget) for k, v in zip(keys, values)}
    if t == "obj":
        return Opaque(d["type"], d["repr"])
    raise WireError(f"an unknown kind of value: {t[:20]!r}")


def _spend_decode(budget: list[int], n: int) -> None:
    budget[0] -= n
    if budget[0] < 0:
        raise WireError(f"an answer of more than {MAX_NUMBERS} numbers")


def _decode_array(d: dict, budget: list[int]) -> Any:
    dtype = np.dtype(d["dtype"])
    if dtype.char not in _DTYPES:
        raise WireError(f"an array of dtype {dtype}")
    shape = tuple(int(n) for n in d["shape"])
    if len(shape) > 32 or any(n < 0 for n in shape):
        raise WireError(f"an array of shape {shape}")
    size = math.prod(shape)
    _spend_decode(budget, max(size, 1))
    raw = base64.b64decode(d["b64"], validate=True)
    if len(raw) != size * dtype.itemsize:
        raise WireError("an array whose data does not fill its shape")
    a = np.frombuffer(raw, dtype=dtype).reshape(shape).copy()
    return a[()] if d.get("scalar") and a.ndim == 0 else a


# ====================================================================== messages
def send(fd: int, message: dict) -> None:
    """Write ``message`` (a JSON object) to the file descriptor ``fd`` as one frame."""
    fd = count(fd, "fd")
    instance(message, "message", dict, "a JSON object (a dict)")
    body = json.dumps(message, allow_nan=False, separators=(",", ":")).encode()
    if len(body) > MAX_MESSAGE:
        raise TooLargeError(f"a message of {len(body)} bytes")
    data = memoryview(_HEADER.pack(len(body)) + body)
    while data:
        data = data[os.write(fd, data) :]


class Receiver:
    """Frames read from a pipe, with a deadline: ``next(deadline)`` gives one message or None when time is up.

    A frame longer than :data:`MAX_MESSAGE` or a body that is not a JSON object raises :class:`WireError`;
    the end of the pipe raises :class:`EOFError`.
    """

    def __init__(self, fd: int):
        self.fd = count(fd, "fd")
        self._buffer = bytearray()

    def next(self, deadline: float) -> dict | None:
        while True:
            message = self._pop()
            if message is not None:
                return message
            wait = deadline - time.monotonic()
            if wait <= 0:
                return None
            ready, _, _ = select.select([self.fd], [], [], None if math.isinf(wait) else wait)
            if ready:
                chunk = os.read(self.fd, 1 << 20)
                if not chunk:
                    raise EOFError("the process at the other end closed the pipe")
                self._buffer += chunk

    def _pop(self) -> dict | None:
        if len(self._buffer) < _HEADER.size:
            return None
        (n,) = _HEADER.unpack_from(self._buffer)
        if n > MAX_MESSAGE:
            raise WireError(f"a message of {n} bytes, more than {MAX_MESSAGE}")
        if len(self._buffer) < _HEADER.size + n:
            return None
        body = bytes(self._buffer[_HEADER.size : _HEADER.size + n])
        del self._buffer[: _HEADER.size + n]
        try:
            message = json.loads(body)
        except ValueError as exc:
            raise WireError(f"a message that is not JSON ({exc})") from None
        if not isinstance(message, dict):
            raise WireError("a message that is not a JSON object")
        return message
