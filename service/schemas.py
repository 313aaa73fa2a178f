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

import numpy as np
from pydantic import (
    BeforeValidator,
    ConfigDict,
    Field,
    GetPydanticSchema,
    PlainSerializer,
    TypeAdapter,
    ValidatorFunctionWrapHandler,
    WrapValidator,
    model_validator,
)

from planner.space.moves import DIRECTIONS_3D, MOVE_SETS_3D
from service.spec_base import StrictSpec
from service.zone_specs import (
    MAX_RALLY_POINTS,
    MAX_VERTICES,
    MAX_ZONES,
    FenceSpec,
    Point3,
    VehicleSpec,
    ZoneSpec,
    zones_from_geojson,
)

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


# Every size a request can set is bounded, here or further on; where no Field bound stands, a
# comment names what bounds it: the body size (max_body_bytes, answered 413 before parsing), the
# grid node limit (max_grid_nodes), or another setting the pipeline checks.

#: The most objectives one request may name. Each is one more float64 (rows, cols) array per
#: move direction in the planner: at the default node limit (4 000 000) with 8-neighbour moves,
#: 8 objectives hold 2 GB. The paper has two; distance, time, fuel and risk are four.
MAX_OBJECTIVES = 8
#: The longest objective name: a word, not a document (names are repeated in every edge's cost
#: and every path of the plan document).
MAX_NAME_LENGTH = 64
#: The largest random weight: every path cost is then an exact integer in float64 (ties are
#: exact), since a path of the default node limit's 4e6 edges sums at most 4e15 per objective and
#: 8e15 over two, below 2**53 (9.007e15). numpy's generator itself stops at 2**63 - 1.
MAX_RANDOM_WEIGHT = 10**9
#: The largest seed: numpy takes a seed of any size, but 2**53 seeds name more grids than anyone
#: will draw, and 2**53 is the largest integer every JSON client reads exactly (the OpenAPI
#: document's bound too).
MAX_SEED = 2**53


def _encodable(value: object) -> object:
    """Refuse text that cannot be written as UTF-8: a lone surrogate (JSON's ``"\\ud800"``) is
    valid JSON but no character, and would fail where the plan is stored or answered.

    A before-validator, so that this message, not a generic one, is what the user reads (today
    pydantic's length constraints refuse such text too, with "unable to parse raw data").
    """
    if isinstance(value, str):
        try:
            value.encode("utf-8")
        except UnicodeEncodeError as exc:
            raise ValueError(
                f"must be valid Unicode text: {value[exc.start]!a} at position {exc.start} is a "
                "lone surrogate, not a character"
            ) from None
    return value


#: Any name a request gives: objectives, directions, the objective asked for.
Name = Annotated[
    str, BeforeValidator(_encodable), Field(min_length=1, max_length=MAX_NAME_LENGTH)
]

#: A node's height above node 1: within 10 km either way, more than any terrain differs from
#: node 1 and far from where squared distances overflow.
Height = Annotated[float, Field(ge=-10_000, le=10_000, allow_inf_nan=False)]


