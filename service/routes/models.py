"""What the answers hold, as the OpenAPI document shows it: plans, listings, uploads, missions,
fences and rally points.

The routes answer with the documents the pipeline and the store give them, not re-validated
against these models (``POST /plan`` serves exactly what ``curveplan plan`` prints); the models
say what those documents are, and the suite checks every answer against them (schemathesis'
response conformance). The examples are the paper's 4x4 request as planned, with long lists cut
to their first entries; a test compares them with a real plan of that request.

Examples hold no ``null``: FastAPI drops null values from the OpenAPI document, so a nullable
field whose example would be null is given a default, and its example left out.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field

from service.problems.document import Problem
from service.schemas import OriginSpec


def _example(example: dict) -> ConfigDict:
    return ConfigDict(json_schema_extra={"examples": [example]})


Costs = dict[str, float]
# Passed through as the store spelt it (ISO 8601, UTC), so a listing and a read agree exactly.
CreatedAt = Annotated[
    str,
    Field(description="When the plan was stored (UTC).", json_schema_extra={"format": "date-time"}),
]
Point = list[float]

EXAMPLE_ID = "0b7c8f0e-2f55-4bb4-9d43-6cbd1f4f0c0e"
EXAMPLE_TIME = "2024-05-01T12:00:00Z"

CURVATURE_EXAMPLE = {
    "max": 0.0987603929105,
    "min": 0.0,
    "max_abs": 0.0987603929105,
    "sign_changes": 0,
    "min_radius_m": 10.1255166218914,
    "bending_energy": 0.118790381191509,
}
PATH_EXAMPLE = {
    "nodes": [1, 5, 6, 10, 11, 15, 16],
    "moves": "NWNWNW",
    "costs": {"distance": 22.0, "time": 39.0},
    "curvature": CURVATURE_EXAMPLE,
}
TIE_EXAMPLE = {
    "nodes": [1, 2, 6, 10, 11, 15, 16],
    "moves": "WNNWNW",
    "costs": {"distance": 25.0, "time": 36.0},
    "curvature": {
        "max": 0.0988289790602,
        "min": -0.138935002744,
        "max_abs": 0.138935002744,
        "sign_changes": 1,
        "min_radius_m": 7.19761025120,
        "bending_energy": 0.193105571412,
    },
}
TIE_BREAK_EXAMPLE = {"winner": 0, "order": [0, 1], "decided_by": "sign_changes"}
CURVE_EXAMPLE = {
    "kind": "bezier",
    "control_points": [
        [0.0, 0.0], [0.0, 10.0], [-10.0, 10.0], [-10.0, 20.0], [-20.0, 20.0], [-20.0, 30.0],
        [-30.0, 30.0],
    ],
    "length_m": 44.1616076600657,
    "max_deviation_m": 2.71890186984783,
    "curvature": CURVATURE_EXAMPLE,
    "profile": [[0.0, 0.0833333333333333], [0.00502512562814070, 0.0861672500179330]],
    "points": [[0.0, 0.0], [-0.00373740663302039, 0.297770131055422]],
}
WAYPOINT_EXAMPLE = {
    "seq": 1,
    "east_m": -0.16356707313999,
    "north_m": 1.91060942361549,
    "s_m": 1.92006989826373,
    "kappa": 0.0974513602875205,
}
MISSION_ITEM_EXAMPLE = {
    "seq": 0, "frame": 0, "command": 16, "current": 1, "autocontinue": 1,
    "param1": 0.0, "param2": 0.0, "param3": 0.0, "param4": 0.0,
    "x": 473977420, "y": 85455940, "z": 488.0, "mission_type": 0,
    "lat": 47.397742, "lon": 8.545594,
}  # fmt: skip
MISSION_EXAMPLE = {
    "flavour": "ardupilot",
    "home": {"lat": 47.397742, "lon": 8.545594, "alt_m": 488.0},
    "speed_mps": 5.0,
    "items": [MISSION_ITEM_EXAMPLE],
}
# A circle exclusion zone (`circle_m` around node 7 of the paper's grid) and a return point;
# fences and rally points have no home and set no speed.
FENCE_EXAMPLE = {
    "flavour": "ardupilot",
    "items": [
        {"seq": 0, "frame": 0, "command": 5004, "current": 0, "autocontinue": 1,
         "param1": 4.0, "param2": 0.0, "param3": 0.0, "param4": 0.0,
         "x": 473978769, "y": 85453953, "z": 0.0, "mission_type": 1,
         "lat": 47.3978769, "lon": 8.5453953},
        {"seq": 1, "frame": 3, "command": 5000, "current": 0, "autocontinue": 1,
         "param1": 0.0, "param2": 0.0, "param3": 0.0, "param4": 0.0,
         "x": 473977000, "y": 85456000, "z": 30.0, "mission_type": 1,
         "lat": 47.3977, "lon": 8.5456},
    ],
}  # fmt: skip
RALLY_EXAMPLE = {
    "flavour": "ardupilot",
    "items": [
        {"seq": 0, "frame": 3, "command": 5100, "current": 0, "autocontinue": 1,
         "param1": 0.0, "param2": 0.0, "param3": 0.0, "param4": 0.0,
         "x": 473978500, "y": 85454500, "z": 40.0, "mission_type": 2,
         "lat": 47.39785, "lon": 8.54545},
    ],
}  # fmt: skip
PLAN_EXAMPLE = {
    "id": EXAMPLE_ID,
    "created_at": EXAMPLE_TIME,
    "path": PATH_EXAMPLE,
    "ties": [PATH_EXAMPLE, TIE_EXAMPLE],
    "tie_break": TIE_BREAK_EXAMPLE,
    "tie_count": 2,
    "ties_capped": False,
    "pareto": [],
    "objectives": ["distance", "time"],
    "objective": "combined",
    "method": "permutation",
    "paths_examined": 20,
    "edges_relaxed": 56,
    "curve": CURVE_EXAMPLE,
    "waypoints": [
        {"seq": 0, "east_m": 0.0, "north_m": 0.0, "s_m": 0.0, "kappa": 0.0833333333333333},
        WAYPOINT_EXAMPLE,
    ],
    "waypoint_spacing_m": 1.92006989826373,
    "origin": {"lat": 47.397742, "lon": 8.545594, "alt_m": 488.0},
    "rotation_deg": 0.0,
    "mission": MISSION_EXAMPLE,
    "timings_ms": {"grid": 0.6, "solve": 0.9, "curve": 8.2, "waypoints": 0.3, "mission": 0.7},
}
ZONE_VIOLATION_EXAMPLE = {"zone": "zones[0]", "kind": "exclusion", "clearance_m": 0.0,
                          "at_m": 31.4}
ZONE_ATTEMPT_EXAMPLE = {"tie": 0, "kind": "bezier", "violated": ["zones[0]"]}
ZONES_EXAMPLE = {
    "margin_m": 2.0, "closed_nodes": 3, "closed_edges": 8, "clearance_m": 2.6, "violations": [],
    "fallback": "piecewise",
    "attempts": [ZONE_ATTEMPT_EXAMPLE, {"tie": 0, "kind": "piecewise", "violated": []}],
}
TIGHTER_EXAMPLE = {"from_m": 27.5, "to_m": 32.5, "min_radius_m": 4.7}
VEHICLE_EXAMPLE = {"min_turn_radius_m": 69.3, "curve_min_radius_m": 4.7, "ok": False,
                   "tighter": [TIGHTER_EXAMPLE]}
CLIMB_EXAMPLE = {"max_climb_deg": 30.0, "max_descent_deg": 20.0, "curve_max_climb_deg": 26.6,
                 "curve_max_descent_deg": 14.0, "climb_at_m": 12.5, "descent_at_m": 40.2,
                 "ok": True, "exceeded": []}
SUMMARY_EXAMPLE = {
    "id": EXAMPLE_ID,
    "created_at": EXAMPLE_TIME,
    "grid": {"rows": 4, "cols": 4},
    "objective": "combined",
    "method": "permutation",
    "costs": PATH_EXAMPLE["costs"],
    "path_nodes": len(PATH_EXAMPLE["nodes"]),
    "tie_count": 2,
}
TRANSFER_EXAMPLE = {
    "target": "udpout:127.0.0.1:14550",
    "mission_type": 0,
    "items": 28,
    "retries": 0,
    "duration_s": 0.094,
    "verified": True,
    "acknowledged": True,
}
REPORTS_EXAMPLE = {
    "mission": TRANSFER_EXAMPLE,
    "fence": TRANSFER_EXAMPLE | {"mission_type": 1, "items": 2, "duration_s": 0.012},
    "rally": TRANSFER_EXAMPLE | {"mission_type": 2, "items": 1, "duration_s": 0.008},
}
REPORT_EXAMPLE = TRANSFER_EXAMPLE | {"reports": REPORTS_EXAMPLE}


class CurvatureSummary(BaseModel):
    """How a curve bends: curvature :math:`\\kappa` in 1/m, signed (left turns positive) on the
    plane and on a level 3-D curve, a magnitude on any other; a 3-D curve adds its torsion and
    its climb gradient."""

    model_config = _example(CURVATURE_EXAMPLE)

    max: float = Field(description="Largest curvature.")
    min: float = Field(description="Smallest (most negative) curvature.")
    max_abs: float = Field(description="Largest magnitude.")
    sign_changes: int = Field(description="Times the curve switches between left and right.")
    min_radius_m: float | None = Field(
        default=None, description="Tightest turn radius, 1 / max_abs; null for a straight line."
    )
    bending_energy: float = Field(description="Integral of kappa squared over arc length.")
    max_abs_torsion: float | None = Field(
        default=None, description="3-D: largest |torsion|, 1/m; null where never defined.")
    torsion_squared_integral: float | None = Field(
        default=None, description="3-D: integral of torsion squared over the arc length where "
        "torsion is defined.")
    torsion_undefined_m: float | None = Field(
        default=None, description="3-D: metres of arc where torsion is undefined (the curve is "
        "straight or stops there: r' x r'' vanishes).")
    max_climb_deg: float | None = Field(
        default=None, description="3-D: steepest climb, degrees above the horizontal.")
    max_descent_deg: float | None = Field(
        default=None, description="3-D: steepest descent, degrees below the horizontal.")


class PathDocument(BaseModel):
    """One path from start to goal: its nodes, moves, cost per objective and, for the optimum
    and its ties, how its curve bends (what the tie-break compares)."""

    model_config = _example(PATH_EXAMPLE)

    nodes: list[int] = Field(description="Node ids from start to goal (the paper's numbering).")
    moves: str = Field(description="One letter (or bracketed diagonal) per move, e.g. `NWNW`.")
    costs: Costs = Field(description="The path's total for every objective.")
    curvature: CurvatureSummary | None = Field(
        default=None, description="Its curve's curvature; absent on Pareto-front paths."
    )


class TieBreak(BaseModel):
    """How one of several equally cheap paths was chosen: by their curves (paper, 4.2)."""

    model_config = _example(TIE_BREAK_EXAMPLE)

    winner: int = Field(description="Index in `ties` of the chosen path.")
    order: list[int] = Field(description="Indices of `ties`, best first.")
    decided_by: str = Field(description="The curvature measure that told them apart.")


class CurveDocument(BaseModel):
    """The curve flown through the chosen path."""

    model_config = _example(CURVE_EXAMPLE)

    kind: Literal["bezier", "piecewise"] = Field(description="As the request asked.")
    control_points: list[Point] | list[list[Point]] = Field(
        description="East/north metres: the Bézier's control points (`bezier`), or each "
        "segment's (`piecewise`)."
    )
    length_m: float = Field(description="Arc length.")
    max_deviation_m: float = Field(description="Farthest the curve strays from the path.")
    curvature: CurvatureSummary = Field(description="How it bends.")
    profile: list[list[float | None]] = Field(
        description="`[t, kappa]` samples of the curvature profile, `[t, kappa, tau]` for a 3-D "
        "curve (tau null where torsion is undefined; kappa null where the curve stops).")
    points: list[Point] = Field(description="East/north samples of the curve, for maps.")


class WaypointDocument(BaseModel):
    """A waypoint, equally spaced along the curve by arc length."""

    model_config = _example(WAYPOINT_EXAMPLE)

    seq: int = Field(description="Its place, from 0.")
    east_m: float = Field(description="Metres east of node 1.")
    north_m: float = Field(description="Metres north of node 1.")
    up_m: float | None = Field(
        default=None, description="Metres above layer 0 (or node 1, with `grid.up_m`); only on "
        "a 3-D curve: its mission altitude is `base_alt_m` (or `mission.altitude_m`) plus it.")
    s_m: float = Field(description="Arc length from the start.")
    kappa: float = Field(description="Curvature there, 1/m.")


class MissionItemDocument(BaseModel):
    """One MISSION_ITEM_INT, with latitude and longitude also in degrees."""

    model_config = _example(MISSION_ITEM_EXAMPLE)

    seq: int = Field(description="Position in the mission, from 0.")
    frame: int = Field(description="MAV_FRAME of the position.")
    command: int = Field(description="MAV_CMD, e.g. 16 NAV_WAYPOINT, 22 NAV_TAKEOFF.")
    current: int = Field(description="1 on the current item.")
    autocontinue: int = Field(description="1: go on to the next item when done.")
    param1: float | None = Field(description="Command parameter 1; null when unset (NaN).")
    param2: float | None = Field(description="Command parameter 2; null when unset (NaN).")
    param3: float | None = Field(description="Command parameter 3; null when unset (NaN).")
    param4: float | None = Field(description="Command parameter 4; null when unset (NaN).")
    x: int = Field(description="Latitude, degrees x 1e7 (as on the wire).")
    y: int = Field(description="Longitude, degrees x 1e7 (as on the wire).")
    z: float | None = Field(description="Altitude in metres, in `frame`.")
    mission_type: int = Field(description="MAV_MISSION_TYPE: 0 mission, 1 fence, 2 rally.")
    lat: float = Field(description="Latitude, degrees (`x` / 1e7).")
    lon: float = Field(description="Longitude, degrees (`y` / 1e7).")


class MissionDocument(BaseModel):
    """The MAVLink mission that flies the waypoints."""

    model_config = _example(MISSION_EXAMPLE)

    flavour: Literal["ardupilot", "px4"] = Field(description="The autopilot it is written for.")
    home: OriginSpec | None = Field(default=None, description="Home; null when unknown.")
    speed_mps: float | None = Field(default=None, description="Speed its items set, if any.")
    items: list[MissionItemDocument] = Field(description="The items, seq 0 first.")


class FenceDocument(MissionDocument):
    """The vehicle's geofence (MAV_MISSION_TYPE 1), built from the request's exclusion and
    inclusion zones and its `fence.return_point`: every polygon's vertices (5001 inclusion,
    5002 exclusion; param1 the vertex count), then every circle (5003 inclusion, 5004
    exclusion; param1 the radius in metres), in request order, then the return point (5000,
    its altitude above home). Cost zones are the planner's alone."""

    model_config = _example(FENCE_EXAMPLE)


