"""The energy objective: the spec's per-edge formula against hand arithmetic, and its checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planner.errors import GridError
from planner.space.energy import STANDARD_GRAVITY, EnergyModel
from planner.space.grid import SpaceGrid

#: The energies are a handful of roundings from the hand values below.
RTOL = 1e-14

MODEL = EnergyModel(mass_kg=1.5, cruise_power_w=180.0, speed_mps=12.0, efficiency=0.6)


def test_energy_of_a_climbing_diagonal_a_level_and_a_descending_edge() -> None:
    # Cells of 3 m, layers of 4 m.
    # NWU, climbing diagonal: length sqrt(3^2 + 3^2 + 4^2) = sqrt(34) m, climb 4 m:
    #   180 W * sqrt(34) m / 12 m/s = 15 sqrt(34) J = 87.4642...  (cruise)
    #   1.5 kg * 9.80665 m/s^2 * 4 m / 0.6 = 98.0665 J              (lift)
    climbing = 15 * math.sqrt(34) + 98.0665
    # W, level: 3 m at 12 m/s for 180 W: 45 J, no lift.
    level = 45.0
    # D, descending: 4 m down at cruise power, 60 J; the descent credits nothing.
    descending = 60.0
    assert MODEL.edge_energy((1, 1, 1), 3.0, 4.0) == pytest.approx(climbing, rel=RTOL)
    assert MODEL.edge_energy((0, 0, 1), 3.0, 4.0) == level
    assert MODEL.edge_energy((-1, 0, 0), 3.0, 4.0) == descending
    # Climbing the same diagonal costs the lift more than descending it.
    assert MODEL.edge_energy((-1, 1, 1), 3.0, 4.0) == pytest.approx(15 * math.sqrt(34), rel=RTOL)
    assert STANDARD_GRAVITY == 9.80665


def test_with_energy_appends_an_objective_exactly_where_the_edges_are() -> None:
    edges = [(1, 8, {"time": 2}), (2, 1, {"time": 1}), (5, 1, {"time": 4})]
    grid = SpaceGrid.from_edges(2, 2, 2, edges, cell_size_m=3.0, layer_height_m=4.0)
    powered = grid.with_energy(MODEL)
    assert powered.objectives == ("time", "energy")
    # 1 -> 8 climbs NW, 2 -> 1 goes east on the ground, 5 -> 1 comes straight down.
    assert powered.edge_cost(1, 8) == pytest.approx(
        {"time": 2.0, "energy": 15 * math.sqrt(34) + 98.0665}, rel=RTOL)
    assert powered.edge_cost(2, 1) == {"time": 1.0, "energy": 45.0}
    assert powered.edge_cost(5, 1) == {"time": 4.0, "energy": 60.0}
    for direction, costs in powered.edge_costs.items():
        np.testing.assert_array_equal(np.isnan(costs[1]), np.isnan(grid.edge_costs[direction][0]))
        np.testing.assert_array_equal(costs[0], grid.edge_costs[direction][0])


def test_a_grid_with_an_energy_objective_cannot_take_another() -> None:
    grid = SpaceGrid.random(2, 2, 2, objectives=("energy",))
    with pytest.raises(GridError) as caught:
        grid.with_energy(MODEL)
    assert caught.value.field == "energy"
    assert "already has an objective called 'energy'" in caught.value.reason


@pytest.mark.parametrize(("field", "value", "reason"), [
    ("mass_kg", 0, "must be a positive finite number, got 0.0"),
    ("cruise_power_w", float("nan"), "must be a positive finite number, got nan"),
    ("speed_mps", -3, "must be a positive finite number, got -3.0"),
    ("speed_mps", "fast", "expected a number, got 'fast'"),
    ("efficiency", float("inf"), "must be a positive finite number, got inf"),
    ("efficiency", 1.2, "must lie in (0, 1] (the fraction of the power that lifts the vehicle), "
                        "got 1.2"),
])
def test_bad_energy_figures_name_their_field(field: str, value: object, reason: str) -> None:
    figures = {"mass_kg": 1.0, "cruise_power_w": 100.0, "speed_mps": 5.0, "efficiency": 1.0}
    with pytest.raises(GridError) as caught:
        EnergyModel(**{**figures, field: value})
    assert (caught.value.field, caught.value.reason) == (f"energy.{field}", reason)
