"""``serve_forever``: the mock autopilot as its own process, as ``curveplan mock-autopilot``
runs it."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from mavlink.gcs.client import MissionClient
from mavlink.mock.autopilot import serve_forever

from .conftest import make_items

ROOT = Path(__file__).resolve().parents[2]


def test_serve_forever_serves_uploads_over_a_lossy_link_until_stopped(tmp_path):
    store = tmp_path / "missions.json"
    code = (
        "from mavlink.mock.autopilot import serve_forever; serve_forever("
        f"'udpin:127.0.0.1:0', loss=0.1, seed=3, capacity=50, flavour='px4', "
        f"store_path={str(store)!r})"
    )
    child = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    try:
        banner = child.stdout.readline()
        assert re.match(
            r"mock autopilot \(px4, capacity 50, loss 10%\) on udpin:127\.0\.0\.1:"
            r"\d+; ground stations connect to udpout:127\.0\.0\.1:\d+$",
            banner,
        )
        url = banner.rsplit(" ", 1)[1].strip()
        mission = make_items(30)
        with MissionClient.connect(url) as client:
            assert client.upload(mission).verified is True
    finally:
        child.terminate()
        child.wait(timeout=5)
    assert '"seq": 29' in store.read_text()


def test_serve_forever_refuses_a_loss_that_is_not_a_fraction():
    with pytest.raises(ValueError, match=r"loss must be a fraction in \[0, 1\), got 20"):
        serve_forever("udpin:127.0.0.1:0", loss=20)