class RallyDocument(MissionDocument):
    """The vehicle's rally points (MAV_MISSION_TYPE 2): one NAV_RALLY_POINT (5100) per point
    of the request's `rally`, its altitude above home."""

    model_config = _example(RALLY_EXAMPLE)


class ZoneViolationDocument(BaseModel):
    """Where a curve comes nearer a zone than the margin."""

    model_config = _example(ZONE_VIOLATION_EXAMPLE)

    zone: str = Field(description="The zone, as the request places it (`zones[2]`); "
                      "`inclusion` for several inclusion zones together.")
    kind: Literal["exclusion", "inclusion"] = Field(description="What kind of zone it is.")
    clearance_m: float = Field(description="The curve's distance to it there (0: inside).")
    at_m: float = Field(description="Arc length along the curve where it is nearest.")


class ZoneAttemptDocument(BaseModel):
    """One curve the planner tried against the zones."""

    model_config = _example(ZONE_ATTEMPT_EXAMPLE)

    tie: int = Field(description="Index into `ties`.")
    kind: Literal["bezier", "piecewise"] = Field(description="The curve kind tried.")
    violated: list[str] = Field(description="The zones it came too near; empty for the one flown.")


class ZonesDocument(BaseModel):
    """What the request's zones did: nodes and edges closed, the flown curve's clearance."""

    model_config = _example(ZONES_EXAMPLE)

    margin_m: float = Field(description="The request's margin.")
    closed_nodes: int = Field(description="Nodes the zones closed.")
    closed_edges: int = Field(description="Edges the zones closed.")
    clearance_m: float | None = Field(
        description="The flown curve's smallest distance to an exclusion zone or, inside the "
        "inclusion zones, to their boundary; null with cost zones only."
    )
    violations: list[ZoneViolationDocument] = Field(description="Empty: the curve is clear.")
    fallback: Literal["bezier", "piecewise"] | None = Field(
        description="The curve kind flown when the one asked for cut into a zone."
    )
    attempts: list[ZoneAttemptDocument] = Field(description="The curves tried, in order.")
    not_in_fence: list[str] = Field(
        default=[], description="Zones with altitude bounds: planned around in 3-D, but left "
        "out of the geofence, which has no altitude bounds (the vehicle would breach it flying "
        "over or under them).")
    banded_violations: list[ZoneViolationDocument] = Field(
        default=[], description="Where the flown curve comes within the margin of a zone with "
        "altitude bounds, inside its band (empty: clear).")


