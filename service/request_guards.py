"""What a request must show before the server spends anything on its body.

Three ASGI middlewares, in front of the app, in the order they act:

:class:`ApiKeyBeforeBody`
    With API keys configured, every route that takes a body needs a key, so a request carrying
    a body without an accepted key is answered 401 before a byte of the body is read: an
    unauthenticated client cannot make the server parse 32 MiB (1.5 s of CPU) to learn it is
    refused. The check is :func:`service.security.require_api_key` itself, as the routes run it,
    so the answer and the constant-time comparison are the same; the 401 closes the connection,
    whose unread body could not carry another request anyway.

:class:`BodyReadTimeout`
    A body that stalls (no bytes for ``idle_s``) or takes longer than ``total_s`` in all is
    answered 408 and its connection closed: a client trickling a body a byte at a time would
    otherwise hold a connection, and the request's memory, for ever. (The request line and
    headers have a timeout of their own, in the server: :mod:`service.http_server`.)

:class:`BodySizeLimit`
    A body over ``max_bytes`` is answered 413 before it is parsed: at once when its declared
    ``Content-Length`` says so, else (chunked) as soon as the bytes counted pass the limit.
    (Starlette's own limiter answers in plain text, which would break the one error shape.)
"""

from __future__ import annotations

from dataclasses import dataclass

import anyio
from starlette.requests import Request
from starlette.types import Message, Receive, Scope, Send

from service.http_middleware import HttpMiddleware
from service.problems.document import FieldError, ProblemError, problem_answer
from service.security import bearer, require_api_key
from service.settings import Settings


def carries_body(scope: Scope) -> bool:
    """Whether the request declares a body: a non-zero ``Content-Length``, or any
    ``Transfer-Encoding`` (chunked)."""
    for name, value in scope["headers"]:
        if name == b"transfer-encoding" or (name == b"content-length" and value.strip() != b"0"):
            return True
    return False


def _content_length(scope: Scope) -> int | None:
    for name, value in scope["headers"]:
        if name == b"content-length":
            return int(value) if value.isdigit() else None
    return None


def _body_refused(status: int, kind: str, title: str, detail: str, reason: str) -> ProblemError:
    """A problem with the body as a whole (field ``request``), answered before all of it was
    read: the connection cannot carry another request, and must not stay busy with the unread
    rest, so the answer closes it."""
    return ProblemError(
        status, kind, title, detail,
        errors=[FieldError(field="request", in_="body", reason=reason)],
        headers={"Connection": "close"},
    )


def body_timeout(seconds: float, *, stalled: bool) -> ProblemError:
    """408: the body sent nothing for ``seconds`` (``stalled``), or was not all there after
    ``seconds``."""
    reason = (
        f"no part of it arrived for {seconds:g} s"
        if stalled
        else f"not all of it arrived within {seconds:g} s"
    )
    return _body_refused(
        408, "body-timeout", "Request body timeout", f"the request body timed out: {reason}",
        reason,
    )


def body_too_large(limit: int) -> ProblemError:
    """413: the body is, or would be, larger than ``limit`` bytes."""
    return _body_refused(
        413, "body-too-large", "Request body too large",
        f"the request body exceeds the limit of {limit} bytes", f"larger than {limit} bytes",
    )


@dataclass
class ApiKeyBeforeBody(HttpMiddleware):
    """ASGI middleware: with keys set, 401 for a request with a body and no accepted key,
    answered from its headers alone."""

    settings: Settings

    async def http(self, scope: Scope, receive: Receive, send: Send) -> None:
        if self.settings.api_keys and carries_body(scope):
            # A Request without receive: reading its body here would fail, not wait.
            request = Request(scope)
            try:
                await require_api_key(self.settings, await bearer(request))
            except ProblemError as refused:
                await problem_answer(refused, request.url.path, close=True)(scope, receive, send)
                return
        await self.app(scope, receive, send)


@dataclass
class BodyReadTimeout(HttpMiddleware):
    """ASGI middleware: 408 when the body stalls ``idle_s`` between two chunks, or is not all
    there ``total_s`` after the request's headers were."""

    idle_s: float
    total_s: float

    async def http(self, scope: Scope, receive: Receive, send: Send) -> None:
        deadline = anyio.current_time() + self.total_s
        body_done = False

        async def timed_receive() -> Message:
            nonlocal body_done
            if body_done:
                # After the body, receive() waits for the client to disconnect: no timeout.
                return await receive()
            total_left = deadline - anyio.current_time()
            with anyio.move_on_after(min(self.idle_s, total_left)):
                message = await receive()
                body_done = message["type"] != "http.request" or not message.get("more_body")
                return message
            stalled = self.idle_s <= total_left
            raise body_timeout(self.idle_s if stalled else self.total_s, stalled=stalled)

        await self.app(scope, timed_receive, send)


@dataclass
class BodySizeLimit(HttpMiddleware):
    """ASGI middleware: 413 for a request body over ``max_bytes``, before it is parsed."""

    max_bytes: int

    async def http(self, scope: Scope, receive: Receive, send: Send) -> None:
        declared = _content_length(scope)
        if declared is not None and declared > self.max_bytes:
            refused = body_too_large(self.max_bytes)
            await problem_answer(refused, Request(scope).url.path)(scope, receive, send)
            return
        received = 0

        async def counting_receive() -> Message:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise body_too_large(self.max_bytes)
            return message

        await self.app(scope, counting_receive, send)
