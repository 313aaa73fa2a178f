"""The plan page and the plan list, read the way a browser reads them: parsed HTML, its images,
links and tables, compared with the plan document they were made from."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser
from urllib.parse import urljoin

import pytest
from fastapi import Request
from hypothesis import given, settings
from hypothesis import strategies as st

from service.pages.plan import plan_page
from service.pages.plan_list import plan_list_page
from service.pipeline import make_plan
from service.routes.plans import plan_list_response
from service.schemas import PlanRequest, paper_example
from service.store import PlanStore


class Page(HTMLParser):
    """What a reader of the page gets: images, links, tables (by their label), scripts, text."""

    def __init__(self, html: str) -> None:
        super().__init__(convert_charrefs=True)
        self.images: list[dict[str, str]] = []
        self.links: list[str] = []
        self.tables: dict[str, list[list[str]]] = {}
        self.tags: list[str] = []
        self.text: list[str] = []
        self.style = ""
        self.row_classes: dict[str, list[str]] = {}
        self._table: str | None = None
        self._cell: list[str] | None = None
        self._in_style = False
        self.feed(html)

    def handle_starttag(self, tag, attrs):
        attributes = {k: v or "" for k, v in attrs}
        self.tags.append(tag)
        if tag == "img":
            self.images.append(attributes)
        elif tag == "a" and "href" in attributes:
            self.links.append(attributes["href"])
        elif tag == "div" and attributes.get("role") == "region":
            self._table = attributes["aria-label"]
            self.tables[self._table] = []
            self.row_classes[self._table] = []
        elif tag == "tr" and self._table is not None:
            self.tables[self._table].append([])
            self.row_classes[self._table].append(attributes.get("class", ""))
        elif tag in ("td", "th") and self._table is not None:
            self._cell = []
        elif tag == "style":
            self._in_style = True

    def handle_endtag(self, tag):
        if tag in ("td", "th") and self._cell is not None:
            self.tables[self._table][-1].append(" ".join("".join(self._cell).split()))
            self._cell = None
        elif tag == "table":
            self._table = None
        elif tag == "style":
            self._in_style = False

    def handle_data(self, data):
        if self._in_style:
            self.style += data
            return
        self.text.append(data)
        if self._cell is not None:
            self._cell.append(data)

    def rows(self, label: str) -> list[dict[str, str]]:
        """The table's body rows as ``{heading: cell}``."""
        head, *body = self.tables[label]
        return [dict(zip(head, row, strict=True)) for row in body]


def planned(request: dict) -> tuple[dict, dict]:
    model = PlanRequest.model_validate(request)
    return make_plan(model), json.loads(model.model_dump_json(by_alias=True))


def stored(document: dict, plan_id: str = "plan-1") -> dict:
    return {"id": plan_id, "created_at": "2026-01-02T03:04:05+00:00", **document}


@pytest.fixture(scope="module")
def paper():
    document, request = planned(paper_example())
    return stored(document), request


def test_the_page_shows_the_figures_that_apply_from_the_figure_routes(paper):
    page = Page(plan_page(*paper))
    assert [image["src"] for image in page.images] == [
        "figures/grid.svg", "figures/curve.svg", "figures/curvature.svg"]
    assert all(len(image["alt"]) > 40 for image in page.images)
    assert {"figures/grid.png", "figures/curve.png", "figures/curvature.png"} <= set(page.links)


def test_the_page_is_self_contained(paper):
    html = plan_page(*paper)
    page = Page(html)
    assert "script" not in page.tags  # no scripts at all, inline or not
    assert not [tag for tag in page.tags if tag in ("iframe", "object", "embed")]
    addresses = [image["src"] for image in page.images] + page.links
    assert not [a for a in addresses if re.match(r"^[a-z]+:", a) and not a.startswith("data:")]
    assert "url(" not in page.style
    assert "@import" not in page.style
    assert "@font-face" not in page.style
    assert '<link rel="icon" href="data:,">' in html  # no request for /favicon.ico


