"""The plan page of a plan with zones: the clearance, the fallback and the turn check in its
summary, and a section that lists the zones, rally points, curves tried and tight turns, all
compared with the request and the plan document they came from, and all escaped."""

from __future__ import annotations

import copy

import pytest

from service.pages.plan import plan_page
from tests.service.test_page import PAGE_TAGS, SCRIPT, SCRIPT_ESCAPED, Page, planned, stored
from tests.service.test_zones_space import ASIDE_M, corridor, wall
from tests.service.zoned_plans import MARGIN_M, MIN_TURN_RADIUS_M, fallback_request, zoned_request


@pytest.fixture(scope="module")
def zoned():
    document, request = planned(zoned_request())
    return stored(document), request


@pytest.fixture(scope="module")
def fallback():
    document, request = planned(fallback_request())
    return stored(document), request


def facts(page: Page) -> str:
    return " ".join(" ".join(page.text).split())


def test_the_summary_gives_the_clearance_and_the_turn_check(zoned):
    document, request = zoned
    text = facts(Page(plan_page(document, request)))
    clearance = document["zones"]["clearance_m"]
    assert f"clearance {clearance:.2f} m (margin {MARGIN_M:g} m)" in text
    assert "zone violations none" in text
    tightest = document["vehicle"]["curve_min_radius_m"]
    assert f"vehicle's turns ok: tightest {tightest:.2f} m ≥ {MIN_TURN_RADIUS_M:.2f} m" in text
    assert "fallback" not in text  # the curve asked for was flown


def test_the_zones_section_lists_each_zone_as_the_request_gave_it(zoned):
    document, request = zoned
    page = Page(plan_page(document, request))
    rows = page.rows("zones")
    assert [row["zone"] for row in rows] == [f"zones[{i}]" for i in range(5)]
    assert [row["kind"].split()[0] for row in rows] == [
        "exclusion", "exclusion", "inclusion", "cost", "cost"]
    assert rows[0]["shape"] == "circle of radius 2.50 m around -10.00 m east, 20.00 m north"
    assert rows[1]["shape"] == "polygon of 4 vertices (lat, lon)"
    assert rows[2]["shape"] == "polygon of 4 vertices (m)"
    lat, lon = request["zones"][4]["circle"]["center"]
    assert rows[4]["shape"] == f"circle of radius 4.00 m around {lat:.7f}, {lon:.7f}"
    assert [row["factor"] for row in rows] == ["—", "—", "—", "time ×3", "distance ×1.5"]
    text = facts(page)
    zones = document["zones"]
    assert (f"closed by the zones {zones['closed_nodes']} node"
            f"{'' if zones['closed_nodes'] == 1 else 's'}, {zones['closed_edges']} edges") in text
    assert f"margin {MARGIN_M:.2f} m" in text


def test_the_rally_points_and_the_return_point_are_listed(zoned):
    document, request = zoned
    page = Page(plan_page(document, request))
    rows = page.rows("rally points")
    assert [(row["lat (°)"], row["lon (°)"], row["alt (m above home)"]) for row in rows] == [
        (f"{lat:.7f}", f"{lon:.7f}", f"{alt:g}") for lat, lon, alt in request["rally"]]
    lat, lon, alt = request["fence"]["return_point"]
    assert f"fence return point {lat:.7f}, {lon:.7f}, {alt:g} m above home" in facts(page)


def test_the_map_figures_captions_say_the_zones_are_drawn(zoned):
    page = Page(plan_page(*zoned))
    captions = {image["src"]: image["alt"] for image in page.images}
    assert "exclusion hatched red" in captions["figures/grid.svg"]
    assert "exclusion hatched red" in captions["figures/curve.svg"]
    assert "zones" not in captions["figures/curvature.svg"]


def test_a_fallback_and_tight_turns_are_said_and_tabled(fallback):
    document, request = fallback
    assert document["zones"]["fallback"] == "piecewise"  # the request is made to need one
    page = Page(plan_page(document, request))
    text = facts(page)
    assert "fallback tie 1 as a piecewise curve, after 1 curve came too near zones[0]" in text
    tried = page.rows("curves tried")
    assert [(row["path"], row["curve"], row["came too near"]) for row in tried] == [
        (f"tie {a['tie'] + 1}", a["kind"], ", ".join(a["violated"]) or "— (flown)")
        for a in document["zones"]["attempts"]]
    assert page.row_classes["curves tried"][1:] == ["", "chosen"]  # the flown one last
    tighter = document["vehicle"]["tighter"]
    assert len(tighter) >= 1
    assert (f"vehicle's turns too tight in {len(tighter)} stretch"
            f"{'' if len(tighter) == 1 else 'es'} (< 20.00 m)") in text
    assert [(row["from s (m)"], row["to s (m)"], row["min radius (m)"])
            for row in page.rows("turns tighter than the vehicle's")] == [
        (f"{t['from_m']:.2f}", f"{t['to_m']:.2f}", f"{t['min_radius_m']:.2f}") for t in tighter]


