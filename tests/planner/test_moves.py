"""The lattice (planner.moves): the paper's numbering, the moves, and what lies one move away."""

from __future__ import annotations

import numpy as np
import pytest

from planner import DIRECTION_ORDER, DIRECTIONS, MOVE_SETS, GridError, PlannerError
from planner.moves import check_moves, inside, node_rc, off_grid, shifted

SIZES = [(1, 1), (1, 4), (3, 1), (3, 4)]


def test_the_directions_are_the_papers_in_listing_order() -> None:
    assert DIRECTION_ORDER == ("N", "W", "S", "E", "NW", "NE", "SW", "SE")
    assert DIRECTIONS["N"] == (1, 0)
    assert DIRECTIONS["W"] == (0, 1)
    for diagonal in ("NW", "NE", "SW", "SE"):  # one move of each of its two letters
        (r1, c1), (r2, c2) = DIRECTIONS[diagonal[0]], DIRECTIONS[diagonal[1]]
        assert DIRECTIONS[diagonal] == (r1 + r2, c1 + c2)
    assert {name: check_moves(name) for name in MOVE_SETS} == dict(MOVE_SETS)
    with pytest.raises(PlannerError, match=r"^moves: unknown move set 'NE'; expected one of "):
        check_moves("NE")


@pytest.mark.parametrize(("rows", "cols"), SIZES)
def test_node_ids_run_west_along_a_row_then_north(rows: int, cols: int) -> None:
    ids = [r * cols + c + 1 for r in range(rows) for c in range(cols)]
    assert [node_rc(rows, cols, "node", i) for i in ids] == [
        (r, c) for r in range(rows) for c in range(cols)
    ]
    for bad, reason in ((0, "node 0 is not on"), (rows * cols + 1, "is not on"),
                        (1.0, "must be an integer node id, got 1.0"),
                        (True, "must be an integer node id, got True")):
        with pytest.raises(GridError, match=f"^blocked\\[2\\]: .*{reason}"):
            node_rc(rows, cols, "blocked[2]", bad)


@pytest.mark.parametrize(("rows", "cols"), SIZES)
@pytest.mark.parametrize("direction", DIRECTION_ORDER)
def test_off_grid_is_where_a_move_would_leave_the_grid(rows: int, cols: int,
                                                       direction: str) -> None:
    drow, dcol = DIRECTIONS[direction]
    expected = np.array([[0 <= r + drow < rows and 0 <= c + dcol < cols for c in range(cols)]
                         for r in range(rows)])
    np.testing.assert_array_equal(inside(rows, cols, direction), expected)
    marked = np.zeros((2, rows, cols), dtype=bool)
    for strip in off_grid(marked, direction):
        strip[...] = True
    np.testing.assert_array_equal(marked, np.broadcast_to(~expected, marked.shape))


@pytest.mark.parametrize("direction", DIRECTION_ORDER)
def test_shifted_holds_what_the_node_one_move_away_holds(direction: str) -> None:
    values = np.arange(12.0).reshape(3, 4)
    drow, dcol = DIRECTIONS[direction]
    out = shifted(values, drow, dcol, fill=-1.0)
    for r, c in np.ndindex(3, 4):
        on_grid = 0 <= r + drow < 3 and 0 <= c + dcol < 4
        assert out[r, c] == (values[r + drow, c + dcol] if on_grid else -1.0)  # exact: copied