def test_the_page_lists_both_tied_paths_with_their_costs_and_curvature(paper):
    document, request = paper
    page = Page(plan_page(document, request))
    rows = page.rows("tied paths")
    assert len(rows) == 2
    for row, tie in zip(rows, document["ties"], strict=True):
        assert row["nodes"] == " → ".join(map(str, tie["nodes"]))
        assert row["moves"] == tie["moves"]
        # Exact: the paper's integer weights give whole totals, which the page writes whole.
        assert float(row["distance"]) == tie["costs"]["distance"]
        assert float(row["time"]) == tie["costs"]["time"]
        assert float(row["objective (combined)"]) == 61  # the paper's equal combined totals
        assert int(row["sign changes"]) == tie["curvature"]["sign_changes"]
    chosen = [i for i, t in enumerate(document["ties"]) if t["nodes"] == document["path"]["nodes"]]
    assert page.row_classes["tied paths"][1:] == [
        "chosen" if i in chosen else "" for i in range(2)]
    text = " ".join("".join(page.text).split())
    assert "2 paths tie at the optimum." in text
    # Why the chosen one won, and each tie's place in the tie-break.
    assert "Here it was decided by the number of sign changes." in text
    winner = document["tie_break"]["winner"]
    assert rows[winner]["path"] == f"tie {winner + 1} (rank 1) · chosen"
    assert [int(r["path"].split("rank ")[1][0]) for r in rows] == [
        document["tie_break"]["order"].index(i) + 1 for i in range(2)]


def test_the_page_tables_every_waypoint_and_mission_item(paper):
    document, request = paper
    page = Page(plan_page(document, request))
    waypoints = page.rows("waypoints")
    assert len(waypoints) == len(document["waypoints"])
    for row, waypoint in zip(waypoints, document["waypoints"], strict=True):
        assert int(row["seq"]) == waypoint["seq"]
        assert float(row["east (m)"]) == pytest.approx(waypoint["east_m"], abs=0.005)
        assert float(row["north (m)"]) == pytest.approx(waypoint["north_m"], abs=0.005)
        assert float(row["arc length s (m)"]) == pytest.approx(waypoint["s_m"], abs=0.0005)
    items = page.rows("mission items")
    assert len(items) == len(document["mission"]["items"])
    assert [row["command"] for row in items][:2] == ["NAV_WAYPOINT (16)", "NAV_TAKEOFF (22)"]
    first_waypoint = next(i for i in document["mission"]["items"] if i["command"] == 16
                          and i["seq"] > 0)
    assert items[first_waypoint["seq"]]["lat (°)"] == f"{first_waypoint['lat']:.7f}"
    assert {"mission.waypoints", "mission.plan", "mission.geojson"} <= set(page.links)


def test_the_page_summarises_the_curve_and_its_curvature(paper):
    document, request = paper
    text = " ".join(" ".join(Page(plan_page(document, request)).text).split())
    curve = document["curve"]
    assert f"length {curve['length_m']:.2f} m" in text
    assert f"sign changes {curve['curvature']['sign_changes']}" in text
    assert f"min turn radius {curve['curvature']['min_radius_m']:.2f} m" in text
    assert f"waypoints {len(document['waypoints'])}" in text


def test_a_pareto_plan_lists_its_front_and_draws_it(paper):
    document, request = planned(paper_example() | {"objective": "pareto"})
    page = Page(plan_page(stored(document), request))
    assert "figures/pareto.svg" in [image["src"] for image in page.images]
    rows = page.rows("Pareto-optimal paths")
    # Exact: the paper's integer weights give whole totals, which the page writes whole.
    assert [(float(r["distance"]), float(r["time"])) for r in rows] == [
        (p["costs"]["distance"], p["costs"]["time"]) for p in document["pareto"]]


def test_a_weighted_objective_is_shown_with_its_weights_and_value():
    weights = {"distance": 0.7, "time": 0.3}
    document, request = planned(paper_example() | {"objective": {"weighted": weights}})
    page = Page(plan_page(stored(document), request))
    (table,) = [label for label in page.tables if label in ("tied paths", "chosen path")]
    heading = "objective (weighted 0.7 × distance + 0.3 × time)"
    for row in page.rows(table):
        expected = 0.7 * float(row["distance"]) + 0.3 * float(row["time"])
        # The page shows 4 significant figures (service.pages.text.number): within 5e-4 relative.
        assert float(row[heading]) == pytest.approx(expected, rel=1e-3)


