"""Which representation a client gets from its ``Accept`` header: HTML for a browser, JSON for
anyone else (curl, HTTP libraries, a client that names JSON first)."""

from __future__ import annotations

import pytest

from service.http_accept import prefers_html


@pytest.mark.parametrize(
    ("accept", "html"),
    [
        ("text/html,application/xhtml+xml,application/xml;q=0.9,*/*;q=0.8", True),  # a browser
        ("*/*", False),  # curl, httpx
        (None, False),
        ("", False),
        ("application/json", False),
        ("application/json, text/html;q=0.5", False),
        ("text/html;q=0.5, application/json;q=0.4", True),
        ("text/html;q=0", False),
        ("application/xhtml+xml", True),
    ],
)
def test_prefers_html_only_when_the_client_asks_for_html_first(accept, html):
    assert prefers_html(accept) is html
