"""The 3-D plan's figures, checked for what they show: the lattice in perspective (its blocked
voxels and terrain, the path's nodes, the flown curve) and the altitude profile (the curve over
the layers and the terrain, the climb angle against the vehicle's limits); and the map figures
of a 3-D plan, seen from above.

Expected values come from the request's own numbers: voxel positions from the node numbering
written out again (``id = l * rows * cols + r * cols + c + 1``; east ``-c * cell``, north
``r * cell``, altitude ``base_alt_m + l * layer_height_m``), terrain under the curve from scipy's
``RegularGridInterpolator``, the climb angle from the Bernstein formula for the derivative.
"""

from __future__ import annotations

import json
import math
import time
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from matplotlib.collections import LineCollection, PolyCollection
from mpl_toolkits.mplot3d import Axes3D
from scipy.interpolate import RegularGridInterpolator

from planner.bezier import BezierCurve
from service.figures import (
    FIGURE_NAMES,
    FigureNotApplicableError,
    applicable_figures,
    build_figure,
    figure_bytes,
    render,
    write_figures,
)
from service.figures.altitude import Profile, altitude_figure_of
from service.figures.grid import BLOCKED_MIN_ALPHA
from service.figures.space import Lattice
from service.figures.space_lattice import CUBE_MARKERS_MAX, VOXEL_MAX, lattice_figure
from service.pipeline import make_plan
from service.schemas import PlanRequest, paper_example
from tests.service.test_figures import gid, gids_starting, legend_texts

#: Positions are whole multiples of the cell and the layer height drawn from the planner's own
#: coordinates: rounding is ~1e-14 m, a misplaced voxel is off by a cell or a layer.
POSITION_TOLERANCE_M = 1e-9
#: The terrain under the curve, bilinear in both the figure and the oracle: rounding only.
TERRAIN_TOLERANCE_M = 1e-9
#: The climb angle from the Bézier's derivative, the figure's and the Bernstein formula's: a
#: low-degree Bézier's derivative rounds at ~1e-14 relative, far below a thousandth of a degree.
ANGLE_TOLERANCE_DEG = 1e-9
#: How long the lattice3d figure of a 100 x 100 x 20 lattice may take to build and save as PNG
#: or SVG; it takes 0.15-0.5 s (the drawing is bounded: space_lattice's docstring).
BIG_LATTICE_SECONDS = 1.5

CELL, LAYER, BASE = 10.0, 5.0, 20.0
#: A ridge across row 1: with the default 10 m clearance it closes layer 0 (20 m) over its two
#: 12 m nodes and nothing above.
RIDGE = [[0, 0, 0, 0], [5, 12, 12, 5], [0, 5, 5, 0], [0, 0, 0, 0]]
RIDGE_VOXELS = {1 * 4 + 1 + 1, 1 * 4 + 2 + 1}  # layer 0, row 1, cols 1 and 2
BLOCKED_ID = 1 * 16 + 2 * 4 + 0 + 1  # layer 1, row 2, col 0


def voxel_position(node: int, rows: int, cols: int) -> tuple[float, float, float]:
    """The numbering written out again: east, north, altitude above home of voxel ``node``."""
    layer, rest = divmod(node - 1, rows * cols)
    row, col = divmod(rest, cols)
    return -col * CELL, row * CELL, BASE + layer * LAYER


def space_request(**extra) -> dict:
    return {"grid": {"rows": 4, "cols": 4, "layers": 3, "cell_size_m": CELL,
                     "layer_height_m": LAYER, "base_alt_m": BASE, "terrain_m": RIDGE},
            "moves": "NWU", "weights": {"random": {"objectives": ["distance", "time"], "seed": 1}},
            "origin": {"lat": 47.397742, "lon": 8.545594, "alt_m": 488}, **extra}


def planned(request: dict) -> tuple[dict, dict]:
    model = PlanRequest.model_validate(request)
    return make_plan(model), json.loads(model.model_dump_json(by_alias=True))


def cube_corners(collection) -> np.ndarray:
    """The cubes of a collection of their faces (six apiece), each its 24 face corners:
    ``(n, 24, 3)``. matplotlib keeps the 3-D faces as given in ``_faces``."""
    return collection._faces.reshape(-1, 24, 3)


def scatter_points(collection) -> np.ndarray:
    """A 3-D scatter's points ``(n, 3)`` as given to it."""
    return np.column_stack(collection._offsets3d)


