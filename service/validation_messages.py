"""pydantic's validation errors as ``(field, reason)`` pairs: the field spelt as the request's
JSON spells it (``weights.edges[3].cost``), the reason in plain words.

The CLI prints the pair as one line; the REST API puts the same field and reason in a problem
document (:mod:`service.problems.mapping`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from pydantic import ValidationError


def field_path(loc: Sequence[str | int]) -> str:
    """``("weights", "edges", 3, "cost")`` -> ``"weights.edges[3].cost"``.

    A name that cannot be written as UTF-8 (a lone surrogate, as a JSON key may hold) is spelt
    with a backslash escape, ``cost.\\ud800``: the path is answered and printed, and must encode.
    """
    text = ""
    for part in loc:
        if isinstance(part, str):
            part = part.encode("utf-8", "backslashreplace").decode("utf-8")
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def validation_messages(exc: ValidationError) -> list[tuple[str, str]]:
    """Each pydantic error as ``(field, reason)``, with union branches and wrappers left out."""
    return error_messages(exc.errors(include_url=False))


def error_messages(errors: Iterable[Mapping[str, Any]]) -> list[tuple[str, str]]:
    """:func:`validation_messages` for pydantic error dicts (``loc``, ``msg``), e.g. the body
    part of FastAPI's ``RequestValidationError``."""
    messages = []
    for error in errors:
        # pydantic names the union branch it tried ("str", "WeightedObjective", "function-after");
        # the user never wrote those, so they are dropped from the path.
        loc = [p for p in error["loc"] if not (isinstance(p, str) and _is_branch_name(p))]
        messages.append((field_path(loc) or "request", _reason(error)))
    return messages


def _reason(error: Mapping[str, Any]) -> str:
    """Why: for a validator's ValueError (``value_error``) the error's own text, which pydantic's
    ``msg`` prefixes with "Value error, "; else pydantic's ``msg``."""
    cause = (error.get("ctx") or {}).get("error")
    if error["type"] == "value_error" and isinstance(cause, BaseException):
        return str(cause)
    return error["msg"]


_TYPE_NAMES = {"str", "int", "float", "bool", "list", "dict", "none", "WeightedObjective"}


def _is_branch_name(part: str) -> bool:
    return part in _TYPE_NAMES or "[" in part
