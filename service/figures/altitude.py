"""The ``altitude`` figure of a 3-D plan: the flown curve's altitude along its arc length over
the layers and the terrain, and its climb angle against the vehicle's limits.

The altitude is the mission's: above home, ``base_alt_m + up``. The climb angle is the
planner's (:func:`planner.curvature.climb_angles`): the tangent's angle above the horizontal,
negative descending, undefined (a gap) where the curve stops.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from planner.curvature import climb_angles

from .plan import _Plan
from .space import GROUND_COLOUR, TERRAIN_COLOUR, Lattice, in_space
from .style import CHOSEN_COLOUR, TITLE_Y, _arrange, _new_figure

LAYER_COLOUR = "#868e96"
LIMIT_COLOUR = "#c92a2a"
#: Waypoints are dots on the curve up to this many; past it, beads under it.
WAYPOINT_DOTS_MAX = 60


@dataclass(frozen=True)
class Profile:
    """The flown curve along its arc length, as the figure draws it."""

    #: Float64 ``(m,)``: arc length from the start, metres, increasing.
    s: np.ndarray
    #: Float64 ``(m, 3)``: east, north, up metres (up from layer 0) at ``s``.
    points: np.ndarray
    #: Float64 ``(m,)``: climb angle at ``s``, degrees, positive climbing (NaN: no tangent).
    climb_deg: np.ndarray
    #: Float64 ``(k, 2)``: each waypoint's arc length and up, metres.
    waypoints: np.ndarray
    #: The vehicle's limits, degrees (both positive), or None where it states none.
    max_climb_deg: float | None = None
    max_descent_deg: float | None = None
    #: The limits the flown curve exceeds, as the plan's vehicle check found: "climb",
    #: "descent" (:class:`planner.climb.ClimbCheck`).
    exceeded: tuple[str, ...] = ()


def altitude_figure_of(profile: Profile, lattice: Lattice, title: str) -> Figure:
    """Two panels against arc length: the altitude (curve, layer lines, terrain filled below
    and its clearance, waypoints) and the climb angle with the vehicle's limits."""
    fig, (height, climb) = _new_figure(panels=2)
    s = profile.s
    altitude = lattice.base_alt_m + profile.points[:, 2]
    handles: list[Any] = []
    layers = lattice.layer_altitudes
    handles.append(height.hlines(layers, s[0], s[-1], colors=LAYER_COLOUR, linewidths=0.8,
                                 linestyles=(0, (4, 3)), zorder=1, gid="layer-lines",
                                 label=f"layers ({len(layers)}, every "
                                       f"{lattice.layer_height_m:g} m from "
                                       f"{lattice.base_alt_m:g} m)"))
    if lattice.terrain_m is not None:
        ground = lattice.terrain_under(profile.points[:, :2])
        floor = min(float(ground.min()), float(layers[0])) - lattice.layer_height_m
        handles.append(height.fill_between(s, ground, floor, color=GROUND_COLOUR, zorder=2,
                                           linewidth=0, gid="terrain",
                                           label="terrain under the curve"))
        if lattice.terrain_clearance_m > 0:
            handles.extend(height.plot(s, ground + lattice.terrain_clearance_m,
                                       color=TERRAIN_COLOUR, linewidth=0.9,
                                       linestyle=(0, (1, 1.5)), zorder=3, gid="clearance",
                                       label=f"terrain + clearance "
                                             f"{lattice.terrain_clearance_m:g} m"))
    handles.insert(0, height.plot(s, altitude, color=CHOSEN_COLOUR, linewidth=2.2, zorder=4,
                                  gid="altitude", label="flown curve")[0])
    if len(profile.waypoints):
        # Few waypoints: dots on the curve. Many: beads under it, so the curve still shows.
        few = len(profile.waypoints) <= WAYPOINT_DOTS_MAX
        handles.extend(height.plot(profile.waypoints[:, 0],
                                   lattice.base_alt_m + profile.waypoints[:, 1],
                                   linestyle="none", marker="o", markersize=3.5 if few else 1.5,
                                   color="#111111", zorder=5 if few else 3, gid="waypoints",
                                   label=f"waypoints ({len(profile.waypoints)})"))
    height.set_ylabel("altitude above home (m)")
    climb.plot(s, profile.climb_deg, color=CHOSEN_COLOUR, linewidth=1.6, zorder=4,
               gid="climb-angle")
    climb.axhline(0.0, color="#555555", linewidth=0.9, zorder=2)
    for limit, sign, kind in ((profile.max_climb_deg, 1, "climb"),
                              (profile.max_descent_deg, -1, "descent")):
        if limit is not None:
            climb.axhline(sign * limit, color=LIMIT_COLOUR, linewidth=1.0, linestyle="--",
                          zorder=3, gid=f"max-{kind}")
            over = ", exceeded" if kind in profile.exceeded else ""
            handles.append(Line2D([], [], color=LIMIT_COLOUR, linewidth=1.0, linestyle="--",
                                  label=f"vehicle's max {kind} {limit:g}°{over}"))
    climb.set_ylabel("climb angle (°)")
    for ax in (height, climb):
        ax.set_xlabel("arc length s (m)")
        ax.set_xlim(s[0], s[-1])
        ax.grid(True, color="#ececec", linewidth=0.6)
    height.set_title(title, fontsize=10, y=TITLE_Y)
    _arrange(fig, [height, climb], handles, panel_height=2.3, columns=1, fontsize=8)
    return fig


def altitude_figure(plan: _Plan) -> Figure:
    """The ``altitude`` figure of ``plan`` (a 3-D plan): the document's flown curve
    (``curve.points``, sampled at evenly spaced parameters) and waypoints, the arc length and
    climb angle from the curve they were sampled from, the vehicle's limits."""
    document = plan.document
    points = in_space(document["curve"]["points"])
    curve = plan.chosen_curve
    t = np.linspace(0.0, 1.0, len(points))  # where the pipeline evaluated curve.points
    # A waypoint of a one-layer lattice (planned on the plane) has no up_m: it flies layer 0.
    waypoints = np.array([[w["s_m"], w.get("up_m", 0.0)]
                          for w in document.get("waypoints") or []])
    vehicle = plan.request.vehicle
    checked = (document.get("vehicle") or {}).get("climb") or {}
    profile = Profile(
        s=curve.arc_length_table.arc_length(t), points=points,
        climb_deg=np.degrees(climb_angles(in_space(curve.derivatives(t)[1]),
                                          curve.stationary_speed)),
        waypoints=waypoints.reshape(-1, 2),
        max_climb_deg=None if vehicle is None else vehicle.max_climb_deg,
        max_descent_deg=None if vehicle is None else vehicle.max_descent_deg,
        exceeded=tuple(checked.get("exceeded", ())),
    )
    rise = np.ptp(points[:, 2])
    title = (f"Altitude along the curve: {document['curve']['length_m']:.1f} m long, "
             f"{rise:.1f} m from lowest to highest")
    return altitude_figure_of(profile, plan.lattice, title)
