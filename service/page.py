"""The plan page and the plan list: self-contained HTML a person reads in a browser.

The markup is in Jinja2 templates (``service/templates/``: ``base.html`` the frame,
``macros.html`` the tables, facts and link lists, ``plan.html`` and ``plans.html`` the two
pages); this module turns a plan document into what they show, as plain text. The templates
autoescape every value, so text from a user (objective names, the plan id, anything in the
documents) is shown as typed and never read as markup; nothing here builds HTML.

Self-contained means the page needs nothing from outside the service: no scripts at all, no
web fonts (the system's own sans-serif), no stylesheet to fetch, not even a favicon request. The
stylesheet is a static file, ``service/static/plan.css``, whose text each page carries in its
``<style>`` element, so a saved page looks as it did; the app serves the same file at
``/static/plan.css`` for anything else that wants it. The figures are ``<img>`` elements
pointing at the figure routes of the same plan, so the HTML stays small and the browser fetches,
decodes and caches each figure on its own. Every link is relative to the page
(``figures/grid.svg`` from ``/plans/{id}/view``), so the page also works behind a proxy that
serves the API under a path prefix.

Layout: one column up to a laptop's width, figures side by side when there is room for two,
tables that scroll sideways inside their own box on a narrow screen instead of widening the page.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from importlib import resources
from typing import Any, ClassVar, Literal

from jinja2 import Environment, PackageLoader, StrictUndefined
from markupsafe import Markup

from mavlink.mission.items import Command, Frame
from service.figures import applicable_figures, objective_text

HTML_MEDIA_TYPE = "text/html; charset=utf-8"
CSS_MEDIA_TYPE = "text/css; charset=utf-8"

#: The stylesheet, in ``service/static/``: inlined into every page, served at ``/static/``.
STYLESHEET = "plan.css"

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


# --------------------------------------------------------------------------- templates

#: Every template is HTML, so every one autoescapes; a name the template does not get is an
#: error, not an empty string. The templates ship inside the package and never change under a
#: running app, so Jinja need not look at their files again (``auto_reload``).
_TEMPLATES = Environment(
    loader=PackageLoader("service", "templates"),
    autoescape=True,
    undefined=StrictUndefined,
    trim_blocks=True,
    lstrip_blocks=True,
    keep_trailing_newline=True,
    auto_reload=False,
)


@functools.cache
def stylesheet() -> str:
    """The text of ``service/static/plan.css``, read once from the installed package."""
    text = resources.files("service").joinpath("static", STYLESHEET).read_text("utf-8")
    # It goes into a <style> element as it is (CSS must not be HTML-escaped): anything that
    # could close the element or fetch something would undo the page's promises.
    for forbidden in ("</", "url(", "@import", "@font-face"):
        if forbidden in text.lower():
            raise ValueError(f"{STYLESHEET} must not contain {forbidden!r}")
    return text


def _render(template: str, **values: Any) -> str:
    """``template`` filled with ``values`` and the stylesheet, the one piece of text it is
    given as markup (it is ours, and checked by :func:`stylesheet`)."""
    return _TEMPLATES.get_template(template).render(stylesheet=Markup(stylesheet()), **values)


# --------------------------------------------------------------------------- formatting


def number(value: object, digits: int = 4) -> str:
    """A number as a person reads it: integers whole, others to ``digits`` significant
    figures, infinity as ``∞``, a missing value as ``—``; anything else as its text.

    >>> [number(v) for v in (61.0, 0.123456, 12, float("inf"), None, "fuel")]
    ['61', '0.1235', '12', '∞', '—', 'fuel']
    """
    if isinstance(value, float):  # most values are: tested first (a page has thousands)
        if value.is_integer():  # never true of infinity or NaN
            return str(int(value)) if abs(value) < 1e15 else f"{value:.{digits}g}"
        if math.isinf(value):
            return "∞" if value > 0 else "−∞"
        if math.isnan(value):
            return "—"
        return f"{value:.{digits}g}"
    return "—" if value is None else str(value)


def fixed(value: object, decimals: int = 2) -> str:
    """Metres and the like at a fixed number of decimals (``—`` when missing)."""
    if value is None or not isinstance(value, int | float) or isinstance(value, bool):
        return "—"
    return f"{value:.{decimals}f}"


def timestamp(value: object) -> str:
    """An ISO 8601 time as a person reads it.

    >>> timestamp("2026-01-02T04:04:05+01:00")
    '2026-01-02 03:04:05 UTC'
    """
    try:
        moment = datetime.fromisoformat(str(value))
    except ValueError:
        return str(value)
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


# --------------------------------------------------------------------------- what the pages show
# Plain text and these few shapes; the templates decide the markup.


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
                 paths: Sequence[tuple[str, Mapping[str, Any]]], *, label: str) -> Table:
    """One row per ``(role, path)``: nodes, moves, every objective's total, the value of the
    request's ``objective``, and (for tied paths) the curvature summary the tie-break
    compared."""
    objectives = list(document.get("objectives", ()))
    chosen_nodes = list(document["path"]["nodes"])
    has_value = objective_value(objective, document["path"]["costs"]) is not None
    has_curvature = any(path.get("curvature") for _, path in paths)
    columns = [Column("path"), Column("nodes", "nodes"), Column("moves", "nodes")]
    columns += [Column(str(name), "num") for name in objectives]
    if has_value:
        columns.append(Column(f"objective ({objective_text(objective)})", "num"))
    if has_curvature:
        columns += [Column("sign changes", "num"), Column("κ range (1/m)", "num"),
                    Column("max |κ| (1/m)", "num")]
    rows = []
    for role, path in paths:
        is_chosen = list(path["nodes"]) == chosen_nodes
        cells: list[Cell] = [role + (" · chosen" if is_chosen and role != "chosen" else ""),
                             Nodes.of(path["nodes"]), Code(str(path["moves"]))]
        cells += [number(path["costs"].get(name)) for name in objectives]
        if has_value:
            cells.append(number(objective_value(objective, path["costs"])))
        if has_curvature:
            curvature = path.get("curvature")
            cells += ([number(curvature["sign_changes"]),
                       number(curvature["max"] - curvature["min"]), number(curvature["max_abs"])]
                      if curvature else ["—", "—", "—"])
        rows.append(Row(cells, "chosen" if is_chosen else ""))
    return Table(label, columns, rows)


def _paths(document: Mapping[str, Any], objective: object) -> dict[str, Any]:
    """The chosen path, every tied optimum and every Pareto alternative, with their costs; and
    for tied optima, how many there are and what decided between them."""
    ties = list(document.get("ties", ()))
    pareto = list(document.get("pareto", ()))
    tie_count = document.get("tie_count", 1)
    shown: dict[str, Any] = {"ties": None, "pareto_table": None}
    if tie_count > 1:
        decided = (document.get("tie_break") or {}).get("decided_by")
        shown["ties"] = {
            "count": number(tie_count),
            "listed": len(ties) if document.get("ties_capped") else None,
            "decided_by": TIE_BREAK_REASONS.get(decided, decided) if decided else None,
        }
        # Rank in the tie-break, 1 the chosen path, when the document says.
        order = (document.get("tie_break") or {}).get("order") or []
        rank = {index: place for place, index in enumerate(order, 1)}
        tied = [(f"tie {i}" + (f" (rank {rank[i - 1]})" if i - 1 in rank else ""), tie)
                for i, tie in enumerate(ties, 1)]
        shown["paths_table"] = _paths_table(document, objective, tied, label="tied paths")
    else:
        chosen = dict(document["path"])
        chosen.setdefault("curvature", (document.get("curve") or {}).get("curvature"))
        shown["paths_table"] = _paths_table(document, objective, [("chosen", chosen)],
                                            label="chosen path")
    if pareto:
        front = [(f"Pareto {i}", path) for i, path in enumerate(pareto, 1)]
        shown["pareto_table"] = _paths_table(document, objective, front,
                                             label="Pareto-optimal paths")
    return shown


def _curve_facts(document: Mapping[str, Any]) -> list[tuple[str, str]]:
    curve = document.get("curve")
    if not curve:
        return []
    summary = curve.get("curvature") or {}
    waypoints = document.get("waypoints") or []
    spacing = (waypoints[1]["s_m"] - waypoints[0]["s_m"]) if len(waypoints) > 1 else None
    bezier = curve["kind"] == "bezier"
    return [
        ("kind", "Bézier (every path node a control point)" if bezier
         else "piecewise (rounded corners)"),
        ("length", f"{fixed(curve.get('length_m'))} m"),
        ("max deviation from the path", f"{fixed(curve.get('max_deviation_m'))} m"),
        ("control points" if bezier else "cubic segments",
         number(len(curve.get("control_points", ())))),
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


def _waypoints_table(document: Mapping[str, Any]) -> Table | None:
    waypoints = document.get("waypoints") or []
    if not waypoints:
        return None
    has_up = any("up_m" in w for w in waypoints)
    columns = [Column("seq", "num"), Column("east (m)", "num"), Column("north (m)", "num")]
    columns += [Column("up (m)", "num")] if has_up else []
    columns += [Column("arc length s (m)", "num"), Column("κ (1/m)", "num")]
    rows = []
    for w in waypoints:
        cells = [number(w["seq"]), fixed(w["east_m"]), fixed(w["north_m"])]
        cells += [fixed(w.get("up_m"))] if has_up else []
        cells += [fixed(w["s_m"], 3), number(w.get("kappa"))]
        rows.append(Row(cells))
    return Table("waypoints", columns, rows)


def _enum_name(enum: type[Command] | type[Frame], value: object) -> str:
    try:
        return f"{enum(value).name} ({value})"
    except ValueError:
        return str(value)


def _mission(document: Mapping[str, Any], links: PageLinks) -> dict[str, Any]:
    """The mission's facts, its files and its items; no table when there is no mission."""
    mission = document.get("mission")
    if not mission or not mission.get("items"):
        return {"mission_table": None}
    columns = [Column("seq", "num"), Column("command"), Column("frame"), Column("param1", "num"),
               Column("param2", "num"), Column("param3", "num"), Column("param4", "num"),
               Column("lat (°)", "num"), Column("lon (°)", "num"), Column("alt (m)", "num")]
    rows = []
    for item in mission["items"]:
        positional = item.get("x", 0) != 0 or item.get("y", 0) != 0
        cells = [number(item["seq"]), _enum_name(Command, item["command"]),
                 _enum_name(Frame, item["frame"])]
        cells += [number(item.get(f"param{i}")) for i in range(1, 5)]
        cells += ([f"{item['lat']:.7f}", f"{item['lon']:.7f}"] if positional else ["—", "—"])
        cells.append(number(item.get("z")))
        rows.append(Row(cells))
    facts = []
    if mission.get("home"):
        home = mission["home"]
        facts = [("home", f"{home['lat']:.7f}, {home['lon']:.7f}"),
                 ("home altitude", f"{fixed(home['alt_m'])} m AMSL")]
    facts += [("flavour", str(mission.get("flavour", "—"))), ("items", number(len(rows))),
              ("speed", f"{number(mission['speed_mps'])} m/s" if mission.get("speed_mps")
               else "vehicle default")]
    return {
        "mission_table": Table("mission items", columns, rows),
        "mission_facts": facts,
        "mission_files": [Link(links.mission_file.format(suffix=suffix), label, download=True)
                          for suffix, label in MISSION_FILES],
    }


