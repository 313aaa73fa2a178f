"""The permutation method on {N^a, W^b, U^c}: distinct arrangements, every path costed, the same
Optimum as the 3-D DP and as brute force, the guard, and the plane's method on one layer."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner import TooManyPathsError, permutation
from planner.space import lattice as space_lattice
from planner.space import permutation as space_permutation
from planner.space.permutation import arrangements, path_count

from .conftest import assert_bit_for_bit, one_layer_window

INF = math.inf
CODE = {"N": 0, "W": 1, "U": 8}  # DIRECTION_ORDER_3D codes
STEP = {"N": (0, 1, 0), "W": (0, 0, 1), "U": (1, 0, 0)}  # (layer, row, col)
LISTING = {"N": 0, "W": 1, "U": 2}  # the letters' listing order, N < W < U


def brute_force(north: np.ndarray, west: np.ndarray,
                up: np.ndarray) -> dict[str, float]:
    """Every arrangement's total, costed move by move in plain Python (listing order)."""
    layers, rows, cols = north.shape
    edges = {"N": north, "W": west, "U": up}
    totals = {}
    for moves in arrangements(rows - 1, cols - 1, layers - 1):
        at, total = (0, 0, 0), 0.0
        for move in moves:
            total += float(edges[move][at])
            at = tuple(i + d for i, d in zip(at, STEP[move], strict=True))
        totals[moves] = total
    return totals


# ----------------------------------------------------------------------------- arrangements

@pytest.mark.parametrize(("a", "b", "c"), [(1, 1, 1), (2, 2, 2), (3, 1, 2), (0, 4, 2), (2, 3, 0)])
def test_arrangements_are_every_distinct_one_once_in_listing_order(a: int, b: int,
                                                                   c: int) -> None:
    listed = list(arrangements(a, b, c))
    assert len(listed) == path_count(a, b, c) == math.factorial(a + b + c) // (
        math.factorial(a) * math.factorial(b) * math.factorial(c))
    assert len(set(listed)) == len(listed)
    assert listed == sorted(listed, key=lambda moves: [LISTING[m] for m in moves])
    # The naive way: permute the multiset and drop the duplicates.
    assert set(listed) == {"".join(p) for p in itertools.permutations("N" * a + "W" * b + "U" * c)}


@pytest.mark.parametrize(("a", "b", "c", "expected"), [
    (0, 0, 0, [""]), (0, 0, 2, ["UU"]), (1, 0, 1, ["NU", "UN"]), (0, 1, 1, ["WU", "UW"]),
])
def test_arrangements_of_degenerate_multisets(a: int, b: int, c: int, expected: list) -> None:
    assert list(arrangements(a, b, c)) == expected


def test_arrangements_reject_negative_counts() -> None:
    with pytest.raises(ValueError, match=r"^n_up: must be an integer >= 0, got -1$"):
        list(arrangements(2, 1, -1))


def test_path_count_is_the_multinomial() -> None:
    assert path_count(5, 5, 5) == 756_756 == math.factorial(15) // math.factorial(5) ** 3
    assert path_count(3, 3, 0) == math.comb(6, 3) == permutation.path_count(3, 3)


# ----------------------------------------------------------------------------- against the DP

@st.composite
def lattices(draw: st.DrawFn) -> list[np.ndarray]:
    """Three ``(L, R, C)`` edge arrays of whole-number weights 1..3 (many ties), some inf."""
    shape = tuple(draw(st.integers(1, 4)) for _ in range(3))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    arrays = [rng.choice([1.0, 2.0, 3.0], size=shape) for _ in range(3)]
    for edges in arrays:
        edges[rng.random(shape) < draw(st.sampled_from([0.0, 0.1, 0.3]))] = INF
    return arrays


