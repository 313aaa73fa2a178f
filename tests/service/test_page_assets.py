"""The pages' templates and stylesheet as files: inlined where a page needs them, served where a
tool asks, and installed with the package."""

from __future__ import annotations

import re
import tomllib
from fnmatch import fnmatch
from pathlib import Path

import service
from service.pages.plan_list import plan_list_page
from service.pages.templates import stylesheet
from service.schemas import paper_example
from tests.service.test_page import Page

SERVICE = Path(service.__file__).parent
PYPROJECT = SERVICE.parent / "pyproject.toml"
STYLESHEET_FILE = SERVICE / "static" / "plan.css"


def test_every_page_carries_the_stylesheet_file_inline_and_fetches_none(client):
    plan = client.post("/plan", json=paper_example()).json()
    pages = [client.get(f"/plans/{plan['id']}/view").text, plan_list_page([], total=0)]
    for html in pages:
        page = Page(html)
        assert page.style.strip() == STYLESHEET_FILE.read_text("utf-8").strip()
        # Only the empty icon is a <link>: no stylesheet to fetch, so a saved page looks the same.
        assert re.findall(r"<link\b[^>]*>", html) == ['<link rel="icon" href="data:,">']


def test_the_stylesheet_loads_nothing_and_cannot_end_its_style_element():
    text = stylesheet().lower()
    for forbidden in ("</", "url(", "@import", "@font-face"):
        assert forbidden not in text


def test_the_app_serves_the_stylesheet_the_pages_carry(client):
    response = client.get("/static/plan.css")
    assert response.status_code == 200
    assert response.headers["content-type"] == "text/css; charset=utf-8"
    assert response.text == STYLESHEET_FILE.read_text("utf-8")
    assert response.headers["cache-control"] == "no-cache"
    again = client.get("/static/plan.css", headers={"If-None-Match": response.headers["etag"]})
    assert again.status_code == 304
    assert again.content == b""
    assert client.head("/static/plan.css").headers["content-length"] == str(len(response.content))
    assert client.get("/static/other.css").status_code == 404
    # Not part of the API: the OpenAPI document (and so schemathesis) leaves it out.
    assert not [path for path in client.get("/openapi.json").json()["paths"]
                if path.startswith("/static")]


def test_the_templates_and_the_stylesheet_are_installed_with_the_package():
    patterns = tomllib.loads(PYPROJECT.read_text())["tool"]["setuptools"]["package-data"][
        "service"]
    assets = [path.relative_to(SERVICE).as_posix()
              for folder in ("templates", "static") for path in (SERVICE / folder).rglob("*")
              if path.is_file()]
    assert "templates/plan.html" in assets
    assert "static/plan.css" in assets
    left_out = [asset for asset in assets if not any(fnmatch(asset, p) for p in patterns)]
    assert left_out == [], "add them to [tool.setuptools.package-data] in pyproject.toml"
