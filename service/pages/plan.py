"""The plan page (``GET /plans/{id}/view``): what was asked, the figures, every path's costs,
the curve's curvature, the zones and the vehicle, the waypoints and the mission with its
files."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from mavlink.mission.items import Command, Frame
from service.figures import applicable_figures
from service.objectives import AnyObjective, objective_text, objective_value
from service.pages.shapes import Cell, Code, Column, Link, Nodes, Row, Table
from service.pages.templates import render
from service.pages.text import fixed, number, timestamp
from service.pages.zones import on_the_map, summary_facts, zones_section
from service.pipeline import MISSION_FILES

#: What each figure shows, for its caption and its ``alt`` text.
FIGURE_CAPTIONS = {
    "grid": "The grid with its edge weights and the chosen path (the paper's Figures 2-5); "
            "tied paths and Pareto alternatives in their own styles.",
    "curve": "The curve through the chosen path inside its control polygon and convex hull, "
             "with the waypoints sampled along it (the paper's Figures 1, 3 and 6).",
    "curvature": "The curvature profile against the curve parameter and against arc length, "
                 "one line per tied path, sign changes marked (the paper's Figure 7).",
    "lattice3d": "The voxel lattice in perspective, metres east and north of node 1 and "
                 "altitude above home: its blocked voxels and terrain, the chosen path's nodes "
                 "and the flown curve, start and goal marked.",
    "altitude": "The flown curve's altitude above home along its arc length over the layers "
                "and the terrain beneath it, with the waypoints; below, its climb angle and "
                "the vehicle's climb and descent limits.",
    "pareto": "The Pareto front: every non-dominated path's totals, the chosen one labelled.",
}
#: Added to the captions of a 3-D plan's map figures: they show its lattice seen from above.
SPACE_MAP_CAPTIONS = {
    "grid": " Here the lattice seen from above: each column of voxels one square, coloured by "
            "the mean cost of the edges leaving its voxels and shaded by the share of them "
            "blocked, the paths' east/north projections over it.",
    "curve": " Here seen from above: the curve's east/north projection.",
}
#: Added to the captions of the map figures of a plan with zones or rally points.
MAP_CAPTION_ZONES = (" Over them, the zones (exclusion hatched red, inclusion outlined, cost "
                     "shaded by factor), the margin dashed, and the rally points.")
MAP_FIGURES = ("grid", "curve")
FIGURE_TITLES = {"grid": "Grid and path", "curve": "Curve", "lattice3d": "Lattice in 3-D",
                 "altitude": "Altitude profile", "curvature": "Curvature profile",
                 "pareto": "Pareto front"}

#: The tie-break's deciding criterion (``tie_break.decided_by``) in words.
TIE_BREAK_REASONS = {
    "sign_changes": "the number of sign changes",
    "curvature_range": "the curvature range (max − min)",
    "max_abs": "the largest |κ|",
    "bending_energy": "the bending energy ∫κ² ds",
    "torsion_squared": "the integral of torsion squared ∫τ² ds",
    "index": "listing order (the curves' figures are alike)",
    "single candidate": "being the only candidate listed",
}

#: How the page names each mission file of :data:`service.pipeline.MISSION_FILES`.
MISSION_FILE_LABELS = {
    "waypoints": "QGC WPL 110 (.waypoints)",
    "plan": "QGroundControl (.plan)",
    "geojson": "GeoJSON (.geojson)",
}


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


def _paths_table(document: Mapping[str, Any], objective: AnyObjective,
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


def _paths(document: Mapping[str, Any], objective: AnyObjective) -> dict[str, Any]:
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
        "mission_files": [Link(links.mission_file.format(suffix=suffix),
                               MISSION_FILE_LABELS[suffix], download=True)
                          for suffix in MISSION_FILES],
    }


def _figures(document: Mapping[str, Any], links: PageLinks,
             zoned: bool) -> list[dict[str, str]]:
    """Each applicable figure's title, caption and links; ``zoned``: the map figures also
    draw zones or rally points, and their captions say so. A 3-D plan's maps are seen from
    above."""
    space = SPACE_MAP_CAPTIONS if document.get("space") else {}
    return [{"name": name, "title": FIGURE_TITLES[name],
             "caption": FIGURE_CAPTIONS[name] + space.get(name, "") + (
                 MAP_CAPTION_ZONES if zoned and name in MAP_FIGURES else ""),
             "svg": links.figure.format(name=name, fmt="svg"),
             "png": links.figure.format(name=name, fmt="png")}
            for name in applicable_figures(document)]


def plan_page(document: Mapping[str, Any], request: Mapping[str, Any],
              links: PageLinks = PageLinks()) -> str:
    """The HTML page of one stored plan: what was asked, the figures, every path's costs, the
    curve's curvature, the zones and the vehicle, the waypoints and the mission with its files.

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
    space = document.get("space")
    cells = f"{number(grid['cell_size_m'])} m cells"
    size = (("grid", f"{grid['rows']} × {grid['cols']} nodes, {cells}") if not space else
            ("lattice", f"{space['layers']} × {grid['rows']} × {grid['cols']} voxels, {cells}, "
                        f"{number(space['layer_height_m'])} m layers from "
                        f"{number(space['base_alt_m'])} m above home"))
    facts = [
        size,
        ("start → goal", f"{number(chosen['nodes'][0])} → {number(chosen['nodes'][-1])}"),
        ("moves", str(request.get("moves", "NW"))),
        ("objective", objective_text(objective)),
        ("method", str(document.get("method"))),
        ("chosen path", f"{len(chosen['nodes'])} nodes"),
        ("its costs", costs),
        ("tied optima", number(document.get("tie_count", 1))),
    ]
    if space:
        facts.append(("blocked voxels", number(space["blocked_voxels"]) + (
            f", those below the terrain + {number(space['terrain_clearance_m'])} m among them"
            if grid.get("terrain_m") is not None else "")))
    elif blocked:
        facts.append(("blocked nodes", number(blocked)))
    facts += summary_facts(document)
    timings = document.get("timings_ms") or {}
    return render(
        "plan.html",
        plan_id=plan_id,
        created=timestamp(document.get("created_at", "—")),
        header_links=[Link(links.plan_list, "All plans"),
                      Link(links.plan_json.format(id=plan_id), "Plan (JSON)"),
                      Link(links.request_json, "Request (JSON)")],
        header_facts=facts,
        figures=_figures(document, links, zoned=on_the_map(request)),
        **_paths(document, objective),
        curve_facts=_curve_facts(document),
        zones=zones_section(document, request),
        waypoints_table=_waypoints_table(document),
        **_mission(document, links),
        timings=", ".join(f"{stage} {number(ms, 3)} ms" for stage, ms in timings.items()),
    )