@pytest.fixture(scope="module")
def ridge():
    """A 4 x 4 x 3 plan over a ridge, one voxel blocked by id, climbs limited."""
    vehicle = {"max_climb_deg": 40, "max_descent_deg": 30}
    return planned(space_request(blocked=[BLOCKED_ID], vehicle=vehicle))


@pytest.fixture(scope="module")
def paper():
    return planned(paper_example())


# --------------------------------------------------------------------------- which figures


def test_a_3d_plan_has_both_3d_figures_after_the_curve(ridge):
    assert FIGURE_NAMES.index("lattice3d") == FIGURE_NAMES.index("curve") + 1
    assert FIGURE_NAMES.index("altitude") == FIGURE_NAMES.index("curve") + 2
    assert applicable_figures(ridge[0]) == ("grid", "curve", "lattice3d", "altitude",
                                            "curvature")


@pytest.mark.parametrize("name", ["lattice3d", "altitude"])
def test_a_2d_plan_has_no_3d_figures_and_is_told_why(paper, name):
    assert name not in applicable_figures(paper[0])
    with pytest.raises(FigureNotApplicableError,
                       match=rf"figure {name}: applies only to 3-D plans \(a request with "
                             r"grid.layers\); this plan is on the plane"):
        build_figure(name, *paper)


@pytest.mark.parametrize("name", ["grid", "curve", "lattice3d", "altitude", "curvature"])
def test_every_figure_of_a_3d_plan_renders_to_a_real_image(ridge, name):
    png = render(name, *ridge, fmt="png")
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    assert width == 704  # 6.4 in at 110 dpi
    assert height > 300
    svg = ET.fromstring(render(name, *ridge, fmt="svg"))
    assert svg.tag == "{http://www.w3.org/2000/svg}svg"


def test_write_figures_writes_the_3d_figures_too(tmp_path, ridge):
    written = write_figures(*ridge, tmp_path, formats=("png",))
    assert [path.name for path in written] == [
        "grid.png", "curve.png", "lattice3d.png", "altitude.png", "curvature.png"]


# --------------------------------------------------------------------------- lattice3d of a plan


def test_lattice3d_draws_the_flown_curve_and_the_path_in_the_missions_frame(ridge):
    document, request = ridge
    fig = build_figure("lattice3d", document, request)
    (ax,) = [ax for ax in fig.axes if isinstance(ax, Axes3D)]
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == (
        "east of node 1 (m)", "north of node 1 (m)", "altitude above home (m)")
    # The curve the mission flies: the document's points, up lifted to above home.
    expected = np.asarray(document["curve"]["points"]) + np.array([0.0, 0.0, BASE])
    np.testing.assert_allclose(np.column_stack(gid(fig, "curve").get_data_3d()), expected,
                               rtol=0, atol=POSITION_TOLERANCE_M)
    nodes = document["path"]["nodes"]
    np.testing.assert_allclose(np.column_stack(gid(fig, "path-nodes").get_data_3d()),
                               [voxel_position(n, 4, 4) for n in nodes],
                               rtol=0, atol=POSITION_TOLERANCE_M)
    for name, node in (("start", nodes[0]), ("goal", nodes[-1])):
        np.testing.assert_allclose(np.column_stack(gid(fig, name).get_data_3d())[0],
                                   voxel_position(node, 4, 4), atol=POSITION_TOLERANCE_M)
    assert {f"start (node {nodes[0]})", f"goal (node {nodes[-1]})"} <= set(legend_texts(fig))


def test_lattice3d_draws_each_blocked_voxel_and_the_ridge_as_cubes(ridge):
    document, request = ridge
    fig = build_figure("lattice3d", document, request)
    cubes = cube_corners(gid(fig, "blocked-voxels"))
    expected = RIDGE_VOXELS | {BLOCKED_ID}
    assert document["space"]["blocked_voxels"] == len(expected)
    # Each cube fills its voxel: a cell wide and deep, a layer tall, around its centre.
    np.testing.assert_allclose(np.ptp(cubes, axis=1), [[CELL, CELL, LAYER]] * len(expected))
    centres = {tuple(centre) for centre in cubes.mean(axis=1)}
    assert centres == {voxel_position(n, 4, 4) for n in expected}
    assert isinstance(gid(fig, "terrain"), PolyCollection)  # the ground as a surface
    texts = legend_texts(fig)
    assert "blocked voxels (1)" in texts
    assert "voxels below terrain + 10 m (2)" in texts


