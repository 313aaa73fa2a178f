"""The API key check for requests that create, delete or upload, and for the reads that
reveal a vehicle (what the embedded autopilot holds, where an upload goes).

With no key configured (``CURVEPLAN_API_KEYS`` unset) nothing is asked for. With keys, such a
request needs ``Authorization: Bearer <key>`` with one of them, or it is answered ``401`` with
``WWW-Authenticate: Bearer``. The comparison runs in constant time (:func:`hmac.compare_digest`)
against every configured key, so the answer's timing tells nothing about how much of a guess
was right, nor which key it was close to. Neither the key sent nor the keys configured appear
in any answer or log line.
"""

from __future__ import annotations

import hmac
from typing import Annotated

from fastapi import Depends
from fastapi.security import HTTPAuthorizationCredentials, HTTPBearer

from service.problems.document import FieldError, ProblemError
from service.routes.deps import SettingsDep

# auto_error=False: a missing or non-Bearer header comes back as None and is answered below
# with the one problem shape, instead of FastAPI's own 403.
bearer = HTTPBearer(
    auto_error=False,
    scheme_name="ApiKey",
    description="`Authorization: Bearer <key>`, needed only when the service is configured "
    "with API keys (`CURVEPLAN_API_KEYS`).",
)


def _unauthorized(detail: str, challenge: str) -> ProblemError:
    return ProblemError(
        401,
        "unauthorized",
        "Unauthorized",
        detail,
        errors=[FieldError(field="authorization", in_="header", reason=detail)],
        headers={"WWW-Authenticate": challenge},
    )


def key_is_accepted(presented: str, keys: list[str]) -> bool:
    """Whether ``presented`` equals one of ``keys``, compared in constant time with each."""
    given = presented.encode()
    accepted = False
    for key in keys:
        # No early exit: every key is compared, whichever matches.
        accepted |= hmac.compare_digest(given, key.encode())
    return accepted


async def require_api_key(
    settings: SettingsDep,
    credentials: Annotated[HTTPAuthorizationCredentials | None, Depends(bearer)],
) -> None:
    """Dependency: refuse the request with 401 unless the configured keys are absent or it
    carries one of them. (``async`` only so that FastAPI runs it without a thread hop.)"""
    if not settings.api_keys:
        return
    if credentials is None:
        raise _unauthorized(
            "this request needs an API key: send 'Authorization: Bearer <key>'", "Bearer"
        )
    keys = [key.get_secret_value() for key in settings.api_keys]
    if not key_is_accepted(credentials.credentials, keys):
        raise _unauthorized("the API key is not accepted", 'Bearer error="invalid_token"')


ApiKey = Annotated[None, Depends(require_api_key)]
