"""Fences and rally points through curveplan's client and mock autopilot: upload, download and
clear of each type on its own, verified by download; and every check the mock makes as its
flavour's firmware does, each refusing with that firmware's MAV_MISSION_RESULT and leaving the
previous fence or rally points as they were."""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import HealthCheck, given, settings

from mavlink.errors import (
    InvalidParam,
    MissionRejected,
    MissionResult,
    NoSpace,
    UnsupportedFrame,
    VerificationFailed,
)
from mavlink.mission.fence import FenceCircle, FencePolygon, build_fence, build_rally
from mavlink.mission.items import Frame, MissionItem, MissionType
from mavlink.mock.autopilot import DEFAULT_HOME

from .conftest import make_items
from .test_fence import fences

FLAVOURS = ["ardupilot", "px4"]
#: A square around the mock's home (47.397742, 8.545594): an inclusion zone PX4 takes.
AROUND_HOME = [(47.40, 8.54), (47.40, 8.55), (47.39, 8.55), (47.39, 8.54)]
NORTH_OF_HOME = [(47.42, 8.54), (47.42, 8.55), (47.41, 8.55)]


def fence(**options):
    return build_fence(
        [FencePolygon(AROUND_HOME), FencePolygon(NORTH_OF_HOME, inclusion=False)],
        [FenceCircle(47.3975, 8.545, 20.0, inclusion=False)],
        return_point=(47.398, 8.546, 30.0),
        **options,
    ).items


RALLY = build_rally([(47.3979, 8.5457, 40.0), (47.3981, 8.5459, 45.0)]).items


@pytest.mark.parametrize("flavour", FLAVOURS)
def test_fence_and_rally_round_trip_each_on_its_own(make_sim, flavour) -> None:
    sim = make_sim(flavour=flavour)
    mission = make_items(5)
    sim.client.upload(mission)
    items = fence(flavour=flavour)
    fence_report = sim.client.upload(items, MissionType.FENCE)
    rally_report = sim.client.upload(RALLY, MissionType.RALLY)
    assert (fence_report.mission_type, fence_report.items, fence_report.verified) == (
        MissionType.FENCE,
        len(items),
        True,
    )
    assert (rally_report.mission_type, rally_report.verified) == (MissionType.RALLY, True)
    assert sim.client.download(MissionType.RALLY) == list(RALLY)
    held = sim.client.download(MissionType.FENCE)
    if flavour == "ardupilot":  # ArduPilot keeps no fence altitude: the return point's is gone
        assert held == [*items[:-1], dataclasses.replace(items[-1], z=0.0)]
    else:
        assert held == list(items)
    assert sim.client.download() == mission
    sim.client.clear(MissionType.FENCE)
    assert sim.client.download(MissionType.FENCE) == []
    assert sim.client.download(MissionType.RALLY) == list(RALLY)
    sim.client.clear(MissionType.RALLY)
    assert sim.autopilot.mission(MissionType.RALLY) == []
    assert sim.client.download() == mission


def test_a_fence_altitude_is_dropped_by_ardupilot_and_the_upload_still_verifies(make_sim) -> None:
    sim = make_sim(flavour="ardupilot")
    high = [dataclasses.replace(item, z=50.0) for item in fence()]
    assert sim.client.upload(high, MissionType.FENCE).verified is True
    assert {item.z for item in sim.autopilot.mission(MissionType.FENCE)} == {0.0}


def refused(sim, items, mission_type, error, result, said):
    """Upload ``items`` to a vehicle holding a mission, a fence and rally points: the typed
    ``error`` with ``result``, the vehicle's words, and all three still as they were."""
    before = {
        MissionType.MISSION: make_items(3),
        MissionType.FENCE: make_items(4, MissionType.FENCE),
        MissionType.RALLY: make_items(2, MissionType.RALLY),
    }
    for kind, stored in before.items():
        sim.autopilot.set_mission(kind, stored)
    with pytest.raises(error) as caught:
        sim.client.upload(items, mission_type)
    assert caught.value.result == result
    assert said in str(caught.value)
    for kind, stored in before.items():
        assert sim.autopilot.mission(kind) == stored
    return caught.value


