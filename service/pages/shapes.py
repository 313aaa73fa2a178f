"""What the pages show, in the few shapes the templates take apart: links, table cells and
tables, all of plain text; the templates decide the markup."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import ClassVar, Literal

#: A path with more nodes than this shows its ends in tables, the rest on demand.
NODES_SHOWN = 12
#: Tables with more rows than this scroll inside a box of limited height.
TALL_TABLE_ROWS = 25


@dataclass(frozen=True)
class Link:
    """A link in a list of links (``nav``): ``download`` asks the browser to save the file."""

    href: str
    text: str
    rel: str | None = None
    download: bool = False


@dataclass(frozen=True)
class Code:
    """A table cell in monospace (moves, a plan id), linked when ``href`` is given."""

    kind: ClassVar[str] = "code"
    text: str
    href: str | None = None


@dataclass(frozen=True)
class Nodes:
    """A table cell with a path's nodes: all of them when short, else the ends (``shown``) and
    the whole list (``all``) on demand."""

    kind: ClassVar[str] = "nodes"
    shown: str
    all: str | None
    count: int

    @classmethod
    def of(cls, nodes: Sequence[int]) -> Nodes:
        text = " → ".join(str(int(n)) for n in nodes)
        if len(nodes) <= NODES_SHOWN:
            return cls(text, None, len(nodes))
        ends = (" → ".join(str(int(n)) for n in nodes[:5]) + " → … → "
                + " → ".join(str(int(n)) for n in nodes[-3:]))
        return cls(ends, text, len(nodes))


Cell = str | Code | Nodes


@dataclass(frozen=True)
class Column:
    """A table column: its heading and the class of its cells, ``num`` (right-aligned),
    ``nodes`` (may wrap) or ``""``."""

    heading: str
    css: Literal["", "num", "nodes"] = ""


@dataclass(frozen=True)
class Row:
    cells: Sequence[Cell]
    css: str = ""  # "chosen" highlights the row


@dataclass(frozen=True)
class Table:
    """A table named ``label`` (its box's ``aria-label``); ``tall`` once it has more than
    :data:`TALL_TABLE_ROWS` rows, which then scroll inside the box."""

    label: str
    columns: Sequence[Column]
    rows: Sequence[Row] = field(default_factory=list)

    def __post_init__(self) -> None:
        for row in self.rows:
            if len(row.cells) != len(self.columns):
                raise ValueError(f"table {self.label!r}: a row of {len(row.cells)} cells "
                                 f"under {len(self.columns)} columns")

    @property
    def tall(self) -> bool:
        return len(self.rows) > TALL_TABLE_ROWS

    @property
    def body(self) -> list[tuple[str, list[tuple[str, Cell]]]]:
        """Each row's class and its cells, each beside its column's class: what the template's
        loop takes apart without an index (a big plan's tables have thousands of cells)."""
        classes = [column.css for column in self.columns]
        return [(row.css, list(zip(classes, row.cells, strict=True))) for row in self.rows]
