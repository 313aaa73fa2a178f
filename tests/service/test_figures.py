"""The paper's figures, checked for what they show: which edges carry which weights, where the
path runs, what the curve and its curvature are, which points make the Pareto front.

Every plan here is a real one (:func:`service.pipeline.make_plan` on a real request); every
expected value comes from an independent source: the request's own numbers, the paper's node
numbering written out again, Bézier derivatives from the Bernstein formula, arc length from
``scipy.integrate.quad``, a brute-force Pareto front. Figures are inspected as matplotlib
objects and as SVG text, never as pixels.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import re
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.collections import LineCollection
from matplotlib.image import AxesImage
from matplotlib.lines import Line2D
from matplotlib.path import Path as MplPath
from matplotlib.text import Text
from scipy.integrate import quad
from scipy.optimize import brentq

from planner.bezier import BezierCurve
from service import figures
from service.figures import (
    FigureNotApplicableError,
    UnknownFigureError,
    applicable_figures,
    build_figure,
    drawing_parameters,
    render,
    write_figures,
)
from service.pipeline import make_plan
from service.routes.views import FigureCache
from service.schemas import PlanRequest, paper_example

# --------------------------------------------------------------------------- plans and oracles

#: Node positions are whole multiples of the cell (metres east and north of node 1) and a figure
#: draws them from the planner's coordinates: any rounding is ~1e-14 m, a misplaced node or a
#: swapped axis is off by a cell.
POSITION_TOLERANCE_M = 1e-9
#: The cost map's means of one or two edge costs, summed in another order than here: rounding is
#: ~1e-16 relative, while with whole-number weights and objective weights in tenths any other
#: mean differs by 0.05 at least.
COST_MEAN_RTOL = 1e-12


def planned(request: dict) -> tuple[dict, dict]:
    """A real plan: the pipeline's document and the request as the plan store keeps it."""
    model = PlanRequest.model_validate(request)
    return make_plan(model), json.loads(model.model_dump_json(by_alias=True))


def node_position(node: int, cols: int, cell: float) -> tuple[float, float]:
    """The paper's numbering, written out again: node 1 south-east, ids grow west then north."""
    row, col = divmod(node - 1, cols)
    return -col * cell, row * cell


def positions(nodes, cols: int, cell: float) -> np.ndarray:
    return np.array([node_position(n, cols, cell) for n in nodes])


def bernstein_derivatives(control: np.ndarray, t: np.ndarray):
    """Position, first and second derivative of a Bézier from the textbook formula (fine at the
    low degrees used here): z' = n sum (P_{i+1} - P_i) B_i^{n-1}, and again for z''."""

    def bezier(points: np.ndarray) -> np.ndarray:
        n = len(points) - 1
        basis = np.array([[math.comb(n, i) * x**i * (1 - x) ** (n - i) for i in range(n + 1)]
                          for x in t])
        return basis @ points

    n = len(control) - 1
    first = n * np.diff(control, axis=0)
    second = (n - 1) * np.diff(first, axis=0)
    return bezier(control), bezier(first), bezier(second)


