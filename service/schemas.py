"""The plan request: the one contract that ``curveplan plan``, ``POST /plan`` and the OpenAPI
document share.

Pydantic checks the shape (types, ranges, which fields exist); the planner and the MAVLink
builder check the meaning (node ids, neighbours, weights) and name the same fields in their
messages, so a user sees ``weights.edges[3].cost.time: ...`` whichever layer caught it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

EXAMPLES_DIR = Path(__file__).parent / "examples"
PAPER_EXAMPLE = EXAMPLES_DIR / "paper-4x4.json"


def paper_example() -> dict:
    """The paper's 4x4 request (bundled): permutation method, combined objective, two ties."""
    return json.loads(PAPER_EXAMPLE.read_text())


def _example(*keys: str | int) -> ConfigDict:
    """A model config whose OpenAPI example is that part of the paper's request."""
    part = paper_example()
    for key in keys:
        part = part[key]
    return ConfigDict(json_schema_extra={"examples": [part]})


#: A node's height above node 1: within 10 km either way, more than any terrain differs from
#: node 1 and far from where squared distances overflow.
Height = Annotated[float, Field(ge=-10_000, le=10_000, allow_inf_nan=False)]


class _Strict(BaseModel):
    # Unknown fields are refused rather than ignored: a misspelt "objectve" must not silently
    # plan with the default objective. strict: nor is a value of another JSON type coerced
    # ("4" for 4, 0 for false): the request must be what the OpenAPI document says.
    model_config = ConfigDict(extra="forbid", populate_by_name=True, strict=True)


class GridSpec(_Strict):
    """The lattice: ``rows x cols`` nodes, node 1 at the south-east (start) corner."""

    model_config = _example("grid")

    rows: int = Field(ge=1, description="Number of node rows (northward).", examples=[4])
    cols: int = Field(ge=1, description="Number of node columns (westward).", examples=[4])
    # A centimetre to ten kilometres: below, a waypoint's position cannot be held on the wire
    # (1e-7 degrees is about 1 cm); above, one cell outgrows what a flat grid can map.
    cell_size_m: float = Field(
        default=1.0,
        ge=0.01,
        le=10_000,
        allow_inf_nan=False,
        description="Distance between neighbouring nodes, metres.",
    )
    up_m: list[list[Height]] | None = Field(
        default=None,
        description=(
            "Height of every node above node 1, metres (within ±10 000), shape (rows, cols) "
            "indexed [row][col]: the curve becomes 3-D (curvature is then its unsigned "
            "magnitude), each waypoint carries `up_m`, and the mission flies "
            "`mission.altitude_m` plus it."
        ),
    )


Cost = dict[str, Annotated[float, Field(allow_inf_nan=True)]]


class EdgeWeight(_Strict):
    """One directed edge of the paper's matrix form: ``matrix[1,2] = {2,3}``."""

    model_config = _example("weights", "edges", 0)

    from_: int = Field(alias="from", description="Node id the edge leaves (1-based).")
    to: int = Field(description="Node id the edge enters; a neighbour of `from`.")
    cost: Cost = Field(
        description="A non-negative finite value for every objective.",
        examples=[{"distance": 2, "time": 3}],
    )


class RandomWeights(_Strict):
    """Seeded integer weights uniform in ``[low, high]``, as the paper generated them."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"objectives": ["distance", "time"], "low": 1, "high": 9, "seed": 0}]
        }
    )

    objectives: list[str] = Field(
        default=["distance", "time"], min_length=1, description="The objectives to draw."
    )
    low: int = Field(default=1, ge=0, description="Smallest weight drawn.")
    high: int = Field(default=9, ge=0, description="Largest weight drawn.")
    seed: int = Field(default=0, ge=0, description="Seed: the same seed draws the same grid.")

    @model_validator(mode="after")
    def _low_not_above_high(self) -> RandomWeights:
        if self.low > self.high:
            raise ValueError(f"low ({self.low}) must not exceed high ({self.high})")
        return self


DenseArray = list[list[float | None]]


class WeightsSpec(_Strict):
    """Exactly one of the three ways to give the edge weights."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"random": {"seed": 7}}]})

    edges: list[EdgeWeight] | None = Field(
        default=None, description="The paper's matrix form: one entry per directed edge."
    )
    arrays: dict[str, dict[str, DenseArray]] | None = Field(
        default=None,
        description=(
            "Dense arrays for big grids: arrays[objective][direction] has shape (rows, cols); "
            "entry [r][c] is the cost of leaving node (r, c) in that direction."
        ),
    )
    random: RandomWeights | None = Field(default=None, description="Seeded random weights.")

    @model_validator(mode="after")
    def _exactly_one_form(self) -> WeightsSpec:
        given = [name for name in ("edges", "arrays", "random") if getattr(self, name) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of 'edges', 'arrays' or 'random'"
                + (f", got {', '.join(given)}" if given else "")
            )
        return self


