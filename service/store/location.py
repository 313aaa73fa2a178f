"""Where the plan store lives: a SQLite file or a PostgreSQL database, read from one setting.

``CURVEPLAN_DATABASE`` (or ``curveplan batch --store``) is a file path, ``sqlite:///PATH`` (as
SQLAlchemy spells it: ``sqlite:///plans.db`` is relative, ``sqlite:////srv/plans.db`` absolute),
or a libpq URL, ``postgresql://USER@HOST:PORT/DB``. Anything else is refused here, at start,
with a message naming the setting, rather than as a confusing file created under a URL's name.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import urlsplit, urlunsplit

_POSTGRES_SCHEMES = ("postgresql", "postgres")
_FORMS = "a file path, sqlite:///PATH or postgresql://USER@HOST:PORT/DB"


@dataclass(frozen=True)
class SqliteFile:
    path: Path

    def __str__(self) -> str:
        return str(self.path)


@dataclass(frozen=True)
class PostgresDatabase:
    #: The libpq URL, password included when one was given (hence not in ``repr``).
    url: str = field(repr=False)
    #: The URL as messages show it, its password (if any) replaced by ``***``.
    shown: str

    def __str__(self) -> str:
        return self.shown


StoreLocation = SqliteFile | PostgresDatabase


def parse_location(database: str | Path, name: str = "database") -> StoreLocation:
    """The store ``database`` names; :class:`ValueError` naming ``name`` when it names none."""
    if isinstance(database, Path):
        return SqliteFile(database)
    text = database.strip()
    if not text:
        raise ValueError(f"{name} is empty; give {_FORMS}")
    scheme, separator, rest = text.partition("://")
    if not separator:
        return SqliteFile(Path(text))
    scheme = scheme.lower()
    if scheme == "sqlite":
        if not rest.startswith("/") or rest == "/":
            raise ValueError(f"{name}: a SQLite URL is sqlite:///PATH (three slashes, then a path)")
        return SqliteFile(Path(rest[1:]))
    if scheme in _POSTGRES_SCHEMES:
        return PostgresDatabase(text, _checked_postgres_url(text, name))
    raise ValueError(f"{name}: unknown store scheme {scheme!r}; give {_FORMS}")


def _checked_postgres_url(url: str, name: str) -> str:
    """``url`` with its password masked, after libpq's own parser accepted it."""
    # Here, not at the top: a SQLite-only service never loads the PostgreSQL driver.
    from psycopg.conninfo import conninfo_to_dict

    parts = urlsplit(url)
    try:
        if "," not in parts.netloc:  # one host (libpq also takes h1:p1,h2:p2)
            _ = parts.port
    except ValueError:
        raise ValueError(f"{name}: the port of a postgresql:// URL is a number") from None
    try:
        conninfo_to_dict(url)
    except Exception as exc:
        # libpq's reason (say, an unknown ?parameter), unless it quotes the password.
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if parts.password and parts.password in reason:
            reason = "libpq cannot parse it"
        raise ValueError(f"{name}: not a valid postgresql:// URL: {reason}") from None
    if parts.password is None:
        return url
    netloc = parts.netloc.replace(f":{parts.password}@", ":***@", 1)
    return urlunsplit(parts._replace(netloc=netloc))
