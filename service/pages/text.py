"""Numbers and times as a person reads them on a page: every value a page shows is text made
here, so a number is written the same way in every table."""

from __future__ import annotations

import math
from datetime import UTC, datetime


def number(value: object, digits: int = 4) -> str:
    """A number as a person reads it: integers whole, others to ``digits`` significant
    figures, infinity as ``∞``, a missing value as ``—``; anything else as its text.

    >>> [number(v) for v in (61.0, 0.123456, 12, float("inf"), None, "fuel")]
    ['61', '0.1235', '12', '∞', '—', 'fuel']
    """
    if isinstance(value, float):  # most values are: tested first (a page has thousands)
        if value.is_integer():  # never true of infinity or NaN
            return str(int(value)) if abs(value) < 1e15 else f"{value:.{digits}g}"
        if math.isinf(value):
            return "∞" if value > 0 else "−∞"
        if math.isnan(value):
            return "—"
        return f"{value:.{digits}g}"
    return "—" if value is None else str(value)


def fixed(value: object, decimals: int = 2) -> str:
    """Metres and the like at a fixed number of decimals (``—`` when missing)."""
    if value is None or not isinstance(value, int | float) or isinstance(value, bool):
        return "—"
    return f"{value:.{decimals}f}"


def timestamp(value: object) -> str:
    """An ISO 8601 time as a person reads it.

    >>> timestamp("2026-01-02T04:04:05+01:00")
    '2026-01-02 03:04:05 UTC'
    """
    try:
        moment = datetime.fromisoformat(str(value))
    except ValueError:
        return str(value)
    if moment.tzinfo is not None:
        moment = moment.astimezone(UTC)
    return moment.strftime("%Y-%m-%d %H:%M:%S") + (" UTC" if moment.tzinfo else "")
