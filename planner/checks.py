"""The curve modules' bottom layer: input checks, and the one range limit their numerics share.

Every curve module validates its inputs with these, so a bad input raises the same
:class:`planner.errors.CurveError` with the same message whichever function met it first.
The curve modules import one another in one direction only (each imports only those before
it): ``checks -> chebyshev -> arclength -> curvature -> deviation -> curvebase -> bezier ->
smoothing -> curve -> tiebreak``; this module needs nothing but :mod:`planner.errors`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from planner.errors import CurveError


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
    # Two reductions cost a third of np.all over two comparisons; NaN fails both tests.
    if values.size and not (values.min() >= 0.0 and values.max() <= 1.0):
        raise CurveError("t", "curve parameters must lie in [0, 1]")
    return values


def clamp(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """``x`` limited to ``[lo, hi]`` (NaN stays NaN): :func:`numpy.clip` without its
    several microseconds of argument handling, which the small arrays here would notice."""
    return np.minimum(np.maximum(x, lo), hi)


def check_cell_size(cell_size_m: float) -> float:
    """The grid's cell size in metres, positive and finite."""
    if isinstance(cell_size_m, bool) or not isinstance(cell_size_m, int | float | np.number):
        raise CurveError("grid.cell_size_m", f"expected a number, got {cell_size_m!r}")
    value = float(cell_size_m)
    if not (np.isfinite(value) and value > 0.0):
        raise CurveError("grid.cell_size_m", f"must be a positive finite number, got {value!r}")
    return value
