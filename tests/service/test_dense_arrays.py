"""Dense ``weights.arrays`` are validated straight into numpy arrays: exact, small, as strict
as any other field, and stored and read back as the JSON rows they came as."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from service.schemas import PlanRequest, WeightsSpec, paper_example
from service.validation_messages import validation_messages


def dense_request(rows: int = 4, cols: int = 4, fill=None) -> dict:
    rng = np.random.default_rng(3)
    arrays = {
        name: {d: rng.integers(1, 10, size=(rows, cols)).tolist() for d in ("N", "W")}
        for name in ("distance", "time")
    }
    if fill is not None:
        fill(arrays)
    return paper_example() | {
        "grid": {"rows": rows, "cols": cols},
        "weights": {"arrays": arrays},
        "goal": None,
    }


def weights_of(arrays: dict) -> dict:
    return WeightsSpec.model_validate({"arrays": arrays}).arrays


def test_integer_weights_are_held_in_the_narrowest_exact_dtype():
    held = weights_of({"t": {"N": [[1, 9], [0, 255]], "W": [[1, 256], [3, 4]], "E": [[-1, 2]]}})
    assert held["t"]["N"].dtype == np.uint8  # 1 byte a weight, where float64 takes 8
    assert held["t"]["W"].dtype == np.uint16
    assert held["t"]["E"].dtype == np.int16
    assert held["t"]["N"].tolist() == [[1, 9], [0, 255]]


def test_floats_and_nulls_are_float64_with_nan_off_the_grid():
    held = weights_of({"t": {"N": [[1, 2.5], [None, 4]]}})["t"]["N"]
    assert held.dtype == np.float64
    assert held[0].tolist() == [1.0, 2.5]  # exact: decimal 1 and 2.5 are binary fractions
    assert np.isnan(held[1, 0])


@pytest.mark.parametrize(
    ("rows", "field"),
    [
        ([[1, "2"]], "arrays.t.N[0][1]"),  # a string is no number, however it reads
        ([[1, 2], [True, 3]], "arrays.t.N[1][0]"),  # nor is a boolean
        ([1, 2], "arrays.t.N[0]"),  # a row must be a list
        ([[1, 2], [3]], "arrays.t.N"),  # rows of different lengths
        ([[10**400]], "arrays.t.N"),  # beyond float64
        ([[[1, 2]], [[3, "x"]]], "arrays.t.N[1][0][1]"),  # a lattice's layers alike
        ([[[1, 2]], [[3, 4], [5, 6]]], "arrays.t.N"),  # layers of different numbers of rows
        ([[[1, 2]], [3, 4]], "arrays.t.N[1][0]"),  # a layer must be rows
    ],
)
def test_an_entry_that_is_no_number_is_named(rows, field):
    with pytest.raises(ValidationError) as caught:
        weights_of({"t": {"N": rows}})
    assert validation_messages(caught.value)[0][0] == field


def test_layers_of_rows_are_one_array_of_the_lattices_shape():
    held = weights_of({"t": {"U": [[[1, 2], [3, 4]], [[5, None], [7, 8]]]}})["t"]["U"]
    assert held.shape == (2, 2, 2)
    assert held.dtype == np.float64
    assert np.isnan(held[1, 0, 1])
    assert held[1, 1].tolist() == [7.0, 8.0]


def test_a_bad_entry_is_a_422_naming_it(client, assert_problem):
    def spoil(arrays):
        arrays["time"]["W"][2][3] = "far"

    response = client.post("/plan", json=dense_request(fill=spoil))
    assert_problem(response, 422, "weights.arrays.time.W[2][3]")


def test_a_dense_request_plans_as_its_edges_would(client):
    """The arrays reach the planner as the numbers sent: the same plan as the same weights
    given edge by edge (pydantic's float lists before)."""
    request = dense_request()
    arrays = request["weights"]["arrays"]
    edges = [
        {"from": r * 4 + c + 1, "to": (r + dr) * 4 + c + dc + 1,
         "cost": {name: arrays[name][d][r][c] for name in arrays}}
        for d, (dr, dc) in {"N": (1, 0), "W": (0, 1)}.items()
        for r in range(4) for c in range(4) if r + dr < 4 and c + dc < 4
    ]  # fmt: skip
    by_arrays = client.post("/plan", json=request).json()
    by_edges = client.post("/plan", json=request | {"weights": {"edges": edges}}).json()
    assert by_arrays["path"] == by_edges["path"]  # integer sums: exact in any order
    assert by_arrays["tie_count"] == by_edges["tie_count"]


def test_the_stored_request_reads_back_equal_with_nulls_as_null(client):
    def off_grid(arrays):
        arrays["time"]["N"][3] = [None] * 4  # the top row has no northward edge

    request = dense_request(fill=off_grid)
    plan = client.post("/plan", json=request).json()
    stored = client.get(f"/plans/{plan['id']}/request").json()
    assert stored["weights"]["arrays"]["time"]["N"][3] == [None] * 4
    assert PlanRequest.model_validate(stored) == PlanRequest.model_validate(request)
    assert PlanRequest.model_validate(stored) != PlanRequest.model_validate(dense_request())
