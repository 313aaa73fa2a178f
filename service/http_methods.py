"""HEAD and OPTIONS on every path, and a true ``Allow`` on every 405 answer.

FastAPI routes answer only the methods they declare, so ``HEAD /health`` (what load balancers
send) was a 405, and each route's 405 listed its own methods only: ``PUT /plans/{id}`` answered
``Allow: GET`` although the path also takes DELETE (its GET and DELETE are two routes). This
middleware, in front of the app:

- answers ``HEAD`` as the ``GET`` of the same path, with the same status and headers (its
  ``Content-Length`` included, as RFC 9110 section 9.3.2 asks) and no body;
- answers ``OPTIONS`` of a path that exists with ``204`` and ``Allow`` (an unknown path stays
  a 404);
- rewrites the ``Allow`` of every 405 to every method the path takes, across its routes.

Nothing is declared in the OpenAPI document: HEAD and OPTIONS are implied by HTTP itself.
"""

from __future__ import annotations

from fastapi.routing import iter_route_contexts
from starlette.responses import Response
from starlette.routing import Match
from starlette.types import Message, Receive, Scope, Send

from service.http_middleware import HttpMiddleware

#: The order ``Allow`` lists methods in: the usual reading order, safe methods first.
METHOD_ORDER = ("GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS")


def allowed_methods(scope: Scope) -> list[str]:
    """Every method the app's routes take at ``scope``'s path, with HEAD wherever GET is and
    OPTIONS (answered here); empty when no route has that path."""
    methods: set[str] = set()
    # iter_route_contexts: FastAPI keeps an included router as one entry of app.routes.
    for route in iter_route_contexts(scope["app"].routes):
        route_methods = getattr(route, "methods", None)
        if route_methods and route.matches(scope)[0] is not Match.NONE:
            methods |= set(route_methods)
    if not methods:
        return []
    methods.add("OPTIONS")
    if "GET" in methods:
        methods.add("HEAD")
    known = {method: rank for rank, method in enumerate(METHOD_ORDER)}
    return sorted(methods, key=lambda m: (known.get(m, len(known)), m))


class HttpMethods(HttpMiddleware):
    """ASGI middleware: HEAD as GET without a body, OPTIONS, and the 405's ``Allow``."""

    async def http(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["method"] == "OPTIONS" and (allowed := allowed_methods(scope)):
            response = Response(status_code=204, headers={"Allow": ", ".join(allowed)})
            await response(scope, receive, send)
            return
        head = scope["method"] == "HEAD"
        if head:
            scope = {**scope, "method": "GET"}

        async def send_as_asked(message: Message) -> None:
            if message["type"] == "http.response.start" and message["status"] == 405:
                allow = ", ".join(allowed_methods(scope)).encode("latin-1")
                headers = [(k, v) for k, v in message.get("headers", []) if k.lower() != b"allow"]
                message = {**message, "headers": [*headers, (b"allow", allow)]}
            elif head and message["type"] == "http.response.body":
                # The headers, Content-Length included, stay those of the GET; the body goes.
                message = {**message, "body": b""}
            await send(message)

        await self.app(scope, receive, send_as_asked)
