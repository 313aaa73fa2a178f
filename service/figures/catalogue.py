"""Which figures exist, which apply to a plan, and how each is built, rendered and written:
the entry points that :mod:`service.figures` exports."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from service.schemas import PlanRequest

from .altitude import altitude_figure
from .curvature import curvature_figure
from .curve import curve_figure
from .errors import FigureNotApplicableError, UnknownFigureError
from .grid import grid_figure
from .output import check_format, figure_bytes
from .pareto import pareto_figure
from .plan import _Plan
from .space_lattice import lattice3d_figure

#: Figure names in the order a page shows them.
FIGURE_NAMES = ("grid", "curve", "lattice3d", "altitude", "curvature", "pareto")
#: The figures only a 3-D plan (its request gives ``grid.layers``) has.
SPACE_FIGURES = ("lattice3d", "altitude")

_BUILDERS = {"grid": grid_figure, "curve": curve_figure, "lattice3d": lattice3d_figure,
             "altitude": altitude_figure, "curvature": curvature_figure,
             "pareto": pareto_figure}


def applicable_figures(plan_document: Mapping[str, Any]) -> tuple[str, ...]:
    """The figure names that apply to this plan, in page order."""
    return tuple(name for name in FIGURE_NAMES if _not_applicable(name, plan_document) is None)


def _not_applicable(name: str, plan_document: Mapping[str, Any]) -> str | None:
    """Why figure ``name`` does not apply to the plan, or None when it does."""
    if name == "pareto":
        if plan_document.get("objective") != "pareto":
            return (f"applies only to plans with objective 'pareto'; this plan's objective is "
                    f"{plan_document.get('objective')!r}")
        if len(plan_document.get("objectives", ())) < 2:
            return "needs at least two objectives to draw one against another"
    if name in SPACE_FIGURES and not plan_document.get("space"):
        return ("applies only to 3-D plans (a request with grid.layers); this plan is on the "
                "plane")
    if name in ("curve", "curvature", *SPACE_FIGURES) and not plan_document.get("curve"):
        return "the plan has no curve"
    return None


def build_figure(name: str, plan_document: Mapping[str, Any],
                 request: PlanRequest | Mapping[str, Any]) -> Figure:
    """The matplotlib figure ``name`` for the plan made from ``request``.

    Raises :class:`UnknownFigureError` for a name not in :data:`FIGURE_NAMES` and
    :class:`FigureNotApplicableError` for a figure this plan does not have.
    """
    if name not in _BUILDERS:
        raise UnknownFigureError(
            f"figure: unknown figure {name!r}; expected one of {', '.join(FIGURE_NAMES)}")
    reason = _not_applicable(name, plan_document)
    if reason is not None:
        raise FigureNotApplicableError(f"figure {name}: {reason}")
    return _BUILDERS[name](_Plan(plan_document, request))


def render(name: str, plan_document: Mapping[str, Any], request: PlanRequest | Mapping[str, Any],
           fmt: str = "png") -> bytes:
    """Figure ``name`` of the plan as PNG or SVG bytes (see :func:`build_figure`)."""
    check_format(fmt)  # before drawing: a bad format costs no figure
    return figure_bytes(build_figure(name, plan_document, request), fmt)


def write_figures(plan_document: Mapping[str, Any], request: PlanRequest | Mapping[str, Any],
                  out_dir: str | Path, formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Write every applicable figure as ``out_dir/<name>.<fmt>``; return the paths written.

    This is what ``curveplan plan --out DIR`` calls. ``out_dir`` is created if missing; each
    file is written beside its final name and renamed into place.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = _Plan(plan_document, request)  # the grid is built once for all figures
    written = []
    for name in applicable_figures(plan_document):
        fig = _BUILDERS[name](plan)
        for fmt in formats:
            path = out / f"{name}.{fmt}"
            # Replaced whole or not at all: a reader never sees half a picture.
            partial = path.with_name(f".{path.name}.partial")
            partial.write_bytes(figure_bytes(fig, fmt))
            os.replace(partial, path)
            written.append(path)
    return written
