"""mavlink's exception tree is as :mod:`mavlink.errors` draws it: input errors and transfer
errors are siblings under MavlinkError, every input error carries ``field``, ``reason`` and
``value``, and every error survives pickling with its attributes."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from mavlink import errors
from mavlink.errors import (
    InvalidInput,
    InvalidLinkUrl,
    InvalidMission,
    MavlinkError,
    MissionTransferError,
)
from mavlink.mission import MissionError, build_mission
from mavlink.mission.files import loads_mission_file
from mavlink.mission.files.common import MissionFileError
from mavlink.mission.geo import GeoError, Origin
from mavlink.protocol.link import parse_url

# (class, its parent in the drawing): every class of the tree, and the mission model's errors.
TREE = [
    (InvalidInput, MavlinkError),
    (InvalidMission, InvalidInput),
    (MissionError, InvalidMission),
    (MissionFileError, InvalidMission),
    (GeoError, InvalidMission),
    (InvalidLinkUrl, InvalidInput),
    (MissionTransferError, MavlinkError),
    (errors.LinkError, MissionTransferError),
    (errors.LinkBusy, MissionTransferError),
    (errors.TransferTimeout, MissionTransferError),
    (errors.TransferCancelled, MissionTransferError),
    (errors.ProtocolError, MissionTransferError),
    (errors.VerificationFailed, MissionTransferError),
    (errors.MissionRejected, MissionTransferError),
    (errors.TransferDenied, errors.MissionRejected),
    (errors.NoSpace, errors.MissionRejected),
    (errors.InvalidSequence, errors.MissionRejected),
    (errors.UnsupportedFrame, errors.MissionRejected),
    (errors.Unsupported, errors.MissionRejected),
    (errors.InvalidParam, errors.MissionRejected),
]

INPUT_ERRORS = [cls for cls, _ in TREE if issubclass(cls, InvalidInput)]
TRANSFER_ERRORS = [cls for cls, _ in TREE if issubclass(cls, MissionTransferError)]


@pytest.mark.parametrize(("cls", "parent"), TREE, ids=lambda c: c.__name__)
def test_each_class_sits_where_the_tree_draws_it(cls, parent):
    assert parent in cls.__mro__[1:]
    assert cls.__name__ in errors.__doc__
    assert issubclass(cls, MavlinkError)


def test_input_errors_and_transfer_errors_are_siblings():
    assert set(INPUT_ERRORS).isdisjoint(TRANSFER_ERRORS)
    assert len(INPUT_ERRORS) + len(TRANSFER_ERRORS) == len(TREE)
    for cls in INPUT_ERRORS:
        assert issubclass(cls, ValueError)  # callers (the CLI) catch bad input as a ValueError
        assert not issubclass(cls, MissionTransferError)
    for cls in TRANSFER_ERRORS:
        assert not issubclass(cls, (ValueError, InvalidInput))
    # A bad URL is no link failure: a retry cannot fix it.
    assert not issubclass(InvalidLinkUrl, errors.LinkError)


def _raised(call) -> InvalidInput:
    with pytest.raises(InvalidInput) as caught:
        call()
    return caught.value


# One real input error of each class, raised by the code that raises it, and its field.
RAISED = [
    (lambda: Origin(100.0, 0.0, 0.0), GeoError, "origin.lat"),
    (
        lambda: build_mission(np.zeros((2, 3)), Origin(1.0, 2.0, 3.0), altitude_m=20.0,
                              end="land?"),
        MissionError,
        "mission.end",
    ),
    (lambda: parse_url("udpout:h:70000"), InvalidLinkUrl, "url"),
    (lambda: loads_mission_file("QGC WPL 110\n0 1 0 16 0 0 0 0 x 0 0 1\n", source="m.txt"),
     MissionFileError, "line 2"),
]


@pytest.mark.parametrize(("call", "cls", "field"), RAISED, ids=[r[1].__name__ for r in RAISED])
def test_every_input_error_carries_its_field_and_reason(call, cls, field):
    error = _raised(call)
    assert type(error) is cls
    assert error.field == field
    assert error.reason
    assert error.reason in str(error)
    assert error.result is None
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is cls
    assert (str(copy), copy.field, copy.reason, copy.value) == (
        str(error), error.field, error.reason, error.value
    )


def test_a_field_reason_error_reads_field_colon_reason():
    error = MissionError("mission.speed_mps", "must be > 0, got -1")
    assert str(error) == "mission.speed_mps: must be > 0, got -1"
    assert (error.field, error.reason, error.value) == ("mission.speed_mps", "must be > 0, got -1",
                                                        None)


def test_a_malformed_link_url_carries_the_url_as_its_value():
    error = _raised(lambda: parse_url("tcp:h:x"))
    assert (error.field, error.value) == ("url", "tcp:h:x")
    assert error.reason == "port must be an integer, got 'x'"
    assert str(error) == "link URL 'tcp:h:x': port must be an integer, got 'x'"
    empty = _raised(lambda: parse_url(""))
    assert str(empty) == "link URL must be a non-empty string, got ''"
    assert empty.reason == "must be a non-empty string, got ''"


def test_a_transfer_error_pickles_with_its_result():
    error = errors.rejection(errors.MissionResult.NO_SPACE, "no space")
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is errors.NoSpace
    assert (str(copy), copy.result) == ("no space", errors.MissionResult.NO_SPACE)
