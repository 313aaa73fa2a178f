"""The paper's figures for a plan, drawn with matplotlib's headless renderers.

Six figures, each named as the routes and ``--out DIR`` name their files:

* ``grid`` (the paper's Figures 2-5): the weighted grid, nodes numbered as the paper numbers
  them, every edge weight written on its edge when the grid is small and a colour map of the
  chosen objective's cost when it is not, blocked nodes, the chosen path, and tied paths and
  Pareto alternatives in their own styles.
* ``curve`` (Figures 1, 3 and 6): the curve inside its control polygon and convex hull, and the
  waypoints sampled along it.
* on both maps (``grid`` and ``curve``), the request's zones: exclusion red and hatched,
  inclusion outlined, cost shaded by factor, the margin dashed; and the rally points and the
  fence's return point. A plan without them is drawn exactly as it was before zones existed.
* ``curvature`` (Figure 7): :math:`\\kappa` against the curve parameter and against arc length,
  one profile per tied path on shared axes with the chosen one highlighted.
* ``pareto``: the Pareto front, one objective against another, the chosen path labelled.
* ``lattice3d`` and ``altitude``, for a plan on layers (the paper's future work): the voxel
  lattice in 3-D with its obstacles, the terrain and the flown curve; and the altitude along
  the curve's arc length with the layers, the terrain under it and the climb angle.

:func:`build_figure` returns the :class:`matplotlib.figure.Figure` (tests read what it contains);
:func:`render` turns it into PNG or SVG bytes that are identical for the same plan, every time.

Big grids are drawn with one artist per kind of thing (an image for the cost map, one
collection for all alternative paths), never one artist per edge: a 100 x 100 grid has 20,000
edges and stays well under a second to draw.

One job per module: :mod:`.plan` reads the plan once, :mod:`.style` holds the geometry, palette
and layout every figure shares, :mod:`.grid`, :mod:`.curve`, :mod:`.curvature` and
:mod:`.pareto` draw one figure each, :mod:`.zones` draws the zones and rally points over the
two maps, :mod:`.output` encodes bytes deterministically, and :mod:`.catalogue` ties them
together. What other modules use is imported from here; the palette
and the layout's measures stay in :mod:`.style`.
"""

from .catalogue import (
    FIGURE_NAMES,
    applicable_figures,
    build_figure,
    render,
    write_figures,
)
from .curvature import PROFILE_LEGEND_MAX, curvature_figure, sign_change_points
from .curve import WAYPOINT_LABEL_MAX, curve_figure
from .errors import FigureError, FigureNotApplicableError, UnknownFigureError
from .grid import EDGE_LABEL_MAX_EDGES, grid_figure
from .output import MEDIA_TYPES, SVG_HASH_SALT, figure_bytes
from .pareto import pareto_figure, pareto_pairs
from .style import FIGURE_WIDTH_IN, PNG_DPI, drawing_parameters

__all__ = [
    "EDGE_LABEL_MAX_EDGES",
    "FIGURE_NAMES",
    "FIGURE_WIDTH_IN",
    "MEDIA_TYPES",
    "PNG_DPI",
    "PROFILE_LEGEND_MAX",
    "SVG_HASH_SALT",
    "WAYPOINT_LABEL_MAX",
    "FigureError",
    "FigureNotApplicableError",
    "UnknownFigureError",
    "applicable_figures",
    "build_figure",
    "curvature_figure",
    "curve_figure",
    "drawing_parameters",
    "figure_bytes",
    "grid_figure",
    "pareto_figure",
    "pareto_pairs",
    "render",
    "sign_change_points",
    "write_figures",
]
