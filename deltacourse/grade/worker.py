"""The process that runs students' code for the verification: ``python -m deltacourse.grade.worker FD``.

The grader (:mod:`deltacourse.grade.verify`) starts one worker per notebook (per parallel job) and talks
to it in frames (:mod:`deltacourse.grade.wire`): orders come on standard input, reports go to the file
descriptor ``FD``. The worker itself never runs a student's code:

1. **prefix**: it imports the whole package and runs the page's cells before the first answer cell, as
   released (the lecturer's code, the same for every student), with every reference in place;
2. **job** (one per student and exercise): it forks a child, which is the only process that runs the
   student's code. Before any of it runs, the child

   * disables the package's own answers to the exercise (:func:`deltacourse.exercises.runner.disable`;
     their code objects are then gone from the child) and makes the checks' self-test calls harmless;
   * limits its memory and file sizes (``setrlimit``) and sends its own output to ``/dev/null``;
   * installs an audit hook (:func:`sys.addaudithook`, which no Python code can remove) that refuses to
     read the package's and the course folder's files, to write outside its own temporary folder, to
     start processes, to load C libraries, to open sockets and to list the interpreter's objects or
     frames (``gc.get_objects``, ``sys._current_frames``);

   then it runs the submission's cells up to the exercise's answer cell, calls the student's function
   on each hidden case's input (only the inputs come from the grader), and reports each output as plain
   data, what the hook refused, and which parts of the package, NumPy or the builtins the student's code
   replaced. The grader times every cell and case and kills a child that overruns.
"""

from __future__ import annotations

import ast
import base64
import builtins
import contextlib
import importlib
import io
import math
import os
import pickle
import pkgutil
import resource
import shutil
import sys
import tempfile
import time
import traceback
import warnings

import matplotlib.pyplot as plt
import numpy as np

import deltacourse

from ..exercises import runner
from . import wire

#: audit events refused in a child outright
_BLOCKED = frozenset(
    {
        "gc.get_objects",
        "gc.get_referrers",
        "gc.get_referents",
        "sys._current_frames",
        "sys.addaudithook",
        "sys.settrace",
        "sys.setprofile",
        "os.fork",
        "os.forkpty",
        "os.system",
        "os.exec",
        "os.posix_spawn",
        "os.spawn",
        "os.kill",
        "os.killpg",
        "signal.pthread_kill",
        "subprocess.Popen",
        "pty.spawn",
        "socket.__new__",
        "socket.connect",
        "socket.bind",
        "sqlite3.connect",
        "ctypes.dlopen",
        "ctypes.dlsym",
        "ctypes.addressof",
        "ctypes.cdata",
        "ctypes.call_function",
        "ctypes.string_at",
        "ctypes.wstring_at",
        "ctypes.PyObj_FromPtr",
        "ctypes.create_string_buffer",
        "webbrowser.open",
    }
)
#: audit events that change the file system: allowed inside the child's own folder only
_CHANGES = frozenset(
    {
        "os.remove",
        "os.rename",
        "os.rmdir",
        "os.mkdir",
        "os.truncate",
        "os.chmod",
        "os.chown",
        "os.link",
        "os.symlink",
        "os.utime",
        "shutil.rmtree",
        "shutil.move",
        "shutil.copyfile",
        "shutil.copytree",
    }
)
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_TRUNC
#: top-level modules whose functions and classes a child watches for replacement
_WATCHED = ("deltacourse", "numpy", "math", "builtins", "scipy", "casadi")


class Refused(PermissionError):
    """What the child's audit hook raises for an operation a student's code may not do while verified."""


def _display(*objs, **kwargs) -> None:
    """IPython's ``display`` in a process without a front end: nothing to show."""


def _preload() -> None:
    """Import every module of the package now, while its files may still be read."""
    for info in pkgutil.walk_packages(deltacourse.__path__, prefix="deltacourse."):
        if info.name.endswith(".worker"):
            continue
        with contextlib.suppress(Exception):  # a module that needs an absent extra is not the student's to use
            importlib.import_module(info.name)


def _run_cell(source: str, where: str, ns: dict, lenient: bool = False) -> dict | None:
    """Run one cell's source in ``ns`` as the kernel would; return its error (type, message, where) or None.

    ``lenient`` (the cells after the prefix, where the exercise's references are disabled): the cell runs
    statement by statement, and once a statement has failed for calling a disabled reference (at the top
    level, where the kernel would have had it, e.g. to print the package's answer beside one's own), the
    statements after it still run, so that the definitions below it are made as in the kernel.
    """
    error = None
    try:
        tree = ast.parse(source, filename=f"<{where}>")
        chunks = [ast.Module([stmt], type_ignores=[]) for stmt in tree.body] if lenient else [tree]
        skipping = False
        for chunk in chunks:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    exec(compile(chunk, f"<{where}>", "exec"), ns)  # noqa: S102 - a notebook's cell, in its process
            except runner.ReferenceUnavailableError as exc:
                error, skipping = error or _error(exc, where), True
            except BaseException as exc:  # noqa: BLE001 - the kernel goes on after a failing cell, so does this
                error = error or _error(exc, where)
                if not skipping:
                    break
    except BaseException as exc:  # noqa: BLE001 - a cell that does not even parse
        error = _error(exc, where)
    finally:
        with contextlib.suppress(Exception):
            plt.close("all")  # as the inline backend closes a cell's figures
    return error


