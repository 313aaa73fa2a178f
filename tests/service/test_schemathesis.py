"""No input produces a server error, and every answer is what the OpenAPI document says.

schemathesis generates requests from the app's own OpenAPI document (valid ones and deliberately
invalid ones) and sends them to the app in-process. Auth is on, so the generated requests also
prove that every operation declaring the API key enforces it.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import schemathesis
from hypothesis import HealthCheck, settings
from schemathesis.config import SchemathesisConfig
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    ignored_auth,
    negative_data_rejection,
    response_schema_conformance,
    status_code_conformance,
)

from service.app import create_app
from service.settings import Settings

API_KEY = "schemathesis-key-5d1e9a"


# Built at import: schemathesis turns the document's operations into tests at collection time.
# Every setting is given, so no CURVEPLAN_* variable of the shell changes what is tested.
_STORE = tempfile.TemporaryDirectory(prefix="curveplan-schemathesis-")
APP = create_app(
    Settings(
        database=Path(_STORE.name) / "plans.sqlite3",
        # The embedded autopilot on a port the OS chooses: generated uploads fly for real.
        autopilot_embedded=True,
        autopilot_address="udpin:127.0.0.1:0",
        api_keys=[API_KEY],
        signing_key=None,
        # Small limits: generated grids are planned in milliseconds, not minutes, and the
        # limit paths (422 for a grid or path count too large, 413) are taken often.
        max_grid_nodes=2_500,
        max_permutation_paths=5_000,
        max_waypoints=1_000,
        max_body_bytes=64 * 1024,
    )
)
# A request past a bound is refused: schemathesis's list of refusals, and 413, for a request
# past the body limit, refused for its size before it is read (as generated requests past a long
# list's bound, 1,000 zones, are).
REFUSALS = ["400", "401", "403", "404", "405", "406", "409", "413", "415", "422", "428", "429",
            "5xx"]
CONFIG = SchemathesisConfig.from_dict(
    {"checks": {"negative_data_rejection": {"expected-statuses": REFUSALS}}})
schema = schemathesis.openapi.from_asgi("/openapi.json", APP, config=CONFIG)


@schema.parametrize()
@settings(
    max_examples=40,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
def test_no_request_makes_the_api_fail_or_contradict_its_document(case):
    case.call_and_validate(
        headers={"Authorization": f"Bearer {API_KEY}"},
        checks=[
            schemathesis.checks.not_a_server_error,
            status_code_conformance,
            content_type_conformance,
            response_schema_conformance,
            negative_data_rejection,
            ignored_auth,
        ],
    )
