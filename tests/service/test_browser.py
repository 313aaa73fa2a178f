"""The plan page in a real browser: headless Chromium against the app served by uvicorn.

A person opens ``/plans`` and a plan's page at a laptop's width and on a phone: every figure
loads, nothing is logged as an error, nothing makes the page scroll sideways. Screenshots are
saved (``CURVEPLAN_SCREENSHOTS=DIR`` keeps them) so a person can look too.

Chromium is driven over the DevTools protocol on a pipe (``--remote-debugging-pipe``: JSON
messages, each ended by a NUL byte, on file descriptors 3 and 4), which needs no websocket
client and no port of its own.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import queue
import shutil
import socket
import subprocess
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import uvicorn

from service.app import create_app
from service.schemas import paper_example
from service.settings import Settings
from tests.service.zoned_plans import zoned_request

pytestmark = pytest.mark.browser

CHROMIUM = next(filter(None, map(shutil.which, ("chromium", "chromium-browser"))), None)
BASH = shutil.which("bash")
#: Read at import: the service tests clear every CURVEPLAN_* variable before each test.
KEEP_SCREENSHOTS = os.environ.get("CURVEPLAN_SCREENSHOTS")
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-quic", "--remote-debugging-pipe",
)
#: Seconds any one browser step may take; generous for a loaded 2-core CI machine.
STEP_TIMEOUT_S = 60.0

LAPTOP = {"width": 1366, "height": 900, "deviceScaleFactor": 1, "mobile": False}
PHONE = {"width": 390, "height": 844, "deviceScaleFactor": 1, "mobile": True}

needs_chromium = pytest.mark.skipif(
    CHROMIUM is None or BASH is None,
    reason="Chromium is not installed (apt-get install -y chromium; .ci/run installs it)",
)


class BrowserError(AssertionError):
    pass


class Chromium:
    """One headless Chromium and one page (tab) in it, driven over the DevTools pipe."""

    def __init__(self, profile: Path, log: Path) -> None:
        to_browser, self._to_browser = os.pipe()
        self._from_browser, from_browser = os.pipe()
        # Chromium reads commands on fd 3 and writes answers on fd 4. bash puts the pipe ends
        # there (without Python code between fork and exec); they are first moved above 9 so
        # that no redirection overwrites another.
        high = [_move_above(fd, 10) for fd in (to_browser, from_browser)]
        wiring = f'exec "$@" 3<&{high[0]} 4>&{high[1]} {high[0]}<&- {high[1]}>&-'
        command = [BASH, "-c", wiring, "bash", CHROMIUM, *CHROMIUM_FLAGS,
                   f"--user-data-dir={profile}", "about:blank"]
        self._log_path = log
        self._log = log.open("wb")
        self.process = subprocess.Popen(command, pass_fds=high, stdin=subprocess.DEVNULL,
                                        stdout=self._log, stderr=subprocess.STDOUT)
        for fd in high:
            os.close(fd)
        self._next_id = 0
        self._answers: dict[int, queue.Queue] = {}
        self._lock = threading.Lock()
        self.events: queue.Queue = queue.Queue()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        target = self.send("Target.createTarget", url="about:blank")["targetId"]
        self.session = self.send("Target.attachToTarget", targetId=target, flatten=True)[
            "sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.send(f"{domain}.enable", session=True)

    def _read(self) -> None:
        buffer = b""
        with os.fdopen(self._from_browser, "rb", buffering=0) as stream:
            while chunk := stream.read(65536):
                buffer += chunk
                *messages, buffer = buffer.split(b"\0")
                for raw in messages:
                    message = json.loads(raw)
                    if "id" in message:
                        with self._lock:
                            waiting = self._answers.get(message["id"])
                        if waiting is not None:
                            waiting.put(message)
                    else:
                        self.events.put(message)

    def send(self, method: str, *, session: bool = False, **params: Any) -> dict[str, Any]:
        """Send one command and wait for its answer (its ``result``)."""
        with self._lock:
            self._next_id += 1
            ident = self._next_id
            answer: queue.Queue = queue.Queue()
            self._answers[ident] = answer
        message: dict[str, Any] = {"id": ident, "method": method, "params": params}
        if session:
            message["sessionId"] = self.session
        try:
            os.write(self._to_browser, json.dumps(message).encode() + b"\0")
            reply = answer.get(timeout=STEP_TIMEOUT_S)
        except (BrokenPipeError, queue.Empty):
            log = self._log_path.read_text(errors="replace")[-2000:]
            raise BrowserError(f"no answer to {method} (Chromium's log ends: {log})") from None
        if "error" in reply:
            raise BrowserError(f"{method}: {reply['error']}")
        return reply["result"]

    def drain_events(self) -> list[dict[str, Any]]:
        found = []
        with contextlib.suppress(queue.Empty):
            while True:
                found.append(self.events.get_nowait())
        return found

    def open(self, url: str, viewport: dict[str, Any]) -> list[dict[str, Any]]:
        """Load ``url`` at ``viewport`` and wait for its load event; returns the events seen."""
        self.send("Emulation.setDeviceMetricsOverride", session=True, **viewport)
        self.drain_events()
        self.send("Page.navigate", session=True, url=url)
        seen = []
        deadline = time.monotonic() + STEP_TIMEOUT_S
        while time.monotonic() < deadline:
            try:
                event = self.events.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                break
            seen.append(event)
            if event.get("method") == "Page.loadEventFired":
                # Errors logged just after load (a late image) arrive within moments.
                time.sleep(0.3)
                return seen + self.drain_events()
        raise BrowserError(f"{url} did not finish loading in {STEP_TIMEOUT_S} s")

    def evaluate(self, expression: str) -> Any:
        result = self.send("Runtime.evaluate", session=True, expression=expression,
                           returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in result:
            raise BrowserError(f"{expression}: {result['exceptionDetails']}")
        return result["result"].get("value")

    def screenshot(self, path: Path) -> Path:
        """The whole page (not only the viewport) as a PNG."""
        size = self.send("Page.getLayoutMetrics", session=True)["cssContentSize"]
        shot = self.send("Page.captureScreenshot", session=True, format="png",
                         captureBeyondViewport=True,
                         clip={"x": 0, "y": 0, "width": size["width"],
                               "height": min(size["height"], 16000), "scale": 1})
        path.write_bytes(base64.b64decode(shot["data"]))
        return path

    def close(self) -> None:
        with contextlib.suppress(BrowserError, OSError):
            self.send("Browser.close")
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait(timeout=10)
        with contextlib.suppress(OSError):
            os.close(self._to_browser)
        self._reader.join(timeout=5)
        self._log.close()


def _move_above(fd: int, floor: int) -> int:
    import fcntl

    moved = fcntl.fcntl(fd, fcntl.F_DUPFD, floor)
    os.close(fd)
    return moved


def problems(events: list[dict[str, Any]]) -> list[str]:
    """Everything a page's console or network would show a developer as an error."""
    found = []
    for event in events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.exceptionThrown":
            found.append(f"exception: {params['exceptionDetails'].get('text')}")
        elif method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            found.append(f"console.{params['type']}: {params.get('args')}")
        elif method == "Log.entryAdded" and params["entry"].get("level") == "error":
            found.append(f"log: {params['entry'].get('text')} {params['entry'].get('url', '')}")
        elif method == "Network.loadingFailed":
            found.append(f"failed to load: {params.get('errorText')}")
        elif method == "Network.responseReceived" and params["response"]["status"] >= 400:
            found.append(f"{params['response']['status']}: {params['response']['url']}")
    return found


