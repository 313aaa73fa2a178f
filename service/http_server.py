"""The HTTP server's own guard: a request's line and headers must arrive within a timeout.

uvicorn closes an idle keep-alive connection (``timeout_keep_alive``), but not a connection that
was opened and sent nothing, nor one whose request line and headers arrive a byte at a time
(slowloris): each holds a socket and a slot of ``limit_concurrency`` for as long as its client
likes, and enough of them keep every other client out. uvicorn has no setting for it, so
:func:`header_timeout_protocol` makes its h11 protocol close a connection whose next request's
headers are not complete ``seconds`` after the connection opened or that request's first byte
came. Nothing is answered: there is no request yet to answer.

The body has its timeout in the app (:class:`service.request_guards.BodyReadTimeout`), which
can answer it with a problem document.

This subclasses uvicorn's h11 protocol, the one it picks when ``httptools`` is not installed (it
is not among curveplan's dependencies), so serving with it changes nothing else.
"""

from __future__ import annotations

import asyncio
from typing import ClassVar

import h11
from uvicorn.protocols.http.h11_impl import H11Protocol


class HeaderTimeoutH11Protocol(H11Protocol):
    """uvicorn's h11 protocol, closing connections whose request headers take longer than
    :attr:`header_timeout_s` (see :func:`header_timeout_protocol`)."""

    header_timeout_s: ClassVar[float] = 10.0
    _header_timer: asyncio.TimerHandle | None = None

    def connection_made(self, transport: asyncio.BaseTransport) -> None:  # type: ignore[override]
        super().connection_made(transport)  # type: ignore[arg-type]
        self._start_header_timer()

    def data_received(self, data: bytes) -> None:
        # Bytes while no request is under way begin the next request (after a keep-alive pause).
        if self.conn.their_state is h11.IDLE:
            self._start_header_timer()
        super().data_received(data)
        if self.conn.their_state is not h11.IDLE:  # the headers are in: the request is the app's
            self._stop_header_timer()

    def connection_lost(self, exc: Exception | None) -> None:
        self._stop_header_timer()
        super().connection_lost(exc)

    def _start_header_timer(self) -> None:
        if self._header_timer is None:
            self._header_timer = self.loop.call_later(self.header_timeout_s, self._headers_late)

    def _stop_header_timer(self) -> None:
        if self._header_timer is not None:
            self._header_timer.cancel()
            self._header_timer = None

    def _headers_late(self) -> None:
        self._header_timer = None
        if self.conn.their_state is h11.IDLE and not self.transport.is_closing():
            self.logger.debug("closing a connection whose request headers took too long")
            self.transport.close()


def header_timeout_protocol(seconds: float) -> type[HeaderTimeoutH11Protocol]:
    """The protocol class for ``uvicorn.run(http=...)`` with a ``seconds`` header timeout."""
    return type(
        "HeaderTimeoutH11Protocol", (HeaderTimeoutH11Protocol,), {"header_timeout_s": seconds}
    )
