"""What every check of :mod:`deltacourse.exercises` shares: the verdict, the runner and the hidden cases.

* the verdict: :class:`CheckResult` and :class:`CheckFailure`;
* formatting: short one-line texts of the inputs and answers (``_fmt``, ``_describe_robot``);
* the runner: ``_run`` calls the student's function on every hidden ``_Case``, catches what it
  raises and words the verdict; the comparisons ``_compare_arrays`` (float arrays),
  ``_compare_bool`` (yes/no answers), ``_unpack_numbers``, ``_wrong_entries`` and ``_unpack_pair`` (tuples)
  give the text "expected ..., got ..." of a wrong answer, with a hint where a typical mistake is
  recognised;
* the hidden cases: random robots (``_random_robot``), well-conditioned reachable states
  (``_states``) and random obstacles (``_random_obstacles``), all drawn from a seed;
* grading: inside :func:`grading` (the graded assignments, ``tools/assignments.py``) the package's own
  answer to an exercise -- the functions a check passes to ``_run`` as its ``references`` -- raises
  :class:`ReferenceUnavailableError` while the student's function runs, so handing back the package's
  answer earns nothing; outside it (the self-checks) nothing changes.

The chapter modules ``ch1`` ... ``ch7`` build their cases and reference answers on top of this.
"""

from __future__ import annotations

import copy
import functools
import math
import numbers
import signal
import threading
import types
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from contextvars import ContextVar
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from .._checks import flag
from .._checks import seed as check_seed
from ..planning import Circle, Rectangle
from ..robot import DeltaRobot, UnreachableError

__all__ = ["CheckResult", "CheckFailure", "ReferenceUnavailableError", "grading", "disable"]


# ====================================================================== the verdict
class CheckFailure(AssertionError):
    """Raised by a check called with ``raise_on_failure=True`` when the answer is not yet right."""


@dataclass(frozen=True)
class CheckResult:
    """The verdict of a check.

    Attributes
    ----------
    passed : bool
        True if the function agreed with the reference on every hidden case.
    message : str
        ``"Check passed: ..."`` or ``"Not yet: ..."`` with the first wrong case.
    n_cases : int
        Number of hidden cases that were run.
    n_passed : int
        Number of hidden cases on which the function agreed with the reference (the graded
        assignments give points in proportion to ``n_passed / n_cases``).

    ``str()``, ``repr()`` and the notebook display all show the message; ``bool(result)`` is
    ``result.passed``.

    Examples
    --------
    >>> r = CheckResult(False, "Not yet: for input x = 1, expected 2, got 3.")
    >>> bool(r), r
    (False, Not yet: for input x = 1, expected 2, got 3.)
    """

    passed: bool
    message: str
    n_cases: int = 0
    n_passed: int = 0

    def __str__(self) -> str:
        return self.message

    def __repr__(self) -> str:
        return self.message

    def __bool__(self) -> bool:
        return bool(self.passed)

    def _repr_pretty_(self, printer, cycle) -> None:  # IPython's display
        printer.text(self.message)


# ====================================================================== grading: the package's answers unavailable
_GRADING: ContextVar[bool] = ContextVar("deltacourse_exercises_grading", default=False)


class ReferenceUnavailableError(RuntimeError):
    """Raised by the package's own answer to an exercise when the student's function calls it while graded.

    ``reference`` names the function, e.g. ``"DeltaRobot.ik"``.
    """

    def __init__(self, reference: str):
        self.reference = reference
        super().__init__(
            f"{reference} is the package's own answer to this exercise: it is not available while your "
            "function is graded"
        )


@contextmanager
def grading() -> Iterator[None]:
    """Grade instead of self-check: the package's own answers are unavailable to the student's function.

    Inside the block, while a check runs the student's function on a hidden case, every package function
    that the check names as its reference (for ``check_ik``: ``DeltaRobot.ik`` and
    ``kinematics.ik_symbolic``) raises :class:`ReferenceUnavailableError`, however the student's code
    reaches it (a method, an imported name, a saved reference), so a function that hands back the package's
    answer is wrong on every case. The check's own reference computations, before and after each call of
    the student's function, are not affected; outside the block (the self-checks) nothing changes. The
    graded assignments' test cells call the checks in this block (``tools/assignments.py``).

    Examples
    --------
    >>> from deltacourse.exercises import check_ik
    >>> print(check_ik(lambda robot, p: robot.ik(p)))                # doctest: +ELLIPSIS
    Check passed: your function agrees with the reference on all 18 hidden cases ...
    >>> with grading():
    ...     print(check_ik(lambda robot, p: robot.ik(p)))            # doctest: +NORMALIZE_WHITESPACE
    Not yet: your function called DeltaRobot.ik, the package's own answer to this exercise, which is not
    available while your function is graded: compute the result yourself.
    """
    token = _GRADING.set(True)
    try:
        yield
    finally:
        _GRADING.reset(token)