class TighterStretchDocument(BaseModel):
    """A stretch of the curve that turns tighter than the vehicle can."""

    model_config = _example(TIGHTER_EXAMPLE)

    from_m: float = Field(description="Where it starts, metres along the curve.")
    to_m: float = Field(description="Where it ends.")
    min_radius_m: float = Field(description="Its tightest radius (sampled).")


class ClimbDocument(BaseModel):
    """The flown curve against the vehicle's steepest climb and descent (degrees)."""

    model_config = _example(CLIMB_EXAMPLE)

    max_climb_deg: float | None = Field(default=None, description="The vehicle's; null: none.")
    max_descent_deg: float | None = Field(default=None, description="The vehicle's; null: none.")
    curve_max_climb_deg: float = Field(description="The curve's steepest climb; 0 when level.")
    curve_max_descent_deg: float = Field(description="The curve's steepest descent, positive.")
    climb_at_m: float | None = Field(
        default=None, description="Where the steepest climb is, metres along the curve.")
    descent_at_m: float | None = Field(
        default=None, description="Where the steepest descent is, metres along the curve.")
    ok: bool = Field(description="Whether the curve climbs and descends within the limits.")
    exceeded: list[Literal["climb", "descent"]] = Field(description="The limits it exceeds.")


class VehicleDocument(BaseModel):
    """The flown curve against the vehicle's smallest turn radius and its climb limits."""

    model_config = _example(VEHICLE_EXAMPLE)

    min_turn_radius_m: float | None = Field(
        default=None, description="The vehicle's, given or from speed and bank; null: none.")
    curve_min_radius_m: float | None = Field(
        default=None, description="The curve's; null when straight or not checked.")
    ok: bool = Field(description="Whether the curve keeps every limit the vehicle has.")
    tighter: list[TighterStretchDocument] = Field(description="Where it turns tighter.")
    climb: ClimbDocument | None = Field(
        default=None, description="The climb check; null when the vehicle has no climb limit.")


