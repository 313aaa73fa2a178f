"""Plans on a lattice with layers, end to end: the planner decides the altitude, each waypoint
flies at ``base_alt_m`` plus its height, the mission files and the upload carry it, a lattice of
one layer plans as the plane does, and every bad 3-D input is a 422 naming its field."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from pymavlink import mavwp

from mavlink.mission import diff_items, item_from_dict, mission_from_dict
from mavlink.mission.files import loads_plan, loads_waypoints
from mavlink.mission.items import Command
from service.pipeline import weight_cells
from service.schemas import EXAMPLES_DIR, PlanRequest, paper_example

ORIGIN = {"lat": 47.397742, "lon": 8.545594, "alt_m": 488.0}


def lattice(**changes) -> dict:
    """A 3 x 4 x 4 lattice, 10 m cells and layers, layer 0 at 20 m, random weights."""
    grid = {"rows": 4, "cols": 4, "layers": 3, "cell_size_m": 10, "layer_height_m": 10,
            "base_alt_m": 20}
    request = {"grid": grid, "weights": {"random": {"seed": 3}}, "origin": ORIGIN,
               "waypoints": {"spacing_m": 5}}
    return request | changes


def ridge(**changes) -> dict:
    """One row of 5 columns and 3 layers, uniform weights, and a ridge under column 2 that
    closes its two lowest layers: the path must climb over it and may come down after."""
    terrain = [[0, 0, 25, 0, 0]]
    grid = {"rows": 1, "cols": 5, "layers": 3, "cell_size_m": 10, "layer_height_m": 10,
            "base_alt_m": 10, "terrain_m": terrain, "terrain_clearance_m": 5}
    return lattice(grid=grid, moves="NWUD", goal=5,
                   weights={"random": {"objectives": ["distance"], "low": 1, "high": 1}}) | changes


def planned(client, request: dict) -> dict:
    response = client.post("/plan", json=request)
    assert response.status_code == 201, response.text
    return response.json()


def layer_of(node: int, rows: int, cols: int) -> int:
    return (node - 1) // (rows * cols)


def test_a_plan_on_layers_flies_each_waypoint_at_base_alt_plus_its_height(client):
    plan = planned(client, lattice())
    assert plan["space"] == {"layers": 3, "layer_height_m": 10.0, "base_alt_m": 20.0,
                             "terrain_clearance_m": 10.0, "blocked_voxels": 0, "terrain": None,
                             "fallback": None, "attempts": []}
    assert plan["path"]["nodes"][0] == 1
    assert plan["path"]["nodes"][-1] == 48
    assert np.asarray(plan["curve"]["points"]).shape[1] == 3
    mission = mission_from_dict(plan["mission"])
    _home, *items = mission.items  # ArduPilot's home is a NAV_WAYPOINT at seq 0
    flown = [item for item in items if item.command == Command.NAV_WAYPOINT]
    assert len(flown) == len(plan["waypoints"])
    for item, waypoint in zip(flown, plan["waypoints"], strict=True):
        assert item.frame == 3  # MAV_FRAME_GLOBAL_RELATIVE_ALT
        assert item.z == np.float32(20.0 + waypoint["up_m"])
    heights = [w["up_m"] for w in plan["waypoints"]]
    assert heights[0] == 0.0
    assert heights[-1] == pytest.approx(20.0)
    takeoff = next(item for item in mission.items if item.command == Command.NAV_TAKEOFF)
    assert takeoff.z == np.float32(20.0)


def test_the_mission_files_and_the_upload_carry_every_altitude(embedded):
    plan = planned(embedded, lattice())
    mission = mission_from_dict(plan["mission"])
    wpl = loads_waypoints(embedded.get(f"/plans/{plan['id']}/mission.waypoints").text)
    assert diff_items(mission.items, wpl.items) == []
    qgc = loads_plan(embedded.get(f"/plans/{plan['id']}/mission.plan").text)
    assert diff_items(mission.items, qgc.items) == []
    response = embedded.post(f"/plans/{plan['id']}/upload", json={"target": "embedded"})
    assert response.status_code == 200, response.text
    held = [item_from_dict(item) for item in embedded.get("/autopilot/mission").json()["items"]]
    assert diff_items(mission.items, held, ignore={"current"}) == []
    assert len({item.z for item in held if item.command == Command.NAV_WAYPOINT}) > 1


def test_pymavlink_reads_each_waypoints_altitude_from_the_wpl_file(client, tmp_path):
    plan = planned(client, lattice())
    path = tmp_path / "mission.waypoints"
    path.write_text(client.get(f"/plans/{plan['id']}/mission.waypoints").text)
    loader = mavwp.MAVWPLoader()
    loader.load(str(path))
    flown = [w for w in loader.wpoints[1:] if w.command == Command.NAV_WAYPOINT]
    assert [np.float32(w.z) for w in flown] == [
        np.float32(20.0 + waypoint["up_m"]) for waypoint in plan["waypoints"]
    ]
    assert {w.frame for w in flown} == {3}


def test_a_ridge_is_climbed_over_and_descended_after(client):
    plan = planned(client, ridge())
    layers = [layer_of(node, 1, 5) for node in plan["path"]["nodes"]]
    cols = [(node - 1) % 5 for node in plan["path"]["nodes"]]
    over = [layer for layer, col in zip(layers, cols, strict=True) if col == 2]
    assert over
    assert min(over) == 2
    assert plan["space"]["blocked_voxels"] == 2
    # Uniform weights: the cheapest climbs exactly to layer 2 and comes back to layer 0.
    assert layers[0] == 0
    assert layers[-1] == 0
    assert plan["path"]["costs"]["distance"] == 4 + 2 + 2  # 4 west, 2 up, 2 down
    # The flown curve is measured over the terrain too: it rounds the corners of the climb.
    terrain = plan["space"]["terrain"]
    assert terrain["clearance_m"] == 5.0
    assert terrain["ok"] is (terrain["below"] == []) is (terrain["min_height_m"] >= 5.0)


def test_the_bundled_ridge_example_crosses_at_the_saddle_within_the_vehicles_limits(client):
    request = json.loads((EXAMPLES_DIR / "ridge-3d.json").read_text())
    plan = planned(client, request)
    layers = [layer_of(node, 6, 8) for node in plan["path"]["nodes"]]
    at_ridge = [(node - 1) % 48 for node in plan["path"]["nodes"] if (node - 1) % 8 == 4]
    # Energy: the cheapest crossing climbs the least, over the 25 m saddle (rows 2 and 3) at
    # layer 2 (40 m >= 25 + 10), not the 35 m or 40 m flanks.
    assert [voxel // 8 for voxel in at_ridge] in ([2], [3])
    assert max(layers) == 2
    assert layers[0] == layers[-1] == 0
    assert plan["vehicle"]["ok"]
    assert plan["vehicle"]["climb"]["exceeded"] == []
    assert plan["space"]["blocked_voxels"] == 28


def test_a_lattice_of_one_layer_plans_exactly_as_the_plane(client):
    flat = planned(client, paper_example())
    request = paper_example()
    request["grid"] = request["grid"] | {"layers": 1}
    request["moves"] = "NWU"
    layered = planned(client, request)
    for key in ("path", "ties", "tie_break", "tie_count", "curve", "waypoints", "mission"):
        assert layered[key] == flat[key], key
    assert layered["space"]["layers"] == 1
    assert flat["space"] is None


def test_energy_is_an_objective_each_edge_costs_by_the_stated_model(client):
    energy = {"mass_kg": 2.0, "cruise_power_w": 150.0, "speed_mps": 10.0, "efficiency": 0.5}
    plan = planned(client, lattice(energy=energy, objective="energy"))
    assert plan["objectives"] == ["distance", "time", "energy"]
    # Every NWU path climbs the same 20 m over the same 30 + 30 m of level moves: each level
    # edge costs 150 * 10 / 10 = 150 J, each climb 150 * 10 / 10 + 2 * 9.80665 * 10 / 0.5.
    climb = 150.0 + 2.0 * 9.80665 * 10.0 / 0.5
    assert plan["path"]["costs"]["energy"] == pytest.approx(6 * 150.0 + 2 * climb, rel=1e-12)
    assert plan["tie_count"] == math.factorial(8) // (math.factorial(3) ** 2 * math.factorial(2))


@pytest.mark.parametrize(("change", "field"), [
    ({"grid": {"rows": 4, "cols": 4, "layers": 0}}, "grid.layers"),
    ({"grid": {"rows": 4, "cols": 4, "layers": 2, "terrain_m": [[0] * 4] * 3}}, "grid.terrain_m"),
    ({"grid": {"rows": 4, "cols": 4, "layer_height_m": 5}}, "grid"),
    ({"moves": "NW"}, "request"),
    ({"blocked": [1]}, "start"),
    ({"blocked": [49]}, "blocked[0]"),
    ({"goal": 3, "start": 20}, "goal"),
])
def test_a_bad_3d_input_is_a_422_naming_its_field(client, assert_problem, change, field):
    problem = assert_problem(client.post("/plan", json=lattice(**change)), 422)
    assert field in [error["field"] for error in problem["errors"]], problem


def test_terrain_over_the_start_is_a_422_naming_the_start(client, assert_problem):
    grid = lattice()["grid"] | {"terrain_m": [[100, 0, 0, 0]] + [[0] * 4] * 3}
    problem = assert_problem(client.post("/plan", json=lattice(grid=grid)), 422, "start")
    assert "blocked" in problem["detail"]


def test_a_curve_that_dips_under_the_terrains_clearance_is_replaced_by_one_that_keeps_it(client):
    # The ridge example asked as a single Bézier: its corners sag toward the saddle, so the
    # planner flies the piecewise curve, which keeps to the voxels the lattice cleared.
    request = json.loads((EXAMPLES_DIR / "ridge-3d.json").read_text())
    request["curve"] = {"kind": "bezier"}
    plan = planned(client, request)
    space = plan["space"]
    assert space["fallback"] == "piecewise"
    assert plan["curve"]["kind"] == "piecewise"
    assert space["attempts"][0] == {"tie": plan["tie_break"]["winner"], "kind": "bezier",
                                    "violated": ["grid.terrain_m"]}
    assert space["attempts"][-1]["violated"] == []
    assert space["terrain"]["ok"]
    assert space["terrain"]["min_height_m"] >= space["terrain_clearance_m"]



def test_a_small_body_asking_for_more_weights_than_the_plane_holds_is_a_422(
    client, assert_problem
):
    # 4 M voxels in 26 directions with 8 random objectives would be 6.6 GB of weights: refused
    # before any is drawn, at the plane's most (8 objectives in 8 directions on 4 M nodes).
    objectives = [f"objective{i}" for i in range(8)]
    request = lattice(grid={"rows": 200, "cols": 200, "layers": 100}, moves="26",
                      weights={"random": {"objectives": objectives}})
    problem = assert_problem(client.post("/plan", json=request), 422, "weights")
    assert "832000000 edge weights exceed the limit of 256000000" in problem["detail"]
    # The same lattice with the monotone moves (3 directions) and 2 objectives is within it.
    assert weight_cells(PlanRequest.model_validate(lattice(
        grid={"rows": 200, "cols": 200, "layers": 100})), 4_000_000) == 4_000_000 * 2 * 3


def test_the_weights_counted_are_those_each_form_can_give():
    arrays = {"t": {"N": [[[1]]], "U": [[[1]]]}, "d": {"N": [[[1]]], "U": [[[1]]]}}
    edges = [{"from": 1, "to": 2, "cost": {"t": 1}}, {"from": 2, "to": 3, "cost": {"t": 1}}]
    grid = {"rows": 1, "cols": 3, "layers": 1}
    assert weight_cells(PlanRequest.model_validate(
        lattice(grid=grid, weights={"arrays": arrays})), 3) == 3 * 2 * 2
    assert weight_cells(PlanRequest.model_validate(
        lattice(grid=grid, weights={"edges": edges}, energy=ENERGY)), 3) == 3 * 2 * 2


def test_weights_that_give_no_objective_are_named_before_they_are_counted(
    client, assert_problem
):
    request = paper_example() | {"weights": {"arrays": {}}}
    assert_problem(client.post("/plan", json=request), 422, "weights.arrays")


ENERGY = {"mass_kg": 2.0, "cruise_power_w": 150.0, "speed_mps": 10.0, "efficiency": 0.5}
