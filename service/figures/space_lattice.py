"""The ``lattice3d`` figure of a 3-D plan: the voxel lattice seen in perspective (matplotlib's
``mplot3d``), its obstacles and terrain, the chosen path's nodes and the flown curve.

The drawing is bounded whatever the lattice's size. Up to :data:`VOXEL_MAX` blocked voxels are
drawn as cubes, one collection of all their faces (not ``ax.voxels``, whose work grows with the
box around the voxels: 150 scattered over 100 x 100 x 20 take 4 s). Past that, the terrain is a
surface (``plot_surface`` on at most :data:`SURFACE_MAX_SIDE` quads a side) and the other
blocked voxels square markers, those on the obstacles' surface only (a voxel whose six
neighbours are all blocked cannot be seen), evenly thinned to at most :data:`CUBE_MARKERS_MAX`:
one artist for them all. A 100 x 100 x 20 lattice draws and saves in 0.15-0.5 s either way.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from .plan import _nodes_text, _Plan
from .space import GROUND_COLOUR, TERRAIN_COLOUR, Lattice, in_space
from .style import (
    BLOCKED_COLOUR,
    CHOSEN_COLOUR,
    GOAL_COLOUR,
    POLYGON_COLOUR,
    START_COLOUR,
    TITLE_Y,
    _arrange,
    _new_figure,
)

#: At most this many blocked voxels are drawn as cubes: 3,000 faces, drawn and saved as SVG in
#: about 0.35 s (PNG 0.16 s); the SVG's time grows by 0.5 ms a cube.
VOXEL_MAX = 500
#: Past :data:`VOXEL_MAX`, at most this many blocked voxels are drawn, as one scatter of square
#: markers (3,000 draw and save in about 0.2 s).
CUBE_MARKERS_MAX = 3000
#: The terrain surface has at most this many quads along a side (40 x 40 draw in about 0.2 s).
SURFACE_MAX_SIDE = 40
#: A lattice much flatter than it is wide is drawn at least this tall (as a share of its width),
#: so its layers stay apart; otherwise the axes keep the metres' true proportions.
MIN_HEIGHT_SHARE = 0.25
#: The panel's height, inches: the box is seen from above at an angle, flatter than the maps.
PANEL_IN = 4.2
#: The box a little smaller than its panel, so the tilted axes' labels stay inside the figure.
BOX_ZOOM = 0.85



def _surface_voxels(mask: np.ndarray) -> np.ndarray:
    """Bool like ``mask`` ``(layers, rows, cols)``: its voxels with a face to see, a
    6-neighbour outside the mask or the lattice's side."""
    p = np.pad(mask, 1, constant_values=False)
    hidden = (p[:-2, 1:-1, 1:-1] & p[2:, 1:-1, 1:-1] & p[1:-1, :-2, 1:-1]
              & p[1:-1, 2:, 1:-1] & p[1:-1, 1:-1, :-2] & p[1:-1, 1:-1, 2:])
    return mask & ~hidden


def _thinned(points: np.ndarray, limit: int) -> np.ndarray:
    """At most ``limit`` of ``points`` ``(n, 3)``, evenly spaced in their order."""
    if len(points) <= limit:
        return points
    return points[np.linspace(0, len(points) - 1, limit).round().astype(int)]


def _unit_cube_faces() -> np.ndarray:
    """Float64 ``(6, 4, 3)``: the faces of the cube with corners at ±1, each its four corners
    in turn (the face ``x = -1``, ``x = +1``, then ``y``, then ``z``)."""
    square = np.array([(-1, -1), (1, -1), (1, 1), (-1, 1)], dtype=np.float64)
    faces = np.empty((3, 2, 4, 3))
    for axis in range(3):
        others = [other for other in range(3) if other != axis]
        for side, sign in enumerate((-1.0, 1.0)):
            faces[axis, side][:, axis] = sign
            faces[axis, side][:, others] = square
    return faces.reshape(6, 4, 3)


_CUBE_FACES = _unit_cube_faces()


def _draw_voxels(ax: Any, lattice: Lattice, handles: list[Any]) -> None:
    """Every blocked voxel a cube, all in one collection of their faces (six apiece, in id
    order): the terrain's brown, the others dark grey."""
    centres = lattice.voxel_positions(lattice.blocked)
    half = 0.5 * np.array([lattice.cell_size_m, lattice.cell_size_m, lattice.layer_height_m])
    faces = (centres[:, None, None, :] + _CUBE_FACES * half).reshape(-1, 4, 3)
    terrain = lattice.under_terrain[lattice.blocked]
    colours = np.where(terrain[:, None], to_rgba(TERRAIN_COLOUR, 0.55),
                       to_rgba(BLOCKED_COLOUR, 0.55))
    ax.add_collection3d(Poly3DCollection(
        faces, facecolors=np.repeat(colours, len(_CUBE_FACES), axis=0), edgecolors="#555555",
        linewidths=0.3, gid="blocked-voxels"))
    _obstacle_legend(lattice, handles, drawn=len(centres), cubes=True)


def _draw_many(ax: Any, lattice: Lattice, handles: list[Any]) -> None:
    """A big lattice: the terrain as a surface, the other obstacles' visible voxels as one
    thinned scatter of square markers."""
    obstacles = lattice.blocked & ~lattice.under_terrain
    points = _thinned(lattice.voxel_positions(_surface_voxels(obstacles)), CUBE_MARKERS_MAX)
    if len(points):
        ax.scatter(*points.T, marker="s", s=14, color=BLOCKED_COLOUR, alpha=0.5,
                   depthshade=False, gid="blocked-cubes")
    _obstacle_legend(lattice, handles, drawn=len(points), cubes=False)