class TransferReportDocument(BaseModel):
    """What the transfer of one mission type did."""

    model_config = _example(TRANSFER_EXAMPLE)

    target: str = Field(description="The link the items went over.")
    mission_type: int = Field(description="MAV_MISSION_TYPE: 0 mission, 1 fence, 2 rally.")
    items: int = Field(description="Items uploaded.")
    retries: int = Field(description="Messages sent again on a lossy link.")
    duration_s: float = Field(description="Seconds from MISSION_COUNT to the last answer.")
    verified: bool | None = Field(
        description="The items read back equal the ones sent; null when not checked."
    )
    acknowledged: bool = Field(
        description="The vehicle's final MISSION_ACK arrived (else a read-back confirmed it)."
    )


class TransferReports(BaseModel):
    """Each mission type's transfer report; null for a type the plan lacks (not uploaded: the
    vehicle keeps its own) or, while an upload runs or after it failed, not uploaded yet."""

    model_config = _example(REPORTS_EXAMPLE)

    mission: TransferReportDocument | None = Field(
        default=None, description="The flight plan's (MAV_MISSION_TYPE 0)."
    )
    fence: TransferReportDocument | None = Field(
        default=None, description="The geofence's (1), uploaded after the flight plan."
    )
    rally: TransferReportDocument | None = Field(
        default=None, description="The rally points' (2), uploaded last."
    )