def test_violations_in_a_document_are_counted_and_tabled(zoned):
    document, request = copy.deepcopy(zoned)
    document["zones"]["violations"] = [
        {"zone": "zones[1]", "kind": "exclusion", "clearance_m": 0.0, "at_m": 12.5}]
    page = Page(plan_page(document, request))
    assert "zone violations 1" in facts(page)
    assert page.rows("zone violations") == [
        {"zone": "zones[1]", "kind": "exclusion", "clearance (m)": "0.00",
         "at arc length (m)": "12.50"}]


def test_a_3d_plan_says_which_zones_the_fence_leaves_out_and_where_it_cuts_into_them():
    # A wall below 35 m (planned over, left out of the fence) and a zone aside at every altitude.
    document, request = planned(corridor(wall(ceiling_m=35),
                                         {"kind": "exclusion", "polygon_m": ASIDE_M}))
    zones = document["zones"]
    assert (zones["not_in_fence"], zones["banded_violations"]) == (["zones[0]"], [])
    page = Page(plan_page(stored(document), request))
    text = facts(page)
    assert ("not in the fence zones[0] (altitude bounds, which a MAVLink fence has not: "
            "planned around in 3-D)") in text
    assert "violations in 3-D none" in text
    assert [row["altitudes (m above home)"] for row in page.rows("zones")] == [
        "below 35", "every altitude"]
    assert "violations in 3-D" not in page.tables
    # A curve that cut into the wall: counted in the summary and tabled.
    cut = copy.deepcopy(document)
    cut["zones"]["banded_violations"] = [
        {"zone": "zones[0]", "kind": "exclusion", "clearance_m": 0.0, "at_m": 18.25}]
    page = Page(plan_page(stored(cut), request))
    assert "violations in 3-D 1" in facts(page)
    assert page.rows("violations in 3-D") == [
        {"zone": "zones[0]", "kind": "exclusion", "clearance (m)": "0.00",
         "at arc length (m)": "18.25"}]


def test_a_2d_plans_zones_table_has_no_altitudes_and_its_facts_no_3d_check(zoned):
    document, request = zoned
    assert document["zones"]["not_in_fence"] == []
    page = Page(plan_page(document, request))
    assert "altitudes (m above home)" not in page.rows("zones")[0]
    text = facts(page)
    assert "not in the fence" not in text
    assert "violations in 3-D" not in text


def test_cost_zones_alone_have_no_clearance_to_give():
    document, request = planned(zoned_request(zones=[zoned_request()["zones"][3]]))
    text = facts(Page(plan_page(stored(document), request)))
    assert document["zones"]["clearance_m"] is None
    assert "clearance" not in text
    assert "zones[0]" in text


def test_a_plan_without_zones_has_no_zones_section():
    document, request = planned({"grid": {"rows": 3, "cols": 3}, "weights": {"random": {}}})
    html = plan_page(stored(document), request)
    assert 'id="zones"' not in html
    for word in ("clearance", "fallback", "rally", "turns"):
        assert word not in facts(Page(html))


def test_every_zone_text_of_a_document_is_shown_escaped(fallback):
    document, request = copy.deepcopy(fallback)
    zones = document["zones"]
    zones["violations"] = [{"zone": SCRIPT, "kind": SCRIPT, "clearance_m": 0.0, "at_m": 1.0}]
    zones["fallback"] = SCRIPT
    zones["attempts"][0]["violated"] = [SCRIPT]
    zones["attempts"][0]["kind"] = SCRIPT
    zones["not_in_fence"] = [SCRIPT]
    zones["banded_violations"] = [{"zone": SCRIPT, "kind": SCRIPT, "clearance_m": 0.0,
                                   "at_m": 1.0}]
    request["zones"][0]["kind"] = SCRIPT  # a store file edited by hand
    html = plan_page(document, request)
    assert "<script" not in html.lower()
    page = Page(html)
    assert set(page.tags) <= PAGE_TAGS
    # The fallback fact (its kind and the zone it came near), the violation's zone and kind,
    # the attempt's kind and zone, the zone's kind; the zone not in the fence, the 3-D
    # violation's zone and kind.
    assert html.count(SCRIPT_ESCAPED) >= 10
    assert "".join(page.text).count(SCRIPT) >= 10
