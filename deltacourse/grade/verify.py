"""The verified score of one exercise: cases and verdict in the grader, the student's function elsewhere.

The grader's process runs no student code. For an exercise it

1. draws the hidden cases from the seed by calling the exercise's own check with a stand-in for the
   student's function that only records each call's input (:func:`hidden_inputs`; the check also names
   the package's references for the exercise);
2. hands the inputs to a worker (:class:`Worker`, one process per notebook and parallel job, see
   :mod:`deltacourse.grade.worker`), whose forked child runs the submission's cells up to the answer
   cell with those references disabled and calls the student's function on each input; only plain
   outputs come back, each case within ``time_limit`` seconds;
3. calls the check once more with a stand-in that hands back the recorded outputs in order
   (:func:`verdict`): the check compares them with its reference answers and words the verdict, as
   it does in the kernel, and the points are ``points * n_passed / n_cases``.

A case that overruns its time, a child that dies or floods its memory, or messages that are not the
protocol's give the exercise 0 points and a reason for the lecturer (:attr:`Outcome.failure`).

Examples
--------
>>> from deltacourse.exercises import check_home_height
>>> inputs, references = hidden_inputs(check_home_height, seed=3)
>>> len(inputs), [r.fget.__qualname__ for r in references]
(8, ['DeltaRobot.home_z'])
>>> outcome = Outcome(results={i: ("value", args[0].home_z) for i, args in enumerate(inputs)})
>>> verdict(check_home_height, 3, outcome, "home_height").message     # doctest: +ELLIPSIS
'Check passed: home_height agrees with the reference on all 8 hidden cases ...'
"""

from __future__ import annotations

import base64
import os
import pickle
import re
import secrets
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from .._checks import count, identifier, instance, number
from .._checks import function as check_function
from ..exercises import runner
from . import wire
from .cells import Step

__all__ = ["Limits", "Outcome", "Worker", "hidden_inputs", "verdict", "reference_names"]

#: what a ``limits`` argument must be, in the messages
LIMITS = "a deltacourse.grade.verify.Limits"
#: how an exercise's check is called
_CHECK = "(fn, seed=...), one of deltacourse.exercises' checks"


@dataclass(frozen=True)
class Limits:
    """What a student's code may take: seconds per case and per cell, bytes of memory beyond the start."""

    time_limit: float = 10.0
    cell_time_limit: float = 120.0
    memory: int = 2 * 2**30

    def __post_init__(self):
        for name in ("time_limit", "cell_time_limit"):
            number(getattr(self, name), f"{name} (seconds)", 0.0, 86400.0, low_open=True, high_open=True)
        object.__setattr__(self, "memory", count(self.memory, "memory (bytes)", 2**26, 2**40))


@dataclass
class Outcome:
    """What came back from a student's run: per case ``("value", v)`` or ``("raised", kind, type, text)``.

    ``failure`` is None or ``(kind, text)``: ``"time"``, ``"memory"``, ``"crash"`` or ``"protocol"``; then
    the exercise earns 0. ``refused`` lists what the audit hook refused, ``changed`` what the student's code
    replaced in the package, NumPy or the builtins, ``cell_errors`` the cells that raised.
    """

    results: dict[int, tuple] = field(default_factory=dict)
    callable: bool = True
    name: str | None = None
    value: Any = None
    failure: tuple[str, str] | None = None
    refused: list[str] = field(default_factory=list)
    changed: list[str] = field(default_factory=list)
    cell_errors: list[dict] = field(default_factory=list)
    case_seconds: list[float] = field(default_factory=list)
    seconds: float = 0.0


# ====================================================================== the check, read in the grader
def hidden_inputs(check: Callable, seed: int) -> tuple[list[tuple], tuple]:
    """The inputs of every hidden case of ``check`` at ``seed``, in the order it calls the function, and
    the package's references for the exercise."""
    check_function(check, "check", _CHECK)
    calls: list[tuple] = []
    references: list = []
    token = runner._OBSERVER.set(references.extend)
    try:
        check(lambda *args: calls.append(args), seed=seed)
    finally:
        runner._OBSERVER.reset(token)
    return calls, tuple(references)


def reference_names(references: Sequence) -> list[list[str]]:
    """``[module, qualname]`` of each reference, as the worker finds them again."""
    out = []
    for ref in references:
        fn = runner._plain_function(ref)
        out.append([fn.__module__, fn.__qualname__])
    return out