def test_a_plan_without_an_origin_says_why_it_has_no_mission():
    request = paper_example()
    del request["origin"]
    document, stored_request = planned(request)
    page = Page(plan_page(stored(document), stored_request))
    assert "mission items" not in page.tables
    assert "No mission: the request gave no origin to place node 1 on the map." in " ".join(
        "".join(page.text).split())


def test_user_text_is_escaped_everywhere():
    hostile = '<img src=x onerror="alert(1)">&'
    request = {"grid": {"rows": 3, "cols": 3},
               "weights": {"random": {"objectives": [hostile, "time"], "seed": 1}},
               "objective": hostile}
    document, stored_request = planned(request)
    html = plan_page(stored(document, plan_id='"><script>alert(2)</script>'), stored_request)
    page = Page(html)
    assert "script" not in page.tags
    assert len(page.images) == 3  # the figures only: the objective's <img> stayed text
    assert hostile in "".join(page.text)  # shown to the reader as typed
    assert "&lt;img src=x onerror=&#34;alert(1)&#34;&gt;&amp;" in html  # as MarkupSafe escapes


#: Markup, and template syntax, where a user may write text: both must come out as typed.
SCRIPT = '<script>alert("owned")</script>{{ 7 * 7 }}'
SCRIPT_ESCAPED = "&lt;script&gt;alert(&#34;owned&#34;)&lt;/script&gt;{{ 7 * 7 }}"


def test_a_script_in_an_objective_name_or_any_field_is_shown_escaped():
    request = {"grid": {"rows": 3, "cols": 3}, "origin": paper_example()["origin"],
               "weights": {"random": {"objectives": [SCRIPT, "time"], "seed": 1}},
               "objective": SCRIPT}
    document, stored_request = planned(request)
    # Every other text field of a stored document too, as a store file edited by hand has them.
    document = stored(document, plan_id=SCRIPT) | {"method": SCRIPT, "timings_ms": {SCRIPT: 1.0}}
    document["mission"] = document["mission"] | {"flavour": SCRIPT}
    html = plan_page(document, stored_request)
    assert "<script" not in html.lower()
    page = Page(html)
    assert "script" not in page.tags
    text = "".join(page.text)
    # The plan id (title, heading, the JSON link), the objective (facts, a column heading, the
    # objective's heading), the method, the mission's flavour, the footer's stage.
    assert html.count(SCRIPT_ESCAPED) >= 8
    assert text.count(SCRIPT) >= 7
    assert f"../{SCRIPT}" in page.links  # an attribute, escaped and read back as written
    (table,) = [label for label in page.tables if label in ("tied paths", "chosen path")]
    assert SCRIPT in page.tables[table][0]


def test_a_script_in_a_listed_plan_is_shown_escaped():
    item = {"id": SCRIPT, "created_at": SCRIPT, "grid": {"rows": 3, "cols": 3},
            "objective": SCRIPT, "method": SCRIPT, "costs": {SCRIPT: 1.0, "time": 2.0},
            "path_nodes": 5, "tie_count": 1}
    html = plan_list_page([item], total=1, next_href=f"plans?cursor={SCRIPT}")
    assert "<script" not in html.lower()
    page = Page(html)
    (row,) = page.rows("stored plans")
    assert row["plan"] == row["objective"] == row["method"] == row["created"] == SCRIPT
    assert row[SCRIPT] == "1"  # the objective's column, headed by its name
    assert f"plans/{SCRIPT}/view" in page.links
    assert f"plans?cursor={SCRIPT}" in page.links


#: Every element the page may contain; anything else would have come from user text.
PAGE_TAGS = {"html", "head", "meta", "link", "title", "style", "body", "header", "main", "footer",
             "h1", "h2", "h3", "p", "a", "nav", "ul", "li", "dl", "div", "dt", "dd", "section",
             "figure", "img", "figcaption", "table", "thead", "tbody", "tr", "th", "td", "code",
             "details", "summary"}


