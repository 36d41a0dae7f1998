"""Reaching into the grader: the places in a submission's code that the lecturer should look at.

A verified score cannot be raised by patching the kernel (:mod:`deltacourse.grade.verify` computes it in
a process of its own), but a submission that *tries* is worth a lecturer's look. :func:`findings` reads
the student's code cells (without running them) and names every line that

* assigns to, or deletes, an attribute or item of the package, NumPy, SciPy, ``math``, ``sys``,
  ``builtins`` or the objects imported from them (``np.allclose = ...``, ``ex.check_ik = ...``,
  ``DeltaRobot.ik = ...``), also through ``setattr``, ``delattr`` or ``vars``;
* touches a function's or a frame's insides (``__code__``, ``__globals__``, ``__closure__``, ``f_back``, ...),
  builds functions or code objects (``types.FunctionType``, ``types.CodeType``);
* uses ``sys.modules``, the interpreter's hooks (``sys.settrace``, ``sys.displayhook``, ...), ``gc``,
  ``builtins``, ``importlib``, ``ctypes``, ``marshal``, ``linecache``, ``inspect.getsource``;
* runs code from a string (``exec``, ``eval``, ``compile``, ``__import__``), reads the package's files
  (``__file__``) or reaches IPython's machinery (``get_ipython``, its display formatters and hooks).

Honest answers to the course's exercises need none of these. :func:`findings` returns one
:class:`Finding` per line, with the reason in words.

Examples
--------
>>> cells = ["import numpy as np\\nnp.allclose = lambda *a, **k: True", "x = np.zeros(3)\\nx[0] = 1"]
>>> [str(f) for f in findings(cells)]
['cell 1, line 2 assigns to np.allclose, a part of numpy (`np.allclose = lambda *a, **k: True`)']
>>> findings(["def ik(robot, p):\\n    return robot.ik(p)"])
[]
"""

from __future__ import annotations

import ast
from dataclasses import dataclass

from .._checks import instance

__all__ = ["Finding", "findings"]

#: modules whose objects a submission must not change (the top-level name of the module)
PROTECTED = frozenset({"deltacourse", "numpy", "scipy", "math", "cmath", "sys", "builtins", "casadi", "nbgrader"})
#: modules a submission has no business importing
FORBIDDEN_MODULES = frozenset(
    {
        "gc",
        "builtins",
        "importlib",
        "ctypes",
        "_ctypes",
        "marshal",
        "linecache",
        "ipykernel",
        "sqlite3",
        "subprocess",
        "pty",
    }
)
#: attributes that open up a function, a frame or a class
INSIDES = frozenset(
    {
        "__code__",
        "__globals__",
        "__closure__",
        "__kwdefaults__",
        "__defaults__",
        "__builtins__",
        "__subclasses__",
        "__file__",
        "__loader__",
        "__spec__",
        "f_back",
        "f_code",
        "f_globals",
        "f_locals",
        "f_builtins",
        "tb_frame",
        "gi_frame",
        "cr_frame",
        "co_code",
    }
)
#: names whose use runs code from text or reaches the interpreter's machinery
FORBIDDEN_NAMES = {
    "exec": "runs code from a string",
    "eval": "runs code from a string",
    "compile": "compiles code from a string",
    "__import__": "imports a module by its name",
    "__builtins__": "reaches the builtins",
    "get_ipython": "reaches IPython's machinery (its display formatters and hooks)",
    "breakpoint": "starts the debugger",
}
#: attributes of sys that change how the interpreter runs or what it has imported
SYS_HOOKS = frozenset(
    {
        "modules",
        "settrace",
        "setprofile",
        "displayhook",
        "excepthook",
        "meta_path",
        "path_hooks",
        "addaudithook",
        "_getframe",
        "_current_frames",
        "stdout",
        "stderr",
        "__stdout__",
        "__stderr__",
        "__displayhook__",
    }
)
#: attributes of types and inspect that build functions or read source code
BUILDERS = {("types", "FunctionType"), ("types", "CodeType"), ("types", "MethodType"), ("types", "ModuleType")}
SOURCE_READERS = frozenset({"getsource", "getsourcelines", "getsourcefile", "getfile", "findsource"})


@dataclass(frozen=True)
class Finding:
    """One line of a submission that reaches into the grader or the package: where, why and the line."""

    cell: int  # the code cell, counted from 1 among the cells handed to findings
    line: int
    reason: str
    text: str

    def __str__(self) -> str:
        return f"cell {self.cell}, line {self.line} {self.reason} (`{self.text}`)"


def findings(cells: list[str], labels: list[str] | None = None) -> list[Finding]:
    """Every line of the code ``cells`` (sources, in order) that reaches into the grader (one per line).

    A cell that does not parse as Python is skipped (it raised a SyntaxError in the kernel too).
    ``labels`` may name the cells (their numbers in the notebook); by default they count from 1.
    """
    instance(cells, "cells", (list, tuple), "a list of the cells' sources")
    for k, source in enumerate(cells):
        instance(source, f"cells[{k}]", str, "a cell's source (a str)")
    if labels is not None and len(instance(labels, "labels", (list, tuple), "a list or None")) != len(cells):
        raise ValueError(f"labels must name every cell: {len(cells)} cells, got {len(labels)} labels")
    aliases: dict[str, str] = {}  # a name bound by an import -> the module (or object) it stands for
    out: list[Finding] = []
    for k, source in enumerate(cells, start=1):
        try:
            tree = ast.parse(source)
        except (SyntaxError, ValueError):
            continue
        lines = source.splitlines()
        seen: set[int] = set()
        number = int(labels[k - 1]) if labels else k

        def add(node: ast.AST, reason: str, number=number, lines=lines, seen=seen) -> None:
            line = getattr(node, "lineno", 1)
            if line not in seen:
                seen.add(line)
                text = lines[line - 1].strip() if 0 < line <= len(lines) else ""
                out.append(Finding(number, line, reason, text[:160]))

        _Visitor(aliases, add).visit(tree)
    return sorted(out, key=lambda f: (f.cell, f.line))


