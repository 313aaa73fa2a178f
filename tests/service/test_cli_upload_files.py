"""``curveplan upload`` of mission files as they come: an ArduPilot ``.txt``, a ``.plan`` with
rally points (uploaded too); what the reader changed or left out is said on stderr, one line
each."""

from __future__ import annotations

import json

from mavlink.mission.items import Command, MissionType
from mavlink.mock.autopilot import MockAutopilot
from service.cli import main

# An ArduPilot autotest-style mission (QGC WPL 110 in a .txt) whose INDEX skips 3.
GAPPED_TXT = (
    "QGC WPL 110\n"
    "0\t1\t0\t16\t0\t0\t0\t0\t-35.363262\t149.165237\t584.09\t1\n"
    "1\t0\t3\t22\t0\t0\t0\t0\t0\t0\t20\t1\n"
    "2\t0\t3\t16\t0\t0\t0\t0\t-35.36\t149.16\t30\t1\n"
    "4\t0\t3\t20\t0\t0\t0\t0\t0\t0\t0\t1\n"
)


def test_upload_of_an_ardupilot_txt_renumbers_it_and_says_so(tmp_path, capsys):
    path = tmp_path / "mission.txt"
    path.write_text(GAPPED_TXT)
    with MockAutopilot("udpin:127.0.0.1:0") as autopilot:
        status = main(["upload", str(path), "--target", autopilot.gcs_url])
        held = autopilot.mission()
    out, err = capsys.readouterr()
    assert status == 0, err
    assert json.loads(out)["items"] == 4
    assert [(item.seq, item.command) for item in held] == [(0, 16), (1, 22), (2, 16), (3, 20)]
    assert err.splitlines() == [
        f"curveplan upload: warning: {path}: line 5: INDEX: 4 read as 3: the items are numbered "
        "in file order, as pymavlink and MAVSDK read them"
    ]


def test_upload_of_a_plan_with_rally_points_flies_the_mission_and_the_points(tmp_path, capsys):
    plan = {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "QGroundControl",
        "mission": {
            "firmwareType": 12,
            "items": [
                {
                    "autoContinue": True,
                    "command": 16,
                    "doJumpId": 1,
                    "frame": 3,
                    "params": [0, 0, 0, None, -35.36, 149.16, 30],
                    "type": "SimpleItem",
                }
            ],
            "plannedHomePosition": [-35.363262, 149.165237, 584],
            "vehicleType": 2,
            "version": 2,
        },
        "rallyPoints": {"points": [[-35.36, 149.17, 40]], "version": 2},
        "version": 1,
    }
    path = tmp_path / "rally.plan"
    path.write_text(json.dumps(plan))
    with MockAutopilot("udpin:127.0.0.1:0", flavour="px4") as autopilot:
        status = main(["upload", str(path), "--target", autopilot.gcs_url])
        held = autopilot.mission()
        rally = autopilot.mission(MissionType.RALLY)
        fence = autopilot.mission(MissionType.FENCE)
    out, err = capsys.readouterr()
    assert status == 0, err
    assert err == ""  # nothing left out
    assert [item.command for item in held] == [16]
    assert [(item.command, item.lat_deg, item.lon_deg, item.z) for item in rally] == [
        (Command.NAV_RALLY_POINT, -35.36, 149.17, 40.0)
    ]
    assert fence == []  # the plan has none: the vehicle's (none) is left as it is
    reports = json.loads(out)["reports"]
    assert (reports["rally"]["items"], reports["fence"]) == (1, None)


def test_upload_of_a_file_that_is_no_mission_says_what_was_expected(tmp_path, capsys):
    path = tmp_path / "notes.txt"
    path.write_text("buy milk\n")
    assert main(["upload", str(path), "--target", "udpout:127.0.0.1:9"]) == 2
    assert "not a mission file: expected a QGC WPL 110 file" in capsys.readouterr().err
