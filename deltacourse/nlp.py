"""Decision variables by name: the bookkeeping of the course's nonlinear programs (DMOC, SPPTO).

An NLP solver sees one long vector ``x``; the course's problems think in blocks: the torques
``u`` (3 x n), the time steps ``h``, the nodes ``p``, the separating lines ``phi`` and ``d``. A
:class:`Variables` layout names every block with its shape and scale once; the symbols for building
the problem, the packed bounds and guesses, and the unpacked solution all come from it, so the
order can never drift between the place that builds the problem and the place that reads the result.

Each block is stored *scaled*: the solver works on ``x = value / scale`` (numbers near 1, which
IPOPT likes), while :meth:`Variables.symbols`, :meth:`Variables.pack` and :meth:`Variables.unpack`
speak in the physical values. Within a block the entries follow CasADi's column-major ``vec``.

Examples
--------
>>> import numpy as np
>>> v = Variables.of(u=((2, 3), 10.0), h=(1, 3))
>>> v.size
9
>>> x, sym = v.symbols()
>>> sym["u"].shape, sym["h"].shape
((2, 3), (1, 3))
>>> packed = v.pack({"u": np.arange(6.0).reshape(2, 3), "h": 0.5})
>>> packed.tolist()
[0.0, 0.3, 0.1, 0.4, 0.2, 0.5, 0.5, 0.5, 0.5]
>>> v.unpack(packed)["u"].tolist()
[[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]]
>>> v.pack({"u": 1.0, "h": 2.0}, scaled=True).tolist()   # bounds in the solver's units
[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0]
>>> v.pack({"u": 0.0})
Traceback (most recent call last):
...
ValueError: no value for the block 'h' (blocks: u, h)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np

__all__ = ["Block", "Variables", "options_key"]


@dataclass(frozen=True)
class Block:
    """One named block of decision variables: a ``rows x cols`` matrix and its scale.

    ``scale`` is a number or an array that broadcasts to the block's shape; the solver sees
    ``value / scale``.
    """

    name: str
    shape: tuple[int, int]
    scale: object = 1.0

    @property
    def size(self) -> int:
        return self.shape[0] * self.shape[1]

    def scale_array(self) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.scale, dtype=float), self.shape)

    def as_matrix(self, value, what: str) -> np.ndarray:
        """``value`` (a number, or anything of the block's shape or size) as a ``shape`` array."""
        a = np.asarray(value, dtype=float)
        if a.ndim == 0:
            return np.full(self.shape, float(a))
        if a.shape == self.shape:
            return a
        if a.size == self.size and 1 in self.shape:
            return a.reshape(self.shape)
        raise ValueError(f"{what} of the block '{self.name}' must have shape {self.shape}, got {a.shape}")


@dataclass(frozen=True)
class Variables:
    """The decision vector of an NLP as an ordered tuple of named :class:`Block` s."""

    blocks: tuple[Block, ...]

    @classmethod
    def of(cls, **blocks) -> Variables:
        """``Variables.of(u=((3, n), tau_max), h=(1, n))``: each block as ``shape`` or ``(shape, scale)``."""
        out = []
        for name, spec in blocks.items():
            if len(spec) == 2 and isinstance(spec[0], tuple):
                shape, scale = spec
            else:
                shape, scale = spec, 1.0
            rows, cols = (int(k) for k in shape)
            if rows < 0 or cols < 0:
                raise ValueError(f"the block '{name}' has a negative shape {shape}")
            out.append(Block(name, (rows, cols), scale))
        return cls(tuple(out))

    @property
    def size(self) -> int:
        return sum(b.size for b in self.blocks)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.blocks)

    def symbols(self, kind=ca.SX) -> tuple[ca.SX, dict]:
        """The solver's vector ``x`` and, by name, each block's physical value ``scale * x_block``."""
        raw = {b.name: kind.sym(b.name, *b.shape) for b in self.blocks}
        x = ca.vertcat(*(ca.vec(raw[b.name]) for b in self.blocks))
        values = {}
        for b in self.blocks:
            s = b.scale_array()
            values[b.name] = raw[b.name] if np.all(s == 1.0) else raw[b.name] * ca.DM(s)
        return x, values

    def split(self, x) -> dict:
        """The solver's (scaled) blocks of a vector ``x`` by name, each with its block's shape (symbolic too)."""
        out, k = {}, 0
        for b in self.blocks:
            out[b.name] = ca.reshape(x[k : k + b.size], *b.shape)
            k += b.size
        return out

    def pack(self, values: Mapping, scaled: bool = False) -> np.ndarray:
        """Physical values by name (numbers broadcast) -> the solver's vector (scaled, column-major).

        Every block needs a value, except an empty one (size 0).

        ``scaled=True``: the values are in the solver's units already (e.g. bounds of ``+-1`` on a
        block scaled by its limit) and are only laid out.
        """
        missing = [b.name for b in self.blocks if b.name not in values and b.size > 0]
        if missing:
            raise ValueError(f"no value for the block '{missing[0]}' (blocks: {', '.join(self.names)})")
        extra = sorted(set(values) - set(self.names))
        if extra:
            raise ValueError(f"unknown block(s) {', '.join(extra)} (blocks: {', '.join(self.names)})")
        parts = []
        for b in self.blocks:
            if b.size == 0:
                continue
            a = b.as_matrix(values[b.name], "the value")
            parts.append((a if scaled else a / b.scale_array()).ravel(order="F"))
        return np.concatenate(parts) if parts else np.zeros(0)

    def unpack(self, x) -> dict[str, np.ndarray]:
        """The solver's vector -> physical values by name, each with its block's shape."""
        x = np.asarray(x, dtype=float).ravel()
        if x.size != self.size:
            raise ValueError(f"expected a vector of {self.size} values, got {x.size}")
        out, k = {}, 0
        for b in self.blocks:
            out[b.name] = x[k : k + b.size].reshape(b.shape, order="F") * b.scale_array()
            k += b.size
        return out


def options_key(options: Mapping | None) -> tuple | None:
    """Solver options as a sorted tuple of items, a key for a cache of built solvers; ``None`` if a value
    cannot be hashed (such a solver is built anew every time).

    >>> options_key({"tol": 1e-8, "max_iter": 100})
    (('max_iter', 100), ('tol', 1e-08))
    >>> options_key(None), options_key({"x": [1]})
    ((), None)
    """
    try:
        key = tuple(sorted(dict(options or {}).items()))
        hash(key)
    except TypeError:
        return None
    return key
