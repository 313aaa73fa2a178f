"""The plan page of a 3-D plan: both 3-D figures with their captions as alt text, the maps said
to be seen from above, the lattice in the facts; and a 2-D plan's page as it was."""

from __future__ import annotations

import itertools

import pytest

from service.pages.plan import FIGURE_CAPTIONS, SPACE_MAP_CAPTIONS, plan_page
from service.schemas import paper_example
from tests.service.test_figures_space import BLOCKED_ID, space_request
from tests.service.test_page import Page, planned, stored


def facts(html: str) -> dict[str, str]:
    """The header's facts, ``{label: value}``, as a reader sees them (the first of each)."""
    page = Page(html)
    text = [t.strip() for t in page.text if t.strip()]
    found: dict[str, str] = {}
    for label, value in itertools.pairwise(text):
        found.setdefault(label, value)
    return found


@pytest.fixture(scope="module")
def ridge_page():
    document, request = planned(space_request(blocked=[BLOCKED_ID]))
    return document, plan_page(stored(document), request)


def test_a_3d_plans_page_shows_both_3d_figures_with_their_alt_text(ridge_page):
    _, html = ridge_page
    page = Page(html)
    assert [image["src"] for image in page.images] == [
        "figures/grid.svg", "figures/curve.svg", "figures/lattice3d.svg",
        "figures/altitude.svg", "figures/curvature.svg"]
    alt = {image["src"]: image["alt"] for image in page.images}
    assert alt["figures/lattice3d.svg"] == FIGURE_CAPTIONS["lattice3d"]
    assert alt["figures/altitude.svg"] == FIGURE_CAPTIONS["altitude"]
    # Its maps are the lattice seen from above, and say so.
    for name in ("grid", "curve"):
        assert alt[f"figures/{name}.svg"] == FIGURE_CAPTIONS[name] + SPACE_MAP_CAPTIONS[name]
        assert "seen from above" in alt[f"figures/{name}.svg"]
    assert {"figures/lattice3d.png", "figures/altitude.png"} <= set(page.links)
    headings = [t.strip() for t in page.text if t.strip()]
    assert {"Lattice in 3-D", "Altitude profile"} <= set(headings)


def test_a_3d_plans_facts_name_the_lattice_and_its_blocked_voxels(ridge_page):
    document, html = ridge_page
    found = facts(html)
    assert found["lattice"] == ("3 × 4 × 4 voxels, 10 m cells, 5 m layers from 20 m above "
                                "home")
    assert found["blocked voxels"] == (
        f"{document['space']['blocked_voxels']}, those below the terrain + 10 m among them")
    assert "grid" not in found
    assert "blocked nodes" not in found


def test_a_2d_plans_page_is_as_it_was():
    document, request = planned(paper_example() | {"blocked": [6]})
    html = plan_page(stored(document), request)
    page = Page(html)
    assert [image["src"] for image in page.images] == [
        "figures/grid.svg", "figures/curve.svg", "figures/curvature.svg"]
    assert [image["alt"] for image in page.images] == [
        FIGURE_CAPTIONS[name] for name in ("grid", "curve", "curvature")]
    found = facts(html)
    assert found["grid"] == "4 × 4 nodes, 10 m cells"
    assert found["blocked nodes"] == "1"
    assert "lattice" not in found
    assert "blocked voxels" not in found
    assert 'id="figure-lattice3d"' not in html
    assert 'id="figure-altitude"' not in html
