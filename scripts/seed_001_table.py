"""The paper-vs-project table that opens both seed-001 results files.

Each row holds a quantity, the paper's value or statement, the project's value, a criterion and the verdict.
The criterion is written so that the verdict follows from the printed cells alone (``tests/test_seed_scripts.py``
recomputes it from results.md):

* ``± t``: the first numbers of the paper and project cells differ by at most ``t``;
* ``<= x`` / ``>= x``: the first number of the project cell is at most / at least ``x``;
* ``-``: the model cannot produce the quantity; the verdict cell says why.

The verdict is computed from the formatted cells (not from the unrounded values), so a value on the
edge of its tolerance cannot print one verdict and read as the other.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def first_number(cell: str) -> float:
    """The first number written in a table cell.

    >>> first_number("1.7684 (measured speed ratio)")
    1.7684
    """
    m = NUMBER.search(cell)
    if m is None:
        raise ValueError(f"no number in the cell {cell!r}")
    return float(m.group())


def verdict(paper: str, project: str, criterion: str) -> str:
    """``pass`` or ``fail`` of a row from its printed cells (see the module docstring).

    >>> verdict("95 mm", "95.0001", "± 0.5"), verdict("yes", "1436 N", "<= 2000"), verdict("yes", "4 of 5", ">= 5")
    ('pass', 'pass', 'fail')
    """
    c = criterion.strip()
    if c.startswith("±"):
        ok = abs(first_number(project) - first_number(paper)) <= first_number(c)
    elif c.startswith("<="):
        ok = first_number(project) <= first_number(c)
    elif c.startswith(">="):
        ok = first_number(project) >= first_number(c)
    else:
        raise ValueError(f"criterion {criterion!r}: write '± t', '<= x' or '>= x'")
    return "pass" if ok else "fail"


@dataclass(frozen=True)
class Row:
    """One row: ``criterion`` None = not produced, ``why`` says why (and goes into the verdict cell)."""

    quantity: str
    paper: str
    project: str = "-"
    criterion: str | None = None
    why: str = ""
    catches: str = ""

    @property
    def verdict(self) -> str:
        return (
            f"not produced: {self.why}" if self.criterion is None else verdict(self.paper, self.project, self.criterion)
        )


def paper_table(rows: list[Row]) -> list[str]:
    """Markdown lines of the table (quantity | paper | project | tolerance | pass/fail)."""
    out = ["| quantity | paper | project | tolerance | pass/fail |", "|---|---|---|---|---|"]
    out += [f"| {r.quantity} | {r.paper} | {r.project} | {r.criterion or '-'} | {r.verdict} |" for r in rows]
    return out + [""]


def catches_list(rows: list[Row]) -> list[str]:
    """Markdown list: what each produced check would catch."""
    return [f"- {r.quantity}: {r.catches}" for r in rows if r.criterion is not None and r.catches] + [""]