class UploadReportDocument(TransferReportDocument):
    """What a finished upload did: the flight plan's transfer report, as before plans carried
    fences, and every type's in `reports`."""

    model_config = _example(REPORT_EXAMPLE)

    reports: TransferReports = Field(
        description="The report of each type uploaded: the mission, then the fence and the "
        "rally points the plan has."
    )


class UploadStatusDocument(BaseModel):
    """A plan's latest upload: progress while it runs, then its report or its problem."""

    model_config = _example(
        {
            "plan_id": EXAMPLE_ID,
            "target": "udpout:127.0.0.1:14550",
            "types": ["mission", "fence", "rally"],
            "state": "running",
            "done": 29,
            "total": 31,
            "started_at": EXAMPLE_TIME,
            "reports": {"mission": TRANSFER_EXAMPLE},
        }
    )

    plan_id: str = Field(description="The plan uploaded.")
    target: str = Field(description="The link it goes over.")
    types: list[Literal["mission", "fence", "rally"]] = Field(
        description="The mission types it uploads, in order: those the plan has."
    )
    state: Literal["running", "succeeded", "failed"] = Field(description="Where it stands.")
    done: int = Field(description="Items the vehicle has confirmed, of all types.")
    total: int = Field(description="Items to upload, of all types.")
    started_at: str = Field(description="When it started (UTC).")
    finished_at: str | None = Field(
        default=None, description="When it ended (UTC); null while running."
    )
    reports: TransferReports = Field(
        description="The report of each type whose transfer has ended, as each ends."
    )
    failed: Literal["mission", "fence", "rally"] | None = Field(
        default=None,
        description="The type whose transfer failed; the types before it were uploaded, those "
        "after it were not. Null unless the upload failed.",
    )
    report: UploadReportDocument | None = Field(
        default=None, description="The report, once it succeeded."
    )
    problem: Problem | None = Field(default=None, description="What went wrong, once it failed.")