def full_and_one_more(sim, mission_type: MissionType, limit: int) -> None:
    """``limit`` items of ``mission_type`` are taken; one more is refused for space."""
    assert sim.client.upload(make_items(limit, mission_type), mission_type).verified
    refused(sim, make_items(limit + 1, mission_type), mission_type, NoSpace,
            MissionResult.NO_SPACE, f"capacity {limit}")


def with_changes(items, index, **changes):
    items = list(items)
    items[index] = dataclasses.replace(items[index], **changes)
    return items


class TestArduPilotChecks:
    """MissionItemProtocol_Fence/_Rally and AC_PolyFence_loader::validate_fence."""

    @pytest.mark.parametrize(
        ("items", "said"),
        [
            (with_changes(fence(), 1, param1=3.0), "polygon at item 0 has vertex"),
            (with_changes(fence(), 1, command=5002), "polygon at item 0 has command"),
            (fence()[:3], "the polygon has 4 vertices"),
            (with_changes(fence(), 7, param1=0.0), "a circle's radius must be > 0"),
            (with_changes(fence(), 7, param1=-20.0), "a circle's radius must be > 0"),
            ([*fence(), fence()[-1].with_seq(9)], "at most one return point"),
            ([dataclasses.replace(i, param1=2.0) for i in fence()[:2]], "at least 3 vertices"),
        ],
        ids=[
            "vertex-count",
            "vertex-type",
            "short-polygon",
            "radius-0",
            "radius<0",
            "two-return-points",
            "two-vertices",
        ],
    )
    def test_a_fence_validate_fence_refuses_is_an_error(self, make_sim, items, said) -> None:
        sim = make_sim(flavour="ardupilot")
        refused(sim, items, MissionType.FENCE, MissionRejected, MissionResult.ERROR, said)

    @pytest.mark.parametrize(
        ("changes", "error", "result"),
        [
            ({"frame": Frame.MISSION}, UnsupportedFrame, MissionResult.UNSUPPORTED_FRAME),
            ({"param1": math.nan}, InvalidParam, MissionResult.INVALID_PARAM1),
            ({"param1": 300.0}, InvalidParam, MissionResult.INVALID_PARAM1),
        ],
    )
    def test_a_bad_fence_item_is_refused_as_it_arrives(
        self, make_sim, changes, error, result
    ) -> None:
        sim = make_sim(flavour="ardupilot")
        refused(sim, with_changes(fence(), 2, **changes), MissionType.FENCE, error, result, "")

    @pytest.mark.parametrize(
        ("changes", "error", "result"),
        [
            ({"frame": Frame.GLOBAL}, UnsupportedFrame, MissionResult.UNSUPPORTED_FRAME),
            ({"z": 40_000.0}, InvalidParam, MissionResult.INVALID_PARAM7),
            ({"x": 950_000_000}, InvalidParam, MissionResult.INVALID_PARAM5_X),
            ({"y": -1_850_000_000}, InvalidParam, MissionResult.INVALID_PARAM6_Y),
        ],
    )
    def test_a_bad_rally_point_is_refused(self, make_sim, changes, error, result) -> None:
        sim = make_sim(flavour="ardupilot")
        refused(sim, with_changes(RALLY, 1, **changes), MissionType.RALLY, error, result, "")

    @pytest.mark.parametrize(
        ("mission_type", "limit"), [(MissionType.FENCE, 84), (MissionType.RALLY, 50)]
    )
    def test_item_limits_are_a_pixhawks(self, make_sim, mission_type, limit) -> None:
        full_and_one_more(make_sim(flavour="ardupilot"), mission_type, limit)


