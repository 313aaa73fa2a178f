"""Plan functions for the planning workers' tests (:mod:`tests.service.test_plan_workers`).

A worker imports the module of the function it runs, so these live apart from the tests, which
import the whole web app: a worker importing this module imports no more than planning needs.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from service.pipeline import Limits, make_plan
from service.schemas import PlanRequest

#: Where :func:`stuck_once` leaves its worker's pid (an environment variable, because the
#: workers inherit the environment and nothing else of the test).
STUCK_FLAG = "CURVEPLAN_TEST_STUCK_FLAG"


def stuck_once(request: PlanRequest, limits: Limits) -> dict:
    """Plans, except in the first worker that calls it: that one writes its pid to the flag
    file and hangs until it is killed."""
    flag = Path(os.environ[STUCK_FLAG])
    try:
        with flag.open("x") as file:
            file.write(str(os.getpid()))
    except FileExistsError:
        return make_plan(request, limits)
    time.sleep(120)
    raise AssertionError("the stuck worker was not killed")


def die(request: PlanRequest, limits: Limits) -> dict:
    """What running out of memory does to a worker: it ends at once, without a word."""
    os._exit(1)


def what_the_worker_imported(request: PlanRequest, limits: Limits) -> dict:
    return {"request": type(request).__name__, "web app": "service.routes.plans" in sys.modules}
