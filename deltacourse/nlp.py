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

import contextlib
import signal
import threading
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ._checks import mapping, reals

__all__ = ["Block", "Variables", "options_key", "ipopt_solver", "call_solver"]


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
        scale = reals(self.scale, f"the scale of the block '{self.name}'")
        try:
            return np.broadcast_to(scale, self.shape)
        except ValueError:
            raise ValueError(
                f"the scale of the block '{self.name}' must fit its shape {self.shape}, got {scale.shape}"
            ) from None

    def as_matrix(self, value, what: str) -> np.ndarray:
        """``value`` (a number, or anything of the block's shape or size) as a ``shape`` array."""
        a = reals(value, f"{what} of the block '{self.name}'", bounds=True)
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
        if kind not in (ca.SX, ca.MX):
            raise ValueError(f"kind must be casadi.SX or casadi.MX, got {kind!r}")
        raw = {b.name: kind.sym(b.name, *b.shape) for b in self.blocks}
        x = ca.vertcat(*(ca.vec(raw[b.name]) for b in self.blocks))
        values = {}
        for b in self.blocks:
            s = b.scale_array()
            values[b.name] = raw[b.name] if np.all(s == 1.0) else raw[b.name] * ca.DM(s)
        return x, values

    def split(self, x) -> dict:
        """The solver's (scaled) blocks of a vector ``x`` by name, each with its block's shape (symbolic too)."""
        if not hasattr(x, "numel") or x.numel() != self.size:
            raise ValueError(f"expected a vector of {self.size} values (a CasADi symbol), got {x!r}")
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
    options = mapping(options, "options")
    try:
        key = tuple(sorted(options.items()))
        hash(key)
    except TypeError:
        return None
    return key


# ====================================================================== IPOPT that Ctrl-C can stop
class _StopRequest:
    """Whether Ctrl-C was pressed while a solver ran (set by the handler of :func:`_ctrl_c`)."""

    pressed = False


class _StopOnCtrlC(ca.Callback):
    """IPOPT's iteration callback: asks IPOPT to stop (returns 1) once Ctrl-C was pressed.

    IPOPT runs in compiled code, where Python cannot raise ``KeyboardInterrupt``; the callback is the Python
    code that runs once per iteration, so a pending Ctrl-C is handled there.
    """

    def __init__(self, nx: int, ng: int, n_p: int) -> None:
        ca.Callback.__init__(self)
        self._sizes = {"x": nx, "f": 1, "g": ng, "lam_x": nx, "lam_g": ng, "lam_p": n_p}
        self.construct("stop_on_ctrl_c", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self._sizes[ca.nlpsol_out(i)], 1)

    def eval(self, arg) -> list:
        return [1.0 if _StopRequest.pressed else 0.0]


#: the callbacks by problem size (CasADi holds them by reference only: they must outlive their solvers)
_CALLBACKS: dict[tuple[int, int, int], _StopOnCtrlC] = {}


def _sizes(problem) -> tuple[int, int, int]:
    """``(nx, ng, np)`` of an NLP given as a dict of expressions or as its oracle Function."""
    if isinstance(problem, ca.Function):
        return tuple(
            problem.numel_in(problem.index_in(k)) if k != "g" else problem.numel_out(problem.index_out(k))
            for k in ("x", "g", "p")
        )
    return tuple(int(problem[k].numel()) if k in problem else 0 for k in ("x", "g", "p"))


def ipopt_solver(name: str, problem, options: Mapping) -> ca.Function:
    """``casadi.nlpsol(name, "ipopt", problem, options)`` that Ctrl-C can stop (see :func:`call_solver`).

    Options IPOPT or CasADi do not accept raise ``ValueError`` naming ``ipopt_options`` and the reason,
    instead of CasADi's internal error.

    >>> x = ca.SX.sym("x")
    >>> solver = ipopt_solver("square", {"x": x, "f": (x - 2) ** 2}, {"print_time": False, "ipopt.print_level": 0,
    ...                                                                 "ipopt.sb": "yes"})
    >>> round(float(call_solver(solver, x0=0.0)["x"]), 6)
    2.0
    >>> ipopt_solver("square", {"x": x, "f": x**2}, {"ipopt.no_such_option": 1})
    Traceback (most recent call last):
    ...
    ValueError: ipopt_options are not accepted: No such IPOPT option: no_such_option
    """
    key = _sizes(problem)
    if key not in _CALLBACKS:
        _CALLBACKS[key] = _StopOnCtrlC(*key)
    try:
        return ca.nlpsol(name, "ipopt", problem, {**options, "iteration_callback": _CALLBACKS[key]})
    except RuntimeError as err:
        text = str(err)
        if "finalize" not in text and "option" not in text.lower():
            raise
        reason = [line.split(": ", 1)[-1] for line in text.splitlines() if line.strip()][-1]
        raise ValueError(f"ipopt_options are not accepted: {reason}") from None


@contextlib.contextmanager
def _ctrl_c() -> Iterator[None]:
    """While a solver runs: Ctrl-C only marks the stop (the callback of :func:`ipopt_solver` asks IPOPT to stop);
    afterwards ``KeyboardInterrupt`` is raised. Outside the main thread (no signals there) nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _StopRequest.pressed = False

    def pressed(signum, frame):
        _StopRequest.pressed = True

    previous = signal.signal(signal.SIGINT, pressed)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler if previous is None else previous)
        stopped, _StopRequest.pressed = _StopRequest.pressed, False
    if stopped:
        raise KeyboardInterrupt("IPOPT stopped by Ctrl-C")


def call_solver(solver: ca.Function, **args) -> dict:
    """Call a solver of :func:`ipopt_solver` with ``args`` (``x0``, ``lbx``, ...); a Ctrl-C while it runs stops
    IPOPT after its current iteration and raises ``KeyboardInterrupt``."""
    for name, value in args.items():
        if not isinstance(value, (ca.DM, ca.SX, ca.MX)):
            reals(value, name, bounds=name.startswith(("lb", "ub")))  # a bound may be infinite
    with _ctrl_c():
        return solver(**args)
