"""The plan page and the plan list: self-contained HTML a person reads in a browser.

Self-contained means the page needs nothing from outside the service: no scripts at all, no
web fonts (the system's own sans-serif), no stylesheet to fetch, not even a favicon request. The
figures are ``<img>`` elements pointing at the figure routes of the same plan, so the HTML stays
small and the browser fetches, decodes and caches each figure on its own. Every link is relative
to the page (``figures/grid.svg`` from ``/plans/{id}/view``), so the page also works behind a
proxy that serves the API under a path prefix.

Every value that came from a user (objective names, the plan id, anything in the documents) goes
through :func:`html.escape`; the markup is built from those escaped pieces only.

Layout: one column up to a laptop's width, figures side by side when there is room for two,
tables that scroll sideways inside their own box on a narrow screen instead of widening the page.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from html import escape
from typing import Any

from mavlink.items import Command, Frame
from service.figures import applicable_figures, objective_text

HTML_MEDIA_TYPE = "text/html; charset=utf-8"

#: A path with more nodes than this shows its ends in tables, the rest on demand.
NODES_SHOWN = 12
#: Tables with more rows than this scroll inside a box of limited height.
TALL_TABLE_ROWS = 25

#: What each figure shows, for its caption and its ``alt`` text.
FIGURE_CAPTIONS = {
    "grid": "The grid with its edge weights and the chosen path (the paper's Figures 2-5); "
            "tied paths and Pareto alternatives in their own styles.",
    "curve": "The curve through the chosen path inside its control polygon and convex hull, "
             "with the waypoints sampled along it (the paper's Figures 1, 3 and 6).",
    "curvature": "The curvature profile against the curve parameter and against arc length, "
                 "one line per tied path, sign changes marked (the paper's Figure 7).",
    "pareto": "The Pareto front: every non-dominated path's totals, the chosen one labelled.",
}
FIGURE_TITLES = {"grid": "Grid and path", "curve": "Curve", "curvature": "Curvature profile",
                 "pareto": "Pareto front"}

#: The tie-break's deciding criterion (``tie_break.decided_by``) in words.
TIE_BREAK_REASONS = {
    "sign_changes": "the number of sign changes",
    "curvature_range": "the curvature range (max − min)",
    "max_abs": "the largest |κ|",
    "index": "listing order (the curves' figures are alike)",
    "single candidate": "being the only candidate listed",
}

MISSION_FILES = (
    ("waypoints", "QGC WPL 110 (.waypoints)"),
    ("plan", "QGroundControl (.plan)"),
    ("geojson", "GeoJSON (.geojson)"),
)

_STYLE = """
:root { color-scheme: light; --fg: #1d1d1f; --muted: #5b6068; --line: #d9dce1;
  --panel: #f5f6f8; --chosen: #fdecea; --link: #0b57d0; }
* { box-sizing: border-box; }
html { -webkit-text-size-adjust: 100%; text-size-adjust: 100%; }
body { margin: 0; color: var(--fg); background: #fff;
  font: 16px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial,
  sans-serif; }
header, main, footer { max-width: 80rem; margin: 0 auto; padding: 0 1rem; }
header { padding-top: 1.25rem; }
footer { color: var(--muted); font-size: .85rem; padding-bottom: 2rem; }
h1 { font-size: 1.55rem; line-height: 1.25; margin: 0 0 .25rem; overflow-wrap: anywhere; }
h3 { font-size: 1.05rem; margin: 1.25rem 0 .4rem; }
h2 { font-size: 1.2rem; margin: 2rem 0 .6rem; padding-bottom: .25rem;
  border-bottom: 1px solid var(--line); }
p { margin: .4rem 0; }
a { color: var(--link); }
.muted { color: var(--muted); }
nav ul { list-style: none; margin: .75rem 0 0; padding: 0; display: flex; flex-wrap: wrap;
  gap: .35rem 1.1rem; }
.facts { display: grid; grid-template-columns: repeat(auto-fill, minmax(9.5rem, 1fr));
  gap: .5rem; margin: 1rem 0 0; }
.facts div { background: var(--panel); border-radius: .5rem; padding: .45rem .75rem; }
.facts dt { font-size: .8rem; color: var(--muted); }
.facts dd { margin: 0; font-weight: 600; font-variant-numeric: tabular-nums;
  overflow-wrap: anywhere; }
.figures { display: grid; gap: 1.25rem;
  grid-template-columns: repeat(auto-fit, minmax(min(100%, 34rem), 1fr)); }
figure { margin: 0; border: 1px solid var(--line); border-radius: .5rem; padding: .5rem;
  background: #fff; min-width: 0; }
figure h3 { font-size: 1rem; margin: .1rem .25rem .4rem; }
figure img { display: block; width: 100%; height: auto; }
figcaption { font-size: .9rem; color: var(--muted); padding: .4rem .25rem 0; }
.table-wrap { overflow-x: auto; border: 1px solid var(--line); border-radius: .5rem;
  max-width: 100%; }
.table-wrap.tall { max-height: 30rem; overflow-y: auto; }
table { border-collapse: collapse; width: 100%; font-size: .92rem;
  font-variant-numeric: tabular-nums; }
caption { text-align: left; padding: .4rem .6rem; color: var(--muted); font-size: .85rem; }
th, td { padding: .35rem .65rem; text-align: left; border-bottom: 1px solid var(--line);
  white-space: nowrap; vertical-align: top; }
thead th { position: sticky; top: 0; background: var(--panel); z-index: 1;
  white-space: normal; min-width: 4.5rem; }
.num { text-align: right; }
td.nodes { white-space: normal; min-width: 12rem; overflow-wrap: anywhere; }
tr.chosen td { background: var(--chosen); font-weight: 600; }
details summary { cursor: pointer; color: var(--link); }
code { font-family: ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; font-size: .9em; }
@media (max-width: 40rem) {
  body { font-size: 15px; }
  h1 { font-size: 1.3rem; }
  header, main, footer { padding: 0 .65rem; }
  header { padding-top: .9rem; }
}
"""


# --------------------------------------------------------------------------- formatting


def _e(value: object) -> str:
    return escape(str(value), quote=True)


def number(value: object, digits: int = 4) -> str:
    """A number as a person reads it: integers whole, others to ``digits`` significant
    figures, infinity as ``∞``, a missing value as ``—``."""
    if value is None:
        return "—"
    if isinstance(value, bool) or not isinstance(value, int | float):
        return _e(value)
    if isinstance(value, float):
        if math.isinf(value):
            return "∞" if value > 0 else "−∞"
        if math.isnan(value):
            return "—"
        if value.is_integer() and abs(value) < 1e15:
            return str(int(value))
    return f"{value:.{digits}g}" if isinstance(value, float) else str(value)


def fixed(value: object, decimals: int = 2) -> str:
    """Metres and the like at a fixed number of decimals (``—`` when missing)."""
    if value is None or not isinstance(value, int | float) or isinstance(value, bool):
        return "—"
    return f"{value:.{decimals}f}"


def timestamp(value: object) -> str:
    """An ISO 8601 time as a person reads it: ``2026-01-02 03:04:05 UTC``."""
    try:
        moment = datetime.fromisoformat(str(value))
    except ValueError:
        return _e(value)
    if moment.tzinfo is not None:
        moment = moment.astimezone(UTC)
    return moment.strftime("%Y-%m-%d %H:%M:%S") + (" UTC" if moment.tzinfo else "")


def objective_value(objective: object, costs: Mapping[str, float]) -> float | None:
    """The scalar the solver minimised (the request's ``objective``) for a path with ``costs``;
    ``None`` for a Pareto plan, which minimises no scalar."""
    if isinstance(objective, Mapping):
        weights = objective.get("weighted", objective)
        return math.fsum(w * costs.get(name, 0.0) for name, w in weights.items())
    if objective == "combined":
        return math.fsum(costs.values())
    if isinstance(objective, str) and objective in costs:
        return costs[objective]
    return None


def _nodes_cell(nodes: Sequence[int]) -> str:
    """The nodes of a path; a long one shows its ends and the whole list on demand."""
    text = " → ".join(str(int(n)) for n in nodes)
    if len(nodes) <= NODES_SHOWN:
        return text
    ends = (" → ".join(str(int(n)) for n in nodes[:5]) + " → … → "
            + " → ".join(str(int(n)) for n in nodes[-3:]))
    return (f"{ends}<details><summary>all {len(nodes)} nodes</summary>{text}</details>")


def _table(columns: Sequence[tuple[str, str]], rows: Sequence[tuple[str, Sequence[str]]],
           *, label: str) -> str:
    """A table in a box that scrolls sideways (and down, when tall) on its own.

    ``columns``: ``(escaped heading, css class)`` with class ``num`` (right-aligned),
    ``nodes`` (may wrap) or ``""``; ``rows``: ``(row css class, escaped cells)``.
    """
    head = "".join(f'<th scope="col" class="{css}">{text}</th>' for text, css in columns)
    body = []
    for row_css, cells in rows:
        tds = "".join(f'<td class="{css}">{cell}</td>'
                      for cell, (_, css) in zip(cells, columns, strict=True))
        body.append(f'<tr class="{row_css}">{tds}</tr>')
    tall = " tall" if len(rows) > TALL_TABLE_ROWS else ""
    # A scrolling box is focusable and named, so a keyboard user can scroll it too.
    return (f'<div class="table-wrap{tall}" role="region" aria-label="{_e(label)}" tabindex="0">'
            f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table></div>")


def _facts(items: Sequence[tuple[str, str]]) -> str:
    """A row of labelled values; both already escaped."""
    cells = "".join(f"<div><dt>{label}</dt><dd>{value}</dd></div>" for label, value in items)
    return f'<dl class="facts">{cells}</dl>'


def _document(title: str, body: str) -> str:
    return ("<!doctype html>\n"
            '<html lang="en"><head><meta charset="utf-8">'
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            # An empty icon: the browser would otherwise ask for /favicon.ico and log a 404.
            '<link rel="icon" href="data:,">'
            f"<title>{title}</title><style>{_STYLE}</style></head>"
            f"<body>{body}</body></html>\n")


# --------------------------------------------------------------------------- the plan page


@dataclass(frozen=True)
class PageLinks:
    """Where the plan page's links point. The defaults are relative to ``/plans/{id}/view``."""

    #: Templates, filled with ``str.format``: ``{name}``/``{fmt}`` of a figure, ``{suffix}`` of a
    #: mission file, ``{id}`` of the plan.
    figure: str = "figures/{name}.{fmt}"
    mission_file: str = "mission.{suffix}"
    plan_json: str = "../{id}"
    request_json: str = "request"
    plan_list: str = "../../plans"


def _paths_table(document: Mapping[str, Any], objective: object,
                 paths: Sequence[tuple[str, Mapping[str, Any]]], *, label: str) -> str:
    """One row per ``(role, path)``: nodes, moves, every objective's total, the value of the
    request's ``objective``, and (for tied paths) the curvature summary the tie-break
    compared."""
    objectives = list(document.get("objectives", ()))
    chosen_nodes = list(document["path"]["nodes"])
    has_value = objective_value(objective, document["path"]["costs"]) is not None
    has_curvature = any(path.get("curvature") for _, path in paths)
    columns = [("path", ""), ("nodes", "nodes"), ("moves", "nodes")]
    columns += [(_e(name), "num") for name in objectives]
    if has_value:
        columns.append((f"objective ({_e(objective_text(objective))})", "num"))
    if has_curvature:
        columns += [("sign changes", "num"), ("κ range (1/m)", "num"), ("max |κ| (1/m)", "num")]
    rows = []
    for role, path in paths:
        is_chosen = list(path["nodes"]) == chosen_nodes
        cells = [_e(role) + (" · chosen" if is_chosen and role != "chosen" else ""),
                 _nodes_cell(path["nodes"]), f"<code>{_e(path['moves'])}</code>"]
        cells += [number(path["costs"].get(name)) for name in objectives]
        if has_value:
            cells.append(number(objective_value(objective, path["costs"])))
        if has_curvature:
            curvature = path.get("curvature")
            cells += ([number(curvature["sign_changes"]),
                       number(curvature["max"] - curvature["min"]), number(curvature["max_abs"])]
                      if curvature else ["—", "—", "—"])
        rows.append(("chosen" if is_chosen else "", cells))
    return _table(columns, rows, label=label)


def _paths_section(document: Mapping[str, Any], objective: object) -> str:
    """The chosen path, every tied optimum and every Pareto alternative, with their costs."""
    ties = list(document.get("ties", ()))
    pareto = list(document.get("pareto", ()))
    parts = []
    tie_count = document.get("tie_count", 1)
    if tie_count > 1:
        listed = (f" The first {len(ties)} are listed." if document.get("ties_capped") else "")
        decided = (document.get("tie_break") or {}).get("decided_by")
        why = f" Here it was decided by {_e(TIE_BREAK_REASONS.get(decided, decided))}." if (
            decided) else ""
        parts.append(
            f"<p>{number(tie_count)} paths tie at the optimum.{listed} The chosen one has the "
            "fewest curvature sign changes, then the smallest curvature range, then the "
            f"smallest max |κ| (the paper's section 4.2).{why}</p>")
        # Rank in the tie-break, 1 the chosen path, when the document says.
        order = (document.get("tie_break") or {}).get("order") or []
        rank = {index: place for place, index in enumerate(order, 1)}
        tied = [(f"tie {i}" + (f" (rank {rank[i - 1]})" if i - 1 in rank else ""), tie)
                for i, tie in enumerate(ties, 1)]
        parts.append(_paths_table(document, objective, tied, label="tied paths"))
    else:
        chosen = dict(document["path"])
        chosen.setdefault("curvature", (document.get("curve") or {}).get("curvature"))
        parts.append(_paths_table(document, objective, [("chosen", chosen)], label="chosen path"))
    if pareto:
        parts.append(f"<h3>Pareto front</h3><p>{len(pareto)} Pareto-optimal paths: for each, no "
                     "other path is as good in every objective and better in one.</p>")
        front = [(f"Pareto {i}", path) for i, path in enumerate(pareto, 1)]
        parts.append(_paths_table(document, objective, front, label="Pareto-optimal paths"))
    return f'<section id="paths"><h2>Paths and their costs</h2>{"".join(parts)}</section>'


def _curve_section(document: Mapping[str, Any]) -> str:
    curve = document.get("curve")
    if not curve:
        return ""
    summary = curve.get("curvature") or {}
    waypoints = document.get("waypoints") or []
    spacing = (waypoints[1]["s_m"] - waypoints[0]["s_m"]) if len(waypoints) > 1 else None
    kind = "Bézier (every path node a control point)" if curve["kind"] == "bezier" else (
        "piecewise (rounded corners)")
    facts = [
        ("kind", _e(kind)),
        ("length", f"{fixed(curve.get('length_m'))} m"),
        ("max deviation from the path", f"{fixed(curve.get('max_deviation_m'))} m"),
        ("control points", number(len(curve.get("control_points", ()))))
        if curve["kind"] == "bezier" else
        ("cubic segments", number(len(curve.get("control_points", ())))),
        ("max κ", f"{number(summary.get('max'))} 1/m"),
        ("min κ", f"{number(summary.get('min'))} 1/m"),
        ("max |κ|", f"{number(summary.get('max_abs'))} 1/m"),
        ("sign changes", number(summary.get("sign_changes"))),
        ("min turn radius", "∞ (straight)" if summary.get("min_radius_m") is None
         else f"{fixed(summary.get('min_radius_m'))} m"),
        ("bending energy ∫κ² ds", f"{number(summary.get('bending_energy'))} 1/m"),
        ("waypoints", number(len(waypoints))),
        ("waypoint spacing", f"{fixed(spacing, 3)} m" if spacing is not None else "—"),
    ]
    return f'<section id="curve"><h2>Curve and curvature</h2>{_facts(facts)}</section>'


def _waypoints_section(document: Mapping[str, Any]) -> str:
    waypoints = document.get("waypoints") or []
    if not waypoints:
        return ""
    has_up = any("up_m" in w for w in waypoints)
    headers = [("seq", "num"), ("east (m)", "num"), ("north (m)", "num")]
    headers += [("up (m)", "num")] if has_up else []
    headers += [("arc length s (m)", "num"), ("κ (1/m)", "num")]
    rows = []
    for w in waypoints:
        cells = [number(w["seq"]), fixed(w["east_m"]), fixed(w["north_m"])]
        cells += [fixed(w.get("up_m"))] if has_up else []
        cells += [fixed(w["s_m"], 3), number(w.get("kappa"))]
        rows.append(("", cells))
    return (f'<section id="waypoints"><h2>Waypoints</h2><p>{len(waypoints)} waypoints at equal '
            "arc length along the curve, metres east and north of node 1.</p>"
            f"{_table(headers, rows, label='waypoints')}</section>")


def _enum_name(enum: type[Command] | type[Frame], value: object) -> str:
    try:
        return f"{enum(value).name} ({value})"
    except ValueError:
        return _e(value)


def _mission_section(document: Mapping[str, Any], links: PageLinks) -> str:
    mission = document.get("mission")
    if not mission or not mission.get("items"):
        return ('<section id="mission"><h2>Mission</h2><p>No mission: the request gave no '
                "<code>origin</code> to place node 1 on the map.</p></section>")
    hrefs = ((_e(links.mission_file.format(suffix=s)), label) for s, label in MISSION_FILES)
    files = "".join(f'<li><a href="{href}" download>{_e(label)}</a></li>' for href, label in hrefs)
    headers = [("seq", "num"), ("command", ""), ("frame", ""), ("param1", "num"),
               ("param2", "num"), ("param3", "num"), ("param4", "num"), ("lat (°)", "num"),
               ("lon (°)", "num"), ("alt (m)", "num")]
    rows = []
    for item in mission["items"]:
        positional = item.get("x", 0) != 0 or item.get("y", 0) != 0
        cells = [number(item["seq"]), _enum_name(Command, item["command"]),
                 _enum_name(Frame, item["frame"])]
        cells += [number(item.get(f"param{i}")) for i in range(1, 5)]
        cells += ([f"{item['lat']:.7f}", f"{item['lon']:.7f}"] if positional else ["—", "—"])
        cells.append(number(item.get("z")))
        rows.append(("", cells))
    facts = []
    if mission.get("home"):
        home = mission["home"]
        facts = [("home", f"{home['lat']:.7f}, {home['lon']:.7f}"),
                 ("home altitude", f"{fixed(home['alt_m'])} m AMSL")]
    facts += [("flavour", _e(mission.get("flavour", "—"))), ("items", number(len(rows))),
              ("speed", f"{number(mission['speed_mps'])} m/s" if mission.get("speed_mps")
               else "vehicle default")]
    return (f'<section id="mission"><h2>Mission</h2>{_facts(facts)}'
            f'<p>Download: </p><nav aria-label="mission files"><ul>{files}</ul></nav>'
            f"{_table(headers, rows, label='mission items')}</section>")


def _figures_section(document: Mapping[str, Any], links: PageLinks) -> str:
    cards = []
    for name in applicable_figures(document):
        svg, png = (_e(links.figure.format(name=name, fmt=fmt)) for fmt in ("svg", "png"))
        cards.append(
            f'<figure id="figure-{name}"><h3>{FIGURE_TITLES[name]}</h3>'
            f'<a href="{svg}"><img src="{svg}" alt="{_e(FIGURE_CAPTIONS[name])}" '
            f'decoding="async"></a>'
            f"<figcaption>{_e(FIGURE_CAPTIONS[name])} "
            f'<a href="{svg}">SVG</a> · <a href="{png}" download>PNG</a></figcaption></figure>')
    return (f'<section id="figures"><h2>Figures</h2><div class="figures">{"".join(cards)}</div>'
            "</section>")


def plan_page(document: Mapping[str, Any], request: Mapping[str, Any],
              links: PageLinks = PageLinks()) -> str:
    """The HTML page of one stored plan: what was asked, the figures, every path's costs, the
    curve's curvature, the waypoints and the mission with its files.

    ``document`` is the stored plan (with ``id`` and ``created_at``), ``request`` the request
    it was planned from (as the store keeps it, every default filled in).
    """
    plan_id = str(document.get("id", ""))
    objective = request.get("objective", document.get("objective"))
    grid = request["grid"]
    chosen = document["path"]
    objectives = list(document.get("objectives", ()))
    costs = ", ".join(f"{_e(name)} {number(chosen['costs'].get(name))}" for name in objectives)
    blocked = len(request.get("blocked") or ())
    facts = [
        ("grid", f"{grid['rows']} × {grid['cols']} nodes, {number(grid['cell_size_m'])} m cells"),
        ("start → goal", f"{number(chosen['nodes'][0])} → {number(chosen['nodes'][-1])}"),
        ("moves", _e(request.get("moves", "NW"))),
        ("objective", _e(objective_text(objective))),
        ("method", _e(document.get("method"))),
        ("chosen path", f"{len(chosen['nodes'])} nodes"),
        ("its costs", costs),
        ("tied optima", number(document.get("tie_count", 1))),
    ]
    if blocked:
        facts.append(("blocked nodes", number(blocked)))
    nav = "".join(f'<li><a href="{_e(href)}">{text}</a></li>' for href, text in (
        (links.plan_list, "All plans"),
        (links.plan_json.format(id=plan_id), "Plan (JSON)"),
        (links.request_json, "Request (JSON)"),
    ))
    header = (f"<header><h1>Plan <code>{_e(plan_id)}</code></h1>"
              f'<p class="muted">Created {timestamp(document.get("created_at", "—"))}</p>'
              f'<nav aria-label="plan"><ul>{nav}</ul></nav>{_facts(facts)}</header>')
    main = "".join((
        _figures_section(document, links),
        _paths_section(document, objective),
        _curve_section(document),
        _waypoints_section(document),
        _mission_section(document, links),
    ))
    timings = document.get("timings_ms") or {}
    planned = ", ".join(f"{_e(stage)} {number(ms, 3)} ms" for stage, ms in timings.items())
    footer = f"<footer><p>curveplan · planned in {planned or '—'}</p></footer>"
    return _document(f"Plan {_e(plan_id)} · curveplan", f"{header}<main>{main}</main>{footer}")


# --------------------------------------------------------------------------- the plan list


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
    headers = [("created", ""), ("plan", ""), ("grid", ""), ("objective", ""),
               ("method", "")]
    headers += [(_e(name), "num") for name in objective_names]
    headers += [("path nodes", "num"), ("tied optima", "num")]
    rows = []
    for item in items:
        plan_id = str(item["id"])
        grid = item.get("grid", {})
        cells = [timestamp(item.get("created_at", "—")),
                 f'<a href="{_e(view_href.format(id=plan_id))}"><code>{_e(plan_id)}</code></a>',
                 f"{number(grid.get('rows'))} × {number(grid.get('cols'))}",
                 _e(objective_text(item.get("objective"))), _e(item.get("method", "—"))]
        cells += [number(item.get("costs", {}).get(name)) for name in objective_names]
        cells += [number(item.get("path_nodes")), number(item.get("tie_count"))]
        rows.append(("", cells))
    pages = []
    if first_href is not None:
        pages.append(f'<li><a href="{_e(first_href)}">Newest plans</a></li>')
    if next_href is not None:
        pages.append(f'<li><a href="{_e(next_href)}" rel="next">Older plans</a></li>')
    nav = f'<nav aria-label="pages"><ul>{"".join(pages)}</ul></nav>' if pages else ""
    listing = (_table(headers, rows, label="stored plans") if rows else
               "<p>No plans yet: <code>POST /plan</code> a request, or run "
               "<code>curveplan demo</code>.</p>")
    body = (f"<header><h1>Plans</h1><p class=\"muted\">{number(total)} stored, newest first."
            "</p></header>"
            f"<main>{listing}{nav}</main><footer><p>curveplan</p></footer>")
    return _document("Plans · curveplan", body)


def prefers_html(accept: str | None) -> bool:
    """Whether a client's ``Accept`` header asks for HTML before JSON (a browser does).

    A browser sends ``text/html,...,*/*;q=0.8``: HTML is named, at a quality above JSON's
    (which only the wildcard gives). ``curl`` and HTTP libraries send ``*/*`` or nothing and
    get JSON, as does anyone who names ``application/json`` first.
    """
    if not accept:
        return False
    quality: dict[str, float] = {}
    for part in accept.split(","):
        media, *params = (piece.strip() for piece in part.split(";"))
        q = 1.0
        for param in params:
            key, _, value = param.partition("=")
            if key.strip().lower() == "q":
                try:
                    q = float(value)
                except ValueError:
                    q = 0.0
        quality[media.lower()] = max(q, quality.get(media.lower(), 0.0))
    html = max(quality.get("text/html", 0.0), quality.get("application/xhtml+xml", 0.0))
    json = quality.get("application/json", quality.get("application/*", quality.get("*/*", 0.0)))
    return html > 0.0 and html >= json
