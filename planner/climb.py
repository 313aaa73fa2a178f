r"""The flown curve against the vehicle's climb and descent limits, as
:func:`planner.clearance.check_turns` holds it to its turn radius.

A vehicle climbs and descends no steeper than its airframe and autopilot allow (ArduPlane's
``TECS_CLMB_MAX`` / ``TECS_SINK_MAX`` are rates, which at a cruise speed are angles of the
flight path). The curve's steepest climb and descent are the extremes of its climb angle
:math:`\operatorname{atan2}(z'_{up}, \lVert (z'_{east}, z'_{north}) \rVert)`,
exact to the summary's accuracy (:func:`planner.curvature.summarize_space`), with the arc
length where each is reached.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.checks import check_positive
from planner.curvature import CurvatureSummary, summarize_curvature
from planner.curve import Curve
from planner.errors import CurveError
from planner.tiebreak import CurveReport

#: The steepest a limit can be: straight up or straight down.
VERTICAL_DEG = 90.0


def check_climb_limit(field: str, value: float | None) -> float | None:
    """A vehicle limit ``vehicle.max_climb_deg`` / ``vehicle.max_descent_deg``: a finite number
    of degrees in (0, 90], or None for no limit."""
    if value is None:
        return None
    degrees = check_positive(field, value)
    if degrees > VERTICAL_DEG:
        raise CurveError(field, f"must be at most {VERTICAL_DEG:g} degrees, got {degrees!r}")
    return degrees


@dataclass(frozen=True)
class ClimbCheck:
    """The curve against the vehicle's limits (degrees, both positive; None: no limit):
    ``climb_deg`` / ``descent_deg`` are the curve's steepest climb and descent (0 if it never
    climbs or descends), ``climb_at_m`` / ``descent_at_m`` the arc length where each is reached
    (None for 0)."""

    max_climb_deg: float | None
    max_descent_deg: float | None
    climb_deg: float
    descent_deg: float
    climb_at_m: float | None
    descent_at_m: float | None

    @property
    def exceeded(self) -> tuple[str, ...]:
        """Which limits the curve exceeds: ``"climb"``, ``"descent"``, both or none."""
        return tuple(
            name
            for name, limit, steepest in (
                ("climb", self.max_climb_deg, self.climb_deg),
                ("descent", self.max_descent_deg, self.descent_deg),
            )
            if limit is not None and steepest > limit
        )

    @property
    def ok(self) -> bool:
        return not self.exceeded

    def as_dict(self) -> dict[str, object]:
        return {
            "max_climb_deg": self.max_climb_deg,
            "max_descent_deg": self.max_descent_deg,
            "curve_max_climb_deg": self.climb_deg,
            "curve_max_descent_deg": self.descent_deg,
            "climb_at_m": self.climb_at_m,
            "descent_at_m": self.descent_at_m,
            "ok": self.ok,
            "exceeded": list(self.exceeded),
        }


def check_climb(
    report_or_curve: CurveReport | Curve,
    max_climb_deg: float | None,
    max_descent_deg: float | None,
) -> ClimbCheck:
    """Where ``report_or_curve``'s curve climbs or descends steeper than the vehicle's limits
    (:func:`check_climb_limit`; None: no limit). A report's summary is the one it keeps; a
    2D curve is level: it never climbs nor descends.

    >>> from planner.bezier import BezierCurve
    >>> check = check_climb(BezierCurve([[0.0, 0.0, 0.0], [0.0, 10.0, 10.0]]), 30.0, 30.0)
    >>> round(check.climb_deg, 9), check.exceeded
    (45.0, ('climb',))
    """
    climb_limit = check_climb_limit("vehicle.max_climb_deg", max_climb_deg)
    descent_limit = check_climb_limit("vehicle.max_descent_deg", max_descent_deg)
    summary: CurvatureSummary = (
        report_or_curve.summary
        if isinstance(report_or_curve, CurveReport)
        else summarize_curvature(report_or_curve)
    )
    space = summary.space
    if space is None:  # a 2D curve
        return ClimbCheck(climb_limit, descent_limit, 0.0, 0.0, None, None)
    return ClimbCheck(
        climb_limit,
        descent_limit,
        space.max_climb_deg,
        space.max_descent_deg,
        space.max_climb_at_m,
        space.max_descent_at_m,
    )