class BelowStretchDocument(BaseModel):
    """A stretch of the flown curve nearer to the ground than the clearance."""

    model_config = _example({"from_m": 61.5, "to_m": 70.25})

    from_m: float = Field(description="Where it starts, metres along the curve.")
    to_m: float = Field(description="Where it ends.")


class TerrainDocument(BaseModel):
    """How high the flown curve stays above the terrain: the lattice keeps the clearance at
    its voxels, and the curve, which flies between them and cuts corners, is measured too."""

    model_config = _example({"clearance_m": 10.0, "min_height_m": 12.4, "at_m": 96.0,
                             "ok": True, "below": []})

    clearance_m: float = Field(description="The request's terrain_clearance_m.")
    min_height_m: float = Field(description="The curve's smallest height above the ground.")
    at_m: float = Field(description="Where that is, metres along the curve.")
    ok: bool = Field(description="Whether the curve keeps the clearance everywhere.")
    below: list[BelowStretchDocument] = Field(description="Where it comes nearer.")


class SpaceDocument(BaseModel):
    """A lattice with layers: where its layers are, and how many voxels are closed."""

    model_config = _example({"layers": 3, "layer_height_m": 10.0, "base_alt_m": 20.0,
                             "terrain_clearance_m": 10.0, "blocked_voxels": 4})

    layers: int = Field(description="Altitude layers, lowest first.")
    layer_height_m: float = Field(description="Height between neighbouring layers, metres.")
    base_alt_m: float = Field(description="Layer 0's altitude above home, metres.")
    terrain_clearance_m: float = Field(description="Clearance kept above the terrain, metres.")
    blocked_voxels: int = Field(description="Voxels closed: blocked, or under the terrain.")
    terrain: TerrainDocument | None = Field(
        default=None, description="The flown curve over the terrain; null without terrain_m.")
    fallback: Literal["bezier", "piecewise"] | None = Field(
        default=None, description="The curve kind flown when the one asked for dipped under the "
        "terrain's clearance or cut into a zone.")
    attempts: list[ZoneAttemptDocument] = Field(
        default=[], description="The curves tried, in order, against the terrain and the zones "
        "(`violated` names `grid.terrain_m` or the zones); empty when nothing was checked.")


