"""The base of the service's ASGI middlewares: each acts on HTTP requests only.

A middleware subclasses :class:`HttpMiddleware` as a dataclass whose fields are its settings
(``app.add_middleware(BodySizeLimit, max_bytes=...)``) and writes :meth:`~HttpMiddleware.http`;
the lifespan's messages pass to the app untouched, which every middleware would otherwise have
to remember.
"""

from __future__ import annotations

from dataclasses import dataclass

from starlette.types import ASGIApp, Receive, Scope, Send


@dataclass
class HttpMiddleware:
    """An ASGI middleware in front of ``app``, called for each HTTP request (:meth:`http`)."""

    app: ASGIApp

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            await self.http(scope, receive, send)
        else:
            await self.app(scope, receive, send)

    async def http(self, scope: Scope, receive: Receive, send: Send) -> None:
        """Handle one HTTP request, passing it on to ``self.app`` or answering it."""
        raise NotImplementedError