def _refused(*args, _dc_error, _dc_reference, **kwargs):
    # the code that a reference runs while it is unavailable: only its own arguments, no globals (it runs
    # with the globals of the function it stands in for), the two keyword-only ones from __kwdefaults__
    raise _dc_error(_dc_reference)


def _plain_function(reference) -> types.FunctionType:
    """The Python function behind a reference: a function, a method or a property's getter."""
    fn = reference.fget if isinstance(reference, property) else getattr(reference, "__func__", reference)
    if not isinstance(fn, types.FunctionType) or fn.__closure__:
        raise TypeError(f"{reference!r} is not a plain Python function, so it cannot be made unavailable")
    return fn


def _reference_name(fn: types.FunctionType) -> str:
    """``DeltaRobot.ik`` for a method or property, ``deltacourse.dynamics.gravity_vector`` for a function."""
    return fn.__qualname__ if "." in fn.__qualname__ else f"{fn.__module__}.{fn.__qualname__}"


def disable(references) -> list[tuple[types.FunctionType, types.CodeType, dict | None]]:
    """Make every one of ``references`` raise :class:`ReferenceUnavailableError` when called.

    The functions' code is swapped, not their names, so that every way of reaching them fails:
    ``robot.ik``, ``DeltaRobot.ik``, a bound method saved before, ``from ... import``. Returns what
    :func:`_restore` needs to undo it; the grader's worker process (:mod:`deltacourse.grade.worker`)
    drops that, so the references' code is gone from the process that runs a student's code.

    >>> from deltacourse import DeltaRobot
    >>> undo = disable([DeltaRobot.ik])
    >>> DeltaRobot().ik([0, 0, -0.4])
    Traceback (most recent call last):
    ...
    deltacourse.exercises.runner.ReferenceUnavailableError: DeltaRobot.ik is the package's own answer ...
    >>> _restore(undo); DeltaRobot().ik([0, 0, -0.4]).shape
    (3,)
    """
    swapped = []
    for fn in [_plain_function(r) for r in references]:  # all checked before the first is swapped
        swapped.append((fn, fn.__code__, fn.__kwdefaults__))
        fn.__code__ = _refused.__code__
        fn.__kwdefaults__ = {"_dc_error": ReferenceUnavailableError, "_dc_reference": _reference_name(fn)}
    return swapped


def _restore(swapped) -> None:
    for fn, code, kwdefaults in reversed(swapped):
        fn.__code__ = code
        fn.__kwdefaults__ = kwdefaults


@contextmanager
def _unavailable(references: tuple) -> Iterator[None]:
    """While the block runs, calling any of ``references`` raises :class:`ReferenceUnavailableError`."""
    swapped = []
    try:
        swapped = disable(references)
        yield
    finally:
        _restore(swapped)


#: set by the grader (:mod:`deltacourse.grade.verify`) while it reads a check: told every check's references
_OBSERVER: ContextVar[Callable[[tuple], None] | None] = ContextVar("deltacourse_exercises_observer", default=None)


# ====================================================================== formatting
_DEFAULT_ROBOT = DeltaRobot()


def _fmt_float(v: float, digits: int = 6) -> str:
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == 0:
        return "0"
    return f"{v:.{digits}g}"


#: an array with more numbers than this is shown by its shape and first numbers
_FMT_NUMBERS = 64