class PlanDocument(BaseModel):
    """A stored plan: the optimum and its ties, the curve, the waypoints, the mission and the
    vehicle's fence and rally points."""

    model_config = ConfigDict(extra="allow", json_schema_extra={"examples": [PLAN_EXAMPLE]})

    id: str = Field(description="The plan's id; `GET /plans/{id}` reads it back.")
    created_at: CreatedAt
    path: PathDocument = Field(description="The chosen optimum (the tie-break's winner).")
    ties: list[PathDocument] = Field(description="Every returned path tied at the optimum.")
    tie_break: TieBreak = Field(description="How the chosen path was picked among the ties.")
    tie_count: int = Field(description="How many paths tie at the optimum in all.")
    ties_capped: bool = Field(description="Whether `ties` was cut at the request's `tie_cap`.")
    pareto: list[PathDocument] = Field(description="The non-dominated paths (objective pareto).")
    objectives: list[str] = Field(description="The grid's objectives, in cost-vector order.")
    objective: str | dict[str, float] = Field(description="The objective that was optimised.")
    method: str = Field(description="The solver that ran (`auto` resolved).")
    paths_examined: int | None = Field(
        description="Complete paths the permutation method costed; null when it did not run."
    )
    edges_relaxed: int | None = Field(
        description="Edges the DP or Dijkstra solver relaxed; null when neither ran."
    )
    curve: CurveDocument = Field(description="The Bézier (or piecewise) curve of the chosen path.")
    waypoints: list[WaypointDocument] = Field(description="Waypoints along the curve.")
    waypoint_spacing_m: float = Field(description="Arc length between waypoints.")
    origin: OriginSpec | None = Field(
        default=None, description="Where node 1 is; null when the request gave none."
    )
    rotation_deg: float = Field(description="Grid rotation, counter-clockwise.")
    mission: MissionDocument | None = Field(
        default=None, description="The MAVLink mission; null without an origin."
    )
    fence: FenceDocument | None = Field(
        default=None,
        description="The vehicle's geofence, of the mission's flavour: the exclusion and "
        "inclusion zones (those given in metres placed with `origin` and `rotation_deg`) and "
        "`fence.return_point`; null without an origin or with neither.",
    )
    rally: RallyDocument | None = Field(
        default=None,
        description="The vehicle's rally points, of the mission's flavour; null without an "
        "origin or without `rally`.",
    )
    zones: ZonesDocument | None = Field(
        default=None, description="What the zones did; null when the request gave none."
    )
    vehicle: VehicleDocument | None = Field(
        default=None, description="The turn and climb checks; null when the request gave no "
        "vehicle."
    )
    space: SpaceDocument | None = Field(
        default=None, description="The lattice's altitudes; null for a plan on the plane."
    )
    timings_ms: dict[str, float] = Field(description="Milliseconds per pipeline stage.")
    upload: UploadStatusDocument | None = Field(
        default=None, description="Only in `POST /plan`'s answer, when it asked for an upload."
    )


class PlanSummary(BaseModel):
    """What a listing shows of one plan."""

    model_config = _example(SUMMARY_EXAMPLE)

    id: str = Field(description="The plan's id.")
    created_at: CreatedAt
    grid: dict[str, int] = Field(description="`rows` and `cols` of the grid, and `layers` "
                                 "on a lattice with layers.")
    objective: str | dict[str, float] = Field(description="The objective that was optimised.")
    method: str = Field(description="The solver that ran.")
    costs: Costs = Field(description="The optimum's total for every objective.")
    path_nodes: int = Field(description="Nodes on the optimal path.")
    tie_count: int = Field(description="How many paths tie at the optimum.")