def signed_curvature(control: np.ndarray, t: np.ndarray) -> np.ndarray:
    _, d1, d2 = bernstein_derivatives(control, t)
    return (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.linalg.norm(d1, axis=1) ** 3


def flown_curve(document: dict) -> BezierCurve:
    """The plan's Bézier, rebuilt from the control points its document gives."""
    return BezierCurve(np.asarray(document["curve"]["control_points"], dtype=np.float64))


def gid(fig, name: str):
    """The one artist of ``fig`` with ``gid`` ``name``."""
    found = fig.findobj(lambda artist: artist.get_gid() == name)
    assert len(found) == 1, f"{len(found)} artists with gid {name!r}"
    return found[0]


def gids_starting(fig, prefix: str) -> list:
    return fig.findobj(lambda artist: (artist.get_gid() or "").startswith(prefix))


def legend_texts(fig) -> list[str]:
    return [text.get_text() for legend in fig.legends for text in legend.get_texts()]


def monotone_paths(rows: int, cols: int):
    """Every N/W path from node 1 to the last node (the paper's permutations), as node lists."""
    for moves in set(itertools.permutations("N" * (rows - 1) + "W" * (cols - 1))):
        row = col = 0
        nodes = [1]
        for move in moves:
            row, col = (row + 1, col) if move == "N" else (row, col + 1)
            nodes.append(row * cols + col + 1)
        yield nodes


@pytest.fixture(scope="module")
def paper():
    """The paper's 4x4 grid with the combined objective: two tied paths (section 4.2)."""
    return planned(paper_example())


@pytest.fixture(scope="module")
def paper_pareto():
    return planned(paper_example() | {"objective": "pareto"})


def dense_request(rows: int, cols: int, seed: int, **extra) -> dict:
    """A grid sent as dense arrays, as a ground station sends a big one."""
    rng = np.random.default_rng(seed)
    arrays = {name: {direction: rng.integers(1, 10, size=(rows, cols)).astype(float).tolist()
                     for direction in ("N", "W")} for name in ("distance", "time")}
    return {"grid": {"rows": rows, "cols": cols, "cell_size_m": 10.0},
            "weights": {"arrays": arrays}, "waypoints": {"spacing_m": 5.0}, **extra}


@pytest.fixture(scope="module")
def big():
    """A 100 x 100 grid (20,000 edges) with a few blocked nodes."""
    return planned(dense_request(100, 100, seed=3, blocked=[5050, 5051, 3030]))


# --------------------------------------------------------------------------- grid and path


def test_grid_writes_every_edge_weight_of_the_paper_beside_its_edge(paper):
    document, request = paper
    fig = build_figure("grid", document, request)
    labels = gids_starting(fig, "edge-label")
    assert len(labels) == len(request["weights"]["edges"]) == 24
    cell = request["grid"]["cell_size_m"]
    placed = [(np.array(t.get_position()), t.get_text()) for t in labels]
    for edge in request["weights"]["edges"]:
        tail = np.array(node_position(edge["from"], 4, cell))
        head = np.array(node_position(edge["to"], 4, cell))
        text = f"{edge['cost']['distance']:g},{edge['cost']['time']:g}"  # matrix[1,2] = {2,3}
        near = [label for where, label in placed
                if np.linalg.norm(where - (tail + head) / 2) < 0.2 * cell]
        assert near == [text], (edge, near)


def test_grid_numbers_the_nodes_as_the_paper_does(paper):
    document, request = paper
    fig = build_figure("grid", document, request)
    numbered = {int(t.get_text()): t.get_position() for t in gids_starting(fig, "node-label")}
    assert sorted(numbered) == list(range(1, 17))
    for node, where in numbered.items():
        assert where == pytest.approx(node_position(node, 4, 10.0), abs=POSITION_TOLERANCE_M)
    # bottom right: the start corner; top left: the goal
    assert numbered[1] == pytest.approx((0.0, 0.0), abs=POSITION_TOLERANCE_M)
    assert numbered[16] == pytest.approx((-30.0, 30.0), abs=POSITION_TOLERANCE_M)


def test_grid_draws_the_chosen_path_through_its_nodes_and_the_other_tie_dashed(paper):
    document, request = paper
    fig = build_figure("grid", document, request)
    chosen = gid(fig, "chosen-path")
    assert isinstance(chosen, Line2D)
    np.testing.assert_allclose(chosen.get_xydata(), positions(document["path"]["nodes"], 4, 10.0),
                               rtol=0, atol=POSITION_TOLERANCE_M)
    assert len(chosen.get_xydata()) - 1 == 6  # six moves from node 1 to node 16
    others = [t["nodes"] for t in document["ties"] if t["nodes"] != document["path"]["nodes"]]
    ties = gid(fig, "tied-paths")
    assert isinstance(ties, LineCollection)
    assert len(ties.get_segments()) == len(others) == 1
    np.testing.assert_allclose(ties.get_segments()[0], positions(others[0], 4, 10.0),
                               rtol=0, atol=POSITION_TOLERANCE_M)
    assert ties.get_linestyle() != chosen.get_linestyle()
    costs = document["path"]["costs"]
    assert legend_texts(fig) == [
        f"chosen path: distance {costs['distance']:g}, time {costs['time']:g}",
        "edge, its weights: distance,time",
        "other tied paths (1)",
        "start (node 1)",
        "goal (node 16)",
    ]
    (ax,) = fig.axes
    assert ax.get_xlabel() == "east of node 1 (m)"
    assert ax.get_ylabel() == "north of node 1 (m)"
    assert "Grid 4 × 4, objective combined (2 tied optima)" in ax.get_title()


def expected_edges(rows: int, cols: int, moves: str) -> int:
    """Directed edges of a full grid, counted by hand: N and W, their reverses, the diagonals."""
    straight = (rows - 1) * cols + rows * (cols - 1)
    diagonal = 2 * (rows - 1) * (cols - 1)
    return {"NW": straight, "4": 2 * straight, "8": 2 * straight + 2 * diagonal}[moves]


@settings(derandomize=True, deadline=None, max_examples=20)
@given(rows=st.integers(2, 6), cols=st.integers(2, 6), moves=st.sampled_from(["NW", "4", "8"]),
       seed=st.integers(0, 1000))
def test_grid_draws_every_edge_once_and_the_path_through_its_nodes(rows, cols, moves, seed):
    document, request = planned({"grid": {"rows": rows, "cols": cols, "cell_size_m": 5.0},
                                 "weights": {"random": {"seed": seed}}, "moves": moves,
                                 "waypoints": {"count": 5}})
    fig = build_figure("grid", document, request)
    edges = expected_edges(rows, cols, moves)
    if edges <= figures.EDGE_LABEL_MAX_EDGES:
        assert len(gid(fig, "edges").get_segments()) == edges
        assert len(gids_starting(fig, "edge-label")) == edges
        assert len(gids_starting(fig, "node-label")) == rows * cols
    else:
        assert gid(fig, "cost-map").get_array().shape == (rows, cols)
    np.testing.assert_allclose(gid(fig, "chosen-path").get_xydata(),
                               positions(document["path"]["nodes"], cols, 5.0),
                               rtol=0, atol=POSITION_TOLERANCE_M)


def test_grid_of_a_pareto_plan_draws_every_other_front_path(paper_pareto):
    document, request = paper_pareto
    fig = build_figure("grid", document, request)
    alternatives = gid(fig, "pareto-paths")
    expected = [positions(p["nodes"], 4, 10.0)
                for p in document["pareto"] if p["nodes"] != document["path"]["nodes"]]
    drawn = list(alternatives.get_segments())
    assert len(drawn) == len(expected)

    def by_nodes(path: np.ndarray) -> tuple:
        # Sorted by their nodes, rounded to the centimetre: nodes lie a cell apart, so rounding
        # noise cannot reorder them.
        return tuple(np.round(path, 2).ravel())

    for mine, theirs in zip(sorted(drawn, key=by_nodes), sorted(expected, key=by_nodes),
                            strict=True):
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=POSITION_TOLERANCE_M)
    assert f"other Pareto-optimal paths ({len(expected)})" in legend_texts(fig)


