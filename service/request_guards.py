"""What a request must show before the server spends anything on its body.

Two ASGI middlewares, in front of the app (and of its body size limit):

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
"""

from __future__ import annotations

import anyio
from starlette.requests import Request
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from service.http_problems import ProblemError, body_timeout, problem_answer
from service.security import bearer, require_api_key
from service.settings import Settings


def carries_body(scope: Scope) -> bool:
    """Whether the request declares a body: a non-zero ``Content-Length``, or any
    ``Transfer-Encoding`` (chunked)."""
    for name, value in scope["headers"]:
        if name == b"transfer-encoding" or (name == b"content-length" and value.strip() != b"0"):
            return True
    return False


class ApiKeyBeforeBody:
    """ASGI middleware: with keys set, 401 for a request with a body and no accepted key,
    answered from its headers alone."""

    def __init__(self, app: ASGIApp, settings: Settings) -> None:
        self.app = app
        self.settings = settings

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http" and self.settings.api_keys and carries_body(scope):
            # A Request without receive: reading its body here would fail, not wait.
            request = Request(scope)
            try:
                await require_api_key(self.settings, await bearer(request))
            except ProblemError as refused:
                await problem_answer(refused, request.url.path, close=True)(scope, receive, send)
                return
        await self.app(scope, receive, send)


class BodyReadTimeout:
    """ASGI middleware: 408 when the body stalls ``idle_s`` between two chunks, or is not all
    there ``total_s`` after the request's headers were."""

    def __init__(self, app: ASGIApp, idle_s: float, total_s: float) -> None:
        self.app = app
        self.idle_s = idle_s
        self.total_s = total_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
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
