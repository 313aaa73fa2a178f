"""The plan store: every planned document, with the request that made it, in a SQLite file (the
default) or a PostgreSQL database that several replicas share.

``PlanStore(database)`` opens whichever ``database`` names (see :mod:`service.store.location`);
both backends behave alike, down to ids, ``created_at`` and listing cursors
(:mod:`service.store.base`), and bring their schema up to date on opening
(:mod:`service.store.migrations`).
"""

from service.store.base import (
    BUSY_TIMEOUT_S,
    PlanPage,
    PlanStore,
    StoredPlan,
    StoreError,
    StoreUnavailableError,
    encode_json,
    iso_utc,
    new_plan_id,
    summarise,
    utc_now,
)
from service.store.location import PostgresDatabase, SqliteFile, StoreLocation, parse_location
from service.store.migrations import SCHEMA_VERSION

__all__ = [
    "BUSY_TIMEOUT_S",
    "SCHEMA_VERSION",
    "PlanPage",
    "PlanStore",
    "PostgresDatabase",
    "SqliteFile",
    "StoreError",
    "StoreLocation",
    "StoreUnavailableError",
    "StoredPlan",
    "encode_json",
    "iso_utc",
    "new_plan_id",
    "parse_location",
    "summarise",
    "utc_now",
]