@settings(derandomize=True, deadline=None, max_examples=80)
@given(edges=lattices(), tie_cap=st.integers(1, 30))
def test_dp_permutation_and_brute_force_agree(edges: list[np.ndarray], tie_cap: int) -> None:
    totals = brute_force(*edges)
    best = min(totals.values())
    # Exact: whole-number sums; arrangements come in listing order.
    tied = [moves for moves, total in totals.items() if total == best] if best < INF else []
    by_dp = space_lattice.optimum(*edges, tie_cap)
    by_permutation = space_permutation.optimum(*edges, tie_cap, 10**6)
    for found in (by_dp, by_permutation):
        assert found.value == best
        assert found.count == len(tied)
        assert found.first == [[CODE[m] for m in moves] for moves in tied[:tie_cap]]
    assert by_permutation.paths_examined == len(totals)


def test_five_of_each_examines_756756_paths_and_matches_the_dp() -> None:
    rng = np.random.default_rng(5)
    edges = [rng.integers(1, 4, (6, 6, 6)).astype(float) for _ in range(3)]
    found = space_permutation.optimum(*edges, 16, 10**6)
    exact = space_lattice.optimum(*edges, 16)
    assert found.paths_examined == 756_756
    assert (found.value, found.count, found.first) == (exact.value, exact.count, exact.first)


def test_small_blocks_give_the_same_answer_as_one_block(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(11)
    edges = [rng.integers(1, 3, (3, 4, 5)).astype(float) for _ in range(3)]
    whole = space_permutation.optimum(*edges, 50, 10**6)
    monkeypatch.setattr(permutation, "BLOCK_LEAVES", 7)  # the blocks are the plane's code's
    blocked = space_permutation.optimum(*edges, 50, 10**6)
    assert blocked == whole  # exact: the same sums, costed in other blocks
    assert blocked.paths_examined == path_count(3, 4, 2)
    assert blocked.count == space_lattice.optimum(*edges, 1).count


# ----------------------------------------------------------------------------- the guard

def test_the_guard_refuses_too_many_paths_stating_the_formula() -> None:
    ones = np.ones((7, 7, 7))  # 18! / (6! 6! 6!) = 17,153,136 paths
    with pytest.raises(TooManyPathsError) as caught:
        space_permutation.optimum(ones, ones, ones, 16, 5_000_000)
    assert caught.value.field == "method"
    assert caught.value.count == 17_153_136 == path_count(6, 6, 6)
    assert caught.value.limit == 5_000_000
    assert str(caught.value) == (
        "method: the permutation method would examine 17153136 paths (18! / (6! 6! 6!), the "
        "arrangements of N x 6, W x 6, U x 6), more than max_permutation_paths = 5000000; use "
        "method=\"dp\", which finds the same optimum exactly in linear time, or raise "
        "max_permutation_paths"
    )


def test_the_guard_limit_is_inclusive() -> None:
    ones = np.ones((3, 3, 3))  # 6! / (2! 2! 2!) = 90 paths
    with pytest.raises(TooManyPathsError, match=r"would examine 90 paths"):
        space_permutation.optimum(ones, ones, ones, 16, 89)
    assert space_permutation.optimum(ones, ones, ones, 16, 90).paths_examined == 90


# ----------------------------------------------------------------------------- the plane

@settings(derandomize=True, deadline=None, max_examples=60)
@given(rows=st.integers(1, 8), cols=st.integers(1, 8), tie_cap=st.integers(1, 30),
       data=st.data())
def test_one_layer_is_the_planes_permutation_method(rows: int, cols: int, tie_cap: int,
                                                    data: st.DataObject) -> None:
    """A window of one layer grows the plane's trees and adds the same numbers in the same
    order: planner.permutation's Optimum, bit for bit, whatever the up arrays hold."""
    north, west, up = one_layer_window(data, rows, cols)
    found = space_permutation.optimum(north, west, up, tie_cap, 10**6)
    assert_bit_for_bit(found, permutation.optimum(north[0], west[0], tie_cap, 10**6))