IMAGES = """Promise.all(Array.from(document.images).map(async (image) => {
  try { await image.decode(); } catch (error) {}
  const box = image.getBoundingClientRect();
  return {src: image.currentSrc, width: image.naturalWidth, height: image.naturalHeight,
          complete: image.complete, right: box.right, shown: box.width};
}))"""
LAYOUT = """({viewport: window.innerWidth, page: document.documentElement.scrollWidth,
  tables: Array.from(document.querySelectorAll('.table-wrap')).map(
    (box) => ({right: box.getBoundingClientRect().right})),
  links: Array.from(document.querySelectorAll('a')).map((a) => a.href)})"""
#: What the inline stylesheet did: parsed to its last rule (the phone's @media) and applied.
STYLE = """(() => { const body = getComputedStyle(document.body);
  const sheets = Array.from(document.styleSheets);
  return {sheets: sheets.length, inline: sheets.every((sheet) => sheet.href === null),
          media: sheets.some((sheet) => Array.from(sheet.cssRules).some((rule) => rule.media)),
          margin: body.margin, font: body.fontFamily,
          header: getComputedStyle(document.querySelector('header')).maxWidth};
})()"""


def assert_styled(style: dict[str, Any], device: str) -> None:
    """The page's one stylesheet is its own <style> (nothing fetched) and took effect."""
    assert style["sheets"] == 1, (device, style)
    assert style["inline"], (device, style)
    assert style["media"], (device, style)
    assert style["margin"] == "0px", (device, style)
    assert "system-ui" in style["font"], (device, style)
    assert style["header"] == "1280px", (device, style)  # 80rem