def _fmt(x: Any, digits: int = 6) -> str:
    """Short, one-line text of a number, array, tuple or other object (never more than ~400 chars)."""
    if x is None:
        return "None"
    if isinstance(x, (bool, np.bool_)):
        return str(bool(x))
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        return _fmt_float(float(x), digits)
    if isinstance(x, tuple):
        return "(" + ", ".join(_fmt(v, digits) for v in x) + ("," if len(x) == 1 else "") + ")"
    try:
        a = np.asarray(x)
    except Exception:  # noqa: BLE001 - an odd object from the student
        a = None
    if a is not None and a.dtype.kind in "biuf" and a.ndim == 0:
        return _fmt(a.item(), digits)
    if a is not None and a.dtype.kind in "biuf" and a.size > _FMT_NUMBERS:
        head = ", ".join(_fmt(v, digits) for v in a.ravel()[:8].tolist())
        return f"[{head}, ...] ({a.size} numbers)"
    if a is not None and a.dtype.kind in "biuf" and a.ndim >= 1:
        if a.ndim == 1:
            text = "[" + ", ".join(_fmt(v, digits) for v in a.tolist()) + "]"
        else:
            text = "[" + ", ".join(_fmt(row, digits) for row in a) + "]"
    elif isinstance(x, list):
        text = "[" + ", ".join(_fmt(v, digits) for v in x[:_FMT_NUMBERS]) + (", ...]" if len(x) > _FMT_NUMBERS else "]")
    else:
        text = repr(x)
    return text if len(text) <= 400 else text[:400] + " ..."


def _describe_robot(robot: DeltaRobot) -> str:
    diffs = [
        f"{f.name}={getattr(robot, f.name)!r}"
        for f in fields(DeltaRobot)
        if f.name != "workspace" and getattr(robot, f.name) != getattr(_DEFAULT_ROBOT, f.name)
    ]
    return "the D4-500 (dc.DeltaRobot())" if not diffs else f"dc.DeltaRobot({', '.join(diffs)})"


def _fn_name(fn) -> str:
    name = getattr(fn, "__name__", None)
    return "your function" if not name or name == "<lambda>" else name


def _real_numbers(got) -> tuple[np.ndarray | None, str | None]:
    """The student's value as a float array, strictly: real numbers only (booleans and integers count).

    Complex numbers, strings and other objects are refused with the reason, where NumPy would drop an
    imaginary part or read a string of digits.

    >>> _real_numbers([1, 2.5])[0]
    array([1. , 2.5])
    >>> _real_numbers(np.array([1 + 0j]))[1]
    'got [(1+0j)], complex numbers: the answer is real (a square root or arccos of a number out of range?)'
    >>> _real_numbers("0.5")[1]
    "got '0.5', a string, not numbers"
    """
    if isinstance(got, (str, bytes)):
        return None, f"got {_fmt(got)}, a string, not numbers"
    try:
        a = np.asarray(got)
    except Exception:  # noqa: BLE001 - an odd object from the student
        return None, f"got {_fmt(got)}, which is not an array of numbers"
    if a.dtype.kind == "c" or isinstance(got, numbers.Complex) and not isinstance(got, numbers.Real):
        if a.dtype.kind != "c" or a.size > _FMT_NUMBERS:
            text = _fmt(got)
        else:
            text = str(a.item()) if a.ndim == 0 else "[" + ", ".join(map(str, a.ravel())) + "]"
        return (
            None,
            f"got {text}, complex numbers: the answer is real (a square root or arccos of a number out of range?)",
        )
    if a.dtype.kind in "USV":
        return None, f"got {_fmt(got)}, strings, not numbers"
    if a.dtype.kind not in "biuf":
        return None, f"got {_fmt(got)}, which is not an array of numbers"
    return a.astype(float), None


def _as_float_array(got, shape: tuple) -> tuple[np.ndarray | None, str | None]:
    """The student's value as a float array of ``shape``, or (None, reason)."""
    if got is None:
        return None, "got None (your function returned nothing: is a `return` missing?)"
    a, why = _real_numbers(got)
    if a is None:
        return None, why
    if a.shape != shape:
        if a.size == int(np.prod(shape)) and len(shape) == 1:
            a = a.reshape(shape)
        else:
            return None, f"got an array of shape {a.shape} ({_fmt(a)}) instead of shape {shape}"
    return a, None


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angles mapped to (-pi, pi]: the difference of two angles that describe the same direction is 0."""
    return np.angle(np.exp(1j * np.asarray(angle, dtype=float)))


# ====================================================================== the runner
@dataclass(frozen=True)
class _Case:
    args: tuple  # what the student's function is called with
    label: str  # the input, in words
    expected: Any  # the reference's answer
    extra: Any = None  # anything the comparison needs besides


def _copy_args(args: tuple) -> tuple:
    """Deep copies of a case's arguments, so that a function that modifies its input (an array, a list, an
    obstacle's cached corners) cannot spoil the check or the cases after it."""
    return copy.deepcopy(args)


#: seconds a student's function may take on one hidden case before the check stops it
CASE_SECONDS = 10.0


class _CaseTimeout(BaseException):
    """Raised into a student's function that runs over :data:`CASE_SECONDS` (not an Exception, so that an
    ``except Exception`` in the student's code does not swallow it)."""