class WeightedObjective(_Strict):
    """A weighted sum of the objectives."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"weighted": {"distance": 0.7, "time": 0.3}}]}
    )

    weighted: dict[str, float] = Field(
        description="The weight of each objective in the sum.",
        examples=[{"distance": 0.7, "time": 0.3}],
    )


Objective = str | WeightedObjective


class CurveSpec(_Strict):
    """The curve flown through the path."""

    model_config = _example("curve")

    kind: Literal["bezier", "piecewise"] = Field(
        default="bezier",
        description=(
            "'bezier': the paper's single curve with every path node as a control point; "
            "'piecewise': low-degree segments that stay within 0.2 cells of the path."
        ),
    )
    profile_samples: int = Field(default=200, ge=2, description="Points in the curvature profile.")


class WaypointSpec(_Strict):
    """Waypoints equally spaced along the curve by arc length: a spacing or a count."""

    model_config = _example("waypoints")

    spacing_m: float | None = Field(
        default=None, gt=0, allow_inf_nan=False, description="Metres between waypoints."
    )
    count: int | None = Field(default=None, ge=2, description="How many waypoints in all.")

    @model_validator(mode="after")
    def _exactly_one(self) -> WaypointSpec:
        if (self.spacing_m is None) == (self.count is None):
            raise ValueError("give exactly one of 'spacing_m' or 'count'")
        return self


class OriginSpec(_Strict):
    """WGS84 position of node 1."""

    model_config = _example("origin")

    lat: float = Field(ge=-90, le=90, allow_inf_nan=False, description="Latitude, degrees.")
    lon: float = Field(ge=-180, le=180, allow_inf_nan=False, description="Longitude, degrees.")
    alt_m: float = Field(
        default=0.0, ge=-500, le=10_000, description="Altitude AMSL of node 1, metres."
    )


class MissionSpec(_Strict):
    """How the waypoints become a MAVLink mission."""

    model_config = _example("mission")

    altitude_m: float = Field(default=30.0, allow_inf_nan=False, description="Above home.")
    takeoff: bool = Field(default=True, description="Start with a NAV_TAKEOFF.")
    speed_mps: float | None = Field(
        default=None, gt=0, allow_inf_nan=False, description="Ground speed; none keeps the default."
    )
    end: Literal["rtl", "land", "none"] = Field(
        default="rtl", description="After the last waypoint: return to launch, land, or nothing."
    )
    acceptance_radius_m: float = Field(
        default=2.0, gt=0, allow_inf_nan=False, description="How near a waypoint counts as reached."
    )
    flavour: Literal["ardupilot", "px4"] = Field(
        default="ardupilot", description="The autopilot the mission is written for."
    )


class PlanRequest(_Strict):
    """A grid, its multi-objective edge weights and an objective: everything to plan a mission."""

    model_config = ConfigDict(
        extra="forbid", populate_by_name=True, json_schema_extra={"examples": [paper_example()]}
    )

    grid: GridSpec = Field(description="The lattice.")
    weights: WeightsSpec = Field(description="The multi-objective edge weights.")
    start: int | None = Field(default=None, description="Start node id; default node 1.")
    goal: int | None = Field(default=None, description="Goal node id; default the last node.")
    moves: Literal["NW", "4", "8"] = Field(
        default="NW", description="'NW': the paper's monotone moves; '4' and '8' neighbours."
    )
    blocked: list[int] = Field(default=[], description="Node ids no path may enter.")
    objective: Objective = Field(
        default="combined",
        description=(
            "An objective's name, 'combined' (the plain sum of all objectives), "
            "{'weighted': {...}}, or 'pareto' (every non-dominated path)."
        ),
    )
    method: Literal["auto", "permutation", "dp", "dijkstra"] = Field(
        default="auto",
        description="'permutation': the paper's enumeration; 'dp', 'dijkstra': exact and fast; "
        "'auto': the fastest exact one.",
    )
    tie_cap: int = Field(default=16, ge=1, le=1000, description="Most tied paths returned.")
    curve: CurveSpec = Field(default=CurveSpec(), description="The curve through the path.")
    waypoints: WaypointSpec = Field(
        default=WaypointSpec(spacing_m=2.0), description="Where along the curve to put waypoints."
    )
    origin: OriginSpec | None = Field(
        default=None, description="Where node 1 is; without it no mission is built."
    )
    rotation_deg: float = Field(
        default=0.0, allow_inf_nan=False, description="Grid rotation, counter-clockwise."
    )
    mission: MissionSpec = Field(default=MissionSpec(), description="The MAVLink mission.")