def _figures(document: Mapping[str, Any], links: PageLinks) -> list[dict[str, str]]:
    return [{"name": name, "title": FIGURE_TITLES[name], "caption": FIGURE_CAPTIONS[name],
             "svg": links.figure.format(name=name, fmt="svg"),
             "png": links.figure.format(name=name, fmt="png")}
            for name in applicable_figures(document)]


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
    costs = ", ".join(f"{name} {number(chosen['costs'].get(name))}" for name in objectives)
    blocked = len(request.get("blocked") or ())
    facts = [
        ("grid", f"{grid['rows']} × {grid['cols']} nodes, {number(grid['cell_size_m'])} m cells"),
        ("start → goal", f"{number(chosen['nodes'][0])} → {number(chosen['nodes'][-1])}"),
        ("moves", str(request.get("moves", "NW"))),
        ("objective", objective_text(objective)),
        ("method", str(document.get("method"))),
        ("chosen path", f"{len(chosen['nodes'])} nodes"),
        ("its costs", costs),
        ("tied optima", number(document.get("tie_count", 1))),
    ]
    if blocked:
        facts.append(("blocked nodes", number(blocked)))
    timings = document.get("timings_ms") or {}
    return _render(
        "plan.html",
        plan_id=plan_id,
        created=timestamp(document.get("created_at", "—")),
        header_links=[Link(links.plan_list, "All plans"),
                      Link(links.plan_json.format(id=plan_id), "Plan (JSON)"),
                      Link(links.request_json, "Request (JSON)")],
        header_facts=facts,
        figures=_figures(document, links),
        **_paths(document, objective),
        curve_facts=_curve_facts(document),
        waypoints_table=_waypoints_table(document),
        **_mission(document, links),
        timings=", ".join(f"{stage} {number(ms, 3)} ms" for stage, ms in timings.items()),
    )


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
    return _render("plans.html", total=number(total),
                   plans_table=Table("stored plans", columns, rows) if rows else None,
                   pages=pages)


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