@contextmanager
def _case_time_limit(seconds: float) -> Iterator[None]:
    """Raise :class:`_CaseTimeout` into the block after ``seconds`` (on the main thread, where signals arrive)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal, "setitimer"):
        yield
        return

    def alarm(signum, frame):
        raise _CaseTimeout

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _checked(check: Callable[..., CheckResult]) -> Callable[..., CheckResult]:
    """Every check's entry: ``seed`` and ``raise_on_failure`` validated before any case is drawn.

    >>> from deltacourse.exercises import check_ik
    >>> check_ik(lambda robot, p: p, seed=-1)
    Traceback (most recent call last):
    ...
    ValueError: seed must be a non-negative integer (below 2**62), got -1
    """

    @functools.wraps(check)
    def entry(fn, *, seed: int = 0, raise_on_failure: bool = False) -> CheckResult:
        raise_on_failure = flag(raise_on_failure, "raise_on_failure")
        return check(fn, seed=check_seed(seed, integer=True), raise_on_failure=raise_on_failure)

    return entry


def _verdict(passed: bool, message: str, n: int, raise_on_failure: bool, n_passed: int = 0) -> CheckResult:
    if not passed and raise_on_failure:
        raise CheckFailure(message)
    return CheckResult(passed, message, n, n_passed)


def _run(
    fn,
    cases: list[_Case],
    compare: Callable[[Any, _Case], str | None],
    *,
    what: str,
    raise_on_failure: bool,
    references: tuple = (),
) -> CheckResult:
    """Call ``fn`` on every case, compare, and word the verdict.

    ``compare(got, case)`` returns None if ``got`` is right, otherwise the text "expected ..., got ...".
    ``what`` describes the hidden cases and the tolerance for the message of a passed check.
    ``references``: the package's own answers to the exercise (functions, methods, properties), which
    are unavailable to ``fn`` inside :func:`grading`. Every case is run, so that ``n_passed`` counts the
    right answers; the message names the first exception ``fn`` raised, or else the first wrong case.
    """
    n = len(cases)
    observer = _OBSERVER.get()
    if observer is not None:
        observer(tuple(references))
    if not callable(fn):
        return _verdict(
            False,
            f"Not yet: the check needs your function itself, got {_fmt(fn)} "
            f"(a {type(fn).__name__}). Pass the function without calling it.",
            n,
            raise_on_failure,
        )
    name = _fn_name(fn)
    guard = (lambda: _unavailable(references)) if references and _GRADING.get() else nullcontext
    wrong: list[tuple[_Case, str]] = []
    error = None  # the message for the first exception fn raised
    n_passed = 0
    for case in cases:
        args = _copy_args(case.args)
        try:
            with np.errstate(all="ignore"), guard(), _case_time_limit(CASE_SECONDS):
                got = fn(*args)
        except _CaseTimeout:
            error = error or (
                f"Not yet: for input {case.label}, {name} did not return within {CASE_SECONDS:g} s, so the check "
                "stopped there (an endless loop? a search without a bound?)."
            )
            break
        except NotImplementedError:
            error = error or (
                f"Not yet: {name} raised NotImplementedError for input {case.label}: "
                "replace the `raise NotImplementedError` of the skeleton by your code."
            )
            continue
        except ReferenceUnavailableError as exc:
            error = error or (
                f"Not yet: {name} called {exc.reference}, the package's own answer to this exercise, which is "
                "not available while your function is graded: compute the result yourself."
            )
            continue
        except Exception as exc:  # noqa: BLE001 - report whatever the student's code raised
            text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
            text = text if len(text) <= 300 else text[:300] + " ..."
            error = error or (
                f"Not yet: for input {case.label}, {name} raised {type(exc).__name__}{': ' + text if text else ''}."
            )
            continue
        try:
            problem = compare(got, case)
        except Exception as exc:  # noqa: BLE001 - an answer so odd that it cannot be compared
            problem = f"got {_fmt(got)}, which the check cannot compare ({type(exc).__name__})"
        if problem:
            wrong.append((case, problem))
        else:
            n_passed += 1
    if error:
        return _verdict(False, error, n, raise_on_failure, n_passed)
    if wrong:
        case, problem = wrong[0]
        head = f"{len(wrong)} of {n} hidden cases are wrong. The first: " if n > 1 else ""
        return _verdict(False, f"Not yet: {head}for input {case.label}, {problem}", n, raise_on_failure, n_passed)
    return _verdict(
        True,
        f"Check passed: {name} agrees with the reference on all {n} hidden cases ({what}).",
        n,
        raise_on_failure,
        n_passed,
    )


def _compare_arrays(
    got,
    expected: np.ndarray,
    *,
    name: str,
    unit: str,
    atol: float,
    rtol: float = 0.0,
    angles: bool = False,
    scale: str = "elementwise",
    hints=(),
) -> str | None:
    """Standard comparison of a float array; returns None or "expected ..., got ... (largest error ...)".

    ``scale="max"``: the relative tolerance refers to the largest entry of ``expected`` (for matrices).
    ``hints``: callables ``hint(got_array) -> str | None`` that explain a typical mistake.
    """
    e = np.asarray(expected, dtype=float)
    a, why = _as_float_array(got, e.shape)
    u = f" {unit}" if unit else ""
    if a is None:
        return f"expected {name} = {_fmt(e)}{u}, {why}."
    same_inf = np.isinf(e) & (a == e)
    with np.errstate(invalid="ignore"):
        err = np.where(same_inf, 0.0, a - e)
    if angles:
        err = _wrap(err)
    err = np.abs(err)
    bound = atol + rtol * (
        np.abs(np.where(np.isinf(e), 0.0, e))
        if scale == "elementwise"
        else np.max(np.abs(e[np.isfinite(e)]), initial=0.0)
    )
    bad = ~(err <= bound)  # NaN counts as wrong
    if not np.any(bad):
        return None
    tol = (
        f"{atol:.0e}{u}"
        if not rtol
        else (f"{rtol:.0e} relative" if not atol else f"{atol:.0e}{u} + {rtol:.0e} relative")
    )
    if np.any(np.isnan(a)):
        detail = "your result contains NaN"
    else:
        detail = f"largest error {_fmt_float(float(np.max(err)), 2)}{u}"
    text = f"expected {name} = {_fmt(e)}{u}, got {_fmt(a)} ({detail}; tolerance {tol})."
    for hint in hints:
        try:
            h = hint(a)
        except Exception:  # noqa: BLE001
            h = None
        if h:
            text += " Hint: " + h
            break
    return text


def _close(a, b, rtol=1e-6, atol=1e-12) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        return False
    with np.errstate(invalid="ignore"):
        return bool(np.all((a == b) | (np.abs(a - b) <= atol + rtol * np.abs(b))))


def _compare_bool(got, expected: bool, why: str, hints=()) -> str | None:
    """Comparison of a yes/no answer; returns None or "expected True (why), got False.".

    ``hints``: callables ``hint() -> str | None``, asked only when ``got`` is a clear but wrong answer.
    """
    if got is None:
        return f"expected {expected} ({why}), got None (is a `return` missing?)."
    plain = isinstance(got, (int, np.integer)) and not isinstance(got, (bool, np.bool_)) and got in (0, 1)
    if isinstance(got, (str, bytes)):
        return f"expected {expected} ({why}), got {_fmt(got)}, a string, not True or False."
    if not isinstance(got, (bool, np.bool_)) and not plain:
        return f"expected {expected} ({why}), got {_fmt(got)}, which is not True or False."
    if bool(got) == expected:
        return None
    text = f"expected {expected} ({why}), got {bool(got)}."
    h = next((h for h in (hint() for hint in hints) if h), None)
    return text + (f" Hint: {h}" if h else "")


def _unpack_numbers(got, size: int, expected: str, numbers: str) -> tuple[np.ndarray | None, str | None]:
    """The student's tuple as ``size`` floats, or (None, "expected ..., got ...").

    ``expected`` names the answer for a missing one ("the tuple (T, V)"), ``numbers`` for one that
    is not ``size`` numbers ("two numbers (T, V)").
    """
    if got is None:
        return None, f"expected {expected}, got None (is a `return` missing?)."
    a, why = _real_numbers(got)
    if a is None:
        return None, f"expected {numbers}, {why}."
    a = a.ravel()
    if a.shape != (size,):
        return None, f"expected {numbers}, got {a.size}: {_fmt(got)}."
    return a, None


def _wrong_entries(names, bad, expected: str, got: str) -> str:
    """Which entries of a tuple are wrong, in words: ``"T and V are wrong: expected (T, V) = ..., got ..."``.

    ``names`` of the entries, ``bad`` a mask of the wrong ones, ``expected`` and ``got`` the texts after
    "expected" and "got".
    """
    wrong = " and ".join(n for n, b in zip(names, bad) if b)
    return f"{wrong} {'is' if int(np.sum(bad)) == 1 else 'are'} wrong: expected {expected}, got {got}"


def _unpack_pair(got, names: str) -> tuple[tuple | None, str | None]:
    """The student's answer unpacked into two parts, or (None, "expected the pair (names), got ...")."""
    if got is None:
        return None, f"expected the pair {names}, got None (is a `return` missing?)."
    try:
        first, second = got
    except (TypeError, ValueError):
        return None, f"expected the pair {names}, got {_fmt(got)}."
    return (first, second), None