def _exception(kind: str, type_name: str, text: str, reference: str | None = None) -> BaseException:
    """The exception a case raised in the child, rebuilt for the check's message (its type's name kept)."""
    if kind == "not_implemented":
        return NotImplementedError(text)
    if kind == "reference":
        return runner.ReferenceUnavailableError(reference or "the package's answer")
    name = re.sub(r"\W", "", type_name)[:80] or "Exception"
    name = name if not name[0].isdigit() else "E" + name
    return type(name, (Exception,), {})(text)


def verdict(check: Callable, seed: int, outcome: Outcome, function: str) -> runner.CheckResult:
    """The check's verdict on the outputs in ``outcome`` (see the module's docstring)."""
    check_function(check, "check", _CHECK)
    instance(outcome, "outcome", Outcome, "an Outcome (what Worker.run returns)")
    identifier(function, "function")
    if outcome.failure:
        inputs, _ = hidden_inputs(check, seed)
        return runner.CheckResult(False, f"Not yet: {outcome.failure[1]}", len(inputs), 0)
    if not outcome.callable:
        return check(outcome.value, seed=seed)
    results = iter(outcome.results.get(i) for i in range(10**9))

    def replay(*args):
        r = next(results)
        if r is None:
            raise RuntimeError("the verification did not run this case")
        if r[0] == "value":
            return r[1]
        raise _exception(*r[1:])

    name = outcome.name if outcome.name and re.fullmatch(r"[A-Za-z_<>][\w<>]*", outcome.name) else function
    replay.__name__ = name
    return check(replay, seed=seed)