@settings(derandomize=True, deadline=None, max_examples=25)
@given(name=st.text(st.characters(exclude_categories=("Cs",)), min_size=1, max_size=12).filter(
    lambda name: name not in ("combined", "pareto", "time")))
def test_any_objective_name_is_shown_as_text_and_never_as_markup(name):
    request = {"grid": {"rows": 3, "cols": 3},
               "weights": {"random": {"objectives": [name, "time"], "seed": 2}},
               "objective": name, "waypoints": {"count": 4}}
    document, stored_request = planned(request)
    page = Page(plan_page(stored(document), stored_request))
    assert set(page.tags) <= PAGE_TAGS
    (table,) = [label for label in page.tables if label in ("tied paths", "chosen path")]
    # A column heading, as the user wrote it (HTML shows runs of white space as one space).
    assert " ".join(name.split()) in page.tables[table][0]


def test_the_plan_list_links_every_plan_to_its_page(tmp_path):
    with PlanStore(tmp_path / "plans.sqlite3") as store:
        ids = []
        for objective in ("distance", "time", "combined"):
            request = PlanRequest.model_validate(paper_example() | {"objective": objective})
            ids.append(store.add(request, make_plan(request))["id"])
        page_of_two = store.page(2)
        html = plan_list_page(page_of_two.items, total=page_of_two.total,
                              next_href=f"plans?cursor={page_of_two.next_cursor}&limit=2")
    page = Page(html)
    rows = page.rows("stored plans")
    assert [row["plan"] for row in rows] == [ids[2], ids[1]]  # newest first
    assert [row["objective"] for row in rows] == ["combined", "time"]
    assert f"plans/{ids[2]}/view" in page.links
    assert f"plans/{ids[1]}/view" in page.links
    assert f"plans?cursor={page_of_two.next_cursor}&limit=2" in page.links
    assert "3 stored, newest first." in "".join(page.text)


def test_a_browser_gets_the_plan_list_as_html_and_others_get_none(tmp_path):
    def asking(accept: str) -> Request:
        return Request({"type": "http", "method": "GET", "path": "/plans",
                        "headers": [(b"accept", accept.encode())]})

    with PlanStore(tmp_path / "plans.sqlite3") as store:
        request = PlanRequest.model_validate(paper_example())
        plan_id = store.add(request, make_plan(request))["id"]
        page = store.page(20)
    browser = "text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8"
    response = plan_list_response(asking(browser), page, limit=20)
    assert response is not None
    assert response.headers["content-type"] == "text/html; charset=utf-8"
    assert response.headers["vary"] == "Accept"
    assert f"plans/{plan_id}/view" in Page(response.body.decode()).links
    assert plan_list_response(asking("*/*"), page, limit=20) is None
    assert plan_list_response(asking("application/json"), page, limit=20) is None


def test_an_empty_plan_list_says_how_to_make_one():
    page = Page(plan_list_page([], total=0))
    assert not page.tables
    assert "No plans yet" in "".join(page.text)


# --------------------------------------------------------------------------- the route


def test_view_route_serves_the_page_of_a_stored_plan(client):
    plan = client.post("/plan", json=paper_example()).json()
    response = client.get(f"/plans/{plan['id']}/view")
    assert response.status_code == 200
    assert response.headers["content-type"] == "text/html; charset=utf-8"
    page = Page(response.text)
    assert f"Plan {plan['id']}" in " ".join("".join(page.text).split())
    # The page's relative links resolve (as a browser resolves them) to routes that answer.
    here = f"/plans/{plan['id']}/view"
    for image in page.images:
        response = client.get(urljoin(here, image["src"]))
        assert response.status_code == 200, image["src"]
        assert response.headers["content-type"] == "image/svg+xml"
    assert urljoin(here, "../../plans") == "/plans"
    assert client.get(urljoin(here, f"../{plan['id']}")).json()["id"] == plan["id"]
    assert client.get(urljoin(here, "request")).status_code == 200


def test_view_route_answers_404_for_an_unknown_plan(client, assert_problem):
    assert_problem(client.get("/plans/no-such-plan/view"), 404, "plan_id", "path")