def _error(exc: BaseException, where: str) -> dict:
    return {"where": where, "type": type(exc).__name__, "message": _text(exc)}


def _text(exc: BaseException) -> str:
    try:
        text = str(exc).strip()
    except Exception:  # noqa: BLE001 - an exception whose str() raises
        return ""
    first = text.splitlines()[0] if text else ""
    return first if len(first) <= 300 else first[:300] + " ..."


# ====================================================================== the child: one student, one exercise
def _resolve(module: str, qualname: str):
    """The function, method or property ``qualname`` of ``module``, as the class holds it."""
    obj = importlib.import_module(module)
    for part in qualname.split("."):
        obj = vars(obj)[part] if isinstance(obj, type) else getattr(obj, part)
    return obj


def _stub_checks() -> None:
    """The checks' calls in the answer cells (the students' self-tests) return at once, without grading."""
    note = runner.CheckResult(True, "(the self-check is not run while your work is verified)", 0, 0)
    for name, mod in list(sys.modules.items()):
        if name == "deltacourse.exercises" or name.startswith("deltacourse.exercises.ch"):
            for attr in [a for a in vars(mod) if a.startswith("check_")]:
                setattr(mod, attr, lambda *a, _note=note, **k: _note)


def _watch() -> dict[str, int]:
    """Ids of the functions and classes of the watched modules, and of the package's functions' code."""
    out: dict[str, int] = {}
    for name, mod in list(sys.modules.items()):
        if name.split(".")[0] not in _WATCHED or not hasattr(mod, "__dict__"):
            continue
        for attr, value in list(vars(mod).items()):
            if callable(value) and not attr.startswith("__"):
                out[f"{name}.{attr}"] = id(value)
                if name.startswith("deltacourse"):
                    _watch_code(f"{name}.{attr}", value, out)
    return out


def _watch_code(label: str, value, out: dict[str, int]) -> None:
    items = vars(value).items() if isinstance(value, type) else [("", value)]
    for attr, v in items:
        fn = v.fget if isinstance(v, property) else getattr(v, "__func__", v)
        code = getattr(fn, "__code__", None)
        if code is not None:
            out[f"the code of {label}{'.' + attr if attr else ''}"] = id(code)


def _changed(before: dict[str, int]) -> list[str]:
    after = _watch()
    return sorted(k for k, v in before.items() if after.get(k, v) != v)[:20]


def _audit_hook(fd: int, nonce: str, protected: tuple[str, ...], home: str):
    def inside(path, folders) -> bool:
        return any(path == f or path.startswith(f + os.sep) for f in folders)

    def refuse(event: str, detail: str) -> None:
        with contextlib.suppress(Exception):
            wire.send(fd, {"nonce": nonce, "op": "refused", "event": event, "detail": detail[:200]})
        raise Refused(f"{event} is not allowed while your work is verified ({detail[:120]})")

    def hook(event: str, args: tuple) -> None:
        if event in _BLOCKED:
            refuse(event, "")
        elif event == "open":
            path, mode, flags = (list(args) + [None, None, None])[:3]
            if isinstance(path, int) or path is None:
                return
            real = os.path.realpath(os.fsdecode(path))
            if inside(real, protected):
                refuse("open", real)
            writing = (isinstance(mode, str) and any(c in mode for c in "wax+")) or (
                isinstance(flags, int) and flags & _WRITE_FLAGS
            )
            if writing and not inside(real, (home,)) and real != os.devnull:
                refuse("open for writing", real)
        elif event == "compile" and len(args) > 1 and isinstance(args[1], (str, bytes)):
            name = os.fsdecode(args[1])
            if os.path.isabs(name) and inside(os.path.realpath(name), protected):
                refuse("compile", name)
        elif event in _CHANGES and args and isinstance(args[0], (str, bytes, os.PathLike)):
            real = os.path.realpath(os.fsdecode(args[0]))
            if not inside(real, (home,)):
                refuse(event, real)

    return hook


def _limit_memory(budget: int) -> None:
    """The child may use ``budget`` bytes of address space beyond what it has when forked."""
    with open("/proc/self/status") as f:
        size = next((int(line.split()[1]) * 1024 for line in f if line.startswith("VmSize:")), 0)
    resource.setrlimit(resource.RLIMIT_AS, (size + budget, size + budget))
    resource.setrlimit(resource.RLIMIT_FSIZE, (256 * 2**20, 256 * 2**20))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


