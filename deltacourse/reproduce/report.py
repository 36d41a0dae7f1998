"""The result of a reproduction: one :class:`Row` per cell of a thesis table, printed as Markdown or CSV."""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Row", "Reproduction", "TABLE_TITLES", "Value", "writable_folder"]

Value = float | str | None

#: Headings of the thesis' tables, in the order they are printed
TABLE_TITLES: dict[str, str] = {
    "3.1": "Table 3.1: parameters of the D4-500",
    "4.1": "Table 4.1: GA parameters, Example 1",
    "4.2": "Table 4.2: GA, Example 1, five runs",
    "4.3": "Table 4.3: PRM, Example 1, five runs",
    "4.4": "Table 4.4: GA parameters, Example 2",
    "4.5": "Table 4.5: GA, Example 2, five runs",
    "4.6": "Table 4.6: PRM, Example 2, five runs",
    "5.1": "Table 5.1: time-optimal motion along the spiral (Example 1), N = 50",
    "5.2": "Table 5.2: time-optimal motion along the 3-D path (Example 2), N = 80",
    "6.1": "Table 6.1: SPPTO initial sets, Example 1",
    "6.2": "Table 6.2: SPPTO vs the conventional method, Example 1",
    "6.3": "Table 6.3: SPPTO vs the conventional method, Example 2",
    "6.4": "Table 6.4: SPPTO initial sets, Example 2",
}


@dataclass(frozen=True)
class Row:
    """One cell of a thesis table: the thesis' figure beside the course's.

    Attributes
    ----------
    table : str
        The thesis' table, e.g. ``"4.2"``.
    quantity : str
        What the cell holds, e.g. ``"best"`` or ``"phase-plane"``.
    thesis : float, str or None
        The figure as the thesis prints it (None: the thesis has none, e.g. the exact optimum).
    course : float, str or None
        The course's figure (None: not computed in this run, or no counterpart).
    unit : str
        SI unit of both figures (``""`` for pure numbers, ``"index"`` for a joint's or a set's number).
    note : str
        Known deviations, briefly.
    """

    table: str
    quantity: str
    thesis: Value
    course: Value
    unit: str
    note: str = ""

    @property
    def ratio(self) -> float | None:
        """``course / thesis`` where both are finite, the thesis' is not zero and the unit is not "index"."""
        if self.unit != "index" and _is_number(self.thesis) and _is_number(self.course) and self.thesis != 0:
            return float(self.course) / float(self.thesis)
        return None


@dataclass(frozen=True)
class Reproduction:
    """The reproduced tables: every :class:`Row`, whether the run was quick, and its wall time.

    Attributes
    ----------
    rows : tuple of Row
    quick : bool
    wall_time : float
        Seconds the run took.
    """

    rows: tuple[Row, ...]
    quick: bool
    wall_time: float

    def tables(self) -> dict[str, tuple[Row, ...]]:
        """The rows grouped by thesis table, in the thesis' order."""
        order = {t: i for i, t in enumerate(TABLE_TITLES)}
        groups: dict[str, list[Row]] = {}
        for r in self.rows:
            groups.setdefault(r.table, []).append(r)
        return {t: tuple(groups[t]) for t in sorted(groups, key=lambda t: (order.get(t, len(order)), t))}

    def markdown(self) -> str:
        """One Markdown table per thesis table: quantity, thesis, course, unit, course/thesis, note.

        Numbers are printed with six significant digits (the CSV has them in full).
        """
        mode = "quick" if self.quick else "full"
        out = [
            f"Thesis (Shareef 2015) beside the course: {len(self.rows)} figures, {mode} run, "
            f"{self.wall_time:.1f} s. The course uses Table 3.1 as printed; '–' = no figure.",
        ]
        head = ("quantity", "thesis", "course", "unit", "course/thesis", "note")
        for table, rows in self.tables().items():
            cells = [
                (
                    r.quantity,
                    _fmt(r.thesis),
                    _fmt(r.course),
                    r.unit,
                    "" if r.ratio is None else f"{r.ratio:.4g}",
                    r.note,
                )
                for r in rows
            ]
            out += ["", f"### {TABLE_TITLES.get(table, 'Table ' + table)}", "", *_md_table(head, cells)]
        return "\n".join(out) + "\n"

    def csv(self) -> str:
        """CSV with the columns ``table, quantity, thesis, course, unit, course/thesis, note`` (full precision)."""
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["table", "quantity", "thesis", "course", "unit", "course/thesis", "note"])
        for r in self.rows:
            w.writerow(
                [r.table, r.quantity, _csv_value(r.thesis), _csv_value(r.course), r.unit, _csv_value(r.ratio), r.note]
            )
        return buf.getvalue()

    def write(self, folder: str | Path) -> list[Path]:
        """Write ``reproduction.md`` and ``reproduction.csv`` into ``folder`` (created if needed).

        Returns
        -------
        list of Path
            The two files, Markdown first.
        """
        folder = writable_folder(folder)
        folder.mkdir(parents=True, exist_ok=True)
        md, cs = folder / "reproduction.md", folder / "reproduction.csv"
        md.write_text("# Reproduction of the thesis' tables\n\n" + self.markdown(), encoding="utf-8")
        cs.write_text(self.csv(), encoding="utf-8")
        return [md, cs]


def writable_folder(folder: str | os.PathLike) -> Path:
    """``folder`` as a Path, if files can be written into it: an existing folder, or one that can be made
    (its nearest existing parent is a folder one may write into); else ValueError saying why.

    >>> writable_folder("")
    Traceback (most recent call last):
    ...
    ValueError: the output folder must be a name, got ''
    """
    if not isinstance(folder, (str, os.PathLike)) or not str(folder).strip():
        raise ValueError(f"the output folder must be a name, got {folder!r}")
    path = Path(folder)
    if path.exists() and not path.is_dir():
        raise ValueError(f"the output folder {str(path)!r} is a file, not a folder")
    parent = path
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"the output folder {str(path)!r} cannot be made: {str(parent)!r} is a file, not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"the output folder {str(path)!r} cannot be written: {str(parent)!r} is not writable")
    return path


def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool) and math.isfinite(v)


def _fmt(v: Value) -> str:
    """A cell for Markdown: '–' for None, integers without a point, else six significant digits."""
    if v is None:
        return "–"
    if isinstance(v, str):
        return v
    v = float(v)
    if not math.isfinite(v):
        return str(v)
    if v == round(v) and abs(v) < 1e6:
        return str(int(round(v)))
    return f"{v:.6g}"


def _csv_value(v: Value) -> str:
    if v is None:
        return ""
    if isinstance(v, str):
        return v
    return repr(float(v))


def _md_table(head: Sequence[str], cells: Sequence[Sequence[str]]) -> list[str]:
    """A Markdown table with padded columns (readable as plain text too); numbers right-aligned."""

    def esc(s: str) -> str:
        return s.replace("|", "\\|")

    rows = [[esc(c) for c in row] for row in cells]
    width = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]
    right = [False, True, True, False, True, False]

    def line(r: Sequence[str]) -> str:
        return "| " + " | ".join(c.rjust(w) if a else c.ljust(w) for c, w, a in zip(r, width, right)) + " |"

    rule = "|" + "|".join(("-" * (w + 1) + ":") if a else ("-" * (w + 2)) for w, a in zip(width, right)) + "|"
    return [line(head), rule, *(line(r) for r in rows)]


def _num(v) -> float | None:
    """A float, or None for None / non-finite values (a failed run)."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None
