"""The flown curve over the terrain, measured against a dense sampling of the same curve and
the same bilinear ground, and the stretches it comes nearer than the clearance."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.space.terrain import ground_slope, ground_under, terrain_clearance
from planner.tiebreak import CurveReport

CELL = 10.0


def test_the_ground_is_bilinear_between_nodes_and_held_beyond_the_edge():
    terrain = [[0.0, 10.0], [20.0, 30.0]]  # [row][col]; east = -col * cell, north = row * cell
    points = [[0.0, 0.0], [-5.0, 0.0], [-5.0, 5.0], [-10.0, 10.0], [-30.0, 20.0]]
    assert ground_under(terrain, CELL, points).tolist() == [0.0, 5.0, 15.0, 30.0, 30.0]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.integers(-3, 0), st.integers(0, 3), st.integers(0, 4)),
                min_size=2, max_size=6, unique=True),
       st.integers(0, 2**31 - 1))
def test_the_lowest_height_is_a_dense_sampling_of_the_curves_within_a_samples_slack(nodes, seed):
    terrain = np.random.default_rng(seed).uniform(0, 30, size=(4, 4))
    points = np.array([[c * CELL, r * CELL, up * 10.0] for c, r, up in nodes])
    report = CurveReport(points, "bezier", cell_size_m=CELL)
    check = terrain_clearance(report, terrain, base_alt_m=20.0, cell_size_m=CELL,
                              clearance_m=5.0)
    dense = report.curve.evaluate(np.linspace(0.0, 1.0, 20_001))
    heights = 20.0 + dense[:, 2] - ground_under(terrain, CELL, dense[:, :2])
    # Within what the ground's model may rise, and the curve sink, between two samples.
    spacing = CELL / 8
    slack = (1 + ground_slope(terrain, CELL)) * spacing
    assert heights.min() - slack <= check.min_height_m <= heights.min() + slack


def test_a_curve_that_cuts_under_the_clearance_names_the_stretch():
    # Level at 25 m above home over a 20 m mound under the middle node: 5 m, under 10 m.
    terrain = [[0.0, 20.0, 0.0]]
    report = CurveReport([[0.0, 0.0, 5.0], [-10.0, 0.0, 5.0], [-20.0, 0.0, 5.0]], "bezier",
                         cell_size_m=CELL)
    check = terrain_clearance(report, terrain, base_alt_m=20.0, cell_size_m=CELL,
                              clearance_m=10.0)
    assert not check.ok
    assert check.min_height_m == pytest.approx(5.0, abs=1e-9)  # over the mound's top
    assert check.at_m == pytest.approx(10.0, abs=CELL / 8)
    (start, stop), = check.below
    # 25 - 2 s under 10 m from s = 7.5 m to 12.5 m (the ground rises 2 m per metre).
    assert start == pytest.approx(7.5, abs=CELL / 8)
    assert stop == pytest.approx(12.5, abs=CELL / 8)
    assert check.as_dict()["below"] == [{"from_m": start, "to_m": stop}]


def test_a_curve_exactly_at_the_clearance_over_a_node_keeps_it():
    # The lattice keeps a voxel exactly at the ground plus the clearance: so does the check.
    report = CurveReport([[0.0, 0.0, 10.0], [-20.0, 0.0, 10.0]], "bezier", cell_size_m=CELL)
    check = terrain_clearance(report, [[0.0, 20.0, 0.0]], base_alt_m=20.0, cell_size_m=CELL,
                              clearance_m=10.0)
    assert check.ok
    assert check.min_height_m == pytest.approx(10.0, abs=1e-9)
    assert check.violations() == ()
