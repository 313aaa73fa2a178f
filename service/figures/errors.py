"""The exceptions the figures raise: every one a ``ValueError`` whose message names the
figure (or format) and the reason, as everywhere in curveplan."""

from __future__ import annotations


class FigureError(ValueError):
    """A figure cannot be drawn; the message names the figure (or format) and the reason."""


class UnknownFigureError(FigureError):
    """The name or format is not one curveplan draws."""


class FigureNotApplicableError(FigureError):
    """The figure exists but does not apply to this plan (e.g. ``pareto`` for ``combined``)."""