def _obstacle_legend(lattice: Lattice, handles: list[Any], drawn: int, *, cubes: bool) -> None:
    """Legend entries for the obstacles: how many voxels are blocked and how many drawn (the
    terrain's as cubes when ``cubes``, else under its surface)."""
    under = lattice.blocked & lattice.under_terrain
    others, terrain = int(lattice.blocked.sum() - under.sum()), int(under.sum())
    if others:
        drawn_others = drawn - (terrain if cubes else 0)
        shown = "" if drawn_others == others else f", {drawn_others} drawn"
        handles.append(Patch(color=BLOCKED_COLOUR, alpha=0.55,
                             label=f"blocked voxels ({others}{shown})"))
    if terrain:
        where = "" if cubes else ", under the surface"
        handles.append(Patch(color=TERRAIN_COLOUR, alpha=0.55,
                             label=f"voxels below terrain + {lattice.terrain_clearance_m:g} m "
                                   f"({terrain}{where})"))


def _draw_terrain(ax: Any, lattice: Lattice) -> None:
    _, rows, cols = lattice.shape
    north, east = np.mgrid[0:rows, 0:cols] * lattice.cell_size_m
    ax.plot_surface(-east, north, np.asarray(lattice.terrain_m, dtype=np.float64),
                    rcount=min(rows, SURFACE_MAX_SIDE), ccount=min(cols, SURFACE_MAX_SIDE),
                    color=GROUND_COLOUR, shade=True, alpha=0.7, linewidth=0, antialiased=False,
                    gid="terrain")


def lattice_figure(lattice: Lattice, nodes: tuple[int, ...], path: np.ndarray,
                   curve: np.ndarray, title: str) -> Figure:
    """The lattice in perspective: obstacles (bounded, module docstring), the terrain, the
    path's nodes ``path`` ``(n, 3)`` and the flown ``curve`` ``(m, 3)``, both east, north and
    altitude above home in metres, with start and goal marked; ``nodes`` are the path's ids."""
    fig, _ = _new_figure(panels=0)
    ax = fig.add_axes((0.1, 0.1, 0.8, 0.8), projection="3d")
    handles: list[Any] = []
    if lattice.blocked.sum() <= VOXEL_MAX:
        if lattice.blocked.any():
            _draw_voxels(ax, lattice, handles)
    else:
        _draw_many(ax, lattice, handles)
    if lattice.terrain_m is not None:
        _draw_terrain(ax, lattice)
        handles.append(Patch(color=GROUND_COLOUR, alpha=0.7, label="terrain"))
    handles.insert(0, ax.plot(*curve.T, color=CHOSEN_COLOUR, linewidth=2.2, zorder=5,
                              gid="curve", label="flown curve")[0])
    handles.insert(1, ax.plot(*path.T, linestyle=":", linewidth=1.2, color=POLYGON_COLOUR,
                              marker="o", markersize=4 if len(path) <= 60 else 2,
                              markerfacecolor="none", gid="path-nodes",
                              label=f"chosen path ({len(path)} nodes)")[0])
    for point, marker, colour, gid, what in ((path[0], "^", START_COLOUR, "start", "start"),
                                             (path[-1], "*", GOAL_COLOUR, "goal", "goal")):
        ax.plot(*point[:, None], marker=marker, markersize=12, linestyle="none", color=colour,
                markeredgecolor="white", gid=gid)
        node = nodes[0] if gid == "start" else nodes[-1]
        handles.append(Line2D([], [], marker=marker, markersize=10, linestyle="none",
                              color=colour, markeredgecolor="white", label=f"{what} (node {node})"))
    extent = lattice.extent()
    for axis, (low, high) in zip("xyz", extent, strict=True):
        getattr(ax, f"set_{axis}lim")(low, high)
    sizes = np.diff(extent, axis=1).ravel()
    ax.set_box_aspect((sizes[0], sizes[1], max(sizes[2], MIN_HEIGHT_SHARE * sizes[:2].max())),
                      zoom=BOX_ZOOM)
    ax.set_xlabel("east of node 1 (m)")
    ax.set_ylabel("north of node 1 (m)")
    ax.set_zlabel("altitude above home (m)")
    ax.set_title(title, fontsize=10, y=TITLE_Y)
    _arrange(fig, [ax], handles, panel_height=PANEL_IN)
    return fig


def lattice3d_figure(plan: _Plan) -> Figure:
    """The ``lattice3d`` figure of ``plan`` (a 3-D plan): :func:`lattice_figure` of its lattice,
    chosen path and the document's flown curve (``curve.points``, east/north/up metres)."""
    lattice = plan.lattice
    lift = np.array([0.0, 0.0, lattice.base_alt_m])
    curve = in_space(plan.document["curve"]["points"]) + lift
    layers, rows, cols = lattice.shape
    title = (f"Lattice {layers} × {rows} × {cols}, {lattice.layer_height_m:g} m layers from "
             f"{lattice.base_alt_m:g} m\npath {_nodes_text(plan.chosen.nodes)}")
    return lattice_figure(lattice, plan.chosen.nodes, in_space(plan.chosen.position) + lift,
                          curve, title)
