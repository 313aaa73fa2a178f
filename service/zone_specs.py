"""The request's zones, rally points, fence and vehicle: their shape, as pydantic checks it.

What they mean (a polygon that crosses itself, a start inside a zone) the planner checks, naming
the same fields (``zones[2]``).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import ConfigDict, Field, Strict, ValidationInfo, field_validator, model_validator

from service.spec_base import StrictSpec

#: The most zones one request may give, and the most vertices of all its polygons together:
#: each vertex is tested against the grid nodes near it, each zone costs a pass over its window.
MAX_ZONES = 1_000
MAX_VERTICES = 100_000
#: The most rally points (ArduPilot keeps up to 100 with RALLY_TOTAL; PX4 takes 32).
MAX_RALLY_POINTS = 100

# Numbers strict (no "4" for 4), pairs lax: a JSON array or a Python list is a pair.
Latitude = Annotated[float, Field(ge=-90, le=90, allow_inf_nan=False), Strict()]
Longitude = Annotated[float, Field(ge=-180, le=180, allow_inf_nan=False), Strict()]
Metres = Annotated[float, Field(ge=-1e7, le=1e7, allow_inf_nan=False), Strict()]
Altitude = Annotated[float, Field(ge=-500, le=10_000, allow_inf_nan=False), Strict()]
LatLon = Annotated[tuple[Latitude, Longitude], Field(strict=False)]
EastNorth = Annotated[tuple[Metres, Metres], Field(strict=False)]
#: A rally point or a fence's return point: ``[lat, lon, alt_m above home]``.
Point3 = Annotated[tuple[Latitude, Longitude, Altitude], Field(strict=False)]
Outline = Annotated[list[LatLon], Field(min_length=3, max_length=MAX_VERTICES)]
OutlineM = Annotated[list[EastNorth], Field(min_length=3, max_length=MAX_VERTICES)]
Radius = Annotated[float, Field(gt=0, le=1e6, allow_inf_nan=False)]


def _example(example: dict) -> ConfigDict:
    return ConfigDict(json_schema_extra={"examples": [example]})


class CircleSpec(StrictSpec):
    """A circle on the map: its centre ``[lat, lon]`` and radius."""

    model_config = _example({"center": [47.3978, 8.5455], "radius_m": 25.0})

    center: LatLon = Field(description="[lat, lon], WGS84 degrees.")
    radius_m: Radius = Field(description="Metres.")


class CircleSpecM(StrictSpec):
    """A circle in the plan's metres: its centre ``[east_m, north_m]`` and radius."""

    model_config = _example({"center": [-15.0, 15.0], "radius_m": 4.0})

    center: EastNorth = Field(description="[east_m, north_m] of node 1, in the grid's axes.")
    radius_m: Radius = Field(description="Metres.")


class ZoneSpec(StrictSpec):
    """One zone: its kind and exactly one shape. ``factor`` (cost zones only) multiplies
    objectives on the edges through the zone, by the fraction of each edge inside it.

    ``floor_m`` / ``ceiling_m`` (metres above home, as the mission's altitudes; with
    ``grid.layers`` only) make an exclusion or cost zone act between those altitudes only:
    absent, from the ground up and without top. An inclusion zone takes neither (its fence
    holds at every altitude). A MAVLink fence has no altitudes: an exclusion zone with either
    is planned around but left out of the vehicle's fence."""

    model_config = _example({"kind": "cost", "factor": {"time": 3},
                             "polygon_m": [[-5, 5], [-25, 5], [-25, 12], [-5, 12]]})

    kind: Literal["exclusion", "inclusion", "cost"] = Field(
        description="exclusion: never entered; inclusion: never left; cost: dearer inside.")
    polygon: Outline | None = Field(default=None, description="[[lat, lon], ...], WGS84.")
    circle: CircleSpec | None = Field(default=None, description="A circle on the map.")
    polygon_m: OutlineM | None = Field(
        default=None, description="[[east_m, north_m], ...] of node 1, in the grid's axes.")
    circle_m: CircleSpecM | None = Field(default=None, description="A circle in metres.")
    factor: dict[Annotated[str, Field(min_length=1, max_length=64)],
                 Annotated[float, Field(ge=0, le=1e6, allow_inf_nan=False)]] | None = Field(
        default=None, max_length=8, description='e.g. {"time": 3, "risk": 10}.')
    floor_m: Altitude | None = Field(
        default=None, description="Metres above home: the zone acts only above it (needs "
        "grid.layers; not for inclusion zones). Absent: from the ground up.")
    ceiling_m: Altitude | None = Field(
        default=None, description="Metres above home, above floor_m: the zone acts only below "
        "it (needs grid.layers; not for inclusion zones). Absent: without top.")

    @property
    def banded(self) -> bool:
        """Whether the zone has altitude bounds (a floor or a ceiling)."""
        return self.floor_m is not None or self.ceiling_m is not None

    @field_validator("floor_m", "ceiling_m")
    @classmethod
    def _bounds(cls, value: float | None, info: ValidationInfo) -> float | None:
        if value is None:
            return value
        if info.data.get("kind") == "inclusion":
            raise ValueError("an inclusion zone takes no altitude bounds: its fence holds at "
                             "every altitude")
        floor = info.data.get("floor_m")
        if info.field_name == "ceiling_m" and floor is not None and floor >= value:
            raise ValueError(f"must be above floor_m ({floor:g} m), got {value:g} m")
        return value

    @model_validator(mode="after")
    def _one_shape(self) -> ZoneSpec:
        shapes = [name for name in ("polygon", "circle", "polygon_m", "circle_m")
                  if getattr(self, name) is not None]
        if len(shapes) != 1:
            raise ValueError("a zone has exactly one of polygon, circle, polygon_m, circle_m; "
                             f"got {', '.join(shapes) or 'none'}")
        return self


