"""The plan store's schema, as numbered steps each backend applies in order when it opens.

Each database records the steps it has in ``schema_version`` (one row per applied version), so
a store opened by this curveplan is brought up to :data:`SCHEMA_VERSION` in one transaction, and
one written by a newer curveplan is refused instead of misread. A versioned table rather than
Alembic: a few tables and steps, no SQLAlchemy models to generate steps from, and no
second schema tool for an operator to run; a new step is one more :class:`Migration` below.

Both backends apply the steps under a lock held for the whole transaction (SQLite's write lock,
PostgreSQL's ``pg_advisory_xact_lock``), so replicas starting at once migrate once, one after
the other: the second finds the steps applied and does nothing.
"""

from __future__ import annotations

from dataclasses import dataclass

from service.store.base import StoreError


@dataclass(frozen=True)
class Migration:
    """One schema step, as the statements each backend runs for it."""

    version: int
    description: str
    sqlite: tuple[str, ...]
    postgres: tuple[str, ...]


MIGRATIONS: tuple[Migration, ...] = (
    Migration(
        1,
        "plans, and the requests they were made from",
        sqlite=(
            # AUTOINCREMENT: a deleted plan's seq is never handed out again, so "newest first"
            # and the listing cursors stay true after deletes.
            """CREATE TABLE plans (
                seq INTEGER PRIMARY KEY AUTOINCREMENT,
                id TEXT NOT NULL UNIQUE,
                created_at TEXT NOT NULL,
                summary TEXT NOT NULL,
                document TEXT NOT NULL
            )""",
            """CREATE TABLE plan_requests (
                plan_seq INTEGER PRIMARY KEY REFERENCES plans (seq) ON DELETE CASCADE,
                request TEXT NOT NULL
            )""",
        ),
        postgres=(
            # An identity column's sequence never hands a value out twice. json, not jsonb:
            # it keeps the text as written, so a document reads back byte for byte, with
            # id and created_at first.
            """CREATE TABLE plans (
                seq bigint GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
                id text NOT NULL UNIQUE,
                created_at timestamptz NOT NULL,
                summary json NOT NULL,
                document json NOT NULL
            )""",
            """CREATE TABLE plan_requests (
                plan_seq bigint PRIMARY KEY REFERENCES plans (seq) ON DELETE CASCADE,
                request json NOT NULL
            )""",
        ),
    ),
    Migration(
        2,
        "batches, and the outcome of each of their lines",
        # No foreign key from batch_lines.plan_id to plans: deleting a plan must not rewrite a
        # batch's history, which says what the batch made (GET /plans/{id} then answers 404).
        sqlite=(
            """CREATE TABLE batches (
                id TEXT PRIMARY KEY,
                created_at TEXT NOT NULL,
                updated_at TEXT NOT NULL,
                total INTEGER NOT NULL,
                state TEXT NOT NULL CHECK (state IN ('running', 'done')),
                owner TEXT NOT NULL
            )""",
            """CREATE TABLE batch_lines (
                batch_id TEXT NOT NULL REFERENCES batches (id) ON DELETE CASCADE,
                line INTEGER NOT NULL,
                plan_id TEXT,
                field TEXT,
                reason TEXT,
                PRIMARY KEY (batch_id, line),
                CHECK ((plan_id IS NULL) = (reason IS NOT NULL))
            )""",
        ),
        postgres=(
            """CREATE TABLE batches (
                id text PRIMARY KEY,
                created_at timestamptz NOT NULL,
                updated_at timestamptz NOT NULL,
                total integer NOT NULL,
                state text NOT NULL CHECK (state IN ('running', 'done')),
                owner text NOT NULL
            )""",
            """CREATE TABLE batch_lines (
                batch_id text NOT NULL REFERENCES batches (id) ON DELETE CASCADE,
                line integer NOT NULL,
                plan_id text,
                field text,
                reason text,
                PRIMARY KEY (batch_id, line),
                CHECK ((plan_id IS NULL) = (reason IS NOT NULL))
            )""",
        ),
    ),
)

#: The schema version this curveplan reads and writes.
SCHEMA_VERSION = MIGRATIONS[-1].version


def to_apply(applied: int, location: str) -> tuple[Migration, ...]:
    """The steps a store at version ``applied`` lacks; :class:`StoreError` naming
    ``location`` when a newer curveplan wrote it."""
    if applied > SCHEMA_VERSION:
        raise StoreError(
            f"{location}: plan store schema version {applied}; this curveplan reads "
            f"version {SCHEMA_VERSION}"
        )
    return tuple(step for step in MIGRATIONS if step.version > applied)