class GridSpec(StrictSpec):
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
    layers: int | None = Field(
        default=None, ge=1,
        description=(
            "Altitude layers, lowest first (the node limit bounds layers x rows x cols): the "
            "planner then decides the altitude too. Node ids go on layer by layer, "
            "id = layer * rows * cols + row * cols + col + 1; moves are 'NWU', 'NWUD', '6' or "
            "'26'. Absent: the plane."
        ),
        examples=[3],
    )
    layer_height_m: float | None = Field(
        default=None, ge=0.01, le=10_000, allow_inf_nan=False,
        description="Height between neighbouring layers, metres; default `cell_size_m`.",
    )
    base_alt_m: float | None = Field(
        default=None, ge=-10_000, le=10_000, allow_inf_nan=False,
        description=(
            "Altitude of layer 0 above home, metres: a waypoint flies at base_alt_m plus its "
            "layer's height, and the takeoff climbs to base_alt_m. Default `mission.altitude_m`."
        ),
    )
    # Sizes: bounded by the body size; the planner then checks them against rows x cols.
    terrain_m: list[list[Height]] | None = Field(
        default=None,
        description=(
            "Ground height above home under every node, metres, shape (rows, cols) indexed "
            "[row][col]: every voxel below the ground plus `terrain_clearance_m` is blocked. "
            "Needs `layers`."
        ),
    )
    terrain_clearance_m: float = Field(
        default=10.0, ge=0, le=10_000, allow_inf_nan=False,
        description="How far above the terrain a voxel must be to be flown, metres.",
    )
    # Sizes: bounded by the body size; the pipeline then checks them against rows x cols.
    up_m: list[list[Height]] | None = Field(
        default=None,
        description=(
            "Height of every node above node 1, metres (within ±10 000), shape (rows, cols) "
            "indexed [row][col]: the curve becomes 3-D (curvature is then its unsigned "
            "magnitude), each waypoint carries `up_m`, and the mission flies "
            "`mission.altitude_m` plus it. Not with `layers`, where the planner decides "
            "the altitude."
        ),
    )

    @model_validator(mode="after")
    def _altitude_one_way(self) -> GridSpec:
        if self.layers is None:
            given = [name for name in ("layer_height_m", "base_alt_m", "terrain_m")
                     if getattr(self, name) is not None]
            if given:
                raise ValueError(f"{given[0]}: needs layers (a lattice with altitude)")
        elif self.up_m is not None:
            raise ValueError("up_m: not with layers; give layers (the planner decides the "
                             "altitude) or up_m (a height per node)")
        return self


Cost = Annotated[
    dict[Name, Annotated[float, Field(allow_inf_nan=True)]], Field(max_length=MAX_OBJECTIVES)
]


class EdgeWeight(StrictSpec):
    """One directed edge of the paper's matrix form: ``matrix[1,2] = {2,3}``."""

    model_config = _example("weights", "edges", 0)

    from_: int = Field(alias="from", description="Node id the edge leaves (1-based).")
    to: int = Field(description="Node id the edge enters; a neighbour of `from`.")
    cost: Cost = Field(
        description="A non-negative finite value for every objective.",
        examples=[{"distance": 2, "time": 3}],
    )


class RandomWeights(StrictSpec):
    """Seeded integer weights uniform in ``[low, high]``, as the paper generated them."""

    model_config = ConfigDict(
        json_schema_extra={
            "examples": [{"objectives": ["distance", "time"], "low": 1, "high": 9, "seed": 0}]
        }
    )

    objectives: list[Name] = Field(
        default=["distance", "time"],
        min_length=1,
        max_length=MAX_OBJECTIVES,
        description="The objectives to draw.",
    )
    low: int = Field(default=1, ge=0, le=MAX_RANDOM_WEIGHT, description="Smallest weight drawn.")
    high: int = Field(default=9, ge=0, le=MAX_RANDOM_WEIGHT, description="Largest weight drawn.")
    seed: int = Field(
        default=0, ge=0, le=MAX_SEED, description="Seed: the same seed draws the same grid."
    )

    @model_validator(mode="after")
    def _low_not_above_high(self) -> RandomWeights:
        if self.low > self.high:
            raise ValueError(f"low ({self.low}) must not exceed high ({self.high})")
        return self


_NUMBER_TYPES = {int, float, type(None)}


#: Strict validation of the dense rows, one adapter per shape: the field's own schema is the
#: union of both, whose errors would name an entry in each branch; raised from the validator,
#: an adapter's errors are reported at the field's place, naming the entry (``[1][0][1]``).
_ROWS = TypeAdapter(list[list[float | None]], config=ConfigDict(strict=True))
_LAYERS = TypeAdapter(list[list[list[float | None]]], config=ConfigDict(strict=True))


