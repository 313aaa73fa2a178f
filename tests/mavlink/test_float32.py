"""The wire's float32: values rounded as MISSION_ITEM_INT carries them, and written as the
shortest decimal that reads back as the same float32 (checked against numpy's own formatting)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mavlink.mission.float32 import as_float32, compact_float32, float32_text

from .conftest import exact, shortest_float32_decimal

FLOAT32_MAX = float(np.finfo(np.float32).max)
#: Every value a MissionItem can hold in a param: any float32, NaN, the infinities.
float32s = st.floats(width=32) | st.sampled_from([0.0, -0.0, FLOAT32_MAX, -FLOAT32_MAX])


@settings(derandomize=True, deadline=None, max_examples=300)
@given(value=st.floats(-FLOAT32_MAX, FLOAT32_MAX) | st.sampled_from([math.inf, -math.inf]))
def test_as_float32_rounds_to_nearest_as_numpy_does(value: float) -> None:
    assert exact(as_float32(value)) == exact(float(np.float32(value)))


def test_as_float32_keeps_nan() -> None:
    assert math.isnan(as_float32(math.nan))


def test_as_float32_refuses_what_no_float32_holds() -> None:
    with pytest.raises(OverflowError):
        as_float32(1e39)
    assert as_float32(3.4028235e38) == FLOAT32_MAX  # the shortest decimal of the largest


@settings(derandomize=True, deadline=None, max_examples=300)
@given(value=float32s)
def test_compact_float32_is_the_shortest_decimal_of_the_float32(value: float) -> None:
    shown = compact_float32(value)
    assert exact(shown) == exact(shortest_float32_decimal(value))
    if shown is not None:
        assert exact(as_float32(shown)) == exact(value)  # reads back as the same float32


@pytest.mark.parametrize(
    ("value", "shown"),
    [
        (0.1, 0.1),
        (as_float32(0.1), 0.1),
        (30.0, 30.0),
        (-0.0, -0.0),
        (1e10, 1e10),
        (math.nan, None),
    ],
)
def test_compact_float32_examples(value: float, shown: float | None) -> None:
    assert exact(compact_float32(value)) == exact(shown)


@pytest.mark.parametrize(
    "value", [np.float32(0.1), np.float64(-0.0), np.array(2.5), 3, -(2**60 + 2**36 + 1), True]
)
def test_other_numbers_are_written_as_their_float32(value: object) -> None:
    assert exact(compact_float32(value)) == exact(float(str(np.float32(value))))  # type: ignore[arg-type]


@settings(derandomize=True, deadline=None, max_examples=200)
@given(value=float32s.filter(lambda value: not math.isnan(value)))
def test_float32_text_spells_the_shortest_decimal(value: float) -> None:
    assert exact(float(float32_text(value))) == exact(shortest_float32_decimal(value))


def test_float32_text_of_nan() -> None:
    assert float32_text(math.nan) == "nan"