def test_lattice3d_keeps_the_metres_proportions(ridge):
    fig = build_figure("lattice3d", *ridge)
    (ax,) = [ax for ax in fig.axes if isinstance(ax, Axes3D)]
    aspect = ax.get_box_aspect()
    # 40 m east and north (three cells and half a cell either side); altitude 0 (the ground) to
    # 32.5 m (the top layer and half of one): true, since it is no flatter than a quarter.
    np.testing.assert_allclose(aspect / aspect[0], [1.0, 1.0, 32.5 / 40.0], rtol=1e-12)


# --------------------------------------------------------------------------- lattice3d bounded


def lattice(layers: int, rows: int, cols: int, blocked_ids=(), terrain=None,
            clearance: float = 10.0) -> Lattice:
    blocked = np.zeros((layers, rows, cols), dtype=bool)
    blocked.ravel()[np.asarray(blocked_ids, dtype=int) - 1] = True
    plain = Lattice(blocked, CELL, LAYER, BASE, terrain, clearance)
    return Lattice(blocked | plain.under_terrain, CELL, LAYER, BASE, terrain, clearance)


def straight_path(shape) -> tuple[tuple[int, int], np.ndarray]:
    layers, rows, cols = shape
    ends = np.array([[0.0, 0.0, BASE],
                     [-(cols - 1) * CELL, (rows - 1) * CELL, BASE + (layers - 1) * LAYER]])
    return (1, layers * rows * cols), ends


def test_past_the_cube_bound_the_visible_voxels_are_markers_within_their_bound():
    rng = np.random.default_rng(7)
    shape = (20, 100, 100)
    ids = 1 + rng.choice(math.prod(shape), 30_000, replace=False)
    cut = lattice(*shape, ids)
    nodes, ends = straight_path(shape)
    fig = lattice_figure(cut, nodes, ends, ends, "big")
    assert not gids_starting(fig, "blocked-voxels")
    points = scatter_points(gid(fig, "blocked-cubes"))
    assert VOXEL_MAX < len(points) <= CUBE_MARKERS_MAX
    # Every marker is a blocked voxel's centre (whole metres: compared exactly).
    assert {tuple(p) for p in points} <= {voxel_position(n, 100, 100) for n in ids}
    assert "blocked voxels (30000, 3000 drawn)" in legend_texts(fig)


def test_a_solid_block_is_drawn_by_its_surface_only():
    # A 10 x 10 x 10 block: 1,000 voxels (past the cube bound), 512 of them hidden inside.
    shape, side = (12, 12, 12), range(1, 11)

    def ids(span):
        return [k * 144 + r * 12 + c + 1 for k in span for r in span for c in span]

    block = lattice(*shape, ids(side))
    fig = lattice_figure(block, *straight_path(shape), np.zeros((2, 3)), "block")
    points = scatter_points(gid(fig, "blocked-cubes"))
    assert len(points) == 1000 - 512
    inner = {voxel_position(n, 12, 12) for n in ids(range(2, 10))}
    assert not inner & {tuple(p) for p in points}


@pytest.mark.parametrize("count", [VOXEL_MAX, VOXEL_MAX + 1])
def test_up_to_the_bound_blocked_voxels_are_cubes_and_past_it_markers(count):
    shape = (20, 100, 100)
    ids = 1 + np.random.default_rng(count).choice(math.prod(shape), count, replace=False)
    fig = lattice_figure(lattice(*shape, ids), *straight_path(shape), np.zeros((2, 3)), "bound")
    if count <= VOXEL_MAX:
        assert len(cube_corners(gid(fig, "blocked-voxels"))) == count
        assert not gids_starting(fig, "blocked-cubes")
    else:
        assert len(scatter_points(gid(fig, "blocked-cubes"))) == count  # all on the surface
        assert not gids_starting(fig, "blocked-voxels")


def test_the_terrain_is_a_surface_and_its_voxels_are_not_drawn_on_a_big_lattice():
    shape = (20, 100, 100)
    row, col = np.mgrid[0:100, 0:100]
    terrain = 30 * np.sin(col / 8) * np.cos(row / 11) + 20
    big = lattice(*shape, [20 * 10_000], terrain=terrain)  # and one voxel at the top
    fig = lattice_figure(big, *straight_path(shape), np.zeros((2, 3)), "terrain")
    surface = gid(fig, "terrain")
    assert len(surface.get_paths()) <= 40 * 40  # at most SURFACE_MAX_SIDE quads a side
    points = scatter_points(gid(fig, "blocked-cubes"))
    np.testing.assert_allclose(points, [voxel_position(20 * 10_000, 100, 100)])
    under = int(big.under_terrain.sum())
    assert under > VOXEL_MAX
    assert f"voxels below terrain + 10 m ({under}, under the surface)" in legend_texts(fig)


