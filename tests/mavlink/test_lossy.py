"""Uploads over a lossy simulated radio: either the new mission, verified, or a timeout with the
old mission in place; never a success report for a mission the vehicle does not hold."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mavlink.errors import TransferTimeout
from mavlink.mission.items import MissionType
from mavlink.protocol.faults import Faults

from .conftest import make_items

# Missions compare exactly (==) here: a MissionItem holds lat/lon as the wire's int32 and params
# and z as the float32 it carries, so a transfer must give them back bit for bit.

LATENCY = 0.005  # one way, seconds: a short radio hop


def upload_over(make_sim, faults: Faults, seed: int, n: int = 40):
    """Upload a new mission over the faulty link to a mock holding an old one."""
    sim = make_sim(uplink=faults, downlink=faults, seed=seed, capacity=1000)
    previous, new = make_items(5, variant=1), make_items(n)
    sim.autopilot.set_mission(MissionType.MISSION, previous)
    try:
        report = sim.client.upload(new)
    except TransferTimeout as exc:
        return sim, previous, new, None, exc
    return sim, previous, new, report, None


@pytest.mark.parametrize("loss", [0.05, 0.2, 0.3, 0.5])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_a_lossy_upload_verifies_or_times_out_leaving_the_old_mission(make_sim, loss, seed):
    faults = Faults(drop=loss, delay=LATENCY)
    sim, previous, new, report, error = upload_over(make_sim, faults, seed)
    if report is not None:
        assert report.verified is True
        assert sim.autopilot.mission() == new
    else:
        assert sim.autopilot.mission() == previous, error
    assert sim.gcs.faults.dropped > 0
    assert sim.vehicle.faults.dropped > 0


@pytest.mark.parametrize("loss", [0.05, 0.3, 0.5])
def test_uploads_complete_however_lossy_the_link(make_sim, loss):
    # the patience is a deadline of silence: loss slows an upload down, it does not end it
    outcomes = [
        upload_over(make_sim, Faults(drop=loss, delay=LATENCY), seed)[3] for seed in range(4)
    ]
    assert all(report is not None and report.verified for report in outcomes)


def test_lost_messages_are_resent_and_counted(make_sim):
    sim, _, new, report, _ = upload_over(make_sim, Faults(drop=0.2, delay=LATENCY), seed=7)
    assert report is not None
    assert report.retries > 0  # duplicate answers and resent COUNT or last item
    assert sim.autopilot.mission() == new


# make_sim is a factory: each example builds its own simulation, so sharing it is safe
@settings(
    derandomize=True,
    deadline=None,
    max_examples=30,
    suppress_health_check=[HealthCheck.function_scoped_fixture],
)
@given(
    drop=st.floats(0.0, 0.5),
    duplicate=st.floats(0.0, 0.3),
    reorder=st.floats(0.0, 0.3),
    jitter=st.floats(0.0, 0.01),
    seed=st.integers(0, 10_000),
    n=st.integers(1, 30),
)
def test_whatever_the_radio_does_success_means_the_vehicle_holds_the_mission(
    make_sim, drop, duplicate, reorder, jitter, seed, n
):
    faults = Faults(
        drop=drop,
        duplicate=duplicate,
        reorder=reorder,
        reorder_delay=0.004,
        delay=LATENCY,
        jitter=jitter,
    )
    sim, previous, new, report, error = upload_over(make_sim, faults, seed, n)
    if report is not None:
        assert report.verified is True
        assert sim.autopilot.mission() == new
    else:
        assert sim.autopilot.mission() == previous, error
