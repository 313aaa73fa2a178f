"""The service's settings: one pydantic-settings class, read from ``CURVEPLAN_*`` variables.

===================================  =========================  ================================
variable                             default                    what it sets
===================================  =========================  ================================
``CURVEPLAN_DATABASE``               ``curveplan.sqlite3``      SQLite file or postgresql:// URL
``CURVEPLAN_AUTOPILOT_EMBEDDED``     ``true``                   run the mock autopilot inside
``CURVEPLAN_AUTOPILOT_ADDRESS``      ``udpin:127.0.0.1:14550``  where the mock autopilot listens
``CURVEPLAN_AUTOPILOT_TARGETS``      (the embedded mock only)   vehicles uploads may go to
``CURVEPLAN_API_KEYS``               (none: no key needed)      comma-separated bearer keys
``CURVEPLAN_SIGNING_KEY``            (none: unsigned MAVLink)   MAVLink 2 signing secret
``CURVEPLAN_MAX_GRID_NODES``         ``4000000``                rows x cols of one request
``CURVEPLAN_MAX_PERMUTATION_PATHS``  ``5000000``                paths the paper's method may try
``CURVEPLAN_MAX_WAYPOINTS``          ``100000``                 waypoints of one plan
``CURVEPLAN_MAX_BODY_BYTES``         ``33554432`` (32 MiB)      raw request body size
``CURVEPLAN_MAX_PROFILE_SAMPLES``    ``10000``                  curvature profile points
``CURVEPLAN_HEADER_TIMEOUT_S``       ``10``                     request line and headers
``CURVEPLAN_BODY_IDLE_TIMEOUT_S``    ``20``                     a body's longest pause
``CURVEPLAN_BODY_TIMEOUT_S``         ``120``                    a whole body
``CURVEPLAN_PLANNING_WORKERS``       CPUs - 1, in [1, 8]        processes computing plans
``CURVEPLAN_DASK_SCHEDULER``         (none: planning workers)   Dask scheduler of batches
``CURVEPLAN_MAX_BATCH_REQUESTS``     ``1000``                   plan requests of one batch
``CURVEPLAN_MAX_BATCHES_IN_FLIGHT``  ``2``                      batches planning at once
===================================  =========================  ================================

The routes receive the one :class:`Settings` the app was created with (see
:func:`service.app.create_app`), never a fresh read of the environment, so a test hands in its
own settings without touching ``os.environ``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated

from pydantic import Field, SecretStr, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict

from mavlink.protocol.link import parse_url
from service.batch import scheduler_address
from service.pipeline import Limits
from service.store.location import parse_location

_DEFAULT_LIMITS = Limits()


def available_cpus() -> int:
    """The CPUs this process may run on (fewer than the machine's under a container's or
    ``taskset``'s affinity mask)."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


class Settings(BaseSettings):
    """Everything an operator configures; secrets are :class:`~pydantic.SecretStr`, so neither
    ``repr`` nor a log line of the settings shows them."""

    # hide_input_in_errors: a bad setting must not print its value, which may be a secret.
    model_config = SettingsConfigDict(
        env_prefix="CURVEPLAN_", extra="forbid", frozen=True, hide_input_in_errors=True
    )

    # A string, not a Path (which would fold a URL's "//"). Left out of repr: a PostgreSQL URL
    # may hold a password.
    database: str = Field(
        default="curveplan.sqlite3",
        repr=False,
        description="The plan store: a SQLite file (a path or sqlite:///PATH), or a PostgreSQL "
        "database that replicas share (postgresql://USER@HOST:PORT/DB).",
    )
    autopilot_embedded: bool = Field(
        default=True, description="Run the built-in mock autopilot while the service runs."
    )
    autopilot_address: str = Field(
        default="udpin:127.0.0.1:14550",
        min_length=1,
        description="Connection the embedded mock autopilot listens on.",
    )
    # NoDecode: a plain comma-separated list, not JSON, as an operator would write it.
    autopilot_targets: Annotated[list[str], NoDecode] = Field(
        default=[],
        description="Link URLs of the vehicles uploads may go to, besides the embedded mock "
        "autopilot; none configured means the vehicle at the ground-station end of "
        "`autopilot_address` only (which is the embedded mock when it runs). Listening "
        "(udpin, tcpin) and serial targets are allowed only when listed here.",
    )
    # NoDecode: the variable is a plain comma-separated list, not JSON, so that
    # CURVEPLAN_API_KEYS=key1,key2 works as an operator would write it.
    api_keys: Annotated[list[SecretStr], NoDecode] = Field(
        default=[],
        description="Bearer keys accepted for requests that create, delete or upload; "
        "none configured means no key is asked for.",
    )
    signing_key: SecretStr | None = Field(
        default=None, description="MAVLink 2 signing secret; none sends unsigned frames."
    )
    max_grid_nodes: int = Field(default=_DEFAULT_LIMITS.max_grid_nodes, ge=1)
    max_permutation_paths: int = Field(default=_DEFAULT_LIMITS.max_permutation_paths, ge=1)
    max_waypoints: int = Field(default=_DEFAULT_LIMITS.max_waypoints, ge=2)
    max_body_bytes: int = Field(default=32 * 1024 * 1024, ge=1024)
    max_profile_samples: int = Field(default=_DEFAULT_LIMITS.max_profile_samples, ge=2)
    # Slow clients: a connection whose headers or body stall is closed (a body's with a 408),
    # so that trickling bytes cannot hold connections for ever. The body's total allows a
    # maximal body (32 MiB) at about 2 Mbit/s. Settings, not constants, so that an operator
    # behind slow links can raise them and a test can lower them to a fraction of a second.
    header_timeout_s: float = Field(default=10.0, gt=0, le=3600)
    body_idle_timeout_s: float = Field(default=20.0, gt=0, le=3600)
    body_timeout_s: float = Field(default=120.0, gt=0, le=86400)
    # One per CPU but the one the server's event loop needs: it spends about 2 ms on each
    # request it hands over. Measured on 2 cores with 32 clients of 4x4 plans: one worker
    # answers about 410 plans/s, two 320 (bench/bench_api.py). At most 8: each worker holds
    # some 85 MB, and one event loop cannot feed many more with small plans.
    planning_workers: int = Field(
        default_factory=lambda: min(max(available_cpus() - 1, 1), 8),
        ge=0,
        le=64,
        description="Processes that compute plans (default: one per CPU but one, at least 1 "
        "and at most 8); 0 plans in a thread of the service's own process, one at a time.",
    )
    # Batches: a fleet's night of missions goes to a Dask cluster when one is named, so the
    # service's own workers stay free for interactive POST /plan; without one, batches share the
    # planning workers, each using at most one per worker at a time (service.batch_jobs).
    dask_scheduler: str | None = Field(
        default=None,
        description="Address of a Dask distributed scheduler (tcp://HOST:PORT) that plans "
        "`POST /batches`; none plans batches in the service's own planning workers.",
    )
    max_batch_requests: int = Field(
        default=1000, ge=1, le=100_000,
        description="Plan requests one `POST /batches` may hold (the body limit applies too).",
    )
    max_batches_in_flight: int = Field(
        default=2, ge=1, le=1000,
        description="Batches planning at once; one more is refused with 429 and Retry-After, "
        "so that one caller's batches cannot take every worker from the others.",
    )

    @field_validator("database", mode="before")
    @classmethod
    def _a_store_location(cls, database: object) -> object:
        if isinstance(database, str | Path):
            parse_location(database, name="CURVEPLAN_DATABASE")  # a ValueError naming it
            return str(database)
        return database

    @field_validator("dask_scheduler")
    @classmethod
    def _a_scheduler_address(cls, address: str | None) -> str | None:
        if not address:  # unset, or set to nothing: the planning workers
            return None
        return scheduler_address(address)  # a ValueError saying what an address looks like

    @field_validator("autopilot_address")
    @classmethod
    def _a_link_url(cls, address: str) -> str:
        parse_url(address)  # raises InvalidLinkUrl (a ValueError) naming what is wrong
        return address

    @field_validator("autopilot_targets")
    @classmethod
    def _link_urls(cls, urls: list[str]) -> list[str]:
        for url in urls:
            parse_url(url)
        return urls

    @field_validator("signing_key")
    @classmethod
    def _not_empty(cls, key: SecretStr | None) -> SecretStr | None:
        if key is not None and not key.get_secret_value():
            raise ValueError("the signing key must not be empty")
        return key

    @field_validator("autopilot_targets", "api_keys", mode="before")
    @classmethod
    def _split_comma_separated(cls, value: object) -> object:
        if isinstance(value, str):
            return [key.strip() for key in value.split(",") if key.strip()]
        return value

    @field_validator("api_keys")
    @classmethod
    def _keys_fit_in_a_header(cls, keys: list[SecretStr]) -> list[SecretStr]:
        for index, key in enumerate(keys):
            text = key.get_secret_value()
            # A key with a space, a comma or a non-ASCII character could never be sent in an
            # Authorization header, so it would lock every client out; the message names the
            # position only, never the key.
            if not text or not text.isascii() or not text.isprintable() or any(
                ch in text for ch in " ,"
            ):
                raise ValueError(
                    f"api key #{index + 1} must be printable ASCII without spaces or commas"
                )
        return keys

    def signing_secret(self) -> str | None:
        """The MAVLink signing secret in the clear, for the link that signs with it."""
        return self.signing_key.get_secret_value() if self.signing_key is not None else None

    def limits(self) -> Limits:
        """The limits one request is planned under."""
        return Limits(
            max_grid_nodes=self.max_grid_nodes,
            max_permutation_paths=self.max_permutation_paths,
            max_waypoints=self.max_waypoints,
            max_profile_samples=self.max_profile_samples,
        )