@pytest.mark.parametrize(("blocked", "with_terrain"), [(5_000, True), (VOXEL_MAX, False)])
def test_the_lattice3d_figure_of_a_big_lattice_draws_in_well_under_a_second(blocked,
                                                                               with_terrain):
    # 100 x 100 x 20: hills and 5,000 voxels blocked at random (markers and a surface), or
    # the most cubes drawn, scattered all over the lattice.
    shape = (20, 100, 100)
    rng = np.random.default_rng(3)
    row, col = np.mgrid[0:100, 0:100]
    terrain = 30 * np.sin(col / 8) * np.cos(row / 11) + 20 if with_terrain else None
    big = lattice(*shape, 1 + rng.choice(math.prod(shape), blocked, replace=False), terrain)
    curve = BezierCurve(np.array([[0.0, 0.0, 0.0], [-500.0, 0.0, 95.0], [-990.0, 990.0, 95.0]]))
    points = curve.evaluate(np.linspace(0.0, 1.0, 1000)) + np.array([0.0, 0.0, BASE])
    nodes, _ = straight_path(shape)
    for fmt in ("png", "svg"):
        started = time.perf_counter()
        figure_bytes(lattice_figure(big, nodes, points[[0, -1]], points, "timed"), fmt)
        elapsed = time.perf_counter() - started
        assert elapsed < BIG_LATTICE_SECONDS, f"{fmt}: {elapsed:.2f} s"


# --------------------------------------------------------------------------- altitude


def test_altitude_draws_the_flown_curve_over_its_layers_and_terrain(ridge):
    document, request = ridge
    fig = build_figure("altitude", document, request)
    height = fig.axes[0]
    assert height.get_ylabel() == "altitude above home (m)"
    assert height.get_xlabel() == "arc length s (m)"
    s, altitude = gid(fig, "altitude").get_xydata().T
    points = np.asarray(document["curve"]["points"])
    np.testing.assert_allclose(altitude, BASE + points[:, 2], rtol=0, atol=POSITION_TOLERANCE_M)
    assert s[0] == pytest.approx(0.0, abs=1e-9)  # the arc-length table's own rounding
    assert s[-1] == pytest.approx(document["curve"]["length_m"], rel=1e-9)
    assert np.all(np.diff(s) > 0)
    layer_lines = gid(fig, "layer-lines")
    assert isinstance(layer_lines, LineCollection)
    heights = sorted({float(y) for segment in layer_lines.get_segments() for y in segment[:, 1]})
    assert heights == [20.0, 25.0, 30.0]  # base_alt_m + l * layer_height_m
    # The terrain under the curve, bilinear between the nodes around each point.
    oracle = RegularGridInterpolator((np.arange(4) * CELL, np.arange(4) * CELL),
                                     np.asarray(RIDGE, float))
    ground = oracle(np.column_stack([points[:, 1], -points[:, 0]]))
    fill = gid(fig, "terrain").get_paths()[0].vertices
    top = fill[1:len(s) + 1]  # fill_between's outline: the top edge, left to right
    np.testing.assert_allclose(top[:, 0], s, rtol=0, atol=1e-12)
    np.testing.assert_allclose(top[:, 1], ground, rtol=0, atol=TERRAIN_TOLERANCE_M)
    np.testing.assert_allclose(gid(fig, "clearance").get_ydata(), ground + 10.0,
                               atol=TERRAIN_TOLERANCE_M)
    waypoints = document["waypoints"]
    np.testing.assert_allclose(gid(fig, "waypoints").get_xydata(),
                               [[w["s_m"], BASE + w["up_m"]] for w in waypoints])


def test_altitude_draws_the_climb_angle_against_the_vehicles_limits(ridge):
    fig = build_figure("altitude", *ridge)
    climb = fig.axes[1]
    assert climb.get_ylabel() == "climb angle (°)"
    assert gid(fig, "max-climb").get_ydata()[0] == 40.0
    assert gid(fig, "max-descent").get_ydata()[0] == -30.0
    # The path's first move is straight up (U): steeper than the vehicle climbs, and said so.
    assert ridge[0]["vehicle"]["climb"]["exceeded"] == ["climb"]
    assert {"vehicle's max climb 40°, exceeded", "vehicle's max descent 30°"} <= set(
        legend_texts(fig))
    angles = gid(fig, "climb-angle").get_ydata()
    assert angles.max() > 0  # the path climbs two layers
    assert np.all(np.abs(angles) <= 90)


