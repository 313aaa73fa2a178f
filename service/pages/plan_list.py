"""The plan list as a page (``GET /plans`` for a browser): the stored plans as a table, newest
first, each linked to its page, a page of them at a time."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from service.objectives import objective_text
from service.pages.shapes import Cell, Code, Column, Link, Row, Table
from service.pages.templates import render
from service.pages.text import number, timestamp


def plan_list_page(items: Sequence[Mapping[str, Any]], *, total: int,
                   next_href: str | None = None,
                   view_href: str = "plans/{id}/view",
                   first_href: str | None = None) -> str:
    """The stored plans as an HTML table, newest first, each linked to its page.

    ``items`` are the store's plan summaries (``id``, ``created_at``, ``grid``, ``objective``,
    ``method``, ``costs``, ``path_nodes``, ``tie_count``); ``view_href`` is the template of a
    plan page's link (``{id}``), relative to ``/plans`` by default; ``next_href`` links the
    next page and ``first_href`` the first.
    """
    objective_names: list[str] = []
    for item in items:
        objective_names += [name for name in item.get("costs", {}) if name not in objective_names]
    columns = [Column("created"), Column("plan"), Column("grid"), Column("objective"),
               Column("method")]
    columns += [Column(str(name), "num") for name in objective_names]
    columns += [Column("path nodes", "num"), Column("tied optima", "num")]
    rows = []
    for item in items:
        plan_id = str(item["id"])
        grid = item.get("grid", {})
        cells: list[Cell] = [
            timestamp(item.get("created_at", "—")),
            Code(plan_id, href=view_href.format(id=plan_id)),
            f"{number(grid.get('rows'))} × {number(grid.get('cols'))}",
            objective_text(item.get("objective")), str(item.get("method", "—")),
        ]
        cells += [number(item.get("costs", {}).get(name)) for name in objective_names]
        cells += [number(item.get("path_nodes")), number(item.get("tie_count"))]
        rows.append(Row(cells))
    pages = []
    if first_href is not None:
        pages.append(Link(first_href, "Newest plans"))
    if next_href is not None:
        pages.append(Link(next_href, "Older plans", rel="next"))
    return render("plans.html", total=number(total),
                   plans_table=Table("stored plans", columns, rows) if rows else None,
                   pages=pages)
