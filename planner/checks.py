"""The planner's input checks: every scalar, point array and parameter array a caller hands in.

Each check is defined once here, so a bad input raises the same message whichever function met it
first; the caller passes the error type of its own room (:class:`~planner.errors.GridError` for
the grid, :class:`~planner.errors.CurveError` for the curves, :class:`~planner.errors.PlannerError`
for the solver's arguments). This module needs nothing but :mod:`planner.errors`, so every
planner module may use it: the curve modules import one another in one direction only
(``checks -> chebyshev -> arclength -> curvature -> deviation -> curvebase -> bezier ->
smoothing -> curve -> tiebreak``), and the grid and the solvers import it beside them.

>>> check_integer("tie_cap", 0, minimum=1)
Traceback (most recent call last):
    ...
planner.errors.PlannerError: tie_cap: must be an integer >= 1, got 0
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike

from planner.errors import CurveError, PlannerError


def is_integer(value: object) -> bool:
    """An integer of any kind (``int``, ``numpy.int64``, ...), but not a bool.

    A plain ``int`` is recognised by its type; only other kinds need the slower look-up of the
    abstract :class:`numbers.Integral` (a request holds thousands of ids and weights).
    """
    return type(value) is int or (
        isinstance(value, numbers.Integral) and not isinstance(value, bool)
    )


def is_number(value: object) -> bool:
    """A real number of any kind (``int``, ``float``, ``numpy.float32``, ...), but not a bool;
    plain ``int`` and ``float`` recognised by their type (see :func:`is_integer`)."""
    return type(value) in (int, float) or (
        isinstance(value, numbers.Real) and not isinstance(value, bool)
    )


def check_integer(field: str, value: object, minimum: int,
                  error: type[PlannerError] = PlannerError) -> int:
    """``value`` as an ``int``, checked to be an integer ``>= minimum``."""
    if not is_integer(value) or value < minimum:
        raise error(field, f"must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_positive(field: str, value: object, error: type[PlannerError] = CurveError) -> float:
    """``value`` as a ``float``, checked to be a finite number ``> 0`` (a spacing, a cell size)."""
    if not is_number(value):
        raise error(field, f"expected a number, got {value!r}")
    number = float(value)
    if not (math.isfinite(number) and number > 0.0):
        raise error(field, f"must be a positive finite number, got {number!r}")
    return number


def check_cell_size(cell_size_m: object, error: type[PlannerError] = CurveError) -> float:
    """The grid's cell size in metres, positive and finite: the grid and the curves both take it.

    >>> check_cell_size(-1)
    Traceback (most recent call last):
        ...
    planner.errors.CurveError: grid.cell_size_m: must be a positive finite number, got -1.0
    """
    return check_positive("grid.cell_size_m", cell_size_m, error)


def check_weight(field: str, value: object, error: type[PlannerError] = PlannerError) -> float:
    """An edge weight as a ``float``: a finite number ``>= 0``."""
    if not is_number(value):
        raise error(field, f"must be a number, got {value!r}")
    if not math.isfinite(value) or value < 0:
        raise error(field, f"must be finite and >= 0, got {value}")
    return float(value)


def as_points(points: ArrayLike, field: str = "curve.control_points") -> np.ndarray:
    """Validate and copy control points (or path nodes) into a read-only float64 array.

    Args:
        points: shape ``(n, 2)`` (east, north) or ``(n, 3)`` (east, north, up), metres.
        field: the request field named in error messages.

    Returns:
        A new ``(n, d)`` float64 array that nobody can write to; the caller's array is untouched.

    >>> as_points([[0, 0], [1, 2]]).tolist()
    [[0.0, 0.0], [1.0, 2.0]]
    """
    try:
        array = np.array(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise CurveError(field, f"expected numbers, got {type(points).__name__}") from exc
    if array.ndim != 2 or array.shape[1] not in (2, 3):
        raise CurveError(
            field, f"expected an array of shape (n, 2) or (n, 3), got shape {array.shape}"
        )
    if array.shape[0] < 2:
        raise CurveError("curve", f"needs at least 2 control points, got {array.shape[0]}")
    finite = np.isfinite(array)
    if not finite.all():
        bad_rows = np.flatnonzero(~finite.all(axis=1))
        row = int(bad_rows[0])
        raise CurveError(
            field, f"coordinates must be finite, row {row} is {array[row].tolist()}"
        )
    array.flags.writeable = False
    return array


def as_parameters(t: ArrayLike) -> np.ndarray:
    """Curve parameters as a 1-D float64 array, checked to lie in ``[0, 1]``."""
    values = np.atleast_1d(np.asarray(t, dtype=np.float64))
    if values.ndim != 1:
        raise CurveError("t", f"expected a scalar or a 1-D array, got shape {values.shape}")
    # The least and the largest value bound them all; NaN fails both comparisons.
    if values.size and not (values.min() >= 0.0 and values.max() <= 1.0):
        raise CurveError("t", "curve parameters must lie in [0, 1]")
    return values