class PlanPage(BaseModel):
    """One page of stored plans, newest first."""

    model_config = _example({"items": [SUMMARY_EXAMPLE], "next_cursor": "41", "total": 42})

    items: list[PlanSummary] = Field(description="The plans on this page, newest first.")
    next_cursor: str | None = Field(
        description="Pass as `cursor` for the next page; null on the last page."
    )
    total: int = Field(description="How many plans the store holds.")


class AutopilotMission(BaseModel):
    """The mission the embedded mock autopilot holds, as downloaded from it."""

    model_config = _example(
        {
            "address": "udpin:127.0.0.1:14550",
            "flavour": "ardupilot",
            "count": 1,
            "items": [MISSION_ITEM_EXAMPLE],
        }
    )

    address: str = Field(description="Where the embedded autopilot listens.")
    flavour: str = Field(description="The autopilot it behaves like: ardupilot or px4.")
    count: int = Field(description="How many items it holds.")
    items: list[MissionItemDocument] = Field(description="The items, in order.")


BATCH_ID_EXAMPLE = "5f0c1d2e-8a4b-4c3d-9e7f-1a2b3c4d5e6f"


class BatchAccepted(BaseModel):
    """A batch accepted for planning: where to follow it."""

    model_config = _example(
        {"id": BATCH_ID_EXAMPLE, "total": 3, "status": f"/batches/{BATCH_ID_EXAMPLE}"}
    )

    id: str = Field(description="The batch's id.")
    total: int = Field(description="How many plan requests the batch holds.")
    status: str = Field(description="Where its progress is: `/batches/{id}` (also `Location`).")


class BatchPlan(BaseModel):
    """A line of a batch that was planned, and the stored plan it made."""

    model_config = _example({"line": 1, "id": EXAMPLE_ID})

    line: int = Field(description="The request's line (JSON lines) or position from 1 (array).")
    id: str = Field(description="The stored plan's id: `GET /plans/{id}` reads it.")


class BatchLineError(BaseModel):
    """A line of a batch that was not planned, and why."""

    model_config = _example(
        {"line": 3, "field": "goal",
         "reason": "node 16 is unreachable from start node 1 with moves 'NW'"}
    )

    line: int = Field(description="The request's line (JSON lines) or position from 1 (array).")
    field: str = Field(description="The request field at fault, as `curveplan plan` names it.")
    reason: str = Field(description="Why it was refused.")


class BatchStatus(BaseModel):
    """How far a batch has come: the lines done and failed, the plans made so far."""

    model_config = _example(
        {
            "id": BATCH_ID_EXAMPLE,
            "state": "running",
            "total": 3,
            "done": 2,
            "failed": 1,
            "created_at": EXAMPLE_TIME,
            "updated_at": EXAMPLE_TIME,
            "plans": [{"line": 1, "id": EXAMPLE_ID}],
            "errors": [
                {"line": 3, "field": "goal",
                 "reason": "node 16 is unreachable from start node 1 with moves 'NW'"}
            ],
        }
    )

    id: str = Field(description="The batch's id.")
    state: Literal["running", "done", "stalled"] = Field(
        description="`running` while lines are planning, `done` once every line is; "
        "`stalled` when it was running but no replica has advanced it for a minute (the one "
        "planning it stopped): its missing lines will not be planned, resubmit them."
    )
    total: int = Field(description="How many plan requests the batch holds.")
    done: int = Field(description="Lines finished: planned and stored, or failed.")
    failed: int = Field(description="Lines that were not planned (see `errors`).")
    created_at: str = Field(
        description="When the batch was accepted (UTC).", json_schema_extra={"format": "date-time"}
    )
    updated_at: str = Field(
        description="When the batch last advanced, or its replica last said it is planning "
        "(every few seconds) (UTC).",
        json_schema_extra={"format": "date-time"},
    )
    plans: list[BatchPlan] = Field(description="The lines planned so far, in line order.")
    errors: list[BatchLineError] = Field(description="The lines that failed, in line order.")