# ====================================================================== hidden robots and states
def _random_robot(rng: np.random.Generator, masses: bool = True, payload: bool | None = None) -> DeltaRobot:
    """A plausible Delta robot that is not the D4-500 (rounded numbers, so that a message can name it)."""
    kw = dict(
        la=round(float(rng.uniform(0.12, 0.20)), 4),
        lb=round(float(rng.uniform(0.34, 0.50)), 4),
        ra=round(float(rng.uniform(0.08, 0.13)), 4),
        rb=round(float(rng.uniform(0.025, 0.05)), 4),
    )
    if masses:
        d = _DEFAULT_ROBOT
        kw.update(
            ma=round(d.ma * float(rng.uniform(0.6, 1.5)), 4),
            mb=round(d.mb * float(rng.uniform(0.6, 1.5)), 4),
            mc=round(d.mc * float(rng.uniform(0.6, 1.5)), 4),
            m_elbow=round(d.m_elbow * float(rng.uniform(0.6, 1.5)), 4),
            im=float(f"{d.im * float(rng.uniform(0.5, 3.0)):.3g}"),
            payload=round(
                float(rng.uniform(0.05, 1.0) if payload or (payload is None and rng.random() < 0.5) else 0.0), 3
            ),
            r=round(float(rng.uniform(0.4, 0.8)), 3),
        )
    return DeltaRobot(**kw)