# --------------------------------------------------------------------------- fixtures


@pytest.fixture
def served(settings: Settings) -> Iterator[str]:
    """The curveplan app (on the test's store) under uvicorn on a free loopback port; stopped
    at the end."""
    app = create_app(settings)
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.bind(("127.0.0.1", 0))  # the kernel picks a free port; no race with a guess
    port = listener.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", lifespan="on"))
    thread = threading.Thread(target=server.run, kwargs={"sockets": [listener]}, daemon=True)
    thread.start()
    deadline = time.monotonic() + STEP_TIMEOUT_S
    while not server.started:
        if not thread.is_alive() or time.monotonic() > deadline:
            raise RuntimeError("uvicorn did not start")
        time.sleep(0.02)
    yield f"http://127.0.0.1:{port}"
    server.should_exit = True
    thread.join(timeout=STEP_TIMEOUT_S)
    listener.close()


@pytest.fixture
def browser(tmp_path) -> Iterator[Chromium]:
    chromium = Chromium(tmp_path / "chromium-profile", tmp_path / "chromium.log")
    try:
        yield chromium
    finally:
        chromium.close()


@pytest.fixture
def shots(tmp_path) -> Path:
    """Where screenshots go: ``CURVEPLAN_SCREENSHOTS`` if set (kept), else the test's tmp."""
    folder = Path(KEEP_SCREENSHOTS) if KEEP_SCREENSHOTS else tmp_path / "screenshots"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def post_plan(base: str, request: dict) -> dict:
    import httpx

    response = httpx.post(f"{base}/plan", json=request, timeout=STEP_TIMEOUT_S)
    assert response.status_code == 201, response.text
    return response.json()


def big_request() -> dict:
    return {"grid": {"rows": 100, "cols": 100, "cell_size_m": 10.0},
            "weights": {"random": {"seed": 11}}, "objective": "pareto",
            "waypoints": {"spacing_m": 10.0}, "origin": paper_example()["origin"]}


# --------------------------------------------------------------------------- the tests