class TestPx4Checks:
    """MavlinkMissionManager (mavlink_mission.cpp), dataman.h, and the navigator's home check."""

    @pytest.mark.parametrize(
        ("mission_type", "limit"), [(MissionType.FENCE, 64), (MissionType.RALLY, 32)]
    )
    def test_item_limits_are_datamans(self, make_sim, mission_type, limit) -> None:
        full_and_one_more(make_sim(flavour="px4"), mission_type, limit)

    def test_an_inclusion_fence_must_contain_home(self, make_sim) -> None:
        sim = make_sim(flavour="px4")
        away = build_fence([FencePolygon(NORTH_OF_HOME)]).items
        refused(
            sim,
            away,
            MissionType.FENCE,
            MissionRejected,
            MissionResult.ERROR,
            "doesn't contain Home",
        )
        circle = build_fence(
            (), [FenceCircle(*DEFAULT_HOME[:2], 5.0), FenceCircle(47.41, 8.545, 5.0)]
        ).items
        refused(
            sim,
            circle,
            MissionType.FENCE,
            MissionRejected,
            MissionResult.ERROR,
            "doesn't contain Home",
        )

    def test_home_inside_or_an_exclusion_fence_is_taken(self, make_sim) -> None:
        sim = make_sim(flavour="px4")
        assert sim.client.upload(fence(flavour="px4"), MissionType.FENCE).verified
        outside = build_fence([FencePolygon(NORTH_OF_HOME, inclusion=False)]).items
        assert sim.client.upload(outside, MissionType.FENCE).verified

    def test_a_home_elsewhere_changes_the_answer(self, make_sim) -> None:
        sim = make_sim(flavour="px4", home=(47.415, 8.545, 400.0))
        assert sim.client.upload(
            build_fence([FencePolygon(NORTH_OF_HOME)]).items, MissionType.FENCE
        ).verified

    def test_too_few_vertices_is_an_error_as_the_vertex_arrives(self, make_sim) -> None:
        sim = make_sim(flavour="px4")
        items = [dataclasses.replace(i, param1=2.0) for i in fence(flavour="px4")[:2]]
        refused(
            sim, items, MissionType.FENCE, MissionRejected, MissionResult.ERROR, "too few vertices"
        )

    @pytest.mark.parametrize("mission_type", [MissionType.FENCE, MissionType.RALLY])
    def test_a_terrain_frame_is_unsupported(self, make_sim, mission_type) -> None:
        sim = make_sim(flavour="px4")
        items = fence(flavour="px4") if mission_type == MissionType.FENCE else RALLY
        refused(
            sim,
            with_changes(items, 0, frame=Frame.GLOBAL_TERRAIN_ALT),
            mission_type,
            UnsupportedFrame,
            MissionResult.UNSUPPORTED_FRAME,
            "frame 10 unsupported",
        )


def test_limits_can_be_set(make_sim) -> None:
    sim = make_sim(fence_capacity=3, rally_capacity=1)
    with pytest.raises(NoSpace):
        sim.client.upload(make_items(4, MissionType.FENCE), MissionType.FENCE)
    with pytest.raises(NoSpace):
        sim.client.upload(make_items(2, MissionType.RALLY), MissionType.RALLY)
    with pytest.raises(ValueError, match="fence capacity must be an integer"):
        make_sim(fence_capacity=0)


def test_a_vehicle_that_moves_a_fence_vertex_fails_verification(make_sim) -> None:
    def shift(mission_type: MissionType, items: list[MissionItem]) -> list[MissionItem]:
        return (
            with_changes(items, 1, x=items[1].x + 10)
            if mission_type == MissionType.FENCE
            else items
        )

    sim = make_sim(tamper=shift)
    with pytest.raises(VerificationFailed) as caught:
        sim.client.upload(fence(), MissionType.FENCE)
    assert [seq for seq, *_ in caught.value.differences] == [1]
    assert caught.value.report.mission_type == MissionType.FENCE


@settings(
    derandomize=True,
    deadline=None,
    max_examples=30,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(fence_mission=fences())
def test_every_built_fence_uploads_verifies_and_reads_back_as_ardupilot_keeps_it(
    make_sim, fence_mission
) -> None:
    """ArduPilot's mock: no home check, so any fence the builder makes is one it takes."""
    sim = make_sim(flavour="ardupilot")
    items = list(fence_mission.items)
    report = sim.client.upload(items, MissionType.FENCE)
    assert (report.verified, report.items) == (True, len(items))
    assert sim.client.download(MissionType.FENCE) == [
        dataclasses.replace(item, z=0.0) for item in items
    ]