def _configurations(rng: np.random.Generator, robot: DeltaRobot, n: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` well-conditioned reachable configurations ``(p, theta)``, ``p`` rounded to 0.01 mm.

    The D4-500: uniform in its workspace box; another robot: plate positions of random motor angles.
    """
    out: list[tuple[np.ndarray, np.ndarray]] = []
    default_box = (
        robot.workspace == _DEFAULT_ROBOT.workspace
        and robot.la == _DEFAULT_ROBOT.la
        and robot.lb == _DEFAULT_ROBOT.lb
        and robot.ra == _DEFAULT_ROBOT.ra
        and robot.rb == _DEFAULT_ROBOT.rb
    )
    ws = np.asarray(robot.workspace, dtype=float)
    for _ in range(200 * n):
        if len(out) == n:
            break
        if default_box:
            p = rng.uniform(ws[:, 0], ws[:, 1])
        else:
            try:
                p = robot.fk(rng.uniform(-0.25, 1.0, 3))
            except UnreachableError:
                continue
        p = np.round(p, 5)
        if not robot.is_reachable(p):
            continue
        theta = robot.ik(p)
        if np.linalg.cond(robot.jacobian(theta)) > 25:
            continue
        out.append((p, theta))
    return out


def _states(seed: int, n_default: int = 10, n_other: int = 8, masses: bool = True):
    """(robot, p, theta) for the D4-500 and one random robot (with a payload if ``masses``)."""
    rng = np.random.default_rng(seed)
    out = []
    for robot, n in ((_DEFAULT_ROBOT, n_default), (_random_robot(rng, masses, payload=masses or None), n_other)):
        out += [(robot, p, th) for p, th in _configurations(rng, robot, n)]
    return out


def _robot_label(robot: DeltaRobot) -> str:
    return f"robot = {_describe_robot(robot)}"


def _random_obstacles(rng: np.random.Generator, n: int, box=0.09) -> list:
    """``n`` random rectangles and circles (about half each) inside the square ``[-box, box]²``."""
    obs = []
    for _ in range(n):
        if rng.random() < 0.5:
            lo = np.round(rng.uniform(-box, box - 0.03, 2), 4)
            hi = np.round(lo + rng.uniform(0.01, 0.04, 2), 4)
            obs.append(Rectangle(tuple(lo.tolist()), tuple(hi.tolist())))
        else:
            obs.append(
                Circle(
                    tuple(np.round(rng.uniform(-box + 0.02, box - 0.02, 2), 4).tolist()),
                    round(float(rng.uniform(0.008, 0.025)), 4),
                )
            )
    return obs