class FenceSpec(StrictSpec):
    """The vehicle's fence beyond the zones: where it returns to when the fence is breached."""

    model_config = _example({"return_point": [47.3977, 8.5456, 30.0]})

    return_point: Point3 | None = Field(
        default=None, description="[lat, lon, alt_m above home].")


class VehicleSpec(StrictSpec):
    """What the vehicle can fly: its smallest turn radius (or the speed and bank it turns at),
    and the steepest it climbs and descends. Each limit given is checked on the flown curve."""

    model_config = _example({"speed_mps": 15.0, "max_bank_deg": 30.0})

    min_turn_radius_m: Annotated[float, Field(gt=0, le=1e5, allow_inf_nan=False)] | None = Field(
        default=None, description="The smallest radius it turns at, metres.")
    speed_mps: Annotated[float, Field(gt=0, le=500, allow_inf_nan=False)] | None = Field(
        default=None, description="Its cruise speed, with max_bank_deg.")
    max_bank_deg: Annotated[float, Field(gt=0, lt=90, allow_inf_nan=False)] | None = Field(
        default=None, description="Its largest bank angle: R = v^2 / (g tan(bank)).")
    max_climb_deg: Annotated[float, Field(gt=0, le=90, allow_inf_nan=False)] | None = Field(
        default=None, description="The steepest it climbs, degrees above the horizontal.")
    max_descent_deg: Annotated[float, Field(gt=0, le=90, allow_inf_nan=False)] | None = Field(
        default=None, description="The steepest it descends, degrees below the horizontal.")

    @property
    def limits_turns(self) -> bool:
        return self.min_turn_radius_m is not None or self.max_bank_deg is not None

    @property
    def limits_climb(self) -> bool:
        return self.max_climb_deg is not None or self.max_descent_deg is not None

    @model_validator(mode="after")
    def _one_limit(self) -> VehicleSpec:
        by_bank = (self.speed_mps is not None, self.max_bank_deg is not None)
        if self.min_turn_radius_m is not None and any(by_bank):
            raise ValueError("give min_turn_radius_m, or speed_mps with max_bank_deg; not both")
        if self.min_turn_radius_m is None and any(by_bank) and not all(by_bank):
            raise ValueError("give speed_mps with max_bank_deg (R = v^2 / (g tan(bank)))")
        if not (self.limits_turns or self.limits_climb):
            raise ValueError("give min_turn_radius_m, or speed_mps with max_bank_deg, and/or "
                             "max_climb_deg and max_descent_deg")
        return self


def zones_from_geojson(value: object) -> object:
    """A GeoJSON ``FeatureCollection`` of zones as the list of zones it holds (any other value
    as it is): a ``Polygon`` feature is a polygon zone, a ``MultiPolygon`` one zone per polygon
    (in order), a ``Point`` with a ``radius_m`` property a circle; the ``kind`` (and ``factor``,
    ``floor_m``, ``ceiling_m``) come from the feature's properties. GeoJSON gives ``[lon, lat]``:
    they are swapped."""
    if not isinstance(value, dict) or value.get("type") != "FeatureCollection":
        return value
    features = value.get("features")
    if not isinstance(features, list) or len(features) > MAX_ZONES:
        raise ValueError(f"a FeatureCollection's features are a list of at most {MAX_ZONES}")
    return [zone for index, feature in enumerate(features)
            for zone in _feature_zones(index, feature)]


def _feature_zones(index: int, feature: object) -> list[dict[str, object]]:
    where = f"features[{index}]"
    if not isinstance(feature, dict) or feature.get("type") != "Feature":
        raise ValueError(f"{where}: must be a GeoJSON Feature")
    properties = feature.get("properties") or {}
    geometry = feature.get("geometry") or {}
    if not isinstance(properties, dict) or not isinstance(geometry, dict):
        raise ValueError(f"{where}: properties and geometry must be objects")
    common = {"kind": properties.get("kind")}
    for name in ("factor", "floor_m", "ceiling_m"):
        if name in properties:
            common[name] = properties[name]
    kind, coordinates = geometry.get("type"), geometry.get("coordinates")
    if kind == "Point":
        if "radius_m" not in properties:
            raise ValueError(f"{where}: a Point zone needs a radius_m property")
        return [common | {"circle": {"center": _lat_lon(where, coordinates),
                                     "radius_m": properties["radius_m"]}}]
    if kind == "Polygon":
        return [common | {"polygon": _outline(where, coordinates)}]
    if kind == "MultiPolygon" and isinstance(coordinates, list):
        return [common | {"polygon": _outline(f"{where}.coordinates[{k}]", polygon)}
                for k, polygon in enumerate(coordinates)]
    raise ValueError(f"{where}: a zone is a Polygon, a MultiPolygon or a Point, not {kind!r}")


def _outline(where: str, rings: object) -> list[list[object]]:
    if not isinstance(rings, list) or not rings:
        raise ValueError(f"{where}: a polygon's coordinates are a list of rings")
    if len(rings) > 1:
        raise ValueError(f"{where}: a zone with holes is not taken; give the holes as zones "
                         "of their own")
    if not isinstance(rings[0], list) or len(rings[0]) > MAX_VERTICES + 1:
        raise ValueError(f"{where}: a ring is a list of at most {MAX_VERTICES} positions")
    return [_lat_lon(where, position) for position in rings[0]]


def _lat_lon(where: str, position: object) -> list[object]:
    if not isinstance(position, list) or len(position) not in (2, 3):
        raise ValueError(f"{where}: a position is [lon, lat] or [lon, lat, alt]")
    return [position[1], position[0]]