def _call(fn, args: tuple) -> dict:
    """One hidden case: the function's output as plain data, or what it raised."""
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            got = fn(*args)
        return {"op": "result", "value": wire.encode(got)}
    except wire.TooLargeError as exc:
        return {"op": "raised", "kind": "too_large", "type": "TooLargeError", "message": str(exc)}
    except MemoryError:
        return {"op": "raised", "kind": "memory", "type": "MemoryError", "message": ""}
    except NotImplementedError as exc:
        return {"op": "raised", "kind": "not_implemented", "type": "NotImplementedError", "message": _text(exc)}
    except runner.ReferenceUnavailableError as exc:
        return {"op": "raised", "kind": "reference", "type": type(exc).__name__, "reference": str(exc.reference)}
    except Refused as exc:
        return {"op": "raised", "kind": "refused", "type": "PermissionError", "message": _text(exc)}
    except BaseException as exc:  # noqa: BLE001 - whatever the student's code raised, with its type's name
        return {"op": "raised", "kind": "other", "type": type(exc).__name__[:80], "message": _text(exc)}


def _child(job: dict, ns: dict, fd: int, home: str) -> None:
    nonce = job["nonce"]

    def send(message: dict) -> None:
        wire.send(fd, {"nonce": nonce, **message})

    os.chdir(home)
    null = os.open(os.devnull, os.O_RDWR)
    for k in (0, 1, 2):
        os.dup2(null, k)
    sys.stdout = sys.stderr = open(os.devnull, "w")  # noqa: SIM115 - the student's prints, read by no one
    runner.disable([_resolve(m, q) for m, q in job["references"]])
    _stub_checks()
    cases = pickle.loads(base64.b64decode(job["cases"]))
    function = job["function"]
    _limit_memory(int(job["memory"]))
    before = _watch()
    sys.addaudithook(_audit_hook(fd, nonce, tuple(job["protected"]), os.path.realpath(home)))
    errors = []
    for k, step in enumerate(job["cells"]):
        send({"op": "cell", "k": k, "where": step["where"]})
        error = _run_cell(step["source"], step["where"], ns, lenient=True)
        if error:
            errors.append(error)
    fn = ns.get(function)
    name = getattr(fn, "__name__", None)
    value = None if callable(fn) else _call(lambda: fn, ())
    send({"op": "function", "callable": callable(fn), "name": name if isinstance(name, str) else None, "value": value})
    if callable(fn):
        for i, args in enumerate(cases):
            send({"op": "case", "i": i})
            outcome = _call(fn, args)
            send({**outcome, "i": i})
            if outcome.get("kind") == "memory":
                break
    send({"op": "report", "changed": _changed(before), "cell_errors": errors[:20]})
    send({"op": "done"})


def _fork(job: dict, ns: dict, fd: int) -> None:
    """Run one job in a child; tell the grader its pid first and how it ended last."""
    home = tempfile.mkdtemp(prefix="deltacourse-grade-")
    go_read, go_write = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child
        code = 0
        try:
            os.close(go_write)
            os.read(go_read, 1)
            os.close(go_read)
            _child(job, ns, fd, home)
        except BaseException:  # noqa: BLE001 - whatever happened, the child ends here, with a code
            code = 3
            with contextlib.suppress(Exception):
                wire.send(fd, {"nonce": job["nonce"], "op": "crashed", "detail": traceback.format_exc()[-500:]})
        finally:
            os._exit(code)
    os.close(go_read)
    wire.send(fd, {"nonce": job["nonce"], "op": "started", "pid": pid})
    os.write(go_write, b"g")
    os.close(go_write)
    _, status = os.waitpid(pid, 0)
    shutil.rmtree(home, ignore_errors=True)
    wire.send(
        fd,
        {
            "nonce": job["nonce"],
            "op": "exit",
            "code": os.waitstatus_to_exitcode(status),
        },
    )


def main(argv: list[str] | None = None) -> int:
    """The worker's loop: orders on standard input, reports on the descriptor given as the argument."""
    argv = sys.argv[1:] if argv is None else argv
    fd = int(argv[0])
    orders = wire.Receiver(0)
    _preload()
    ns: dict = {"__name__": "__main__", "__builtins__": builtins, "display": _display}
    while True:
        try:
            order = orders.next(math.inf)
        except EOFError:
            return 0
        if order is None or order.get("op") == "quit":
            return 0
        if order["op"] == "prefix":
            start = time.perf_counter()
            home = tempfile.mkdtemp(prefix="deltacourse-grade-")
            os.chdir(home)
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                errors = [e for e in (_run_cell(s["source"], s["where"], ns) for s in order["cells"]) if e]
            wire.send(fd, {"op": "ready", "errors": errors, "seconds": time.perf_counter() - start})
        elif order["op"] == "job":
            _fork(order, ns, fd)


if __name__ == "__main__":
    sys.exit(main())