def test_grid_marks_blocked_nodes_in_black(paper):
    request = paper_example() | {"moves": "4", "method": "dijkstra", "blocked": [6, 7]}
    document, stored = planned(request)
    fig = build_figure("grid", document, stored)
    blocked = gid(fig, "blocked")
    np.testing.assert_allclose(sorted(map(tuple, blocked.get_offsets())),
                               sorted([node_position(6, 4, 10.0), node_position(7, 4, 10.0)]),
                               rtol=0, atol=POSITION_TOLERANCE_M)
    assert "blocked node" in legend_texts(fig)
    assert not set(document["path"]["nodes"]) & {6, 7}


def test_a_big_grid_is_a_cost_map_not_twenty_thousand_labels(big):
    document, request = big
    fig = build_figure("grid", document, request)
    assert not gids_starting(fig, "edge-label")
    assert not gids_starting(fig, "node-label")
    assert len(fig.findobj(Text)) < 80  # ticks, axis labels, title, legend, colour bar
    ax = fig.axes[0]
    # Never one artist per edge: an image, a few lines and collections, whatever the size.
    assert len(ax.lines) + len(ax.collections) + len(ax.images) + len(ax.texts) < 12
    image = gid(fig, "cost-map")
    assert isinstance(image, AxesImage)
    # The picture at node (r, c) shows the mean combined cost of the edges leaving it, computed
    # here from the request's own arrays.
    arrays = request["weights"]["arrays"]
    data = np.asarray(image.get_array())
    left, right, bottom, top = image.get_extent()
    rng = np.random.default_rng(0)
    for r, c in [(0, 0), (99, 99), (0, 99), (99, 0), *rng.integers(0, 100, size=(20, 2))]:
        east, north = -c * 10.0, r * 10.0
        i = int((north - bottom) / (top - bottom) * data.shape[0])
        j = int((east - left) / (right - left) * data.shape[1])
        leaving = [sum(arrays[name][d][r][c] for name in ("distance", "time"))
                   for d, ok in (("N", r < 99), ("W", c < 99)) if ok]
        if leaving:
            assert data[i, j] == pytest.approx(np.mean(leaving), rel=COST_MEAN_RTOL), (r, c)
        else:
            assert np.ma.is_masked(data[i, j]) or np.isnan(data[i, j])  # the goal leaves nowhere
    colorbar_labels = [ax.get_ylabel() for ax in fig.axes[1:]]
    assert colorbar_labels == ["mean cost of the edges leaving a node (combined)"]