def _dense_array(value: object, _union: ValidatorFunctionWrapHandler) -> np.ndarray:
    """Rows of numbers or nulls -> a ``(rows, cols)`` array, or layers of such rows -> a
    ``(layers, rows, cols)`` array, straight from the parsed JSON.

    A maximal body is millions of numbers: validated as ``list[list[float]]`` each integer would
    become a float object (32 bytes where JSON spent 2: ``"1,"``) and be pickled to a planning
    worker as such. Here no number is copied into Python: the rows' types are checked in bulk,
    numpy reads them at once, and integers keep the narrowest dtype that holds them exactly
    (``uint8`` for 1-digit weights), which the planner widens to float64 itself. Nulls (entries
    off the grid) become NaN. Anything else (a string, a boolean, a row that is no list) goes
    to pydantic's own strict validation of that shape (:data:`_ROWS`, :data:`_LAYERS`), for its
    message naming the entry (``[2][3]``).
    """
    if not isinstance(value, list) or not all(isinstance(row, list) for row in value):
        _ROWS.validate_python(value)  # raises, naming what is not a list
    rows, strict = value, _ROWS
    if value and value[0] and isinstance(value[0][0], list):  # layers of rows
        strict = _LAYERS
        if not all(isinstance(row, list) for layer in value for row in layer):
            strict.validate_python(value)  # raises, naming what is not a list
        if len({len(layer) for layer in value}) > 1:
            raise ValueError(
                "must be a (layers, rows, cols) array: its layers have different numbers of rows"
            )
        rows = [row for layer in value for row in layer]
    types: set[type] = set()
    for row in rows:
        types.update(map(type, row))  # no per-number Python code: map and set run in C
    if not types <= _NUMBER_TYPES:
        strict.validate_python(value)  # raises for the first entry that is no number
    if len({len(row) for row in rows}) > 1:
        raise ValueError("must be a (rows, cols) array: its rows have different lengths")
    if types <= {int}:
        try:
            integers = np.array(value, dtype=np.int64)
        except OverflowError:  # beyond int64: as floats, as the planner would take them
            pass
        else:
            if integers.size == 0:
                return integers
            narrow = np.result_type(
                np.min_scalar_type(integers.min()), np.min_scalar_type(integers.max())
            )
            return integers.astype(narrow)
    try:
        return np.array(value, dtype=np.float64)
    except OverflowError:
        raise ValueError("must hold numbers within the float64 range") from None


def _dense_list(array: np.ndarray) -> list:
    """The array as the request's JSON gave it: rows of numbers, NaN as null."""
    if array.dtype.kind == "f" and np.isnan(array).any():
        spelt = array.astype(object)
        spelt[np.isnan(array)] = None
        return spelt.tolist()
    return array.tolist()


_DenseRows = list[list[float | None]] | list[list[list[float | None]]]
#: One objective's costs in one direction, shape (rows, cols), or (layers, rows, cols) on a
#: lattice with layers: JSON rows of numbers or nulls, held as a numpy array (see
#: :func:`_dense_array`). The JSON schema is the rows'.
DenseArray = Annotated[
    np.ndarray,
    # Validated, and documented, as the JSON rows; the wrap turns them into the array.
    GetPydanticSchema(lambda _, handler: handler(_DenseRows)),
    WrapValidator(_dense_array),
    PlainSerializer(_dense_list, return_type=_DenseRows),
]


