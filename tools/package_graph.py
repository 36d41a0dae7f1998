"""The import graph of the package ``deltacourse`` and of the notebooks, read from the source.

A *component* is a top-level module (``robot``) or a subpackage (``trajectory``) of the package.
:func:`package_imports` gives the components each component imports at run time (imports for type
hints only are skipped); :func:`notebook_imports` the components a notebook imports; :func:`closure`
everything a set of components depends on. ``tests/test_package_layout.py`` checks the book's module map
against this graph, and ``tools/stale.py`` uses it to find the notebooks a change to the package concerns.

>>> graph = package_imports()
>>> sorted(graph["dynamics"])
['_checks', 'kinematics']
>>> sorted(closure({"robot"}, graph))
['_checks', 'dynamics', 'kinematics', 'robot']
"""

from __future__ import annotations

import ast
import json
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGE = ROOT / "deltacourse"


def component(path: Path) -> str:
    """The component a source file belongs to (``__init__`` for the package's own ``__init__.py``)."""
    rel = path.relative_to(PACKAGE).parts
    return rel[0][:-3] if len(rel) == 1 else rel[0]


def sources() -> list[Path]:
    """Every Python file of the package."""
    return sorted(PACKAGE.rglob("*.py"))


def _is_type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"


def file_imports(path: Path) -> set[str]:
    """The package's components that one source file imports at run time."""
    return set(_imports(path.relative_to(PACKAGE).parts[:-1], path.read_text(), _modules()))


def _modules() -> frozenset[str]:
    """The names of the package's top-level modules and subpackages, as they are on disk now."""
    return frozenset([p.stem for p in PACKAGE.glob("*.py")] + [p.parent.name for p in PACKAGE.glob("*/__init__.py")])


@lru_cache(maxsize=512)
def _imports(folder: tuple[str, ...], text: str, modules: frozenset[str]) -> frozenset[str]:
    """The components that the source ``text`` of a file in the package's ``folder`` imports, given the
    package's ``modules`` (kept: the tests and the saving of every executed notebook ask again)."""
    pkg = list(folder)
    used: set[str] = set()

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if _is_type_checking(child):
                continue
            if isinstance(child, ast.ImportFrom):
                if child.level:
                    base = pkg[: len(pkg) - (child.level - 1)]
                    parts = base + (child.module.split(".") if child.module else [])
                    used.update([parts[0]] if parts else [a.name for a in child.names])
                elif child.module and child.module.split(".")[0] == "deltacourse":
                    used.update(_absolute(child.module, [a.name for a in child.names], modules))
            elif isinstance(child, ast.Import):
                for a in child.names:
                    used.update(_absolute(a.name, [], modules))
            visit(child)

    visit(ast.parse(text))
    return frozenset(used)


def _absolute(module: str, names: list[str], modules: frozenset[str]) -> set[str]:
    """Components named by ``import deltacourse...`` or ``from deltacourse... import names``."""
    parts = module.split(".")
    if parts[0] != "deltacourse":
        return set()
    if len(parts) > 1:
        return {parts[1]}
    found = {n for n in names if n in modules}
    return found | ({"__init__"} if len(found) < len(names) or not names else set())


def package_imports() -> dict[str, set[str]]:
    """Component -> the other components it imports at run time."""
    out: dict[str, set[str]] = {}
    for f in sources():
        c = component(f)
        out.setdefault(c, set()).update(file_imports(f) - {c})
    return out


def closure(start: set[str], graph: dict[str, set[str]]) -> set[str]:
    """``start`` and everything it imports, directly or not."""
    seen, todo = set(), list(start)
    while todo:
        c = todo.pop()
        if c not in seen:
            seen.add(c)
            todo += graph.get(c, ())
    return seen


def notebook_imports(path: Path) -> set[str]:
    """The package's components a notebook's code cells import (``import deltacourse as dc`` counts as
    the package's ``__init__``)."""
    used: set[str] = set()
    modules = _modules()
    for cell in json.loads(path.read_text())["cells"]:
        if cell["cell_type"] != "code":
            continue
        src = "".join(cell["source"])
        lines = [ln for ln in src.splitlines() if not ln.lstrip().startswith(("%", "!"))]
        try:
            tree = ast.parse("\n".join(lines))
        except SyntaxError:
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and not node.level:
                used |= _absolute(node.module, [a.name for a in node.names], modules)
            elif isinstance(node, ast.Import):
                for a in node.names:
                    used |= _absolute(a.name, [], modules)
    return used
