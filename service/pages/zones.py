"""What the plan page says of the zones, the rally points and the vehicle: the clearance, the
fallback and the turn check for its summary, and the section that lists them.

The request says what was asked (each zone's kind, shape and factor, the rally points, the
fence's return point), the plan document what came of it (its ``"zones"``: what they closed,
the flown curve's clearance and violations, the curves tried; on a 3-D plan the zones with
altitude bounds left out of the fence, ``not_in_fence``, and those the curve cuts into in 3-D,
``banded_violations``; its ``"vehicle"``: the turns tighter than the vehicle flies). A plan with
none of them shows nothing of them.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from service.pages.shapes import Column, Row, Table
from service.pages.text import fixed, number

#: How a zone's kind reads in the zones table.
ZONE_KINDS = {
    "exclusion": "exclusion (never entered)",
    "inclusion": "inclusion (never left)",
    "cost": "cost (dearer inside)",
}


def _plural(count: int, one: str, many: str | None = None) -> str:
    return f"{number(count)} {one if count == 1 else many or one + 's'}"


def _metres(value: object) -> str:
    return f"{fixed(value)} m"


def _turns(vehicle: Mapping[str, Any]) -> str:
    limit = _metres(vehicle.get("min_turn_radius_m"))
    if vehicle.get("ok"):
        tightest = vehicle.get("curve_min_radius_m")
        return f"ok: tightest {'∞ (straight)' if tightest is None else _metres(tightest)} ≥ {limit}"
    tighter = vehicle.get("tighter") or []
    return f"too tight in {_plural(len(tighter), 'stretch', 'stretches')} (< {limit})"


def _count(items: Sequence[object] | None) -> str:
    return number(len(items)) if items else "none"


def _fallback(zones: Mapping[str, Any]) -> str | None:
    """Which curve was flown when the first one asked for came too near a zone, else None."""
    attempts = zones.get("attempts") or []
    if len(attempts) < 2:
        return None
    flown, tried = attempts[-1], attempts[:-1]
    near = sorted({str(zone) for attempt in tried for zone in attempt.get("violated") or ()})
    kind = str(zones.get("fallback") or flown.get("kind"))
    return (f"tie {number(flown.get('tie', 0) + 1)} as a {kind} curve, after "
            f"{_plural(len(tried), 'curve')} came too near {', '.join(near) or 'a zone'}")


def summary_facts(document: Mapping[str, Any]) -> list[tuple[str, str]]:
    """The page summary's facts of the zones and the vehicle: the flown curve's clearance and
    its violations, the fallback when one was taken, the turn check."""
    facts = []
    zones = document.get("zones")
    if zones and zones.get("clearance_m") is not None:
        margin = zones.get("margin_m") or 0
        facts.append(("clearance", _metres(zones["clearance_m"])
                      + (f" (margin {number(margin)} m)" if margin else "")))
        facts.append(("zone violations", _count(zones.get("violations"))))
    if zones and zones.get("not_in_fence"):
        facts.append(("violations in 3-D", _count(zones.get("banded_violations"))))
    fallback = _fallback(zones) if zones else None
    if fallback:
        facts.append(("fallback", fallback))
    vehicle = document.get("vehicle")
    if vehicle:
        facts.append(("vehicle's turns", _turns(vehicle)))
    return facts


def _shape(spec: Mapping[str, Any]) -> str:
    """A zone's shape as the request gave it."""
    if spec.get("polygon"):
        return f"polygon of {number(len(spec['polygon']))} vertices (lat, lon)"
    if spec.get("polygon_m"):
        return f"polygon of {number(len(spec['polygon_m']))} vertices (m)"
    if spec.get("circle"):
        lat, lon = spec["circle"]["center"]
        return (f"circle of radius {_metres(spec['circle']['radius_m'])} around {lat:.7f}, "
                f"{lon:.7f}")
    if spec.get("circle_m"):
        east, north = spec["circle_m"]["center"]
        return (f"circle of radius {_metres(spec['circle_m']['radius_m'])} around {fixed(east)} m "
                f"east, {fixed(north)} m north")
    return "—"


def _altitudes(spec: Mapping[str, Any]) -> str:
    """A zone's altitude bounds as the request gave them (metres above home)."""
    floor, ceiling = spec.get("floor_m"), spec.get("ceiling_m")
    if floor is None and ceiling is None:
        return "every altitude"
    if ceiling is None:
        return f"above {number(floor)}"
    return f"below {number(ceiling)}" if floor is None else \
        f"{number(floor)} to {number(ceiling)}"