class WeightsSpec(StrictSpec):
    """Exactly one of the three ways to give the edge weights."""

    model_config = ConfigDict(json_schema_extra={"examples": [{"random": {"seed": 7}}]})

    # Sizes: the edge count and the arrays' rows are bounded by the body size; the arrays' shapes
    # are checked against rows x cols (the node limit) by the planner.
    edges: list[EdgeWeight] | None = Field(
        default=None, description="The paper's matrix form: one entry per directed edge."
    )
    arrays: (
        Annotated[
            dict[Name, Annotated[dict[Name, DenseArray], Field(max_length=len(DIRECTIONS_3D))]],
            Field(max_length=MAX_OBJECTIVES),
        ]
        | None
    ) = Field(
        default=None,
        description=(
            "Dense arrays for big grids: arrays[objective][direction] has shape (rows, cols); "
            "entry [r][c] is the cost of leaving node (r, c) in that direction. With "
            "`grid.layers`: shape (layers, rows, cols), entry [l][r][c], directions up to the "
            "26 of the lattice (N, W, S, E, NW, NE, SW, SE, U, D, NU, ..., SED)."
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

    def __eq__(self, other: object) -> bool:
        # The dense arrays are numpy arrays, whose == answers entry by entry: the same weights
        # are equal whatever their dtype (NaN, off the grid, equal to NaN).
        if not isinstance(other, WeightsSpec):
            return NotImplemented
        if (self.edges, self.random) != (other.edges, other.random):
            return False
        mine, theirs = self.arrays, other.arrays
        if mine is None or theirs is None:
            return mine is theirs
        return mine.keys() == theirs.keys() and all(
            mine[name].keys() == theirs[name].keys()
            and all(
                np.array_equal(array, theirs[name][direction], equal_nan=True)
                for direction, array in mine[name].items()
            )
            for name in mine
        )


class WeightedObjective(StrictSpec):
    """A weighted sum of the objectives."""

    model_config = ConfigDict(
        json_schema_extra={"examples": [{"weighted": {"distance": 0.7, "time": 0.3}}]}
    )

    weighted: dict[Name, float] = Field(
        max_length=MAX_OBJECTIVES,
        description="The weight of each objective in the sum.",
        examples=[{"distance": 0.7, "time": 0.3}],
    )


Objective = Name | WeightedObjective


class CurveSpec(StrictSpec):
    """The curve flown through the path."""

    model_config = _example("curve")

    kind: Literal["bezier", "piecewise"] = Field(
        default="bezier",
        description=(
            "'bezier': the paper's single curve with every path node as a control point; "
            "'piecewise': low-degree segments that stay within 0.2 cells of the path."
        ),
    )
    # Bounded by the max_profile_samples setting, which the pipeline checks.
    profile_samples: int = Field(default=200, ge=2, description="Points in the curvature profile.")


class WaypointSpec(StrictSpec):
    """Waypoints equally spaced along the curve by arc length: a spacing or a count."""

    model_config = _example("waypoints")

    spacing_m: float | None = Field(
        default=None, gt=0, allow_inf_nan=False, description="Metres between waypoints."
    )
    # Bounded by the max_waypoints setting, as is the count a spacing_m gives.
    count: int | None = Field(default=None, ge=2, description="How many waypoints in all.")

    @model_validator(mode="after")
    def _exactly_one(self) -> WaypointSpec:
        if (self.spacing_m is None) == (self.count is None):
            raise ValueError("give exactly one of 'spacing_m' or 'count'")
        return self


class OriginSpec(StrictSpec):
    """WGS84 position of node 1."""

    model_config = _example("origin")

    lat: float = Field(ge=-90, le=90, allow_inf_nan=False, description="Latitude, degrees.")
    lon: float = Field(ge=-180, le=180, allow_inf_nan=False, description="Longitude, degrees.")
    alt_m: float = Field(
        default=0.0, ge=-500, le=10_000, description="Altitude AMSL of node 1, metres."
    )


class MissionSpec(StrictSpec):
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


class EnergySpec(StrictSpec):
    """The vehicle's energy per edge: cruise power over the flight time, plus the work of
    climbing at a drive-train efficiency; descending is credited nothing."""

    model_config = ConfigDict(json_schema_extra={"examples": [
        {"mass_kg": 2.5, "cruise_power_w": 180.0, "speed_mps": 12.0, "efficiency": 0.7}
    ]})

    mass_kg: float = Field(gt=0, le=100_000, allow_inf_nan=False, description="Take-off mass.")
    cruise_power_w: float = Field(
        gt=0, le=1e7, allow_inf_nan=False, description="Electrical power in level cruise, watts."
    )
    speed_mps: float = Field(gt=0, le=500, allow_inf_nan=False, description="Cruise speed.")
    efficiency: float = Field(
        gt=0, le=1, allow_inf_nan=False,
        description="Share of electrical energy that becomes potential energy when climbing.",
    )


class PlanRequest(StrictSpec):
    """A grid, its multi-objective edge weights and an objective: everything to plan a mission."""

    model_config = ConfigDict(
        extra="forbid", populate_by_name=True, json_schema_extra={"examples": [paper_example()]}
    )

    grid: GridSpec = Field(description="The lattice.")
    weights: WeightsSpec = Field(description="The multi-objective edge weights.")
    start: int | None = Field(default=None, description="Start node id; default node 1.")
    goal: int | None = Field(default=None, description="Goal node id; default the last node.")
    moves: Literal["NW", "4", "8", "NWU", "NWUD", "6", "26"] = Field(
        default="NW",
        description=(
            "'NW': the paper's monotone moves; '4' and '8' neighbours. With `grid.layers` "
            "(default there 'NWU'): 'NWU' north, west and up (monotone), 'NWUD' monotone in "
            "the plane and free in altitude, '6' and '26' neighbours."
        ),
    )
    # Bounded by the body size (an id is at least 2 bytes, "1,").
    blocked: list[int] = Field(
        default=[], description="Node ids no path may enter (voxel ids with `grid.layers`)."
    )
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
    zones: Annotated[
        list[ZoneSpec], BeforeValidator(zones_from_geojson), Field(max_length=MAX_ZONES)
    ] = Field(
        default=[],
        description="Exclusion, inclusion and cost zones: a list, or a GeoJSON FeatureCollection "
        "whose features carry their kind in their properties.",
    )
    margin_m: float = Field(
        default=0.0, ge=0, le=10_000, allow_inf_nan=False,
        description="How far every node, edge and the flown curve keep from the zones.",
    )
    rally: list[Point3] = Field(
        default=[], max_length=MAX_RALLY_POINTS,
        description="Rally points [lat, lon, alt_m above home], uploaded as the rally list.",
    )
    fence: FenceSpec = Field(
        default=FenceSpec(), description="The geofence beyond the zones: its return point."
    )
    vehicle: VehicleSpec | None = Field(
        default=None,
        description="The vehicle's turn and climb limits, checked on the flown curve.",
    )
    energy: EnergySpec | None = Field(
        default=None,
        description=(
            "A physical model that adds the objective 'energy' (joules) to every edge. Needs "
            "`grid.layers` (a flat plan takes `layers: 1`)."
        ),
    )

    @model_validator(mode="after")
    def _moves_fit_the_lattice(self) -> PlanRequest:
        spatial = self.grid.layers is not None
        if spatial and "moves" not in self.model_fields_set:
            self.moves = "NWU"  # the paper's moves plus climbing
        if spatial != (self.moves in MOVE_SETS_3D):
            expected = ("'NWU', 'NWUD', '6' or '26' with grid.layers" if spatial
                        else "'NW', '4' or '8' without grid.layers")
            raise ValueError(f"moves: {self.moves!r} does not fit the lattice; use {expected}")
        if self.energy is not None and not spatial:
            raise ValueError("energy: needs grid.layers (a flat plan takes layers: 1)")
        return self

    @model_validator(mode="after")
    def _vertices_bounded(self) -> PlanRequest:
        vertices = sum(len(zone.polygon or zone.polygon_m or ()) for zone in self.zones)
        if vertices > MAX_VERTICES:
            raise ValueError(f"zones: {vertices} polygon vertices in all, more than the limit "
                             f"of {MAX_VERTICES}")
        return self
