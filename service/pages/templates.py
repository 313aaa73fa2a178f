"""The pages' Jinja2 templates and their stylesheet, and the one function that renders them."""

from __future__ import annotations

import functools
from importlib import resources
from typing import Any

from jinja2 import Environment, PackageLoader, StrictUndefined
from markupsafe import Markup

HTML_MEDIA_TYPE = "text/html; charset=utf-8"
CSS_MEDIA_TYPE = "text/css; charset=utf-8"

#: The stylesheet, in ``service/static/``: inlined into every page, served at ``/static/``.
STYLESHEET = "plan.css"

#: Every template is HTML, so every one autoescapes; a name the template does not get is an
#: error, not an empty string. The templates ship inside the package and never change under a
#: running app, so Jinja need not look at their files again (``auto_reload``).
_TEMPLATES = Environment(
    loader=PackageLoader("service", "templates"),
    autoescape=True,
    undefined=StrictUndefined,
    trim_blocks=True,
    lstrip_blocks=True,
    keep_trailing_newline=True,
    auto_reload=False,
)


@functools.cache
def stylesheet() -> str:
    """The text of ``service/static/plan.css``, read once from the installed package."""
    text = resources.files("service").joinpath("static", STYLESHEET).read_text("utf-8")
    # It goes into a <style> element as it is (CSS must not be HTML-escaped): anything that
    # could close the element or fetch something would undo the page's promises.
    for forbidden in ("</", "url(", "@import", "@font-face"):
        if forbidden in text.lower():
            raise ValueError(f"{STYLESHEET} must not contain {forbidden!r}")
    return text


def render(template: str, **values: Any) -> str:
    """``template`` filled with ``values`` and the stylesheet, the one piece of text it is
    given as markup (it is ours, and checked by :func:`stylesheet`)."""
    return _TEMPLATES.get_template(template).render(stylesheet=Markup(stylesheet()), **values)
