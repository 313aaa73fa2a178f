"""The zones on the map figures: where each zone, the margin and the rally points are drawn, in
which style, as matplotlib artists and as the SVG a browser shows.

Every expected position comes from the request's own numbers (metres east and north of node 1,
or WGS84 points made from them with pymap3d, see :mod:`tests.service.zoned_plans`), never from
the service's conversion; shapes are compared as vertex sets, since a figure may start a ring
anywhere and wind it either way.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import shapely
from matplotlib.collections import LineCollection, PathCollection

from service.figures import applicable_figures, build_figure, render
from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example
from tests.service.zoned_plans import (
    COST_CIRCLE,
    COST_STRIP,
    EXCLUSION_CIRCLE,
    EXCLUSION_SQUARE,
    INCLUSION_RECTANGLE,
    MARGIN_M,
    RALLY_EN,
    RETURN_EN,
    lat_lon,
    zoned_request,
)

#: The service converts WGS84 to the grid's metres exactly as pymap3d placed the points (on the
#: tangent plane, along the normal): any difference is rounding, far below a millimetre.
MAP_TOLERANCE_M = 1e-6
#: A circle zone is a polygon within a centimetre outside the circle (planner.zones).
CIRCLE_TOLERANCE_M = 0.01
MAP_FIGURES = ("grid", "curve")
ZONE_GIDS = ("exclusion-zones", "inclusion-zones", "cost-zones", "zone-margin", "rally-points",
             "return-point")
SVG = "{http://www.w3.org/2000/svg}"


def planned(request: dict) -> tuple[dict, dict]:
    model = PlanRequest.model_validate(request)
    return make_plan(model), json.loads(model.model_dump_json(by_alias=True))


@pytest.fixture(scope="module")
def zoned():
    return planned(zoned_request())


@pytest.fixture(scope="module")
def zoned_figures(zoned):
    return {name: build_figure(name, *zoned) for name in MAP_FIGURES}


def gid(fig, name: str):
    found = fig.findobj(lambda artist: artist.get_gid() == name)
    assert len(found) == 1, f"{len(found)} artists with gid {name!r}"
    return found[0]


def legend_texts(fig) -> list[str]:
    return [text.get_text() for legend in fig.legends for text in legend.get_texts()]


def vertex_set(points) -> set[tuple[float, float]]:
    """The distinct vertices of a ring, to the micrometre (they are metres, a few tens)."""
    return {(round(float(x), 6), round(float(y), 6)) for x, y in np.asarray(points)}


def is_red(rgba) -> bool:
    red, green, blue, _ = rgba
    return red > 0.7 and green < 0.3 and blue < 0.3


# --------------------------------------------------------------------------- as artists


@pytest.mark.parametrize("name", MAP_FIGURES)
def test_exclusion_zones_are_red_hatched_patches_on_their_outlines(zoned_figures, name):
    zones = gid(zoned_figures[name], "exclusion-zones")
    assert isinstance(zones, PathCollection)
    circle, square = zones.get_paths()
    (center, radius) = EXCLUSION_CIRCLE
    distances = np.linalg.norm(circle.vertices - center, axis=1)
    assert distances.min() >= radius - 1e-9
    assert distances.max() <= radius + 2 * CIRCLE_TOLERANCE_M
    assert len(circle.vertices) >= 16
    assert vertex_set(square.vertices) == vertex_set(EXCLUSION_SQUARE)
    np.testing.assert_allclose(sorted(map(tuple, square.vertices[:-1])),
                               sorted(EXCLUSION_SQUARE), atol=MAP_TOLERANCE_M)
    assert zones.get_hatch() == "////"
    (edge,) = zones.get_edgecolor()
    assert is_red(edge)
    assert "2 exclusion zones" in legend_texts(zoned_figures[name])


@pytest.mark.parametrize("name", MAP_FIGURES)
def test_an_inclusion_zone_is_an_outline_only(zoned_figures, name):
    outline = gid(zoned_figures[name], "inclusion-zones")
    assert isinstance(outline, LineCollection)
    (ring,) = outline.get_segments()
    np.testing.assert_allclose(ring[0], ring[-1])  # closed
    assert vertex_set(ring) == vertex_set(INCLUSION_RECTANGLE)
    assert "1 inclusion zone" in legend_texts(zoned_figures[name])


@pytest.mark.parametrize("name", MAP_FIGURES)
def test_cost_zones_are_shaded_the_darker_the_dearer(zoned_figures, name):
    shaded = gid(zoned_figures[name], "cost-zones")
    strip, circle = shaded.get_paths()
    assert vertex_set(strip.vertices) == vertex_set(COST_STRIP)
    center, radius = COST_CIRCLE  # given in WGS84: placed back where pymap3d put it
    distances = np.linalg.norm(circle.vertices - center, axis=1)
    assert radius - 1e-6 <= distances.min() <= distances.max() <= radius + 2 * CIRCLE_TOLERANCE_M
    time_3, distance_1_5 = shaded.get_facecolor()
    assert time_3[3] > distance_1_5[3] > 0  # factor 3 darker than factor 1.5
    assert "2 cost zones, factor ×1.5 to ×3" in legend_texts(zoned_figures[name])


@pytest.mark.parametrize("name", MAP_FIGURES)
def test_the_margin_is_dashed_around_each_exclusion_zone_and_inside_the_inclusion_one(
        zoned_figures, name):
    margin = gid(zoned_figures[name], "zone-margin")
    rings = margin.get_segments()
    assert len(rings) == 3  # the two exclusion zones grown, the inclusion zone shrunk
    (center, radius) = EXCLUSION_CIRCLE
    grown_circle = np.linalg.norm(rings[0] - center, axis=1)
    assert grown_circle.min() >= radius + MARGIN_M - 1e-6
    assert grown_circle.max() <= radius + MARGIN_M + 2 * CIRCLE_TOLERANCE_M
    square = shapely.Polygon(EXCLUSION_SQUARE)
    np.testing.assert_allclose(shapely.distance(shapely.points(rings[1]), square), MARGIN_M,
                               atol=1e-6)
    shrunk = {(x - math.copysign(MARGIN_M, x + 15), y - math.copysign(MARGIN_M, y - 15))
              for x, y in INCLUSION_RECTANGLE}  # each corner moved 1 m towards (-15, 15)
    assert vertex_set(rings[2]) == vertex_set(list(shrunk))
    dashes = margin.get_linestyle()[0][1]
    assert dashes is not None  # dashed, not solid
    assert len(dashes) >= 2
    assert f"margin {MARGIN_M:g} m" in legend_texts(zoned_figures[name])


@pytest.mark.parametrize("name", MAP_FIGURES)
def test_rally_points_and_the_return_point_are_where_the_request_put_them(zoned_figures, name):
    fig = zoned_figures[name]
    np.testing.assert_allclose(gid(fig, "rally-points").get_xydata(),
                               [(east, north) for east, north, _ in RALLY_EN], atol=MAP_TOLERANCE_M)
    np.testing.assert_allclose(gid(fig, "return-point").get_xydata(), [RETURN_EN[:2]],
                               atol=MAP_TOLERANCE_M)
    assert {"2 rally points", "fence return point"} <= set(legend_texts(fig))


def test_rally_points_are_always_in_view_and_zones_never_widen_it():
    plain_document, plain_request = planned(paper_example())
    far = [[-1000, -1000], [1000, -1000], [1000, 1000], [-1000, 1000]]
    fenced = planned(paper_example() | {"zones": [{"kind": "inclusion", "polygon_m": far}]})
    with_rally = planned(paper_example() | {"rally": [[*lat_lon(60.0, 10.0), 30.0]]})
    for name in MAP_FIGURES:
        plain = build_figure(name, plain_document, plain_request).axes[0]
        plain.apply_aspect()
        fence = build_figure(name, *fenced).axes[0]
        fence.apply_aspect()
        assert fence.get_xlim() == pytest.approx(plain.get_xlim())
        assert fence.get_ylim() == pytest.approx(plain.get_ylim())
        rally = build_figure(name, *with_rally).axes[0]
        assert rally.get_xlim()[1] >= 60.0 - MAP_TOLERANCE_M
        assert plain.get_xlim()[1] < 60.0


def test_a_plan_without_zones_draws_none_of_them():
    document, request = planned(paper_example())
    for name in applicable_figures(document):
        fig = build_figure(name, document, request)
        assert not fig.findobj(lambda artist: artist.get_gid() in ZONE_GIDS), name
        assert not any("zone" in text or "rally" in text for text in legend_texts(fig))


def test_a_hundred_zones_are_three_artists_not_a_hundred():
    zones = [{"kind": ("exclusion", "cost")[i % 2], "circle_m": {
        "center": [-15.0 - 30.0 * (i % 10), 15.0 + 30.0 * (i // 10)], "radius_m": 3.0}}
        | ({"factor": {"time": 1 + i % 4}} if i % 2 else {}) for i in range(100)]
    request = {"grid": {"rows": 31, "cols": 31, "cell_size_m": 10.0},
               "weights": {"random": {"seed": 2}}, "waypoints": {"spacing_m": 10.0},
               "zones": zones, "margin_m": 1.0, "curve": {"kind": "piecewise"}}
    document, stored = planned(request)
    for name in MAP_FIGURES:
        fig = build_figure(name, document, stored)
        assert len(gid(fig, "exclusion-zones").get_paths()) == 50
        assert len(gid(fig, "cost-zones").get_paths()) == 50
        assert len(gid(fig, "zone-margin").get_segments()) == 50
        ax = fig.axes[0]
        assert len(ax.collections) + len(ax.lines) + len(ax.patches) + len(ax.images) < 20


# --------------------------------------------------------------------------- as SVG and PNG


def svg_groups(svg: bytes) -> tuple[ET.Element, dict[str, ET.Element]]:
    root = ET.fromstring(svg)
    return root, {g.get("id"): g for g in root.iter(f"{SVG}g") if g.get("id")}


def style_of(element: ET.Element) -> dict[str, str]:
    return dict(part.strip().split(": ", 1) for part in element.get("style", "").split(";")
                if part.strip())


@pytest.mark.parametrize("name", MAP_FIGURES)
def test_the_svg_shows_hatched_zones_outlines_shades_and_a_dashed_margin(zoned, name):
    root, groups = svg_groups(render(name, *zoned, "svg"))
    patterns = {p.get("id"): p for p in root.iter(f"{SVG}pattern")}
    hatched = groups["exclusion-zones"].findall(f"{SVG}path")
    assert len(hatched) == 2
    for path in hatched:
        fill = style_of(path)["fill"]
        assert fill.startswith("url(#"), fill
        pattern = patterns[fill.removeprefix("url(#").removesuffix(")")]
        (lines,) = pattern.findall(f"{SVG}path")  # the hatch's diagonal lines
        assert style_of(lines)["stroke"] == style_of(path)["stroke"]
        assert is_red([int(style_of(path)["stroke"][i:i + 2], 16) / 255 for i in (1, 3, 5)]
                      + [1.0])
    (outline,) = groups["inclusion-zones"].findall(f"{SVG}path")
    assert style_of(outline)["fill"] == "none"
    shades = [float(style_of(p)["fill-opacity"]) for p in groups["cost-zones"].findall(
        f"{SVG}path")]
    assert len(shades) == 2
    assert shades[0] > shades[1]
    margin = groups["zone-margin"].findall(f"{SVG}path")
    assert len(margin) == 3
    assert all("stroke-dasharray" in style_of(p) for p in margin)
    assert {"rally-points", "return-point"} <= set(groups)


def test_every_figure_of_a_zoned_pareto_plan_renders_in_both_formats():
    document, request = planned(zoned_request(objective="pareto"))
    assert applicable_figures(document) == ("grid", "curve", "curvature", "pareto")
    for name in applicable_figures(document):
        png = render(name, document, request, "png")
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        _, groups = svg_groups(render(name, document, request, "svg"))
        assert ("exclusion-zones" in groups) == (name in MAP_FIGURES)
        # Drawn the same, every time.
        assert render(name, document, request, "png") == png


def test_a_zoned_plan_renders_the_same_bytes_from_a_geojson_collection(zoned):
    _, request = zoned
    ring = [[lon, lat] for lat, lon in request["zones"][1]["polygon"]]
    collection = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"kind": "exclusion"},
         "geometry": {"type": "Polygon", "coordinates": [[*ring, ring[0]]]}}]}
    from_geojson = planned(paper_example() | {"zones": collection})
    listed = planned(paper_example() | {"zones": [request["zones"][1]]})
    for name in MAP_FIGURES:
        assert render(name, *from_geojson, "svg") == render(name, *listed, "svg")
