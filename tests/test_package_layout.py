"""The package's layering, as the book's page "The package deltacourse" (book/package.md) shows it.

That page's table names every module, what it holds and which of the package's modules it uses; a
module may use only modules above it. These tests read the table and the source, and check that the
table is true: the imports are exactly the listed ones, the layers have no cycle, imports sit at the
top of modules, and no module is too long to read in one sitting.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))
import package_graph  # noqa: E402  (tools/package_graph.py: the import graph, shared with tools/stale.py)

#: modules longer than this are split into a subpackage (about a sitting's reading)
MAX_LINES = 700


def _table() -> dict[str, set[str]]:
    """The rows of the page's table: module -> the modules it uses, in the page's order."""
    rows = {}
    for line in (ROOT / "book" / "package.md").read_text().splitlines():
        m = re.match(r"\|\s*`(\w+)`\s*\|[^|]*\|([^|]*)\|\s*$", line)
        if m:
            rows[m.group(1)] = set(re.findall(r"`(\w+)`", m.group(2)))
    return rows


def _sources() -> list[Path]:
    return package_graph.sources()


def _actual() -> dict[str, set[str]]:
    return package_graph.package_imports()


def test_the_table_lists_every_module():
    listed = set(_table())
    present = set(_actual()) - {"__init__", "__main__"}
    assert present == listed, f"not on the page: {sorted(present - listed)}; gone: {sorted(listed - present)}"


#: the argument checks every module may use; the page says so once instead of in every row
CHECKS = "_checks"


@pytest.mark.parametrize("module", sorted(_table()))
def test_a_module_uses_exactly_what_the_table_says(module):
    actual = _actual()[module] - {"__init__", CHECKS}
    assert actual == _table()[module], f"{module} imports {sorted(actual)}"


def test_the_checks_come_first_and_use_no_other_module():
    assert list(_table())[0] == CHECKS
    assert _actual()[CHECKS] == set()


def test_a_module_uses_only_modules_above_it():
    order = list(_table())
    for row, uses in _table().items():
        later = [u for u in uses if u not in order or order.index(u) >= order.index(row)]
        assert not later, f"{row} uses {later}, which are not above it"


def test_imports_sit_at_the_top_of_modules():
    inside = []
    for f in _sources():
        for fn in ast.walk(ast.parse(f.read_text())):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                inside += [
                    f"{f.relative_to(ROOT)}:{n.lineno}"
                    for n in ast.walk(fn)
                    if isinstance(n, (ast.Import, ast.ImportFrom))
                ]
    assert not inside, f"imports inside functions: {inside}"


def test_no_module_is_too_long_to_read_in_one_sitting():
    long = {str(f.relative_to(ROOT)): n for f in _sources() if (n := len(f.read_text().splitlines())) > MAX_LINES}
    assert not long, f"modules over {MAX_LINES} lines: {long}"


def test_the_reader_of_the_table_sees_what_it_should():
    table = _table()
    assert table["dynamics"] == {"kinematics"}
    assert table["kinematics"] == set()
    assert list(table)[:2] == [CHECKS, "kinematics"]