def _zones_table(specs: Sequence[Mapping[str, Any]]) -> Table | None:
    """The zones as asked; with an altitudes column when one of them has altitude bounds."""
    if not specs:
        return None
    banded = any(spec.get("floor_m") is not None or spec.get("ceiling_m") is not None
                 for spec in specs)
    columns = [Column("zone"), Column("kind"), Column("shape"), Column("factor")]
    columns += [Column("altitudes (m above home)")] if banded else []
    rows = [Row([f"zones[{index}]", ZONE_KINDS.get(spec.get("kind"), str(spec.get("kind"))),
                 _shape(spec),
                 ", ".join(f"{name} ×{number(value)}"
                           for name, value in (spec.get("factor") or {}).items()) or "—",
                 *([_altitudes(spec)] if banded else [])])
            for index, spec in enumerate(specs)]
    return Table("zones", columns, rows)


def _violations_table(zones: Mapping[str, Any] | None, key: str = "violations",
                      label: str = "zone violations") -> Table | None:
    """The document's ``zones[key]`` (each a violation's zone, kind, clearance and arc length)
    as the table ``label``; None without any."""
    violations = (zones or {}).get(key) or []
    if not violations:
        return None
    columns = [Column("zone"), Column("kind"), Column("clearance (m)", "num"),
               Column("at arc length (m)", "num")]
    rows = [Row([str(v.get("zone")), str(v.get("kind")), fixed(v.get("clearance_m")),
                 fixed(v.get("at_m"))]) for v in violations]
    return Table(label, columns, rows)


def _attempts_table(zones: Mapping[str, Any] | None) -> Table | None:
    attempts = (zones or {}).get("attempts") or []
    if len(attempts) < 2:
        return None
    columns = [Column("try", "num"), Column("path"), Column("curve"), Column("came too near")]
    rows = [Row([number(place), f"tie {number(attempt.get('tie', 0) + 1)}",
                 str(attempt.get("kind")),
                 ", ".join(map(str, attempt.get("violated") or ())) or "— (flown)"],
                "chosen" if place == len(attempts) else "")
            for place, attempt in enumerate(attempts, 1)]
    return Table("curves tried", columns, rows)


def _rally_table(rally: Sequence[Sequence[float]]) -> Table | None:
    if not rally:
        return None
    columns = [Column("rally point", "num"), Column("lat (°)", "num"), Column("lon (°)", "num"),
               Column("alt (m above home)", "num")]
    rows = [Row([number(index), f"{lat:.7f}", f"{lon:.7f}", number(alt)])
            for index, (lat, lon, alt) in enumerate(rally, 1)]
    return Table("rally points", columns, rows)


def _tighter_table(vehicle: Mapping[str, Any] | None) -> Table | None:
    tighter = (vehicle or {}).get("tighter") or []
    if not tighter:
        return None
    columns = [Column("from s (m)", "num"), Column("to s (m)", "num"),
               Column("min radius (m)", "num")]
    rows = [Row([fixed(stretch.get("from_m")), fixed(stretch.get("to_m")),
                 fixed(stretch.get("min_radius_m"))]) for stretch in tighter]
    return Table("turns tighter than the vehicle's", columns, rows)


def zones_section(document: Mapping[str, Any],
                  request: Mapping[str, Any]) -> dict[str, Any] | None:
    """The page's section on the zones, the rally points and the vehicle: what was asked and
    what came of it (its facts, and its tables under their headings, those that have rows);
    None when the request gave none of them."""
    zones = document.get("zones")
    vehicle = document.get("vehicle")
    rally = request.get("rally") or []
    return_point = (request.get("fence") or {}).get("return_point")
    if not (zones or vehicle or rally or return_point):
        return None
    facts = []
    if zones:
        facts += [("margin", _metres(zones.get("margin_m"))),
                  ("closed by the zones", f"{_plural(zones.get('closed_nodes', 0), 'node')}, "
                                          f"{_plural(zones.get('closed_edges', 0), 'edge')}")]
        if zones.get("not_in_fence"):
            facts.append(("not in the fence", ", ".join(map(str, zones["not_in_fence"]))
                          + " (altitude bounds, which a MAVLink fence has not: planned around "
                          "in 3-D)"))
    if return_point:
        lat, lon, alt = return_point
        facts.append(("fence return point", f"{lat:.7f}, {lon:.7f}, {number(alt)} m above home"))
    if vehicle:
        facts.append(("vehicle's min turn radius", _metres(vehicle.get("min_turn_radius_m"))))
    tables = [("Zones", _zones_table(request.get("zones") or [])),
              ("Where the flown curve comes too near a zone", _violations_table(zones)),
              ("Where the flown curve comes too near a zone with altitude bounds, in 3-D",
               _violations_table(zones, "banded_violations", "violations in 3-D")),
              ("Curves tried, the flown one last", _attempts_table(zones)),
              ("Rally points", _rally_table(rally)),
              ("Where the curve turns tighter than the vehicle can",
               _tighter_table(vehicle))]
    return {"facts": facts, "tables": [(heading, t) for heading, t in tables if t is not None]}


def on_the_map(request: Mapping[str, Any]) -> bool:
    """Whether the map figures draw anything of the request's zones, rally points or fence."""
    return bool(request.get("zones") or request.get("rally")
                or (request.get("fence") or {}).get("return_point"))