def test_altitude_without_terrain_or_limits_draws_neither():
    document, request = planned(space_request() | {"grid": space_request()["grid"] | {
        "terrain_m": None}})
    fig = build_figure("altitude", document, request)
    assert not gids_starting(fig, "terrain")
    assert not gids_starting(fig, "clearance")
    assert not gids_starting(fig, "max-")


def test_the_climb_angle_is_the_flown_beziers_own(ridge):
    # The oracle: the Bézier's first derivative from the textbook formula,
    # z' = n sum (P_{i+1} - P_i) B_i^{n-1}(t), at the parameters curve.points were taken at.
    document, request = ridge
    fig = build_figure("altitude", document, request)
    control = np.asarray(document["curve"]["control_points"])
    t = np.linspace(0.0, 1.0, len(document["curve"]["points"]))
    n = len(control) - 1
    basis = np.array([[math.comb(n - 1, i) * x**i * (1 - x) ** (n - 1 - i) for i in range(n)]
                      for x in t])
    first = n * basis @ np.diff(control, axis=0)
    expected = np.degrees(np.arctan2(first[:, 2], np.hypot(first[:, 0], first[:, 1])))
    np.testing.assert_allclose(gid(fig, "climb-angle").get_ydata(), expected,
                               rtol=0, atol=ANGLE_TOLERANCE_DEG)


def test_altitude_of_synthetic_arrays_draws_every_layer_once():
    flat = lattice(50, 2, 2)
    s = np.linspace(0.0, 10.0, 5)
    points = np.column_stack([np.zeros(5), s, np.linspace(0.0, 245.0, 5)])
    fig = altitude_figure_of(Profile(s=s, points=points, climb_deg=np.zeros(5),
                                     waypoints=np.empty((0, 2))), flat, "synthetic")
    heights = [segment[0, 1] for segment in gid(fig, "layer-lines").get_segments()]
    np.testing.assert_allclose(heights, BASE + LAYER * np.arange(50))
    assert not gids_starting(fig, "waypoints")


# --------------------------------------------------------------------------- the maps of 3-D


def test_the_grid_figure_of_a_3d_plan_is_the_lattice_seen_from_above(ridge):
    document, request = ridge
    fig = build_figure("grid", document, request)
    ax = fig.axes[0]
    assert ax.get_title().startswith("Lattice 3 × 4 × 4 seen from above")
    np.testing.assert_allclose(gid(fig, "chosen-path").get_xydata(),
                               [voxel_position(n, 4, 4)[:2] for n in document["path"]["nodes"]],
                               rtol=0, atol=POSITION_TOLERANCE_M)
    # Each column shaded by the share of its three voxels blocked: the ridge's two columns
    # and the blocked voxel's column one in three each (columns mirrored: col 0 drawn east);
    # the opacity from BLOCKED_MIN_ALPHA for a little to 1 for all.
    overlay = gid(fig, "blocked").get_array()[:, ::-1]
    shade = np.zeros((4, 4))
    shade[1, 1] = shade[1, 2] = shade[2, 0] = BLOCKED_MIN_ALPHA + (1 - BLOCKED_MIN_ALPHA) / 3
    np.testing.assert_allclose(overlay[..., 3], shade, rtol=1e-12)
    assert "blocked voxels (the darker, the more of the column's layers)" in legend_texts(fig)
    cost = gid(fig, "cost-map").get_array()
    assert cost.shape == (4, 4)
    assert np.isfinite(cost).all()


def test_the_curve_figure_of_a_3d_plan_draws_its_projection(ridge):
    document, request = ridge
    fig = build_figure("curve", document, request)
    assert "seen from above" in fig.axes[0].get_title()
    polygon = np.asarray(document["curve"]["control_points"])[:, :2]
    np.testing.assert_allclose(gid(fig, "control-polygon").get_xydata(), polygon,
                               atol=POSITION_TOLERANCE_M)
    np.testing.assert_allclose(gid(fig, "waypoints").get_xydata(),
                               [[w["east_m"], w["north_m"]] for w in document["waypoints"]])