# ====================================================================== the worker process
class Worker:
    """One worker process (:mod:`deltacourse.grade.worker`) holding a notebook's prefix, ready to fork.

    ``prefix`` are the steps that run first (the lecturer's cells), ``protected`` the folders a student's
    code may not read (the package, the course folder).
    """

    def __init__(self, prefix: Sequence[Step], protected: Sequence[str], limits: Limits):
        instance(limits, "limits", Limits, LIMITS)
        for k, step in enumerate(prefix):
            instance(step, f"prefix[{k}]", Step, "a deltacourse.grade.cells.Step")
        self.prefix, self.protected, self.limits = list(prefix), [os.path.realpath(p) for p in protected], limits
        self.proc: subprocess.Popen | None = None
        self.prefix_errors: list[dict] = []

    def start(self) -> None:
        read, write = os.pipe()
        env = {
            **os.environ,
            "MPLBACKEND": "Agg",
            "OPENBLAS_NUM_THREADS": "1",
            "OMP_NUM_THREADS": "1",
            "MKL_NUM_THREADS": "1",
            "PYTHONDONTWRITEBYTECODE": "1",
            "TQDM_DISABLE": "1",
        }
        env.pop("DELTACOURSE_STATIC_WIDGETS", None)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "deltacourse.grade.worker", str(write)],
            stdin=subprocess.PIPE,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            pass_fds=(write,),
            env=env,
            start_new_session=True,  # the grader's Ctrl-C is the grader's; it stops the workers itself
        )
        os.close(write)
        self.receiver = wire.Receiver(read)
        self._read = read
        self._order({"op": "prefix", "cells": [{"source": s.source, "where": s.where} for s in self.prefix]})
        deadline = time.monotonic() + 60 + self.limits.cell_time_limit * max(len(self.prefix), 1)
        while True:
            message = self.receiver.next(deadline)
            if message is None:
                self.close()
                raise TimeoutError("the page's own cells did not run within their time in the grader's worker")
            if message.get("op") == "ready":
                self.prefix_errors = message.get("errors", [])
                return

    def _order(self, message: dict) -> None:
        wire.send(self.proc.stdin.fileno(), message)

    def close(self) -> None:
        if self.proc is None:
            return
        if self.proc.poll() is None:
            try:
                self._order({"op": "quit"})
                self.proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired, ValueError):
                self.proc.kill()
                self.proc.wait(timeout=5)
        for closing in (self.proc.stdin.close, lambda: os.close(self._read)):
            try:
                closing()
            except OSError:
                pass
        self.proc = None

    def __enter__(self) -> Worker:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def run(self, steps: Sequence[Step], function: str, inputs: list[tuple], references: Sequence) -> Outcome:
        """Run one student's ``steps`` and function on ``inputs`` in a forked child; restart the worker if it died."""
        if self.proc is None or self.proc.poll() is not None:
            self.close()
            self.start()
        nonce = secrets.token_hex(8)
        start = time.monotonic()
        self._order(
            {
                "op": "job",
                "nonce": nonce,
                "references": reference_names(references),
                "cells": [{"source": s.source, "where": s.where} for s in steps],
                "function": function,
                "cases": base64.b64encode(pickle.dumps(inputs)).decode(),
                "memory": self.limits.memory,
                "protected": self.protected,
            }
        )
        outcome = Outcome()
        # a bound on the whole job that no message of the child can move
        budget = 60 + self.limits.cell_time_limit * len(steps) + self.limits.time_limit * (len(inputs) + 1)
        try:
            self._follow(nonce, outcome, len(inputs), start + budget)
        except (EOFError, OSError):
            outcome.failure = outcome.failure or ("crash", "the verification's worker process ended unexpectedly.")
            self.close()
        outcome.seconds = time.monotonic() - start
        return outcome

    def _follow(self, nonce: str, outcome: Outcome, n_cases: int, end: float) -> None:
        limits, pid, done = self.limits, None, False
        deadline = time.monotonic() + 60  # until the child has started and set itself up
        what = "its set-up"
        case_start = None
        while True:
            try:
                message = self.receiver.next(deadline if outcome.failure else min(deadline, end))
            except wire.WireError as exc:
                self._kill(pid)
                outcome.failure = outcome.failure or ("protocol", f"the process that ran your code sent {exc}.")
                raise EOFError from exc
            if message is None:  # time is up
                self._kill(pid)
                if outcome.failure is None and time.monotonic() >= end:
                    outcome.failure = ("time", f"the verification ran over its time as a whole, at {what}.")
                elif outcome.failure is None:
                    seconds = limits.time_limit if what.startswith("hidden case") else limits.cell_time_limit
                    outcome.failure = ("time", f"{what} did not finish within {seconds:g} s, so it was stopped there.")
                deadline = time.monotonic() + 30
                what = "the end of the stopped process"
                continue
            if message.get("nonce") != nonce:
                continue  # a message of an earlier job, or none of ours
            op = message.get("op")
            if op == "started" and pid is None:
                pid = int(message["pid"])
            elif op == "cell":
                what = f"the notebook's {message.get('where', 'cell')!s:.60}"
                deadline = time.monotonic() + limits.cell_time_limit
            elif op == "function":
                outcome.callable = bool(message.get("callable"))
                outcome.name = message.get("name") if isinstance(message.get("name"), str) else None
                if not outcome.callable:
                    kind, *rest = self._value(message.get("value") or {"op": "result", "value": None})
                    outcome.value = rest[0] if kind == "value" else None
            elif op == "case":
                i = int(message["i"])
                what, case_start = f"hidden case {i + 1} of {n_cases}", time.monotonic()
                deadline = case_start + limits.time_limit
            elif op in ("result", "raised"):
                i = int(message["i"])
                if not 0 <= i < n_cases or i in outcome.results:
                    continue
                if case_start is not None:
                    outcome.case_seconds.append(time.monotonic() - case_start)
                outcome.results[i] = self._value(message)
                if op == "raised" and message.get("kind") == "memory":
                    outcome.failure = (
                        "memory",
                        f"your code ran out of memory on hidden case {i + 1} "
                        f"(the limit is {limits.memory / 2**30:g} GiB).",
                    )
                deadline = time.monotonic() + limits.time_limit
            elif op == "refused" and len(outcome.refused) < 20:
                outcome.refused.append(f"{message.get('event')!s:.40} {message.get('detail')!s:.200}".strip())
            elif op == "report":
                outcome.changed = [str(c)[:200] for c in message.get("changed", [])][:20]
                outcome.cell_errors = [e for e in message.get("cell_errors", []) if isinstance(e, dict)][:20]
            elif op == "done":
                done = True
                deadline = time.monotonic() + 30
            elif op == "exit":
                if not done and outcome.failure is None:
                    outcome.failure = (
                        "crash",
                        "the process that ran your code ended before the verification was "
                        f"complete (exit code {message.get('code')}).",
                    )
                if done and len(outcome.results) < n_cases and outcome.failure is None and outcome.callable:
                    outcome.failure = ("crash", "the verification did not get an answer for every hidden case.")
                return

    @staticmethod
    def _value(message: dict) -> tuple:
        if message.get("op") == "raised":
            return (
                "raised",
                str(message.get("kind")),
                str(message.get("type", "Exception"))[:80],
                str(message.get("message", ""))[:400],
                message.get("reference"),
            )
        return ("value", wire.decode(message.get("value")))

    @staticmethod
    def _kill(pid: int | None) -> None:
        if pid:
            try:
                os.kill(pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
