"""The notation page (``book/notation.md``), the source of the course's symbols: one row per symbol.

The page's symbol tables (those whose first column is headed "symbol") list in their first column the
symbols of each row, each written alone between dollars, and in the second what they mean. A symbol is
its letter -- Latin or Greek, upper or lower case, calligraphic apart -- with its *named* subscript, if it
has one ($m_a$, $\\tau_{\\max}$, $\\theta_\\text{ref}$); decorations (bold, hats, dots, bars, tildes,
primes), superscripts and an index as subscript (the counters $i$, $j$, $k$, $n$ or digits: $\\theta_i$,
$h_k$, $r_0$) make no new symbol. So $\\mathbf v_i$, $v$ and $v_k$ are one symbol, and a second row for
any of them is a second meaning. Each letter of the page is one test.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "book" / "notation.md"

GREEK = (
    "alpha beta gamma delta epsilon varepsilon zeta eta theta vartheta iota kappa lambda mu nu xi pi varpi "
    "rho varrho sigma varsigma tau upsilon phi varphi chi psi omega Gamma Delta Theta Lambda Xi Pi Sigma "
    "Upsilon Phi Psi Omega ell"
).split()
DECORATION = re.compile(r"\\(?:mathbf|boldsymbol|bm|hat|widehat|dot|ddot|bar|overline|tilde|widetilde|vec)\b")
#: a subscript that counts (an index), not one that names
INDEX = re.compile(r"[ijkn0-9,+\-\s]+")


def symbol_rows(text: str) -> list[tuple[str, list[str], str]]:
    """``(section, symbols, meaning)`` of every row of the page's symbol tables."""
    rows, section, header = [], "", None
    for line in text.splitlines():
        if line.startswith("#"):
            section, header = line.lstrip("# ").strip(), None
            continue
        if not line.startswith("|"):
            header = None
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header = cells[0].lower()
            continue
        if header != "symbol" or set(cells[0]) <= set("-: "):
            continue
        rows.append((section, re.findall(r"\$([^$]+)\$", cells[0]), cells[1] if len(cells) > 1 else ""))
    return rows


def _group(s: str, start: int) -> tuple[str, int]:
    """The braced group or single token of ``s`` at ``start``: its content and the index after it."""
    if s[start] == "{":
        depth = 0
        for k in range(start, len(s)):
            depth += {"{": 1, "}": -1}.get(s[k], 0)
            if depth == 0:
                return s[start + 1 : k], k + 1
    m = re.match(r"\\[A-Za-z]+|.", s[start:])
    end = start + m.end()
    if m.group(0) in ("\\text", "\\mathrm", "\\operatorname", "\\textrm") and s[end : end + 1] == "{":
        return _group(s, end)  # \text{nodes}: the word
    return m.group(0), end


def key(symbol: str) -> tuple[str, str]:
    """``(letter, symbol)`` of one symbol as the page writes it.

    >>> key(r"\\mathbf v_i"), key(r"\\tau_{\\max}"), key(r"\\mathcal C_\\text{obs}"), key(r"\\mathbf F_k^-")
    (('v', 'v'), ('tau', 'tau_max'), ('mathcal C', 'mathcal C_obs'), ('F', 'F'))
    >>> key(r"\\tilde\\theta"), key("r_0"), key(r"\\omega_n"), key("m_{nt}"), key(r"f''")
    (('theta', 'theta'), ('r', 'r'), ('omega', 'omega'), ('m', 'm_nt'), ('f', 'f'))
    """
    s = DECORATION.sub("", symbol).replace(" ", "")
    s = re.sub(r"^\{(.*)\}", r"\1", s)
    calligraphic = s.startswith(("\\mathcal", "\\mathscr"))
    if calligraphic:
        s = re.sub(r"^\\math(?:cal|scr)", "", s)
    letter, end = _group(s, 0)
    letter = letter.strip("{}").lstrip("\\")
    if letter not in GREEK and not re.fullmatch(r"[A-Za-z]", letter):
        raise ValueError(f"not a symbol: {symbol!r}")
    letter = f"mathcal {letter}" if calligraphic else letter
    named = ""
    rest = s[end:].lstrip("'")
    while rest:
        mark, rest = rest[0], rest[1:]
        if mark not in "_^":
            break  # an argument, (s) or (theta, thetadot)
        group, after = _group(rest, 0)
        rest = rest[after:].lstrip("'")
        if mark == "_" and not INDEX.fullmatch(group):
            named = re.sub(r"\\(?:text|mathrm|operatorname)\{([^}]*)\}|\\", r"\1", group)
    return letter, f"{letter}_{named}" if named else letter


ROWS = symbol_rows(PAGE.read_text())
KEYS = [(section, symbol, key(symbol), meaning) for section, symbols, meaning in ROWS for symbol in symbols]
LETTERS = sorted({letter for _, _, (letter, _), _ in KEYS})


def test_the_page_has_symbol_tables():
    assert len(ROWS) > 60, "the notation page's symbol tables were not found"
    assert {"Chapter 1", "Chapter 2", "Chapter 4", "Chapter 5"} <= {s.split(":")[0] for s, _, _ in ROWS}


@pytest.mark.parametrize("section, symbols, meaning", ROWS, ids=[" ".join(s) for _, s, _ in ROWS])
def test_every_row_names_symbols_and_says_what_they_mean(section, symbols, meaning):
    assert symbols, f"{section}: a row without a symbol"
    assert meaning, f"{section}: {symbols} without a meaning"
    for symbol in symbols:
        formula = re.search(r"=|\\le|\\ge|<|>", symbol)
        assert not formula, f"{section}: write {symbol!r} alone, its formula in the meaning"


@pytest.mark.parametrize("letter", LETTERS)
def test_one_meaning_per_symbol(letter):
    rows: dict[str, set[str]] = {}
    for section, _, (lt, name), meaning in KEYS:
        if lt == letter:
            rows.setdefault(name, set()).add(f"{section}: {meaning[:60]}")
    twice = {name: sorted(where) for name, where in rows.items() if len(where) > 1}
    assert not twice, f"listed with two meanings: {twice}"


def test_two_meanings_are_found():
    page = """## Chapter 2
| symbol | meaning |
|---|---|
| $\\mathbf b_i$ | Codourey's vector |

## Chapter 5
| symbol | meaning |
|---|---|
| $b$, $b_k$ | the squared pseudo-velocity |
| $m_a$ | one mass |
| $m_b$ | another |
"""
    keys = [(s, key(sym)) for s, syms, _ in symbol_rows(page) for sym in syms]
    by_symbol: dict[str, set[str]] = {}
    for section, (_, name) in keys:
        by_symbol.setdefault(name, set()).add(section)
    assert {n for n, where in by_symbol.items() if len(where) > 1} == {"b"}
