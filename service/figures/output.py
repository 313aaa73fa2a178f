"""A drawn figure as PNG or SVG bytes, identical for an identical figure: no dates, no
software entry, SVG element ids from a fixed salt, one save at a time."""

from __future__ import annotations

import io
import threading
from typing import Any

import matplotlib
from matplotlib.figure import Figure

from .errors import UnknownFigureError
from .style import PNG_DPI

#: Output formats and their media types.
MEDIA_TYPES = {"png": "image/png", "svg": "image/svg+xml"}
#: Salt for the SVG writer's element ids, so they depend on the content only (deterministic).
SVG_HASH_SALT = "curveplan"

# matplotlib's renderers share state (the text cache, rcParams), so one figure is saved at a time.
_SAVE_LOCK = threading.Lock()


def check_format(fmt: str) -> None:
    """Raise :class:`UnknownFigureError` unless ``fmt`` is one of :data:`MEDIA_TYPES`."""
    if fmt not in MEDIA_TYPES:
        raise UnknownFigureError(
            f"format: unknown format {fmt!r}; expected one of {', '.join(MEDIA_TYPES)}")


def figure_bytes(fig: Figure, fmt: str = "png") -> bytes:
    """``fig`` as PNG or SVG bytes, identical for an identical figure (no dates, fixed ids)."""
    check_format(fmt)
    buffer = io.BytesIO()
    # PNG: no "Software" entry; SVG: no date, and element ids from a fixed salt.
    options: dict[str, Any] = (
        # zlib level 1: a third of the default level's time for a file about a quarter larger.
        {"metadata": {"Software": None}, "pil_kwargs": {"compress_level": 1}} if fmt == "png"
        else {"metadata": {"Date": None}})
    with _SAVE_LOCK, matplotlib.rc_context({"svg.hashsalt": SVG_HASH_SALT}):
        fig.savefig(buffer, format=fmt, dpi=PNG_DPI, **options)
    return buffer.getvalue()
