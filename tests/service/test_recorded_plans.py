"""Every recorded request plans as it was recorded (tests/service/recorded_plans.py): what was
exact (paths, costs, tie counts, mission items) exactly, every other number within
:data:`RTOL`, so a change made for speed is seen to answer the same.

Integers stay exact: mission positions are the wire's whole 1e-7 degrees, which the pinned
numpy computes alike on every machine of one architecture; a change that moves one by a unit
has changed where the vehicle flies, and should say so by rewriting the record."""

from __future__ import annotations

import math

import pytest

from tests.service.recorded_plans import answer, recorded

#: Floats from curves and sampling may differ by rounding where a faster computation adds in
#: another order; far below anything a vehicle or a user would notice.
RTOL = 1e-9
ATOL = 1e-12

RECORDS = recorded()


def differences(now: object, then: object, where: str = "") -> list[str]:
    """Where ``now`` differs from ``then``: floats beyond the tolerance, anything else at all."""
    if isinstance(then, float) or isinstance(now, float):
        if isinstance(now, int | float) and isinstance(then, int | float) and (
                now == then or math.isclose(now, then, rel_tol=RTOL, abs_tol=ATOL)):
            return []
        return [f"{where}: {now!r} != {then!r}"]
    if isinstance(then, dict) and isinstance(now, dict):
        if now.keys() != then.keys():
            return [f"{where}: keys {sorted(now)} != {sorted(then)}"]
        return [d for key in then for d in differences(now[key], then[key], f"{where}.{key}")]
    if isinstance(then, list) and isinstance(now, list):
        if len(now) != len(then):
            return [f"{where}: {len(now)} items != {len(then)}"]
        return [d for i, (a, b) in enumerate(zip(now, then, strict=True))
                for d in differences(a, b, f"{where}[{i}]")]
    return [] if now == then else [f"{where}: {now!r} != {then!r}"]


def without_curvature(exact: dict) -> dict:
    """A large plan's exact parts without the curvature figures of its paths, which are floats
    from the curve (compared within :data:`RTOL`, like every other float)."""
    def bare(path: dict) -> dict:
        return {key: value for key, value in path.items() if key != "curvature"}
    return exact | {"path": bare(exact["path"]), "ties": [bare(tie) for tie in exact["ties"]]}


@pytest.mark.parametrize("record", RECORDS, ids=[record["name"] for record in RECORDS])
def test_a_recorded_request_plans_as_it_was_recorded(record):
    now, then = answer(record["request"]), record["answer"]
    if "summary" in then:
        exact_now, exact_then = now["summary"]["exact"], then["summary"]["exact"]
        assert without_curvature(exact_now) == without_curvature(exact_then)
    assert differences(now, then) == []


def test_the_comparison_sees_a_change_beyond_rounding():
    assert differences({"a": [1.0, 2]}, {"a": [1.0 + 1e-13, 2]}) == []
    assert differences({"a": [1.0, 2]}, {"a": [1.0 + 1e-6, 2]}) == ["\x2ea[0]: 1.0 != 1.000001"]
    assert differences({"a": [1.0, 3]}, {"a": [1.0, 2]}) == [".a[1]: 3 != 2"]
    assert differences({"a": None}, {"a": 0.0}) == [".a: None != 0.0"]