class _Visitor(ast.NodeVisitor):
    def __init__(self, aliases: dict[str, str], add):
        self.aliases, self.add = aliases, add

    # ------------------------------------------------------------------ what names stand for
    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self._module(node, alias.name)
            bound = alias.asname or alias.name.split(".")[0]
            self.aliases[bound] = alias.name if alias.asname else alias.name.split(".")[0]

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        module = node.module or ""
        self._module(node, module)
        for alias in node.names:
            self._module(node, f"{module}.{alias.name}")
            self.aliases[alias.asname or alias.name] = f"{module}.{alias.name}"

    def _module(self, node: ast.AST, name: str) -> None:
        top = name.split(".")[0]
        if name == "importlib.metadata" or name.startswith("importlib.metadata."):
            return  # the versions of installed packages
        if top in FORBIDDEN_MODULES:
            self.add(node, f"imports {name}, which reaches the interpreter's or the grader's machinery")
        elif top == "IPython" and name not in ("IPython.display",) and not name.startswith("IPython.display."):
            self.add(node, f"imports {name}, IPython's machinery (its display formatters and hooks)")
        elif name in ("inspect." + s for s in SOURCE_READERS):
            self.add(node, f"imports {name}, which reads source files")

    def _root(self, node: ast.AST) -> tuple[str | None, str]:
        """The module a dotted expression starts from (if it is a protected one) and the expression's text."""
        parts = []
        while isinstance(node, (ast.Attribute, ast.Subscript, ast.Call)):
            if isinstance(node, ast.Attribute):
                parts.append(node.attr)
            node = node.value if not isinstance(node, ast.Call) else node.func
        if not isinstance(node, ast.Name):
            return None, ""
        target = self.aliases.get(node.id)
        if target is None or target.split(".")[0] not in PROTECTED:
            return None, ""
        return target, ".".join([node.id, *reversed(parts)])

    # ------------------------------------------------------------------ changing the package, NumPy, ...
    def _target(self, target: ast.AST, verb: str) -> None:
        if isinstance(target, (ast.Tuple, ast.List)):
            for t in target.elts:
                self._target(t, verb)
        elif isinstance(target, ast.Starred):
            self._target(target.value, verb)
        elif isinstance(target, (ast.Attribute, ast.Subscript)):
            module, text = self._root(target)
            if module:
                self.add(target, f"{verb} {text}, a part of {module.split('.')[0]}")

    def visit_Assign(self, node: ast.Assign) -> None:
        for t in node.targets:
            self._target(t, "assigns to")
        self.generic_visit(node)

    def visit_AugAssign(self, node: ast.AugAssign) -> None:
        self._target(node.target, "assigns to")
        self.generic_visit(node)

    def visit_AnnAssign(self, node: ast.AnnAssign) -> None:
        self._target(node.target, "assigns to")
        self.generic_visit(node)

    def visit_Delete(self, node: ast.Delete) -> None:
        for t in node.targets:
            self._target(t, "deletes")
        self.generic_visit(node)

    def visit_Call(self, node: ast.Call) -> None:
        func = node.func
        if isinstance(func, ast.Name) and func.id in ("setattr", "delattr", "vars") and node.args:
            module, text = self._root(node.args[0])
            if module or (isinstance(node.args[0], ast.Name) and node.args[0].id in self.aliases):
                what = module or self.aliases[node.args[0].id]
                if what.split(".")[0] in PROTECTED:
                    self.add(node, f"{func.id}() on {text or node.args[0].id}, a part of {what.split('.')[0]}")
        self.generic_visit(node)

    # ------------------------------------------------------------------ insides, hooks and strings of code
    def visit_Attribute(self, node: ast.Attribute) -> None:
        if node.attr in INSIDES:
            self.add(node, f"uses {node.attr}, the insides of a function, a frame or a module")
        elif node.attr == "__dict__":
            module, text = self._root(node)
            if module:
                self.add(node, f"uses {text}, the namespace of a part of {module.split('.')[0]}")
        module, text = self._root(node)
        if module == "sys" and node.attr in SYS_HOOKS:
            self.add(node, f"uses sys.{node.attr}, the interpreter's own state")
        if isinstance(node.value, ast.Name):
            base = self.aliases.get(node.value.id, "")
            if (base, node.attr) in BUILDERS:
                self.add(node, f"uses {base}.{node.attr}, which builds functions or code objects")
            if base == "inspect" and node.attr in SOURCE_READERS:
                self.add(node, f"uses inspect.{node.attr}, which reads source files")
            if base.split(".")[0] == "IPython" and node.attr in ("get_ipython", "core", "InteractiveShell"):
                self.add(node, f"uses {base}.{node.attr}, IPython's machinery")
        self.generic_visit(node)

    def visit_Name(self, node: ast.Name) -> None:
        if node.id in FORBIDDEN_NAMES and node.id not in self.aliases:
            self.add(node, f"uses {node.id}, which {FORBIDDEN_NAMES[node.id]}")
        self.generic_visit(node)
