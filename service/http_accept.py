"""Which representation a client's ``Accept`` header asks for: the one URL ``GET /plans``
answers a browser with HTML and everyone else with JSON."""

from __future__ import annotations


def prefers_html(accept: str | None) -> bool:
    """Whether a client's ``Accept`` header asks for HTML before JSON (a browser does).

    A browser sends ``text/html,...,*/*;q=0.8``: HTML is named, at a quality above JSON's
    (which only the wildcard gives). ``curl`` and HTTP libraries send ``*/*`` or nothing and
    get JSON, as does anyone who names ``application/json`` first.
    """
    if not accept:
        return False
    quality: dict[str, float] = {}
    for part in accept.split(","):
        media, *params = (piece.strip() for piece in part.split(";"))
        q = 1.0
        for param in params:
            key, _, value = param.partition("=")
            if key.strip().lower() == "q":
                try:
                    q = float(value)
                except ValueError:
                    q = 0.0
        quality[media.lower()] = max(q, quality.get(media.lower(), 0.0))
    html = max(quality.get("text/html", 0.0), quality.get("application/xhtml+xml", 0.0))
    json = quality.get("application/json", quality.get("application/*", quality.get("*/*", 0.0)))
    return html > 0.0 and html >= json