@needs_chromium
@pytest.mark.parametrize(("request_name", "request_of"), [
    ("paper-4x4", paper_example),
    ("paper-4x4-pareto", lambda: paper_example() | {"objective": "pareto"}),
    ("random-100x100-pareto", big_request),
])
def test_a_plan_page_reads_well_on_a_laptop_and_a_phone(served, browser, shots, request_name,
                                                        request_of):
    plan = post_plan(served, request_of())
    url = f"{served}/plans/{plan['id']}/view"
    expected_figures = 4 if plan["objective"] == "pareto" else 3
    for device, viewport in (("laptop", LAPTOP), ("phone", PHONE)):
        events = browser.open(url, viewport)
        images = browser.evaluate(IMAGES)
        assert len(images) == expected_figures
        for image in images:
            assert image["complete"], image
            assert image["width"] > 0, f"broken image {image['src']}"
            assert image["height"] > 0, f"broken image {image['src']}"
            # Each figure fits the screen: scaled down, never cut off or scrolled to.
            assert image["right"] <= viewport["width"] + 0.5, image
            assert image["shown"] > 0.6 * min(viewport["width"], 600), image
        assert problems(events) == [], device
        layout = browser.evaluate(LAYOUT)
        # Nothing makes the whole page scroll sideways: wide tables scroll in their own box.
        assert layout["page"] <= layout["viewport"], (device, layout["page"])
        assert all(box["right"] <= layout["viewport"] + 0.5 for box in layout["tables"])
        assert not [link for link in layout["links"] if not link.startswith(served)]
        assert_styled(browser.evaluate(STYLE), device)
        browser.screenshot(shots / f"{request_name}-{device}.png")


@needs_chromium
def test_the_plan_list_in_a_browser_links_each_plan_to_its_page(served, browser, shots):
    first = post_plan(served, paper_example())
    second = post_plan(served, paper_example() | {"objective": "time"})
    events = browser.open(f"{served}/plans", LAPTOP)
    served_as = browser.evaluate("document.contentType")
    assert served_as == "text/html", (
        f"GET /plans answered a browser with {served_as}: for an Accept header that prefers "
        "HTML (service.http_accept.prefers_html) it must answer "
        "service.pages.plan_list.plan_list_page")
    assert problems(events) == []
    assert_styled(browser.evaluate(STYLE), "laptop")
    links = browser.evaluate("Array.from(document.querySelectorAll('a')).map((a) => a.href)")
    assert f"{served}/plans/{second['id']}/view" in links
    assert f"{served}/plans/{first['id']}/view" in links
    browser.screenshot(shots / "plan-list-laptop.png")
    # Following the link opens the page with its figures.
    events = browser.open(f"{served}/plans/{first['id']}/view", PHONE)
    assert problems(events) == []
    assert all(image["width"] > 0 for image in browser.evaluate(IMAGES))


#: Every address the page asked the network for, and the zones section's text as shown.
REQUESTS = "performance.getEntriesByType('resource').map((entry) => entry.name)"
ZONES_TEXT = "document.querySelector('#zones').innerText"


@needs_chromium
def test_a_plan_page_with_zones_loads_only_its_own_figures(served, browser, shots):
    plan = post_plan(served, zoned_request())
    url = f"{served}/plans/{plan['id']}/view"
    for device, viewport in (("laptop", LAPTOP), ("phone", PHONE)):
        events = browser.open(url, viewport)
        assert problems(events) == [], device
        asked = [event["params"]["request"]["url"] for event in events
                 if event.get("method") == "Network.requestWillBeSent"]
        assert asked, device  # the page and its figures were seen being fetched
        assert [address for address in asked + browser.evaluate(REQUESTS)
                if not address.startswith(served)] == [], device
        images = browser.evaluate(IMAGES)
        assert len(images) == 3
        assert all(image["complete"] and image["width"] > 0 for image in images), images
        layout = browser.evaluate(LAYOUT)
        assert layout["page"] <= layout["viewport"], (device, layout["page"])
        shown = browser.evaluate(ZONES_TEXT)
        assert "zones[4]" in shown
        assert "rally point" in shown
        summary = browser.evaluate("document.querySelector('header').innerText")
        assert f"{plan['zones']['clearance_m']:.2f} m" in summary
        assert "ok: tightest" in summary
        browser.screenshot(shots / f"paper-4x4-zones-{device}.png")