def test_the_cost_map_of_a_weighted_objective_weighs_the_request_arrays():
    weights = {"distance": 0.7, "time": 0.3}
    document, request = planned(dense_request(30, 30, seed=8, objective={"weighted": weights}))
    fig = build_figure("grid", document, request)
    image = gid(fig, "cost-map")
    data = np.asarray(image.get_array())[:, ::-1]  # back to (row, col), col 0 east
    arrays = request["weights"]["arrays"]
    for r, c in [(0, 0), (12, 7), (29, 3), (5, 29)]:
        leaving = [sum(w * arrays[name][d][r][c] for name, w in weights.items())
                   for d, ok in (("N", r < 29), ("W", c < 29)) if ok]
        assert data[r, c] == pytest.approx(np.mean(leaving), rel=COST_MEAN_RTOL)
    assert "objective weighted 0.7 × distance + 0.3 × time" in fig.axes[0].get_title()


def test_a_big_grid_shows_blocked_nodes_as_an_overlay(big):
    document, request = big
    fig = build_figure("grid", document, request)
    overlay = np.asarray(gid(fig, "blocked").get_array())
    opaque = np.argwhere(overlay[:, :, 3] > 0)
    # Columns are mirrored so that column 0 is drawn east: (row, 99 - col).
    expected = sorted((node - 1) // 100 for node in (5050, 5051, 3030))
    assert sorted(int(r) for r, _ in opaque) == expected
    assert sorted(99 - int(c) for _, c in opaque) == sorted((n - 1) % 100 for n in (5050, 5051,
                                                                                     3030))


# --------------------------------------------------------------------------- curve


def test_curve_figure_shows_the_papers_bezier_inside_its_convex_hull(paper):
    document, request = paper
    fig = build_figure("curve", document, request)
    nodes = positions(document["path"]["nodes"], 4, 10.0)
    polygon = gid(fig, "control-polygon")
    np.testing.assert_allclose(polygon.get_xydata(), nodes,  # every node a control point
                               rtol=0, atol=POSITION_TOLERANCE_M)
    assert polygon.get_linestyle() == ":"  # the paper's dotted control polygon
    curve = gid(fig, "curve").get_xydata()
    # Endpoint interpolation (eq. 9) and the curve itself, against the Bernstein formula.
    np.testing.assert_allclose(curve[[0, -1]], nodes[[0, -1]], atol=1e-9)
    t = drawing_parameters(flown_curve(document))
    expected, _, _ = bernstein_derivatives(nodes, t)
    np.testing.assert_allclose(curve, expected, atol=1e-9)
    hull = MplPath(gid(fig, "convex-hull").get_xy())
    assert hull.contains_points(curve, radius=1e-6).all() or \
        hull.contains_points(curve, radius=-1e-6).all()  # the convex hull property
    (ax,) = fig.axes
    assert ax.get_aspect() == 1.0  # a setting, not a computation: "equal" is stored as 1.0
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("east of node 1 (m)", "north of node 1 (m)")
    assert "of degree 6" in ax.get_title()


def test_curve_figure_numbers_the_waypoints_of_a_small_plan(paper):
    document, request = paper
    fig = build_figure("curve", document, request)
    waypoints = document["waypoints"]
    marks = gid(fig, "waypoints").get_xydata()
    np.testing.assert_allclose(marks, [[w["east_m"], w["north_m"]] for w in waypoints],
                               rtol=0, atol=POSITION_TOLERANCE_M)
    numbers = sorted(int(t.get_text()) for t in gids_starting(fig, "waypoint-label"))
    assert numbers == [w["seq"] for w in waypoints]
    assert f"waypoints ({len(waypoints)}), numbered" in legend_texts(fig)


def test_curve_figure_of_a_long_path_marks_waypoints_without_numbers(big):
    document, request = big
    fig = build_figure("curve", document, request)
    assert len(gid(fig, "waypoints").get_xydata()) == len(document["waypoints"]) > 40
    assert not gids_starting(fig, "waypoint-label")


def test_piecewise_curve_figure_stays_within_a_fifth_of_a_cell_of_the_path():
    request = dense_request(30, 30, seed=5, curve={"kind": "piecewise"})
    document, stored = planned(request)
    fig = build_figure("curve", document, stored)
    nodes = positions(document["path"]["nodes"], 30, 10.0)
    np.testing.assert_allclose(gid(fig, "control-polygon").get_xydata(), nodes,
                               rtol=0, atol=POSITION_TOLERANCE_M)
    curve = gid(fig, "curve").get_xydata()
    a, b = nodes[:-1], nodes[1:]
    ab = b - a
    u = np.clip(np.einsum("mkd,kd->mk", curve[:, None] - a, ab) / (ab**2).sum(1), 0, 1)
    distance = np.linalg.norm(curve[:, None] - (a + u[..., None] * ab), axis=2).min(axis=1)
    assert distance.max() <= 0.2 * 10.0
    assert len(gid(fig, "segment-control-points").get_xydata()) == 4 * len(
        document["curve"]["control_points"])


# --------------------------------------------------------------------------- curvature


def test_curvature_profile_reproduces_the_papers_figure_7(paper):
    document, request = paper
    fig = build_figure("curvature", document, request)
    by_t, by_s = fig.axes
    assert by_t.get_xlabel() == "curve parameter t"
    assert by_s.get_xlabel() == "arc length s (m)"
    assert by_t.get_ylabel() == by_s.get_ylabel() == "curvature κ (1/m)"
    assert gid(by_t, "zero-line").get_ydata() == pytest.approx([0.0, 0.0])
    chosen = document["path"]["nodes"]
    (other,) = [t["nodes"] for t in document["ties"] if t["nodes"] != chosen]
    for index, nodes in enumerate([chosen, other]):
        t, kappa = gid(by_t, f"profile-{index}").get_xydata().T
        np.testing.assert_allclose(kappa, signed_curvature(positions(nodes, 4, 10.0), t),
                                   rtol=1e-9, atol=1e-12)
    chosen_kappa = gid(by_t, "profile-0").get_ydata()
    other_kappa = gid(by_t, "profile-1").get_ydata()
    # Section 4.2: the chosen curve never turns right; the other one does, once.
    assert chosen_kappa.min() >= -1e-12
    assert other_kappa.min() < -0.05
    marks = gid(by_t, "sign-changes").get_xdata()
    assert len(marks) == sum(t["curvature"]["sign_changes"] for t in document["ties"]) == 1
    # The mark sits where the curvature crosses zero (found here by root finding).
    def kappa_of(x: float) -> float:
        return float(signed_curvature(positions(other, 4, 10.0), np.array([x]))[0])

    root = brentq(kappa_of, marks[0] - 0.05, marks[0] + 0.05, xtol=1e-12)
    assert marks[0] == pytest.approx(root, abs=1e-4)
    assert gid(by_t, "profile-0").get_linewidth() > gid(by_t, "profile-1").get_linewidth()
    texts = legend_texts(fig)
    assert texts[0].startswith("chosen: 1→5→6→10→11→15→16\n0 sign changes")
    assert texts[1].startswith("tie 1: 1→2→6→10→11→15→16\n1 sign change,")


def test_curvature_against_arc_length_uses_the_curves_true_length(paper):
    document, request = paper
    fig = build_figure("curvature", document, request)
    _, by_s = fig.axes
    nodes = positions(document["path"]["nodes"], 4, 10.0)
    t = drawing_parameters(flown_curve(document))
    s = gid(by_s, "profile-s-0").get_xdata()

    def speed(x: float) -> float:
        return float(np.linalg.norm(bernstein_derivatives(nodes, np.array([x]))[1]))

    for i in (0, len(t) // 3, len(t) // 2, len(t) - 1):
        assert s[i] == pytest.approx(quad(speed, 0.0, t[i], epsabs=1e-12)[0], rel=1e-8, abs=1e-9)
    assert s[-1] == pytest.approx(document["curve"]["length_m"], rel=1e-9)
    assert by_s.get_xlim() == pytest.approx((0.0, document["curve"]["length_m"]), rel=1e-9)


def test_many_tied_profiles_share_one_grey_style_and_one_legend_entry(big):
    document, request = big
    others = len(document["ties"]) - 1
    assert others > figures.PROFILE_LEGEND_MAX  # the 100 x 100 grid ties many times over
    fig = build_figure("curvature", document, request)
    by_t, by_s = fig.axes
    for ax in (by_t, by_s):
        assert len(gid(ax, "tied-profiles").get_segments()) == others
    assert any(text.startswith(f"the other {others} tied paths") for text in legend_texts(fig))


# --------------------------------------------------------------------------- pareto front


def test_pareto_figure_plots_exactly_the_brute_force_front(paper_pareto):
    document, request = paper_pareto
    weights = {(e["from"], e["to"]): e["cost"] for e in request["weights"]["edges"]}
    totals = {tuple(sum(weights[a, b][k] for a, b in itertools.pairwise(nodes))
                    for k in ("distance", "time")) for nodes in monotone_paths(4, 4)}
    front = {p for p in totals
             if not any(q != p and q[0] <= p[0] and q[1] <= p[1] for q in totals)}
    fig = build_figure("pareto", document, request)
    (ax,) = fig.axes
    chosen = tuple(gid(ax, "chosen-point").get_offsets()[0])
    others = {tuple(p) for p in gid(ax, "pareto-points").get_offsets()}
    # Exact: totals of the paper's integer weights are whole numbers, exact in any order of sums.
    assert chosen == (document["path"]["costs"]["distance"], document["path"]["costs"]["time"])
    assert others | {chosen} == front
    assert chosen not in others
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("total distance", "total time")
    assert gid(ax, "chosen-label").get_text() == "chosen"
    assert f"Pareto front: {len(front)} non-dominated paths" in ax.get_title()


def test_pareto_figure_of_three_objectives_draws_every_pair():
    request = {"grid": {"rows": 5, "cols": 5}, "objective": "pareto",
               "weights": {"random": {"objectives": ["distance", "time", "risk"], "seed": 4}}}
    document, stored = planned(request)
    fig = build_figure("pareto", document, stored)
    pairs = [(ax.get_xlabel(), ax.get_ylabel()) for ax in fig.axes]
    assert pairs == [("total distance", "total time"), ("total distance", "total risk"),
                     ("total time", "total risk")]


# --------------------------------------------------------------------------- errors


def test_a_figure_that_does_not_apply_is_refused_with_the_reason(paper):
    document, request = paper
    assert applicable_figures(document) == ("grid", "curve", "curvature")
    with pytest.raises(FigureNotApplicableError, match=r"^figure pareto: applies only to plans "
                       r"with objective 'pareto'; this plan's objective is 'combined'$"):
        render("pareto", document, request)


def test_unknown_figures_and_formats_are_refused_naming_the_choices(paper):
    document, request = paper
    with pytest.raises(UnknownFigureError, match=r"^figure: unknown figure 'map'; expected one "
                       r"of grid, curve, lattice3d, altitude, curvature, pareto$"):
        render("map", document, request)
    with pytest.raises(UnknownFigureError, match=r"^format: unknown format 'jpg'; expected one "
                       r"of png, svg$"):
        render("grid", document, request, "jpg")


# --------------------------------------------------------------------------- the bytes


@pytest.mark.parametrize("fmt", ["png", "svg"])
def test_the_same_plan_renders_to_the_same_bytes(paper_pareto, fmt):
    document, request = paper_pareto
    for name in applicable_figures(document):
        first = render(name, document, request, fmt)
        again = render(name, copy.deepcopy(document), copy.deepcopy(request), fmt)
        assert first == again, name


def test_another_process_renders_the_same_bytes(paper_pareto):
    # After a restart the cache is empty: the figure drawn again must be the one a browser
    # (or a file from --out) already holds.
    document, request = paper_pareto
    script = ("import hashlib, json, sys; from service.figures import render; "
              "plan = json.load(sys.stdin); "
              "print(*(hashlib.sha256(render(n, plan['document'], plan['request'], f)).hexdigest()"
              " for n in ('grid', 'curvature', 'pareto') for f in ('png', 'svg')))")
    answer = subprocess.run([sys.executable, "-c", script], check=True, capture_output=True,
                            text=True, input=json.dumps({"document": document,
                                                         "request": request}))
    here = [hashlib.sha256(render(n, document, request, f)).hexdigest()
            for n in ("grid", "curvature", "pareto") for f in ("png", "svg")]
    assert answer.stdout.split() == here


def test_svg_carries_no_date_and_its_path_has_one_segment_per_move(paper):
    document, request = paper
    svg = render("grid", document, request, "svg").decode()
    assert "<dc:date>" not in svg
    root = ET.fromstring(svg)
    ns = {"svg": "http://www.w3.org/2000/svg"}
    (group,) = [g for g in root.iter("{http://www.w3.org/2000/svg}g")
                if g.get("id") == "chosen-path"]
    (path,) = group.findall("svg:path", ns)
    segments = re.findall(r"\bL\b", path.get("d"))
    assert len(segments) == len(document["path"]["nodes"]) - 1 == 6
    assert "<!-- east of node 1 (m) -->" in svg
    assert "<!-- north of node 1 (m) -->" in svg


def test_png_has_the_figures_size(paper):
    document, request = paper
    fig = build_figure("curve", document, request)
    data = figures.figure_bytes(fig, "png")
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = struct.unpack(">II", data[16:24])
    expected = np.round(fig.get_size_inches() * figures.PNG_DPI)
    assert (width, height) == (expected[0], expected[1])


def test_write_figures_writes_every_applicable_figure(tmp_path, paper, paper_pareto):
    written = write_figures(*paper, tmp_path / "combined")
    assert sorted(p.name for p in written) == sorted(
        f"{name}.{fmt}" for name in ("grid", "curve", "curvature") for fmt in ("png", "svg"))
    assert all(p.stat().st_size > 1000 for p in written)
    written = write_figures(*paper_pareto, tmp_path / "pareto", formats=("svg",))
    assert sorted(p.name for p in written) == ["curvature.svg", "curve.svg", "grid.svg",
                                               "pareto.svg"]
    assert (tmp_path / "pareto" / "grid.svg").read_bytes() == render("grid", *paper_pareto, "svg")


# --------------------------------------------------------------------------- the routes


def test_figure_route_serves_the_rendered_figure_and_caches_it(client):
    plan = client.post("/plan", json=paper_example()).json()
    stored_request = client.get(f"/plans/{plan['id']}/request").json()
    response = client.get(f"/plans/{plan['id']}/figures/grid.svg")
    assert response.status_code == 200
    assert response.headers["content-type"] == "image/svg+xml"
    assert response.headers["cache-control"] == "public, max-age=3600"
    assert response.content == render("grid", plan, stored_request, "svg")
    cache = client.app.state.figure_cache
    hits = cache.hits
    again = client.get(f"/plans/{plan['id']}/figures/grid.svg")
    assert again.content == response.content
    assert cache.hits == hits + 1
    png = client.get(f"/plans/{plan['id']}/figures/curvature.png")
    assert png.headers["content-type"] == "image/png"
    assert png.content[:4] == b"\x89PNG"


def test_figure_route_answers_problems_naming_the_field(client, assert_problem):
    plan = client.post("/plan", json=paper_example()).json()
    base = f"/plans/{plan['id']}/figures"
    problem = assert_problem(client.get(f"{base}/pareto.png"), 404, "name", "path")
    assert "objective 'pareto'" in problem["detail"]
    assert_problem(client.get(f"{base}/map.png"), 422, "name", "path")
    assert_problem(client.get(f"{base}/grid.jpg"), 422, "fmt", "path")
    assert_problem(client.get("/plans/no-such-plan/figures/grid.png"), 404, "plan_id", "path")
    client.get(f"{base}/grid.png")  # cached now; a deleted plan still has no figures
    assert client.delete(f"/plans/{plan['id']}").status_code == 204
    assert_problem(client.get(f"{base}/grid.png"), 404, "plan_id", "path")


def test_figure_cache_evicts_the_least_recently_used_past_its_size():
    cache = FigureCache(max_bytes=10)
    made = []

    def maker(value: bytes):
        return lambda: made.append(value) or value

    cache.get_or_make(("a",), maker(b"aaaa"))
    cache.get_or_make(("b",), maker(b"bbbb"))
    cache.get_or_make(("a",), maker(b"never"))  # a hit: now "b" is the least recently used
    cache.get_or_make(("c",), maker(b"cccc"))  # 12 bytes > 10: "b" goes
    assert made == [b"aaaa", b"bbbb", b"cccc"]
    assert cache.get_or_make(("a",), maker(b"x")) == b"aaaa"
    assert cache.get_or_make(("b",), maker(b"bbbb")) == b"bbbb"
    assert made[-1] == b"bbbb"  # it had been evicted: made again
    assert len(cache) == 2
